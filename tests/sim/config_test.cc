// The configs owned by their components: every shipped file round-trips through its one
// Serialize; each range is declared once (the YAML reader, the validate archive and the components'
// constructors reject the same value with the same allowed range); the type enums.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>

#include "refshape/io/config_archive.h"
#include "refshape/io/input_error.h"
#include "refshape/io/yaml_archive.h"
#include "refshape/io/yaml_reader.h"
#include "refshape/shaper/reference_shaper.h"
#include "refshape/sim/replay.h"
#include "refshape/sim/scenario.h"
#include "refshape/sim/embedded_controller.h"
#include "refshape/sim/sensor_model.h"

namespace refshape::sim {
namespace {
namespace fs = std::filesystem;

const fs::path kScenarios = fs::path(REFSHAPE_SOURCE_DIR) / "scenarios";

std::string Exact(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%a", v);  // hex float: equal text = equal bits
  return buf;
}

// Every field of a config as path -> exact text: two configs with the same map are the same struct
// (everything a config holds is visited by its Serialize).
class FlattenArchive {
 public:
  explicit FlattenArchive(std::map<std::string, std::string>* out, std::string prefix = {})
      : out_(out), prefix_(std::move(prefix)) {}
  void Visit(const char* key, double* v, const io::Range&) { (*out_)[prefix_ + key] = Exact(*v); }
  void Visit(const char* key, int* v, const io::Range&) { (*out_)[prefix_ + key] = std::to_string(*v); }
  void Visit(const char* key, std::uint64_t* v, const io::Range&) { (*out_)[prefix_ + key] = std::to_string(*v); }
  void Visit(const char* key, Eigen::Vector3d* v, const io::Range&) {
    (*out_)[prefix_ + key] = Exact(v->x()) + " " + Exact(v->y()) + " " + Exact(v->z());
  }
  void VisitPerAxis(const char* key, Eigen::Vector3d* v, const io::Range& r) { Visit(key, v, r); }
  template <class E>
    requires std::is_enum_v<E>
  void Visit(const char* key, E* v, io::ChoiceNames<std::type_identity_t<E>> names) {
    (*out_)[prefix_ + key] = std::string(io::ChoiceName(names, *v));
  }
  template <class T>
    requires requires(T& t, FlattenArchive* a) { t.Serialize(a); }
  void Visit(const char* key, T* config) {
    FlattenArchive child(out_, prefix_ + key + ".");
    config->Serialize(&child);
  }
  void VisitEither(const char* k1, std::optional<double>* v1, const io::Range&, const char* k2,
                   std::optional<double>* v2, const io::Range&) {
    (*out_)[prefix_ + k1] = *v1 ? Exact(**v1) : "absent";
    (*out_)[prefix_ + k2] = *v2 ? Exact(**v2) : "absent";
  }
  void VisitPath(const char* key, fs::path* v, std::string_view) { (*out_)[prefix_ + key] = v->string(); }
  template <class V>
  void Require(bool, const char*, const V&, std::string_view, const std::string&) {}

 private:
  std::map<std::string, std::string>* out_;
  std::string prefix_;
};

template <class T>
std::map<std::string, std::string> Flatten(T config) {
  std::map<std::string, std::string> out;
  FlattenArchive a(&out);
  config.Serialize(&a);
  return out;
}

// Every number field of a config: its key path, its declared range and a way to set it.
struct Field {
  std::string path;
  io::Range range;
  bool list = false;      // a list of exactly three (the reader names a bad entry path[0])
  bool per_axis = false;  // a number or three (the validate archive names entry path[0])
  std::function<void(double)> set;
};

class FieldListArchive {
 public:
  explicit FieldListArchive(std::vector<Field>* out, std::string prefix = {}) : out_(out), prefix_(std::move(prefix)) {}
  void Visit(const char* key, double* v, const io::Range& r) { Add(key, r, false, false, [v](double x) { *v = x; }); }
  void Visit(const char* key, int* v, const io::Range& r) {
    Add(key, r, false, false, [v](double x) { *v = static_cast<int>(x); });
  }
  void Visit(const char* key, std::uint64_t* v, const io::Range& r) {
    Add(key, r, false, false, [v](double x) { *v = static_cast<std::uint64_t>(x); });
  }
  void Visit(const char* key, Eigen::Vector3d* v, const io::Range& r) {
    Add(key, r, true, false, [v](double x) { v->setConstant(x); });
  }
  void VisitPerAxis(const char* key, Eigen::Vector3d* v, const io::Range& r) {
    Add(key, r, false, true, [v](double x) { v->setConstant(x); });
  }
  template <class E>
    requires std::is_enum_v<E>
  void Visit(const char*, E*, io::ChoiceNames<std::type_identity_t<E>>) {}
  template <class T>
    requires requires(T& t, FieldListArchive* a) { t.Serialize(a); }
  void Visit(const char* key, T* config) {
    FieldListArchive child(out_, prefix_ + key + ".");
    config->Serialize(&child);
  }
  void VisitEither(const char* k1, std::optional<double>* v1, const io::Range& r1, const char* k2,
                   std::optional<double>* v2, const io::Range& r2) {
    Add(k1, r1, false, false, [v1, v2](double x) { *v1 = x, v2->reset(); });
    Add(k2, r2, false, false, [v1, v2](double x) { *v2 = x, v1->reset(); });
  }
  void VisitPath(const char*, fs::path*, std::string_view) {}
  template <class V>
  void Require(bool, const char*, const V&, std::string_view, const std::string&) {}

