// Parameters of the reference-level reaction strategies (docs/law.md): plain structs with documented
// defaults, each with its Serialize (every field with its range, refshape/io/config_archive.h: the
// scenario reader and the validators below check those same ranges). Each strategy's descriptor
// (its name, its parameter struct and its factory) is in its own header; the scenario's list of
// strategies is the simulator's registry (sim/strategy_registry.h).
//
// Every strategy detects contact with the same ContactDetector and the same threshold fth (the gate
// |F_i| >= fth, first passing sample = tc, latched until Reset). The equations of each strategy are
// documented in its own header (none_strategy.h, stop_strategy.h, admittance_strategy.h,
// impedance_strategy.h, retract_strategy.h, shaper_strategy.h).
//
// `float` and `reflex` are torque-level controller modes and live in sim/; they are not listed
// here.
#pragma once

#include <string>

#include "refshape/shaper/reference_shaper.h"

namespace refshape::shaper {

// The parameters of a strategy that has none (none, stop): no block in the scenario.
struct NoParams {
  template <class Archive>
  void Serialize(Archive*) {}
};

// admittance: sd' = Df / k_a from detection on (see admittance_strategy.h).
struct AdmittanceParams {
  // Damping of the reference [N s/m] per world axis, > 0. 50 N s/m = the shaper's default k, so
  // that admittance and shaper differ only by the shaper's C1 switch If(z).
  Vec3 k_a = Vec3::Constant(50.0);

  template <class Archive>
  void Serialize(Archive* a) {
    a->VisitPerAxis("k_a", &k_a, io::Range::Positive("N*s/m"));
  }
};

// impedance: sd = sn + e, M e'' + D e' + K e = Df (see impedance_strategy.h). Per world axis, > 0.
// Defaults: K = 100 N/m gives 1 cm of static deflection per newton (the paper's human-contact peak
// forces are 0.76-1.64 N and its after-contact displacements 1-2 cm); D = 50 N s/m = the shaper's
// k, so that just after contact (t - tc << D/K = 0.5 s) the yield rate F/D equals the shaper's F/k;
// M = D^2 / (4K) = 6.25 kg makes it critically damped: natural frequency wn = sqrt(K/M) = 4 rad/s
// (0.64 Hz), damping ratio zeta = D / (2 sqrt(K M)) = 1, time constant 1/wn = 0.25 s.
struct ImpedanceParams {
  Vec3 m = Vec3::Constant(6.25);   // virtual mass [kg]
  Vec3 d = Vec3::Constant(50.0);   // virtual damping [N s/m]
  Vec3 k = Vec3::Constant(100.0);  // virtual stiffness [N/m]

  template <class Archive>
  void Serialize(Archive* a) {
    a->VisitPerAxis("m", &m, io::Range::Positive("kg"));
    a->VisitPerAxis("d", &d, io::Range::Positive("N*s/m"));
    a->VisitPerAxis("k", &k, io::Range::Positive("N/m"));
  }
};

// retract: on detection, move d_r along n = F(tc)/|F(tc)| over T_r on a rest-to-rest quintic, then
// freeze (see retract_strategy.h). Defaults after [8]'s "accelerated away, then freezes": d_r =
// 0.02 m, about twice the paper's after-contact displacement (0.0107 m at 0.1 m/s), enough to clear
// the contact; T_r = 0.2 s puts the peak retract speed 1.875 d_r / T_r = 0.19 m/s under the 0.25
// m/s "reduced speed" of ISO 10218-1, with peak acceleration 5.77 d_r / T_r^2 = 2.9 m/s^2.
struct RetractParams {
  double distance = 0.02;  // d_r [m], finite > 0
  double duration = 0.2;   // T_r [s], finite > 0

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("distance", &distance, io::Range::Positive("m"));
    a->Visit("duration", &duration, io::Range::Positive("s"));
  }
};

// Each returns empty when valid; otherwise one sentence naming the parameter, the value and the
// allowed range, e.g. "k_a[1] = -2 is out of range: must be a finite number > 0 (N*s/m)".
std::string ValidateAdmittanceParams(const AdmittanceParams& params);
std::string ValidateImpedanceParams(const ImpedanceParams& params);
std::string ValidateRetractParams(const RetractParams& params);
// For the control period dt [s] (known only when the scenario is set up): empty when the
// semi-implicit Euler step of impedance_strategy.h is stable on every axis, i.e.
// (dt wn)^2 + 2 dt d/m < 4 with wn^2 = k/m; otherwise a sentence naming the axis, m, d, k and dt.
std::string ValidateImpedanceSampling(const ImpedanceParams& params, double dt);
}  // namespace refshape::shaper
