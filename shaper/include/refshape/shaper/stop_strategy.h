// StopStrategy (`stop`, after [6]): on detection the reference is held where it was.
//
//   sd(t) = sn(t)    for t <  tc
//   sd(t) = sn(tc)   for t >= tc, until Reset()  (whatever sn and F do afterwards)
//
// The reference velocity jumps from sn'(tc) to 0 at tc (the controller brakes as hard as its gains
// allow); the contact force at tc stays applied, since the robot neither yields nor retreats.
#pragma once

#include <memory>
#include <string_view>

#include "refshape/shaper/contact_detector.h"
#include "refshape/shaper/reference_strategy.h"
#include "refshape/shaper/strategy_params.h"

namespace refshape::shaper {

class StopStrategy final : public ReferenceStrategy {
 public:
  // Throws std::invalid_argument if fth is not a finite number >= 0.
  explicit StopStrategy(double fth);

  const Vec3& Step(double t, const Vec3& sn, const Vec3& force) noexcept override;
  void Reset() noexcept override;
  bool detected() const noexcept override { return detector_.detected(); }
  double t_detect() const noexcept override { return detector_.t_detect(); }
  std::string_view name() const noexcept override;  // StopKind::kName

  const ContactDetector& detector() const noexcept { return detector_; }

 private:
  ContactDetector detector_;
  Vec3 sd_ = Vec3::Zero();  // sn while not detected, then sn(tc)
};

// The descriptor of `stop` (reference_strategy.h "ReferenceStrategyKind"): its name, no
// parameters (no block in the scenario) and its factory.
struct StopKind {
  static constexpr std::string_view kName = "stop";
  using Params = NoParams;
  static std::unique_ptr<ReferenceStrategy> Make(double fth, const Params&) {
    return std::make_unique<StopStrategy>(fth);
  }
};

inline std::string_view StopStrategy::name() const noexcept { return StopKind::kName; }

}  // namespace refshape::shaper
