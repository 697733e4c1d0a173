// Scenario: one simulated experiment, composed of the components' configs (SI units, documented
// defaults). Each config is declared beside its component with one Serialize (every field with its
// default and range, refshape/io/config_archive.h) that serves the strict YAML reader (an unknown key
// is an error; every number is range-checked), `--set key.path=VALUE` overrides (VALUE is a YAML
// flow value) and the fully resolved text written back, so any run can be repeated exactly. The
// fixed key paths are kept; the schema is documented in scenarios/README.md.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "refshape/io/range.h"
#include "refshape/io/override.h"
#include "refshape/sim/embedded_controller.h"
#include "refshape/sim/controller_registry.h"
#include "refshape/sim/hand_config.h"
#include "refshape/sim/plant_config.h"
#include "refshape/sim/sensor_config.h"
#include "refshape/sim/strategy_config.h"
#include "refshape/sim/trajectory.h"

namespace refshape::sim {

using Vec3 = Eigen::Vector3d;

// The robot's controller stack: the embedded controller (controller.type, one descriptor per
// controller: controller_registry.h) with its own parameters and gains, the scales on them, the
// controller's model mismatch and the differential IK gain. Defaults and sources: docs/models.md.
struct ControllerScenarioConfig {
  // The chosen controller; default the kind of kDefaultControllerType, computed_torque (docs/models.md:
  // the evidence).
  ControllerKindId type = DefaultType();
  // Each kind's own parameters, by id (empty: none), read and written in this mapping, after `type`
  // (computed_torque's error dynamics e'' + 2 zeta w e' + w^2 e = 0, w = 2 pi bandwidth: bandwidth
  // [Hz] and damping_ratio [-]).
  std::vector<std::optional<ErasedConfig>> params = DefaultParams();
  double kp_scale = 1.0;   // multiplies the law's stiffness gains (pd_gravity: the profile's; computed_torque: w^2)
  double kd_scale = 1.0;   // multiplies the law's damping gains (pd_gravity: the profile's; computed_torque: 2 zeta w)
  double model_mass_scale = 1.0;  // the controller's model of the link masses (model mismatch)
  double ik_gain = 200.0;  // differential IK position gain [1/s]

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("type", &type, ControllerRegistry::Global().names());
    for (auto& p : params)
      if (p) p->Serialize(a);
    a->Visit("kp_scale", &kp_scale, io::Range::OpenClosed(0.0, 1e6));
    a->Visit("kd_scale", &kd_scale, io::Range::OpenClosed(0.0, 1e6));
    a->Visit("model_mass_scale", &model_mass_scale, io::Range::OpenClosed(0.0, 100.0));
    a->Visit("ik_gain", &ik_gain, io::Range::OpenClosed(0.0, 1e5, "1/s"));
  }

  const ControllerKind& kind() const { return ControllerRegistry::Global().kind(type); }
  std::string_view name() const { return kind().name; }
  const ErasedConfig* kind_params() const {
    const auto& p = params.at(static_cast<std::size_t>(type));
    return p ? &*p : nullptr;
  }
  // The parameters of the kind `name` as a P (throws std::invalid_argument if it holds none).
  template <class P>
  const P& Params(std::string_view name) const {
    const ControllerKind* k = ControllerRegistry::Global().Find(name);
    const auto i = k ? static_cast<std::size_t>(k - &ControllerRegistry::Global().kind(ControllerKindId{0})) : params.size();
    const P* p = i < params.size() && params[i] ? params[i]->get<P>() : nullptr;
    if (!p) throw std::invalid_argument("controller kind '" + std::string(name) + "' holds no parameters of this type");
    return *p;
  }

 private:
  // The kind running the one default law (embedded_controller.h's kDefaultControllerType).
  static ControllerKindId DefaultType() {
    const ControllerRegistry& r = ControllerRegistry::Global();
    for (std::size_t i = 0; i < r.size(); ++i)
      if (r.kind(static_cast<ControllerKindId>(i)).law == kDefaultControllerType) return static_cast<ControllerKindId>(i);
    return ControllerKindId{0};
  }
  static std::vector<std::optional<ErasedConfig>> DefaultParams() {
    std::vector<std::optional<ErasedConfig>> out;
    for (std::size_t i = 0; i < ControllerRegistry::Global().size(); ++i)
      out.push_back(ControllerRegistry::Global().kind(static_cast<ControllerKindId>(i)).params);
    return out;
  }
};

