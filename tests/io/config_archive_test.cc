// The config pattern: one Serialize per config, run by the validate archive, the strict YAML reader
// (with --set overrides) and the writer of the resolved text.
#include "refshape/io/config_archive.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <filesystem>
#include <map>
#include <fstream>

#include "refshape/io/yaml_archive.h"
#include "refshape/io/input_error.h"
#include "refshape/io/number_text.h"
#include "refshape/io/output_path.h"
#include "refshape/io/yaml_reader.h"

#include <limits>

namespace refshape::io {
namespace {

enum class Shape { kRound, kSquare };
constexpr std::array<std::pair<Shape, std::string_view>, 2> kShapeNames{{
    {Shape::kRound, "round"},
    {Shape::kSquare, "square"},
}};

struct Inner {
  double gain = 2.0;
  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("gain", &gain, Range::OpenClosed(0.0, 10.0, "N/m"));
  }
};

// One field of every kind an archive offers.
struct Toy {
  double width = 1.0;
  int count = 3;
  Eigen::Vector3d where{0.0, 0.0, 0.0};
  Eigen::Vector3d per_axis = Eigen::Vector3d::Constant(5.0);
  Shape shape = Shape::kRound;
  Inner inner;
  std::optional<double> speed = 0.5;
  std::optional<double> time;
  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("width", &width, Range::Positive("m"));
    a->Visit("count", &count, Range::Whole(1, 9));
    a->Visit("where", &where, Range::Closed(-1.0, 1.0, "m"));
    a->VisitPerAxis("per_axis", &per_axis, Range::Positive("kg"));
    a->Visit("shape", &shape, kShapeNames);
    a->Visit("inner", &inner);
    a->VisitEither("speed", &speed, Range::Positive("m/s"), "time", &time, Range::Positive("s"));
    a->Require(width < 2.0 * inner.gain, "width", width, "is not below twice inner.gain",
               "a width < " + ShortNumberText(2.0 * inner.gain) + " m");
  }
};

std::string ConfigErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no error";
}

class ConfigArchiveTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("refshape_archive_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path Write(const std::string& text) {
    const auto p = dir_ / "toy.yaml";
    std::ofstream(p) << text;
    return p;
  }
  Toy Load(const std::string& text, const std::vector<Override>& o = {}) {
    Toy t;
    LoadYamlConfig(Write(text), o, &t);
    return t;
  }
  std::string LoadError(const std::string& text, const std::vector<Override>& o = {}) {
    return ConfigErrorOf([&] { Load(text, o); });
  }
  std::filesystem::path dir_;
};

TEST(Range, WholeRangesDescribeAndAdmitWholeNumbersOnly) {
  EXPECT_EQ(Range::Whole(1, 100).Describe(), "a whole number in [1, 100]");
  EXPECT_TRUE(Range::Whole(1, 100).Contains(100.0));
  EXPECT_FALSE(Range::Whole(1, 100).Contains(1.5));
  EXPECT_FALSE(Range::Whole(1, 100).Contains(0.0));
  EXPECT_EQ(Range::OpenClosed(0.0, 5.0, "m/s").Describe(), "a finite number > 0 and <= 5 (m/s)");
  constexpr Range kDeclared = Range::Positive("N");  // a range can be a compile-time constant
  static_assert(kDeclared.lo_open && kDeclared.unit == "N");
}

TEST(ValidateArchive, NamesThePathTheValueAndTheDeclaredRange) {
  Toy t;
  EXPECT_EQ(ValidateConfig(t), "");
  t.per_axis[2] = -1.0;
  EXPECT_EQ(ValidateConfig(t), "per_axis[2] = -1 is out of range: must be a finite number > 0 (kg)");
  EXPECT_EQ(ValidateConfig(t, "toy."), "toy.per_axis[2] = -1 is out of range: must be a finite number > 0 (kg)");
  t = Toy{};
  t.count = 10;
  EXPECT_EQ(ValidateConfig(t), "count = 10 is out of range: must be a whole number in [1, 9]");
  t = Toy{};
  t.inner.gain = 11.0;
  EXPECT_EQ(ValidateConfig(t), "inner.gain = 11 is out of range: must be a finite number > 0 and <= 10 (N/m)");
  t = Toy{};
  t.shape = static_cast<Shape>(7);
  EXPECT_EQ(ValidateConfig(t), "shape = 7 is out of range: must be one of round, square");
  t = Toy{};
  t.time = 1.0;
  EXPECT_EQ(ValidateConfig(t), "speed and time are both given: must be exactly one of them");
  t = Toy{};
  t.width = 4.5;
  EXPECT_EQ(ValidateConfig(t), "width = 4.5 is not below twice inner.gain: must be a width < 4 m");
  EXPECT_EQ(ConfigErrorOf([&] { ValidateConfigOrThrow(t, "Toy"); }),
            "Toy: width = 4.5 is not below twice inner.gain: must be a width < 4 m");
}