 private:
  void Add(const char* key, const io::Range& r, bool list, bool per_axis, std::function<void(double)> set) {
    out_->push_back({prefix_ + key, r, list, per_axis, std::move(set)});
  }
  std::vector<Field>* out_;
  std::string prefix_;
};

// A value just outside the range (above it where it has an upper bound).
double OutOf(const io::Range& r) {
  if (std::isfinite(r.hi)) return r.hi_open ? r.hi : r.hi + 1.0;
  return r.lo_open ? r.lo : r.lo - 1.0;
}

std::string After(const std::string& text, const std::string& marker) {
  const std::size_t at = text.find(marker);
  return at == std::string::npos ? "<no '" + marker + "' in: " + text + ">" : text.substr(at + marker.size());
}

std::string LoadError(const fs::path& file, const std::vector<Override>& o) {
  try {
    LoadScenario(file, o);
  } catch (const io::InputError& e) {
    return e.what();
  }
  return "no error";
}

// The shipped files: scenarios (a sweep has `base:`, a shaper params file `fth:`, the reproduction
// protocol `stages:`).
struct ShippedFiles {
  std::vector<fs::path> scenarios, params;
};

ShippedFiles Shipped() {
  ShippedFiles out;
  for (const auto& entry : fs::recursive_directory_iterator(kScenarios)) {
    if (entry.path().extension() != ".yaml") continue;
    const YAML::Node root = io::LoadYamlFile(entry.path());
    if (root["base"]) continue;
    if (root["stages"] && root["claims"]) continue;  // the reproduction protocol (protocol_test.cc)
    (root["fth"] ? out.params : out.scenarios).push_back(entry.path());
  }
  return out;
}

class ConfigTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("refshape_config_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
  fs::path dir_;
};

// load -> resolved text -> load gives the same struct, for every shipped scenario.
TEST_F(ConfigTest, EveryShippedScenarioRoundTripsThroughItsResolvedText) {
  const ShippedFiles files = Shipped();
  ASSERT_GE(files.scenarios.size(), 3u) << "wood_contact, human_contact, paper/comparison_base at least";
  for (const fs::path& f : files.scenarios) {
    const Scenario a = LoadScenario(f);
    EXPECT_EQ(io::ValidateConfig(a), "") << f << ": a loaded scenario passes its own ranges";
    const std::string text = ResolvedScenarioYaml(a);
    const Scenario b = LoadScenario(Write("resolved.yaml", text));
    const auto fa = Flatten(a), fb = Flatten(b);
    EXPECT_GT(fa.size(), 60u);
    EXPECT_EQ(fa, fb) << f;
    EXPECT_EQ(ResolvedScenarioYaml(b), text) << f;
  }
}

// The scenario's strategy.shaper and `refshape shape --params` are read by one serializer.
TEST_F(ConfigTest, ShaperParamsFileAndScenarioShaperBlockReadAlike) {
  const ShippedFiles files = Shipped();
  ASSERT_EQ(files.params.size(), 1u);  // scenarios/replay/params.yaml
  const std::string block = "{fth: 0.25, k: [10, 20, 30], ko: 7, delta: 0.5, switching: cubic}";
  const shaper::ShaperParams p = LoadShaperParamsFile(Write("p.yaml", "fth: 0.25\nk: [10, 20, 30]\nko: 7\ndelta: 0.5\nswitching: cubic\n"));
  Write("robot.yaml", "# placeholder\n");
  const Scenario s = LoadScenario(Write("s.yaml", "robot: robot.yaml\nstrategy:\n  shaper: " + block + "\n"));
  EXPECT_EQ(Flatten(p), Flatten(s.strategy.shaper()));
  EXPECT_EQ(Flatten(LoadShaperParamsFile(files.params[0])),
            Flatten(LoadScenario(kScenarios / "wood_contact.yaml").strategy.shaper()));
  // The params file keeps its required keys; the scenario's block does not need them.
  try {
    LoadShaperParamsFile(Write("q.yaml", "fth: 0.5\nk: 50\n"));
    FAIL();
  } catch (const io::InputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir_ / "q.yaml").string() +
                                         ":1: key 'ko' is missing; allowed: fth, k and ko, the law's gains, are "
                                         "required (delta and switching are optional)");
  }
  EXPECT_EQ(LoadScenario(Write("t.yaml", "robot: robot.yaml\nstrategy: {shaper: {k: 5}}\n")).strategy.shaper().ko,
            shaper::ShaperParams{}.ko);
}

