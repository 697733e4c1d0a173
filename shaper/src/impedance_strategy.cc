#include "refshape/shaper/impedance_strategy.h"

#include <cmath>
#include <stdexcept>

namespace refshape::shaper {
namespace {

const ImpedanceParams& Checked(const ImpedanceParams& params) {
  if (std::string err = ValidateImpedanceParams(params); !err.empty())
    throw std::invalid_argument(err);
  return params;
}

}  // namespace

ImpedanceStrategy::ImpedanceStrategy(double fth, const ImpedanceParams& params)
    : detector_(fth), params_(Checked(params)), inv_m_(params.m.cwiseInverse()) {}

const Vec3& ImpedanceStrategy::Step(double t, const Vec3& sn, const Vec3& force) noexcept {
  const double dt = std::isnan(t_prev_) ? 0.0 : t - t_prev_;
  t_prev_ = t;
  ImpedanceState& s = state_;
  const bool detected_now = detector_.Update(t, force);
  if (!detector_.detected() || detected_now) {
    s.e.setZero();  // e = e' = 0 until detection; the detection sample integrates nothing
    s.e_dot.setZero();
    s.sd = sn;
    return s.sd;
  }
  const Vec3& df = detector_.gated_force();
  for (int i = 0; i < 3; ++i) {
    // Semi-implicit Euler: the new rate first, then the offset with the new rate.
    const double e_ddot = (df[i] - params_.d[i] * s.e_dot[i] - params_.k[i] * s.e[i]) * inv_m_[i];
    s.e_dot[i] += dt * e_ddot;
    s.e[i] += dt * s.e_dot[i];
    s.sd[i] = sn[i] + s.e[i];
  }
  return s.sd;
}

void ImpedanceStrategy::Reset() noexcept {
  detector_.Reset();
  state_.e.setZero();
  state_.e_dot.setZero();
}

}  // namespace refshape::shaper