TEST_F(ConfigArchiveTest, ReaderChecksTheSameRangesAndNamesFileLineKey) {
  const Toy t = Load("width: 0.5\ncount: 9\nwhere: [0.1, 0.2, 0.3]\nper_axis: 7\nshape: square\n"
                     "inner: {gain: 3}\ntime: 2\n");
  EXPECT_EQ(t.width, 0.5);
  EXPECT_EQ(t.count, 9);
  EXPECT_EQ(t.where, Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_EQ(t.per_axis, Eigen::Vector3d::Constant(7.0));
  EXPECT_EQ(t.shape, Shape::kSquare);
  EXPECT_EQ(t.inner.gain, 3.0);
  EXPECT_FALSE(t.speed.has_value());  // giving one of an exclusive pair replaces the other
  EXPECT_EQ(t.time, 2.0);
  const std::string file = (dir_ / "toy.yaml").string();
  EXPECT_EQ(LoadError("inner:\n  gain: 11\n"),
            file + ":2: key 'inner.gain': value '11' is out of range; allowed: a finite number > 0 and <= 10 (N/m)");
  EXPECT_EQ(LoadError("shape: oval\n"),
            file + ":1: key 'shape': value 'oval' is not a known choice; allowed: one of round, square");
  EXPECT_EQ(LoadError("speed: 1\ntime: 2\n"),
            file + ":2: keys 'speed' and 'time' are both given; allowed: exactly one of them");
  EXPECT_EQ(LoadError("count: 2.5\n"),
            file + ":1: key 'count': value '2.5' is not a whole number; allowed: a whole number in [1, 9]");
}

// A check across fields is reported after the mapping's unknown keys (a misspelt key first).
TEST_F(ConfigArchiveTest, RequireIsReportedAtItsKeyAfterUnknownKeys) {
  const std::string file = (dir_ / "toy.yaml").string();
  EXPECT_EQ(LoadError("width: 4.5\n"),
            file + ":1: key 'width': value '4.5' is not below twice inner.gain; allowed: a width < 4 m");
  EXPECT_NE(LoadError("width: 4.5\nwidht: 1\n").find(":2: key 'widht' is not a known key"), std::string::npos);
  // Not in the file: the value it has, at no line.
  EXPECT_EQ(LoadError("inner: {gain: 0.25}\n"),
            file + ": key 'width': value '1' is not below twice inner.gain; allowed: a width < 0.5 m");
}

TEST_F(ConfigArchiveTest, OverridesAreReadByTheSameSerializeAndReplaceTheirPartner) {
  const Toy t = Load("speed: 1\n", {ParseOverride("time=3"), ParseOverride("inner.gain=4")});
  EXPECT_FALSE(t.speed.has_value());
  EXPECT_EQ(t.time, 3.0);
  EXPECT_EQ(t.inner.gain, 4.0);
  const Toy u = Load("time: 1\n", {ParseOverride("time=3"), ParseOverride("speed=0.25")});
  EXPECT_EQ(u.speed, 0.25);  // the last of the two overrides wins
  EXPECT_FALSE(u.time.has_value());
  EXPECT_EQ(LoadError("", {ParseOverride("per_axis=[1, 2, 0]")}),
            "--set per_axis: key 'per_axis[2]': value '0' is out of range; allowed: a finite number > 0 (kg)");
  EXPECT_NE(LoadError("", {ParseOverride("inner.gian=1")}).find("key 'inner.gian' is not a known key; allowed: one of gain"),
            std::string::npos);
}

TEST_F(ConfigArchiveTest, WrittenTextReadsBackToTheSameConfig) {
  Toy t;
  t.where = Eigen::Vector3d(0.1, -0.2, 1.0 / 3.0);
  t.per_axis = Eigen::Vector3d(1.0, 2.0, 3.0);
  t.shape = Shape::kSquare;
  t.inner.gain = 0.7 + 0.2;  // not exactly 0.9: the text must keep all 17 digits
  t.speed.reset();
  t.time = 7.0;
  const std::string text = WriteYamlConfig(t);
  const Toy u = Load(text);
  EXPECT_EQ(u.where, t.where);
  EXPECT_EQ(u.per_axis, t.per_axis);
  EXPECT_EQ(u.shape, t.shape);
  EXPECT_EQ(u.inner.gain, t.inner.gain);
  EXPECT_EQ(u.time, 7.0);
  EXPECT_FALSE(u.speed.has_value());
  EXPECT_EQ(WriteYamlConfig(u), text);
  EXPECT_NE(WriteYamlConfig(Toy{}).find("per_axis: 5\n"), std::string::npos) << "equal axes: one number";
}

// Lists of structs, lists of names, mappings and optional sections: one Serialize each, read,
// checked and written by the same archives.
struct Stage {
  std::string name;
  double band = 0.1;
  bool quick = false;
  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("name", &name);
    a->Visit("band", &band, Range::Closed(0.0, 1.0));
    a->Visit("quick", &quick);
  }
};

