#include "refshape/shaper/admittance_strategy.h"

#include <cmath>
#include <stdexcept>

namespace refshape::shaper {
namespace {

const AdmittanceParams& Checked(const AdmittanceParams& params) {
  if (std::string err = ValidateAdmittanceParams(params); !err.empty())
    throw std::invalid_argument(err);
  return params;
}

}  // namespace

AdmittanceStrategy::AdmittanceStrategy(double fth, const AdmittanceParams& params)
    : detector_(fth), params_(Checked(params)), inv_k_a_(params.k_a.cwiseInverse()) {}

const Vec3& AdmittanceStrategy::Step(double t, const Vec3& sn, const Vec3& force) noexcept {
  const double dt = std::isnan(t_prev_) ? 0.0 : t - t_prev_;
  t_prev_ = t;
  const bool detected_now = detector_.Update(t, force);
  if (!detector_.detected() || detected_now) {
    sd_ = sn;  // sd(tc) = sn(tc); the detection sample integrates nothing
  } else {
    // Same operation order as ReferenceShaper's x (eq. 4): the two agree bitwise (tested).
    const Vec3& df = detector_.gated_force();
    for (int i = 0; i < 3; ++i) sd_[i] += dt * df[i] * inv_k_a_[i];
  }
  return sd_;
}

void AdmittanceStrategy::Reset() noexcept { detector_.Reset(); }

}  // namespace refshape::shaper
