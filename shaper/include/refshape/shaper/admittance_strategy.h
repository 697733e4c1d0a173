// AdmittanceStrategy (`admittance`, after [6]): from detection on, the reference yields to the
// force at once, with no smooth switch. It is the reference shaper with If jumping from 0 to 1 at
// tc:
//
//   sd(t) = sn(t)                               t <  tc
//   sd(tc) = sn(tc),  sd_i' = Df_i / k_a_i      t >= tc, Df_i = F_i if |F_i| >= fth else 0   [m]
//
// Discrete time: the detection sample sets sd = sn(tc) and integrates nothing; each later sample
// does sd_i += dt Df_i / k_a_i (explicit Euler, as the shaper's x in eq. 4).
//
// Why the GATED force after detection (and not the raw F): (a) it is exactly the shaper's x (eq.
// 4), so admittance vs shaper isolates the C1 switch If(z) and nothing else; (b) once the contact
// is lost the reference stops (|F| < fth gives sd' = 0) instead of integrating sensor noise and
// bias into a random-walk drift (0.1 N of bias at k_a = 50 N s/m would drift 2 mm/s forever).
//
// What the baseline shows: the reference velocity jumps at tc from sn'(tc) to Df(tc+)/k_a, i.e. by
// |sn'(tc)| + |F|/k_a when F opposes the motion (the shaper keeps sd' continuous: Corollary 1).
#pragma once

#include <memory>
#include <string_view>

#include <limits>

#include "refshape/shaper/contact_detector.h"
#include "refshape/shaper/reference_strategy.h"
#include "refshape/shaper/strategy_params.h"

namespace refshape::shaper {

class AdmittanceStrategy final : public ReferenceStrategy {
 public:
  // Throws std::invalid_argument naming the bad parameter (fth or k_a[i]).
  AdmittanceStrategy(double fth, const AdmittanceParams& params);

  const Vec3& Step(double t, const Vec3& sn, const Vec3& force) noexcept override;
  void Reset() noexcept override;
  bool detected() const noexcept override { return detector_.detected(); }
  double t_detect() const noexcept override { return detector_.t_detect(); }
  std::string_view name() const noexcept override;  // AdmittanceKind::kName

  const AdmittanceParams& params() const noexcept { return params_; }
  const ContactDetector& detector() const noexcept { return detector_; }

 private:
  ContactDetector detector_;
  AdmittanceParams params_;
  Vec3 inv_k_a_;
  double t_prev_ = std::numeric_limits<double>::quiet_NaN();
  Vec3 sd_ = Vec3::Zero();
};

// The descriptor of `admittance` (reference_strategy.h "ReferenceStrategyKind"): its name, its
// parameters (strategy.admittance.*) and its factory.
struct AdmittanceKind {
  static constexpr std::string_view kName = "admittance";
  using Params = AdmittanceParams;
  static std::unique_ptr<ReferenceStrategy> Make(double fth, const Params& params) {
    return std::make_unique<AdmittanceStrategy>(fth, params);
  }
};

inline std::string_view AdmittanceStrategy::name() const noexcept { return AdmittanceKind::kName; }

}  // namespace refshape::shaper