struct Plan {
  std::vector<Stage> stages{Stage{"first", 0.2, false}};
  std::vector<std::string> joints;
  std::vector<double> gains{1.0, 2.0};
  std::map<std::string, double> home;
  std::map<std::string, Inner> parts;
  OrderedMap<Inner> ordered;
  std::optional<Inner> extra;
  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("stages", &stages, ListRule{1, "[{name: N, band: B}, ...]"});
    a->Visit("joints", &joints, ListRule{0, "[joint_a, ...]", "a joint name"});
    a->Visit("gains", &gains, Range::Positive("N/m"));
    a->Visit("home", &home, Range::Closed(-1.0, 1.0, "rad"), "{joint: angle, ...}");
    a->Visit("parts", &parts);
    a->Visit("ordered", &ordered);
    a->Visit("extra", &extra);
  }
};

class ContainerArchiveTest : public ConfigArchiveTest {
 protected:
  Plan LoadPlan(const std::string& text, const std::vector<Override>& o = {}) {
    Plan p;
    LoadYamlConfig(Write(text), o, &p);
    return p;
  }
  std::string PlanError(const std::string& text, const std::vector<Override>& o = {}) {
    return ConfigErrorOf([&] { LoadPlan(text, o); });
  }
  std::string file() const { return (dir_ / "toy.yaml").string(); }
};

TEST_F(ContainerArchiveTest, AListOfStructsIsReadEntryByEntryFromDefaults) {
  const Plan p = LoadPlan("stages:\n  - {name: a, band: 0.5}\n  - name: b\n    quick: true\n");
  ASSERT_EQ(p.stages.size(), 2u);
  EXPECT_EQ(p.stages[0].name, "a");
  EXPECT_EQ(p.stages[0].band, 0.5);
  EXPECT_FALSE(p.stages[0].quick);
  EXPECT_EQ(p.stages[1].name, "b");
  EXPECT_EQ(p.stages[1].band, 0.1);  // the element's own default, not the list default's
  EXPECT_TRUE(p.stages[1].quick);
  EXPECT_EQ(LoadPlan("").stages.size(), 1u);  // absent: the default list is kept
}

