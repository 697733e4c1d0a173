// NoneStrategy (`none`, baseline): no reaction. sd = sn at every sample, bitwise; contact detection
// (ContactDetector) still runs and is reported, so its tc can be compared with the other
// strategies.
#pragma once

#include "refshape/shaper/contact_detector.h"
#include "refshape/shaper/reference_strategy.h"

namespace refshape::shaper {

class NoneStrategy final : public ReferenceStrategy {
 public:
  // Throws std::invalid_argument if fth is not a finite number >= 0.
  explicit NoneStrategy(double fth);

  const Vec3& Step(double t, const Vec3& sn, const Vec3& force) noexcept override;
  void Reset() noexcept override;
  bool detected() const noexcept override { return detector_.detected(); }
  double t_detect() const noexcept override { return detector_.t_detect(); }
  std::string_view name() const noexcept override { return "none"; }

  const ContactDetector& detector() const noexcept { return detector_; }

 private:
  ContactDetector detector_;
  Vec3 sd_ = Vec3::Zero();
};

}  // namespace refshape::shaper
