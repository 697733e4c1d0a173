#include "refshape/shaper/reference_strategy.h"

namespace refshape::shaper {

ReferenceStrategy::~ReferenceStrategy() = default;

}  // namespace refshape::shaper