TEST_F(ContainerArchiveTest, AListEntrysErrorNamesItsIndexLineValueAndAllowed) {
  EXPECT_EQ(PlanError("stages:\n  - {name: a}\n  - {name: b}\n  - {name: c,\n     band: 2}\n"),
            file() + ":5: key 'stages[2].band': value '2' is out of range; allowed: a finite number in [0, 1]");
  EXPECT_EQ(PlanError("stages:\n  - {name: a}\n  - {name: b, bnd: 1}\n"),
            file() + ":3: key 'stages[1].bnd' is not a known key; allowed: one of name, band, quick");
  EXPECT_EQ(PlanError("stages:\n  - {name: a, quick: yes}\n"),
            file() + ":2: key 'stages[0].quick': value 'yes' is not a boolean; allowed: true or false");
  EXPECT_EQ(PlanError("stages:\n  - 3\n"),
            file() + ":2: key 'stages[0]': value '3' is not a mapping; allowed: a mapping of keys to values");
  EXPECT_EQ(PlanError("stages: []\n"),
            file() + ":1: key 'stages': value '[]' is not a non-empty list; allowed: [{name: N, band: B}, ...]");
  EXPECT_EQ(PlanError("stages: {name: a}\n"),
            file() + ":1: key 'stages': value '{name: a}' is not a non-empty list; allowed: [{name: N, band: B}, ...]");
  EXPECT_EQ(PlanError("joints: [a, [b]]\n"),
            file() + ":1: key 'joints[1]': value '[b]' is not a name; allowed: a joint name");
  EXPECT_EQ(PlanError("gains: [1, -2]\n"),
            file() + ":1: key 'gains[1]': value '-2' is out of range; allowed: a finite number > 0 (N/m)");
}

TEST_F(ContainerArchiveTest, MappingsNameEachEntryByItsKey) {
  const Plan p = LoadPlan("home: {b: 0.5, a: -0.25}\nparts:\n  z: {gain: 4}\n  y: {}\n"
                          "ordered:\n  z: {gain: 4}\n  y: {gain: 5}\n");
  EXPECT_EQ(p.home, (std::map<std::string, double>{{"a", -0.25}, {"b", 0.5}}));
  ASSERT_EQ(p.parts.size(), 2u);
  EXPECT_EQ(p.parts.at("z").gain, 4.0);
  EXPECT_EQ(p.parts.at("y").gain, 2.0);  // an entry starts from the struct's defaults
  ASSERT_EQ(p.ordered.size(), 2u);
  EXPECT_EQ(p.ordered[0].first, "z");  // the order written
  EXPECT_EQ(p.ordered[1].first, "y");
  EXPECT_EQ(p.ordered[1].second.gain, 5.0);
  EXPECT_TRUE(LoadPlan("home:\n").home.empty());  // null: an empty mapping
  EXPECT_EQ(PlanError("home:\n  a: 0\n  b: 3\n"),
            file() + ":3: key 'home.b': value '3' is out of range; allowed: a finite number in [-1, 1] (rad)");
  EXPECT_EQ(PlanError("home: [1, 2]\n"),
            file() + ":1: key 'home': value '[1, 2]' is not a mapping; allowed: {joint: angle, ...}");
  EXPECT_EQ(PlanError("parts:\n  y: {gian: 1}\n"),
            file() + ":2: key 'parts.y.gian' is not a known key; allowed: one of gain");
  EXPECT_EQ(PlanError("ordered:\n  a: {gain: 1}\n  b: {gain: 0}\n"),
            file() + ":3: key 'ordered.b.gain': value '0' is out of range; allowed: a finite number > 0 and <= 10 (N/m)");
}

TEST_F(ContainerArchiveTest, AnOptionalSectionIsEmptyUnlessGivenAndTakesOverrides) {
  EXPECT_FALSE(LoadPlan("").extra.has_value());
  const Plan given = LoadPlan("extra: {gain: 7}\n");
  ASSERT_TRUE(given.extra.has_value());
  EXPECT_EQ(given.extra->gain, 7.0);
  EXPECT_EQ(LoadPlan("extra: {}\n").extra->gain, 2.0);
  const Plan set = LoadPlan("", {ParseOverride("extra.gain=3")});
  ASSERT_TRUE(set.extra.has_value());
  EXPECT_EQ(set.extra->gain, 3.0);
  EXPECT_EQ(PlanError("", {ParseOverride("extra.gain=30")}),
            "--set extra.gain: key 'extra.gain': value '30' is out of range; allowed: a finite number > 0 and <= 10 (N/m)");
  EXPECT_EQ(PlanError("extra: {gain: 1, more: 2}\n"),
            file() + ":1: key 'extra.more' is not a known key; allowed: one of gain");
}

