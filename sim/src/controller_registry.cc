#include "refshape/sim/controller_registry.h"

#include <numbers>

#include "refshape/io/number_text.h"

namespace refshape::sim {
namespace {

// pd_gravity: tau = Kp (q_ref - q) + Kd (qd_ref - qd) + G(q) with the profile's joint gains, times
// the scales.
ControllerKind PdGravityController() {
  ControllerKind k;
  k.name = "pd_gravity";
  k.law = ControllerType::kPdGravity;
  k.gains = [](const ErasedConfig*, const ControllerGainsInput& in) {
    return std::pair<Eigen::VectorXd, Eigen::VectorXd>(in.profile_kp * in.kp_scale, in.profile_kd * in.kd_scale);
  };
  k.explain = [](const ErasedConfig*, const ControllerGainsInput& in) -> std::string {
    if (in.kp_scale == 1.0 && in.kd_scale == 1.0) return {};
    return " (the profile's gains times controller.kp_scale = " + io::ShortNumberText(in.kp_scale) +
           ", controller.kd_scale = " + io::ShortNumberText(in.kd_scale) + ")";
  };
  k.from_scenario = [](const ControllerGainsInput& in) { return in.kp_scale != 1.0 || in.kd_scale != 1.0; };
  return k;
}

const ComputedTorqueParams& ComputedTorqueOf(const ErasedConfig* params) {
  static const ComputedTorqueParams kDefault;
  const ComputedTorqueParams* p = params ? params->get<ComputedTorqueParams>() : nullptr;
  return p ? *p : kDefault;
}

ControllerKind ComputedTorqueController() {
  ControllerKind k;
  k.name = "computed_torque";
  k.law = ControllerType::kComputedTorque;
  k.params.emplace(ComputedTorqueParams{});
  k.gains = [](const ErasedConfig* params, const ControllerGainsInput& in) {
    const ComputedTorqueParams& p = ComputedTorqueOf(params);
    const auto n = in.profile_kp.size();
    const double w = 2.0 * std::numbers::pi * p.bandwidth;  // [rad/s]
    return std::pair<Eigen::VectorXd, Eigen::VectorXd>(Eigen::VectorXd::Constant(n, w * w * in.kp_scale),
                                                       Eigen::VectorXd::Constant(n, 2.0 * p.damping_ratio * w * in.kd_scale));
  };
  k.explain = [](const ErasedConfig* params, const ControllerGainsInput& in) -> std::string {
    const ComputedTorqueParams& p = ComputedTorqueOf(params);
    return " (controller.type = computed_torque: Kp = (2 pi controller.bandwidth)^2 * controller.kp_scale, "
           "Kd = 2 controller.damping_ratio (2 pi controller.bandwidth) * controller.kd_scale with "
           "controller.bandwidth = " + io::ShortNumberText(p.bandwidth) + " Hz, controller.damping_ratio = " +
           io::ShortNumberText(p.damping_ratio) + ", controller.kp_scale = " + io::ShortNumberText(in.kp_scale) +
           ", controller.kd_scale = " + io::ShortNumberText(in.kd_scale) + ")";
  };
  k.from_scenario = [](const ControllerGainsInput&) { return true; };
  return k;
}

}  // namespace

// The controllers of the scenario, in the order messages list them: one line per controller.
ControllerRegistry::ControllerRegistry() {
  kinds_.push_back(PdGravityController());
  kinds_.push_back(ComputedTorqueController());
  for (std::size_t i = 0; i < kinds_.size(); ++i) names_.emplace_back(static_cast<ControllerKindId>(i), kinds_[i].name);
}

const ControllerRegistry& ControllerRegistry::Global() {
  static const ControllerRegistry* registry = new ControllerRegistry;  // never destroyed
  return *registry;
}

const ControllerKind* ControllerRegistry::Find(std::string_view name) const noexcept {
  for (const ControllerKind& k : kinds_)
    if (k.name == name) return &k;
  return nullptr;
}

}  // namespace refshape::sim
