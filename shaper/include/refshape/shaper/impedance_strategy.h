// ImpedanceStrategy (`impedance`, [7]-like): a compliant offset e that RETURNS to zero when the
// force vanishes, so the robot goes back to its nominal path (and presses on a persistent obstacle
// again).
//
//   sd_i = sn_i + e_i,    M_i e_i'' + D_i e_i' + K_i e_i = Df_i      per world axis       [m]
//   Df_i = F_i if |F_i| >= fth else 0 (the common gate);  e = e' = 0 until detection
//
// With M, D, K > 0 the response is stable; natural frequency wn = sqrt(K/M) [rad/s], damping ratio
// zeta = D / (2 sqrt(K M)). Under a constant force the static deflection is e = F/K; after the
// force vanishes, a critically damped axis (zeta = 1) decays as e(s) = (e0 + (v0 + wn e0) s)
// exp(-wn s). Note (honest numbers): such a decay is at 4% of e0 after 5/wn and below 1e-4 of e0
// only after about 11.6/wn (for v0 = 0); the defaults (strategy_params.h) have 1/wn = 0.25 s.
//
// Discrete time (semi-implicit, a.k.a. symplectic, Euler; dt from the sample clock):
//   detection sample:  e = e' = 0, nothing integrated (sd(tc) = sn(tc))
//   later samples:     e' += dt (Df - D e' - K e) / M;   e += dt e'
// Its fixed point is exactly e = Df/K, e' = 0. The step matrix has determinant 1 - dt D/M and trace
// 2 - (dt wn)^2 - dt D/M, so it is stable iff (dt wn)^2 + 2 dt D/M < 4 (Jury); at the defaults and
// 1 kHz that sum is 0.016 (ValidateImpedanceSampling checks it for a given dt at setup). Before
// detection sd = sn bitwise.
//
// sd is C1 at tc (e' starts at 0): only its acceleration jumps, by Df/M.
#pragma once

#include <memory>
#include <string_view>

#include <limits>
#include <string>

#include "refshape/shaper/contact_detector.h"
#include "refshape/shaper/reference_strategy.h"
#include "refshape/shaper/strategy_params.h"

namespace refshape::shaper {

struct ImpedanceState {
  Vec3 e = Vec3::Zero();      // offset from the nominal [m]
  Vec3 e_dot = Vec3::Zero();  // its rate [m/s]
  Vec3 sd = Vec3::Zero();     // sn + e [m]
};

class ImpedanceStrategy final : public ReferenceStrategy {
 public:
  // Throws std::invalid_argument naming the bad parameter (fth, m[i], d[i] or k[i]).
  ImpedanceStrategy(double fth, const ImpedanceParams& params);

  const Vec3& Step(double t, const Vec3& sn, const Vec3& force) noexcept override;
  void Reset() noexcept override;
  bool detected() const noexcept override { return detector_.detected(); }
  double t_detect() const noexcept override { return detector_.t_detect(); }
  std::string_view name() const noexcept override;  // ImpedanceKind::kName

  const ImpedanceParams& params() const noexcept { return params_; }
  const ImpedanceState& state() const noexcept { return state_; }
  const ContactDetector& detector() const noexcept { return detector_; }

 private:
  ContactDetector detector_;
  ImpedanceParams params_;
  Vec3 inv_m_;
  double t_prev_ = std::numeric_limits<double>::quiet_NaN();
  ImpedanceState state_;
};

// The descriptor of `impedance` (reference_strategy.h "ReferenceStrategyKind"): its name, its
// parameters (strategy.impedance.*) and its factory.
struct ImpedanceKind {
  static constexpr std::string_view kName = "impedance";
  using Params = ImpedanceParams;
  static std::unique_ptr<ReferenceStrategy> Make(double fth, const Params& params) {
    return std::make_unique<ImpedanceStrategy>(fth, params);
  }
  // The semi-implicit Euler step is stable only below a bound on the control period.
  static std::string CheckControlPeriod(const Params& params, double dt) {
    return ValidateImpedanceSampling(params, dt);
  }
};

inline std::string_view ImpedanceStrategy::name() const noexcept { return ImpedanceKind::kName; }

}  // namespace refshape::shaper