TEST_F(ContainerArchiveTest, ValidateNamesTheEntryPath) {
  Plan p;
  EXPECT_EQ(ValidateConfig(p), "");
  p.stages.push_back(Stage{"b", 1.5, false});
  EXPECT_EQ(ValidateConfig(p, "plan."), "plan.stages[1].band = 1.5 is out of range: must be a finite number in [0, 1]");
  p = Plan{};
  p.stages.clear();
  EXPECT_EQ(ValidateConfig(p),
            "stages has 0 entries: must be a list of at least 1, [{name: N, band: B}, ...]");
  p = Plan{};
  p.home["q1"] = 2.0;
  EXPECT_EQ(ValidateConfig(p), "home.q1 = 2 is out of range: must be a finite number in [-1, 1] (rad)");
  p = Plan{};
  p.parts["x"].gain = -1.0;
  EXPECT_EQ(ValidateConfig(p), "parts.x.gain = -1 is out of range: must be a finite number > 0 and <= 10 (N/m)");
  p = Plan{};
  p.ordered.emplace_back("o", Inner{0.0});
  EXPECT_EQ(ValidateConfig(p), "ordered.o.gain = 0 is out of range: must be a finite number > 0 and <= 10 (N/m)");
  p = Plan{};
  p.extra = Inner{12.0};
  EXPECT_EQ(ValidateConfig(p), "extra.gain = 12 is out of range: must be a finite number > 0 and <= 10 (N/m)");
  p = Plan{};
  p.gains[1] = 0.0;
  EXPECT_EQ(ValidateConfig(p), "gains[1] = 0 is out of range: must be a finite number > 0 (N/m)");
}

TEST_F(ContainerArchiveTest, WrittenTextKeepsOrderAndReadsBack) {
  Plan p = LoadPlan("stages:\n  - {name: a, band: 0.5}\n  - {name: b, quick: true}\njoints: [j1, j2]\n"
                    "home: {j1: 0.5}\nparts: {x: {gain: 3}}\nordered: {z: {gain: 4}, a: {gain: 5}}\n"
                    "extra: {gain: 6}\n");
  const std::string text = WriteYamlConfig(p);
  EXPECT_LT(text.find("z:"), text.find("a:\n"));  // an ordered mapping is written in its order
  EXPECT_EQ(WriteYamlConfig(Plan{}).find("extra"), std::string::npos);  // an absent section is not written
  const Plan back = LoadPlan(text);
  EXPECT_EQ(WriteYamlConfig(back), text);
  ASSERT_EQ(back.stages.size(), 2u);
  EXPECT_TRUE(back.stages[1].quick);
  EXPECT_EQ(back.joints, (std::vector<std::string>{"j1", "j2"}));
  EXPECT_EQ(back.ordered[0].first, "z");
  EXPECT_EQ(back.extra->gain, 6.0);
}

// What the sweep and protocol readers need besides: ordered mappings of names to numbers and to
// lists of numbers, of key paths to YAML values (a case's free keys), lists of any YAML value,
// required keys, and where each key path is, for the checks across fields after the read.
struct Overrides {
  OrderedMap<std::string> set;
  template <class Archive>
  void Serialize(Archive* a) { a->VisitEntries(&set, "key paths with values"); }
};
struct Spec {
  std::string base;
  OrderedMap<double> where;
  OrderedMap<std::vector<double>> band;
  OrderedMap<std::string> set;
  OrderedMap<Overrides> cases;
  std::vector<std::string> values;
  SourceLines lines;
  template <class Archive>
  void Serialize(Archive* a) {
    a->VisitLines(&lines);
    a->RequireGiven("base", "a file");
    a->Visit("base", &base);
    a->Visit("where", &where, Range::Positive(), "{key: number}");
    a->Visit("band", &band, Range::Any(), "{key: [numbers]}");
    a->Visit("set", &set, "{key.path: value}");
    a->Visit("cases", &cases);
    a->Visit("values", &values, ListRule{.min_size = 1, .allowed = "[v, ...]", .element = "YAML values", .any_value = true});
  }
};

