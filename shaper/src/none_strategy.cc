#include "refshape/shaper/none_strategy.h"

namespace refshape::shaper {

NoneStrategy::NoneStrategy(double fth) : detector_(fth) {}

const Vec3& NoneStrategy::Step(double t, const Vec3& sn, const Vec3& force) noexcept {
  detector_.Update(t, force);
  sd_ = sn;
  return sd_;
}

void NoneStrategy::Reset() noexcept { detector_.Reset(); }

}  // namespace refshape::shaper