// Each range is written once: for every number of the scenario, a value just outside its range is
// refused by the YAML reader (--set) and by the validate archive with the same allowed range, the
// one its Serialize declares; the components' constructors check that same range.
TEST(ConfigRanges, EveryRangeIsDeclaredOnceAndCheckedAlikeEverywhere) {
  const fs::path base = kScenarios / "wood_contact.yaml";
  Scenario s = LoadScenario(base);
  std::vector<Field> fields;
  FieldListArchive list(&fields);
  s.Serialize(&list);
  ASSERT_GE(fields.size(), 56u);
  std::size_t checked = 0;
  for (const Field& f : fields) {
    if (!std::isfinite(f.range.lo) && !std::isfinite(f.range.hi)) continue;
    const double bad = OutOf(f.range);
    const std::string allowed = f.range.Describe();
    char text[40];
    std::snprintf(text, sizeof text, "%.17g", bad);
    const std::string value = f.list ? "[" + std::string(text) + ", " + text + ", " + text + "]" : text;
    const std::string key = f.path + (f.list ? "[0]" : "");
    const std::string entry = f.path + (f.list || f.per_axis ? "[0]" : "");
    // The reader.
    const std::string read = LoadError(base, {ParseOverride(f.path + "=" + value)});
    EXPECT_EQ(read, "--set " + f.path + ": key '" + key + "': value '" + text + "' is out of range; allowed: " + allowed);
    // The validate archive, on the same scenario built in code.
    Scenario c = LoadScenario(base);
    std::vector<Field> in_c;
    FieldListArchive list_c(&in_c);
    c.Serialize(&list_c);
    for (const Field& g : in_c)
      if (g.path == f.path) g.set(bad);
    const std::string validated = io::ValidateConfig(c);
    EXPECT_EQ(validated.rfind(entry + " = ", 0), 0u) << validated;
    EXPECT_EQ(After(validated, "is out of range: must be "), allowed) << f.path;
    EXPECT_EQ(After(read, "allowed: "), After(validated, "must be ")) << f.path;
    // The component's own constructor, where it takes the config alone.
    std::string built = "no error";
    try {
      if (f.path.rfind("strategy.shaper.", 0) == 0) shaper::ReferenceShaper shaper(c.strategy.shaper());
      if (f.path.rfind("sensor.", 0) == 0) SensorModel sensor(c.sensor, c.physics.dt, 1);
    } catch (const std::invalid_argument& e) {
      built = e.what();
    }
    if (f.path.rfind("strategy.shaper.", 0) == 0 || f.path.rfind("sensor.", 0) == 0) {
      EXPECT_EQ(After(built, "is out of range: must be "), allowed) << f.path << ": " << built;
    }
    ++checked;
  }
  EXPECT_EQ(checked, fields.size()) << "every number of the scenario has a bounded range";
}

TEST(ConfigRanges, KoOutOfRangeHasOneMessageFromYamlCodeAndTheLaw) {
  const std::string allowed = "a finite number > 0 (1/(N*s))";
  EXPECT_EQ(LoadError(kScenarios / "wood_contact.yaml", {ParseOverride("strategy.shaper.ko=-3")}),
            "--set strategy.shaper.ko: key 'strategy.shaper.ko': value '-3' is out of range; allowed: " + allowed);
  shaper::ShaperParams p;
  p.ko = Vec3(50, 50, -3);
  EXPECT_EQ(shaper::ValidateShaperParams(p), "ko[2] = -3 is out of range: must be " + allowed);
  EXPECT_THROW(shaper::ReferenceShaper{p}, std::invalid_argument);
}

