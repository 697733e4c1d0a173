// RetractStrategy (`retract`, [8]-like): on detection the reference is moved away along the contact
// force by a fixed distance on a rest-to-rest quintic, then frozen.
//
//   n     = F(tc) / |F(tc)|          unit direction, fixed at tc (the RAW measured force at the
//                                     detection sample, all three axes; |F(tc)| >= fth > 0 there)
//   sd(t) = sn(t)                                          t <  tc
//   sd(t) = sn(tc) + d_r S((t - tc) / T_r) n               t >= tc, S(u) = 10u^3 - 15u^4 + 6u^5,
//                                                          S = 1 for u >= 1: frozen at sn(tc) + d_r
//                                                          n
//
// F is the force of the environment ON the robot, so +n points away from the obstacle. S is the
// switching quintic of switching.h: S' = S'' = 0 at both ends, so the retract starts and ends at
// rest and is C2 in between; peak speed 1.875 d_r / T_r at u = 1/2, peak acceleration (10/sqrt 3)
// d_r/T_r^2. At tc itself the reference velocity jumps from sn'(tc) to 0 (the nominal is abandoned
// at once, as in `stop`). The force after tc is ignored: a second contact during or after the
// retract is not reacted to until Reset().
#pragma once

#include <memory>
#include <string_view>

#include <limits>

#include "refshape/shaper/contact_detector.h"
#include "refshape/shaper/reference_strategy.h"
#include "refshape/shaper/strategy_params.h"

namespace refshape::shaper {

struct RetractState {
  Vec3 start = Vec3::Zero();      // sn(tc) [m]
  Vec3 direction = Vec3::Zero();  // n [-], unit once detected
  double progress = 0.0;          // S((t - tc) / T_r) [-], 1 once frozen
  Vec3 sd = Vec3::Zero();         // [m]
};

class RetractStrategy final : public ReferenceStrategy {
 public:
  // Throws std::invalid_argument naming the bad parameter (fth, distance or duration).
  RetractStrategy(double fth, const RetractParams& params);

  const Vec3& Step(double t, const Vec3& sn, const Vec3& force) noexcept override;
  void Reset() noexcept override;
  bool detected() const noexcept override { return detector_.detected(); }
  double t_detect() const noexcept override { return detector_.t_detect(); }
  std::string_view name() const noexcept override;  // RetractKind::kName

  const RetractParams& params() const noexcept { return params_; }
  const RetractState& state() const noexcept { return state_; }
  const ContactDetector& detector() const noexcept { return detector_; }

 private:
  ContactDetector detector_;
  RetractParams params_;
  RetractState state_;
};

// The descriptor of `retract` (reference_strategy.h "ReferenceStrategyKind"): its name, its
// parameters (strategy.retract.*) and its factory.
struct RetractKind {
  static constexpr std::string_view kName = "retract";
  using Params = RetractParams;
  static std::unique_ptr<ReferenceStrategy> Make(double fth, const Params& params) {
    return std::make_unique<RetractStrategy>(fth, params);
  }
};

inline std::string_view RetractStrategy::name() const noexcept { return RetractKind::kName; }

}  // namespace refshape::shaper
