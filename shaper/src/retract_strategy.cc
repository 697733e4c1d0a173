#include "refshape/shaper/retract_strategy.h"

#include <stdexcept>

#include "refshape/shaper/switching.h"

namespace refshape::shaper {
namespace {

const RetractParams& Checked(const RetractParams& params) {
  if (std::string err = ValidateRetractParams(params); !err.empty())
    throw std::invalid_argument(err);
  return params;
}

}  // namespace

RetractStrategy::RetractStrategy(double fth, const RetractParams& params)
    : detector_(fth), params_(Checked(params)) {}

const Vec3& RetractStrategy::Step(double t, const Vec3& sn, const Vec3& force) noexcept {
  RetractState& s = state_;
  const bool detected_now = detector_.Update(t, force);
  if (!detector_.detected()) {
    s.sd = sn;
    return s.sd;
  }
  if (detected_now) {
    // |F| > 0 here: some axis passed the gate, |F_i| >= fth, with F_i != 0.
    s.start = sn;
    s.direction = force / force.norm();
    s.progress = 0.0;
    s.sd = sn;
    return s.sd;
  }
  if (s.progress < 1.0) {
    // S(u) is exactly 1 for u >= 1 (switching.h): the reference then freezes at start + d_r n.
    s.progress = SwitchValue(Switching::kQuintic, (t - detector_.t_detect()) / params_.duration);
    s.sd = s.start + (params_.distance * s.progress) * s.direction;
  }
  return s.sd;
}

void RetractStrategy::Reset() noexcept {
  detector_.Reset();
  state_.start.setZero();
  state_.direction.setZero();
  state_.progress = 0.0;
}

}  // namespace refshape::shaper