TEST_F(ConfigArchiveTest, OrderedNumbersFreeKeysAnyValuesRequiredKeysAndTheirLines) {
  Spec s;
  LoadYamlConfig(Write("base: b.yaml\nwhere: {z.k: 2, a: 1}\nband:\n  x.y: [1, 2]\nset: {a.b: [1, 2], c: x}\n"
                       "cases:\n  one.1:\n    k: 5\n  two: {m: {n: 1}}\nvalues: [1, [2, 3], x]\n"),
                 {}, &s);
  EXPECT_EQ(s.where, (OrderedMap<double>{{"z.k", 2.0}, {"a", 1.0}}));  // in the order written
  EXPECT_EQ(s.band, (OrderedMap<std::vector<double>>{{"x.y", {1.0, 2.0}}}));
  EXPECT_EQ(s.set, (OrderedMap<std::string>{{"a.b", "[1, 2]"}, {"c", "x"}}));
  ASSERT_EQ(s.cases.size(), 2u);
  EXPECT_EQ(s.cases[0].first, "one.1");
  EXPECT_EQ(s.cases[1].second.set, (OrderedMap<std::string>{{"m", "{n: 1}"}}));
  EXPECT_EQ(s.values, (std::vector<std::string>{"1", "[2, 3]", "x"}));
  // Lines: of a value, of a key, of a list entry, through keys that hold dots; the mapping's own
  // line for a key not given.
  EXPECT_EQ(s.lines.line, 1);
  EXPECT_EQ(s.lines.Of("band.x.y[1]"), 4);
  EXPECT_EQ(s.lines.KeyOf("band.x.y"), 4);
  EXPECT_EQ(s.lines.KeyOf("cases.one.1"), 7);
  EXPECT_EQ(s.lines.Of("cases.one.1.k"), 8);
  EXPECT_EQ(s.lines.Text("cases.two"), "{m: {n: 1}}");
  EXPECT_TRUE(s.lines.Given("where.z.k"));
  EXPECT_FALSE(s.lines.Given("where.z"));
  EXPECT_EQ(s.lines.Of("nothere"), 1);
  // Written back: the same text reads to the same struct.
  const std::string text = WriteYamlConfig(s);
  Spec back;
  LoadYamlConfig(Write(text), {}, &back);
  EXPECT_EQ(WriteYamlConfig(back), text);
  // Each kind's errors: one line with the file, line, key path, value and what is allowed.
  auto error = [&](const std::string& t) {
    return ConfigErrorOf([&] {
      Spec x;
      LoadYamlConfig(Write(t), {}, &x);
    });
  };
  const std::string f = (dir_ / "toy.yaml").string();
  EXPECT_EQ(error("where: {a: 1}\n"), f + ":1: key 'base' is missing; allowed: a file");
  EXPECT_EQ(error("base: b\nwhere: {a: 0}\n"), f + ":2: key 'where.a': value '0' is out of range; allowed: a finite number > 0");
  EXPECT_EQ(error("base: b\nband: {a: 3}\n"),
            f + ":2: key 'band.a': value '3' is not a list of numbers; allowed: [a, b, ...], each a finite number");
  EXPECT_EQ(error("base: b\nset: {a: }\n"), f + ":2: key 'set.a': value '' is empty; allowed: a YAML value");
  EXPECT_EQ(error("base: b\nset: [a]\n"), f + ":2: key 'set': value '[a]' is not a mapping; allowed: {key.path: value}");
  EXPECT_EQ(error("base: b\ncases: {c: {k: }}\n"), f + ":2: key 'cases.c.k': value '' is empty; allowed: a YAML value");
  EXPECT_EQ(error("base: b\nvalues: [1, ~]\n"), f + ":2: key 'values': value '' holds an empty value; allowed: YAML values");
  EXPECT_EQ(error("base: b\nvalues: []\n"), f + ":2: key 'values': value '[]' is not a non-empty list; allowed: [v, ...]");
  // Validated in code: the same ranges.
  Spec bad = s;
  bad.where[1].second = -1;
  EXPECT_EQ(ValidateConfig(bad), "where.a = -1 is out of range: must be a finite number > 0");
}

}  // namespace
}  // namespace refshape::io

