// NoneStrategy (`none`, baseline): no reaction. sd = sn at every sample, bitwise; contact detection
// (ContactDetector) still runs and is reported, so its tc can be compared with the other
// strategies.
#pragma once

#include <memory>
#include <string_view>

#include "refshape/shaper/contact_detector.h"
#include "refshape/shaper/reference_strategy.h"
#include "refshape/shaper/strategy_params.h"

namespace refshape::shaper {

class NoneStrategy final : public ReferenceStrategy {
 public:
  // Throws std::invalid_argument if fth is not a finite number >= 0.
  explicit NoneStrategy(double fth);

  const Vec3& Step(double t, const Vec3& sn, const Vec3& force) noexcept override;
  void Reset() noexcept override;
  bool detected() const noexcept override { return detector_.detected(); }
  double t_detect() const noexcept override { return detector_.t_detect(); }
  std::string_view name() const noexcept override;  // NoneKind::kName

  const ContactDetector& detector() const noexcept { return detector_; }

 private:
  ContactDetector detector_;
  Vec3 sd_ = Vec3::Zero();
};

// The descriptor of `none` (reference_strategy.h "ReferenceStrategyKind"): its name, no
// parameters (no block in the scenario) and its factory.
struct NoneKind {
  static constexpr std::string_view kName = "none";
  using Params = NoParams;
  static std::unique_ptr<ReferenceStrategy> Make(double fth, const Params&) {
    return std::make_unique<NoneStrategy>(fth);
  }
};

inline std::string_view NoneStrategy::name() const noexcept { return NoneKind::kName; }

}  // namespace refshape::shaper
