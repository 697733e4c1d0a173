// The embedded controllers a scenario can name (`controller.type`): one descriptor per controller,
// listed in one table (sim/src/controller_registry.cc).
//
// A descriptor (ControllerKind) is the controller's name, the law of the embedded controller it runs
// (embedded_controller.h), its own parameters (a struct with Serialize whose keys sit in the
// `controller` mapping itself, e.g. computed_torque's bandwidth and damping_ratio; or none), and how
// it turns them and the robot profile's gains into the controller's gains. The scenario reader takes
// the names from here; the scenario holds every kind's parameters (ControllerScenarioConfig,
// scenario.h); the simulation asks the chosen kind for the gains and, when they are refused, for how
// they were made.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "refshape/io/range.h"
#include "refshape/sim/embedded_controller.h"
#include "refshape/sim/erased_config.h"

namespace refshape::sim {

// The index of a kind in the table (its position in the names), as the scenario holds it.
enum class ControllerKindId : int {};

// computed_torque: the error dynamics e'' + 2 zeta w e' + w^2 e = 0, w = 2 pi bandwidth, every joint
// (the keys controller.bandwidth and controller.damping_ratio).
struct ComputedTorqueParams {
  double bandwidth = 20.0;     // natural frequency [Hz]
  double damping_ratio = 0.7;  // zeta [-]

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("bandwidth", &bandwidth, io::Range::OpenClosed(0.0, 1000.0, "Hz"));
    a->Visit("damping_ratio", &damping_ratio, io::Range::OpenClosed(0.0, 10.0));
  }
};

// What a kind's gains are made from.
struct ControllerGainsInput {
  Eigen::VectorXd profile_kp, profile_kd;  // the robot profile's joint PD gains [N m/rad], [N m s/rad]
  double kp_scale = 1.0, kd_scale = 1.0;   // controller.kp_scale, controller.kd_scale
};

struct ControllerKind {
  std::string name;                            // controller.type
  ControllerType law = ControllerType::kPdGravity;  // the embedded controller's law: its row of EmbeddedController::Laws()
  std::optional<ErasedConfig> params;          // the default parameters (keys in `controller`); nullopt: none
  // The gains (kp, kd, one entry per joint of the profile) for these parameters (null: none).
  std::pair<Eigen::VectorXd, Eigen::VectorXd> (*gains)(const ErasedConfig* params, const ControllerGainsInput& in) = nullptr;
  // How the gains were made, for the message that refuses them (" (...)", or empty), and whether
  // they are the scenario's (else the profile's: the message names that file).
  std::string (*explain)(const ErasedConfig* params, const ControllerGainsInput& in) = nullptr;
  bool (*from_scenario)(const ControllerGainsInput& in) = nullptr;
};

class ControllerRegistry {
 public:
  static const ControllerRegistry& Global();

  const ControllerKind* Find(std::string_view name) const noexcept;
  const ControllerKind& kind(ControllerKindId id) const { return kinds_.at(static_cast<std::size_t>(id)); }
  std::size_t size() const noexcept { return kinds_.size(); }
  io::ChoiceNames<ControllerKindId> names() const noexcept { return names_; }

 private:
  ControllerRegistry();
  std::vector<ControllerKind> kinds_;
  std::vector<std::pair<ControllerKindId, std::string_view>> names_;
};

}  // namespace refshape::sim