// How much of a run its folder keeps (run_folder/README.md): `full` the time series (one row every
// `decimation` ticks) and the poses; `metrics` only metrics.json, the scenario and the manifest
// (timeseries.csv has its header and no rows, poses.bin no frames): for big sweeps, whose summary
// needs the metrics alone. The metrics are computed from every tick at any level.
enum class RecordLevel { kFull, kMetrics };
inline constexpr std::array<std::pair<RecordLevel, std::string_view>, 2> kRecordLevelNames{{
    {RecordLevel::kFull, "full"},
    {RecordLevel::kMetrics, "metrics"},
}};

// What the run records (the run folder).
struct RecordConfig {
  int decimation = 1;          // one timeseries row every N ticks
  double pose_rate = 100.0;    // link poses for rendering [Hz]; 0 = none
  RecordLevel level = RecordLevel::kFull;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("decimation", &decimation, io::Range::Whole(1, 1000000));
    a->Visit("pose_rate", &pose_rate, io::Range::Closed(0.0, 10000.0, "Hz"));
    a->Visit("level", &level, kRecordLevelNames);
  }
};

struct Scenario {
  std::filesystem::path file;   // where it came from (not a key)
  std::uint64_t seed = 1;
  double duration = 6.0;        // simulated time [s]
  // Robot profile, resolved to an absolute path; LoadScenario's default: DefaultRobotProfile().
  std::filesystem::path robot;
  PhysicsConfig physics;
  TrajectoryConfig trajectory;
  ObstacleConfig obstacle;
  SensorConfig sensor;
  StrategyConfig strategy;
  ControllerScenarioConfig controller;
  HandConfig hand;
  RecordConfig record;

  // The keys in the order of the resolved text.
  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("seed", &seed, io::Range::Whole(0, 2147483647));
    a->VisitPath("robot", &robot, "a robot profile path, relative to the scenario file");
    a->Visit("trajectory", &trajectory);
    a->Visit("duration", &duration, io::Range::OpenClosed(0.0, 3600.0, "s"));
    a->Visit("physics", &physics);
    a->Visit("obstacle", &obstacle);
    a->Visit("sensor", &sensor);
    a->Visit("strategy", &strategy);
    a->Visit("controller", &controller);
    a->Visit("hand", &hand);
    a->Visit("record", &record);
  }
};

// "key.path=VALUE" from the command line (refshape/io/override.h).
using io::Override;
using io::ParseOverride;
using io::ParseOverrides;

// Loads, applies the overrides, checks; throws io::InputError.
Scenario LoadScenario(const std::filesystem::path& path, const std::vector<Override>& overrides = {});
// The fully resolved scenario as YAML text (every default written out).
std::string ResolvedScenarioYaml(const Scenario& scenario);

// A key of the schema that takes a whole number (seed, physics.bullet.substeps, record.decimation, ...)
// and its allowed range, read from the same Serialize as LoadScenario; nullopt for any other path.
// Lets a sweep refuse a value that is not a whole number before any run (scenarios/README.md).
struct IntegerKey {
  long lo = 0;
  long hi = 0;
};
std::optional<IntegerKey> FindIntegerKey(const std::string& key_path);

// The data folder (robots/, scenarios/, scripts/), found from the binary holding this code:
// $REFSHAPE_DATA_DIR if set, else walking up from the executable's folder, then the shared object's
// (the Python module), the first share/refshape holding robots/lwr4plus_shadow_lite/profile.yaml
// (installed) or folder holding it (a build tree in the source tree). Looked up once per process;
// throws io::InputError when there is none (a binary copied away from its data).
std::filesystem::path DataDir();
// The robot profile when a scenario names none: robots/lwr4plus_shadow_lite/profile.yaml in DataDir().
std::filesystem::path DefaultRobotProfile();

}  // namespace refshape::sim
