// ShaperStrategy (`shaper`, the paper): ReferenceShaper (eqs. 2-11, reference_shaper.h) behind the
// ReferenceStrategy interface. The law is unchanged; detected() is the shaper's latch and
// t_detect() its tc. ReferenceShaper keeps its own inline gate and latch, which follow the same
// rule as ContactDetector (tests check that both detect at the same sample).
#pragma once

#include <memory>
#include <string_view>

#include "refshape/shaper/reference_shaper.h"
#include "refshape/shaper/reference_strategy.h"

namespace refshape::shaper {

class ShaperStrategy final : public ReferenceStrategy {
 public:
  // Throws std::invalid_argument if ValidateShaperParams(params) is not empty.
  explicit ShaperStrategy(const ShaperParams& params) : shaper_(params) {}

  const Vec3& Step(double t, const Vec3& sn, const Vec3& force) noexcept override {
    return shaper_.Step(t, sn, force);
  }
  void Reset() noexcept override { shaper_.Reset(); }
  bool detected() const noexcept override { return shaper_.state().latched; }
  double t_detect() const noexcept override { return shaper_.state().t_contact; }
  std::string_view name() const noexcept override;  // ShaperKind::kName
  const ShaperState* shaper_state() const noexcept override { return &shaper_.state(); }

  const ReferenceShaper& shaper() const noexcept { return shaper_; }

 private:
  ReferenceShaper shaper_;
};

// The descriptor of `shaper` (reference_strategy.h "ReferenceStrategyKind"): its name, its
// parameters (strategy.shaper.*; its fth is replaced by the common one) and its factory.
struct ShaperKind {
  static constexpr std::string_view kName = "shaper";
  using Params = ShaperParams;
  static std::unique_ptr<ReferenceStrategy> Make(double fth, const Params& params) {
    ShaperParams p = params;
    p.fth = fth;  // one threshold for every strategy
    return std::make_unique<ShaperStrategy>(p);
  }
};

inline std::string_view ShaperStrategy::name() const noexcept { return ShaperKind::kName; }

}  // namespace refshape::shaper