// The eight names come from the registry, one descriptor each (strategy_registry.h); six are the
// shaper library's reference-level kinds, named as that library names them.
TEST(StrategyTypes, EightNamesParsedOnceAgreeWithTheShaperLibrary) {
  const StrategyRegistry& registry = StrategyRegistry::Global();
  EXPECT_EQ(io::ChoiceList<StrategyKindId>(registry.names()),
            "one of shaper, none, stop, float, reflex, admittance, impedance, retract");
  int reference = 0;
  for (const auto& [id, name] : registry.names()) {
    EXPECT_EQ(io::ParseChoice<StrategyKindId>(registry.names(), name), id);
    EXPECT_EQ(registry.kind(id).name, name);
    EXPECT_EQ(registry.Find(name), &registry.kind(id));
    StrategyConfig c;
    c.type = id;
    EXPECT_EQ(c.name(), name);
    if (registry.kind(id).reference_level) {
      ++reference;
      StrategySetup setup;
      setup.fth = c.shaper().fth;
      EXPECT_NE(c.MakeStage(setup), nullptr) << name;  // the shaper library's strategy of that name
    }
  }
  EXPECT_EQ(reference, 6);
  EXPECT_FALSE(registry.Find("float")->reference_level);
  EXPECT_FALSE(registry.Find("reflex")->reference_level);
  EXPECT_EQ(registry.Find("Stop"), nullptr);
  const fs::path wood = kScenarios / "wood_contact.yaml";
  EXPECT_EQ(LoadScenario(wood, {ParseOverride("strategy.type=reflex")}).strategy.name(), "reflex");
  EXPECT_EQ(LoadScenario(wood, {ParseOverride("strategy.type=retract")}).strategy.name(), "retract");
  EXPECT_NE(ResolvedScenarioYaml(LoadScenario(wood, {ParseOverride("strategy.type=float")})).find("  type: float\n"),
            std::string::npos);
}

TEST(ObstacleTypes, ThreeNamesParsedOnce) {
  EXPECT_EQ(io::ChoiceList<ObstacleType>(kObstacleTypeNames), "one of box, forearm, none");
  for (const auto& [type, name] : kObstacleTypeNames) {
    EXPECT_EQ(ObstacleTypeName(type), name);
    EXPECT_EQ(io::ParseChoice<ObstacleType>(kObstacleTypeNames, name), type);
  }
  const fs::path wood = kScenarios / "wood_contact.yaml";
  EXPECT_EQ(LoadScenario(wood).obstacle.type, ObstacleType::kBox);
  EXPECT_EQ(LoadScenario(kScenarios / "human_contact.yaml").obstacle.type, ObstacleType::kForearm);
  EXPECT_EQ(LoadScenario(wood, {ParseOverride("obstacle.type=none")}).obstacle.type, ObstacleType::kNone);
}

// One source of truth for the human: the shipped human scenarios leave the forearm to the schema,
// so a scenario written from the schema gets the same forearm (field by field, via the resolved text).
TEST(ForearmDefaults, TheShippedHumanIsTheSchemasForearm) {
  const auto flat = [](ForearmConfig f) { return io::WriteYamlConfig(f); };  // every key
  for (const char* name : {"human_contact.yaml", "paper/comparison_base.yaml"}) {
    const Scenario s = LoadScenario(kScenarios / name);
    EXPECT_EQ(flat(s.obstacle.forearm), flat(ForearmConfig{})) << name;
  }
  // And the schema's forearm is the soft tissue over bone of docs/models.md (not the old 2e3 N/m skin).
  const ForearmConfig f;
  EXPECT_EQ(f.skin_stiffness, 100.0);
  EXPECT_EQ(f.skin_damping, 5.0);
  EXPECT_EQ(f.tissue_thickness, 0.025);
  EXPECT_EQ(f.skin_stiffening, 1.0);
}

// One trajectory-timing function: the scenario's motion duration is the trajectory's.
TEST(TrajectoryConfig, OneTimingFunction) {
  TrajectoryConfig t;
  t.contact_velocity = 0.3;
  EXPECT_EQ(t.MotionDuration(), QuinticTrajectory::FromPeakSpeed(t.start, t.end, 0.3).duration());
  EXPECT_EQ(t.Make().duration(), t.MotionDuration());
  EXPECT_EQ(t.Make().t0(), t.hold);
  EXPECT_NEAR(t.Make().peak_speed(), 0.3, 1e-15);
  t.contact_velocity.reset();
  t.duration = 2.5;
  EXPECT_EQ(t.Make().duration(), 2.5);
  EXPECT_EQ(io::ValidateConfig(t), "");
  t.contact_velocity = 0.1;  // both: the validate archive refuses, as the reader does
  EXPECT_EQ(io::ValidateConfig(t), "contact_velocity and duration are both given: must be exactly one of them");
}

}  // namespace
}  // namespace refshape::sim

// One default controller law: a scenario without `controller.type` and a ControllerConfig built
// without one run the same law (the scenario's default, what users get).
TEST(ControllerDefaults, TheScenarioAndTheControllerConfigDefaultToOneLaw) {
  EXPECT_EQ(refshape::sim::ControllerConfig{}.type, refshape::sim::ControllerScenarioConfig{}.kind().law);
  EXPECT_EQ(refshape::sim::ControllerScenarioConfig{}.kind().law, refshape::sim::ControllerType::kComputedTorque);
  EXPECT_EQ(refshape::sim::ControllerScenarioConfig{}.name(), "computed_torque");
}
