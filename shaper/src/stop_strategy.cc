#include "refshape/shaper/stop_strategy.h"

namespace refshape::shaper {

StopStrategy::StopStrategy(double fth) : detector_(fth) {}

const Vec3& StopStrategy::Step(double t, const Vec3& sn, const Vec3& force) noexcept {
  const bool detected_now = detector_.Update(t, force);
  // Until detection sd follows sn; the detection sample takes sn(tc) and from then on sd is kept.
  if (!detector_.detected() || detected_now) sd_ = sn;
  return sd_;
}

void StopStrategy::Reset() noexcept { detector_.Reset(); }

}  // namespace refshape::shaper