// ---- one form for every message: numbers, "allowed:", extensions, --set given twice

namespace refshape::io {
namespace {

TEST(MessageForm, NumbersAreWrittenInTheirShortestRoundTripForm) {
  // Before: 17 significant digits ("5.9900000000000002", "0.10000000000000001").
  EXPECT_EQ(NumberText(5.99), "5.99");
  EXPECT_EQ(NumberText(0.1), "0.1");
  EXPECT_EQ(NumberText(0.1 + 0.2), "0.30000000000000004");  // shortest that reads back exactly
  EXPECT_EQ(NumberText(1e-15), "1e-15");
  EXPECT_EQ(NumberText(-0.0), "-0");
  EXPECT_EQ(NumberText(1e6), "1e+06");  // the shorter of the two forms
  EXPECT_EQ(NumberText(1234567.0), "1234567");
  EXPECT_EQ(NumberText(123456789.125), "123456789.125");
  EXPECT_EQ(NumberText(std::numeric_limits<double>::infinity()), "inf");
  for (const double v : {5.99, 1.0 / 3.0, 6.02214076e23, 4.9e-324, -1234.5678})
    EXPECT_EQ(std::strtod(NumberText(v).c_str(), nullptr), v) << NumberText(v);
  EXPECT_EQ(FormatNumber(5.99), "5.99");
  EXPECT_EQ(Range::Closed(0.0, 5.99, "s").Describe(), "a finite number in [0, 5.99] (s)");
  EXPECT_EQ(Range::OpenClosed(0.1, 0.7).Describe(), "a finite number > 0.1 and <= 0.7");
}

TEST(MessageForm, AllowedIsSaidOnce) {
  // Before: "allowed: allowed: ..." when a caller's text already began with it.
  EXPECT_EQ(std::string(InputError({"f.yaml", 2}, "key 'a'", "3", "is out of range", "allowed: 0 to 2").what()),
            "f.yaml:2: key 'a': value '3' is out of range; allowed: 0 to 2");
  EXPECT_EQ(std::string(InputError({}, "--x: value 'y' is wrong; allowed: allowed: z").what()),
            "--x: value 'y' is wrong; allowed: z");
}

TEST(MessageForm, AFileOutputsExtensionNamesItsFormat) {
  EXPECT_NO_THROW(CheckOutputExtension("--out", "a/b.MP4", {".mp4"}, "a video"));
  EXPECT_NO_THROW(CheckOutputExtension("--out", "f.svg", {".png", ".svg"}, "a figure"));
  EXPECT_EQ(ConfigErrorOf([] { CheckOutputExtension("--out", "v.avi", {".mp4"}, "a video"); }),
            "--out: value 'v.avi' is not a video (its extension is '.avi'); allowed: a file name ending in .mp4");
  EXPECT_EQ(ConfigErrorOf([] { CheckOutputExtension("--out", "dir/v", {".png", ".svg"}, "a figure"); }),
            "--out: value 'dir/v' is not a figure (it has no extension); allowed: a file name ending in .png or .svg");
}

TEST(MessageForm, AKeySetTwiceOnTheCommandLineIsRefused) {
  // Before: --set a=1 --set a=2 silently took the last.
  EXPECT_EQ(ParseOverrides({"a.b=1", "a.c=2"}).size(), 2u);
  EXPECT_EQ(ConfigErrorOf([] { ParseOverrides({"a.b=1", "x=0", "a.b=2"}); }),
            "--set: key path: value 'a.b' is set twice (--set a.b=1 and --set a.b=2); allowed: each key once");
  EXPECT_NE(ConfigErrorOf([] { ParseOverrides({"a={b: 1}", "a.b=2"}); }).find("overlaps --set a={b: 1}"),
            std::string::npos);
  EXPECT_NE(ConfigErrorOf([] { ParseOverrides({"a.b.c=1", "a.b=2"}); }).find("overlaps"), std::string::npos);
  EXPECT_EQ(ParseOverrides({"ab=1", "a=2"}).size(), 2u);  // a prefix of the text is not a key above
}

}  // namespace
}  // namespace refshape::io
