// Strict YAML reading: types, ranges, unknown keys, line numbers in messages.
#include "refshape/io/yaml_reader.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <time.h>

#include <filesystem>
#include <functional>
#include <fstream>

#include "refshape/io/limits.h"

namespace refshape::io {
namespace {

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(ParseFiniteNumber, AcceptsDecimalsOnly) {
  EXPECT_EQ(ParseFiniteNumber("1.5"), 1.5);
  EXPECT_EQ(ParseFiniteNumber(" -2e-3 "), -2e-3);
  EXPECT_EQ(ParseFiniteNumber("+4"), 4.0);
  EXPECT_FALSE(ParseFiniteNumber("nan"));
  EXPECT_FALSE(ParseFiniteNumber("inf"));
  EXPECT_FALSE(ParseFiniteNumber("1.5x"));
  EXPECT_FALSE(ParseFiniteNumber(""));
  EXPECT_FALSE(ParseFiniteNumber("0x10"));
  EXPECT_FALSE(ParseFiniteNumber("1e999"));
}

TEST(Range, Describes) {
  EXPECT_EQ(Range::Positive("N").Describe(), "a finite number > 0 (N)");
  EXPECT_EQ(Range::NonNegative().Describe(), "a finite number >= 0");
  EXPECT_EQ(Range::Closed(1, 2, "m").Describe(), "a finite number in [1, 2] (m)");
  EXPECT_TRUE(Range::Positive().Contains(1e-300));
  EXPECT_FALSE(Range::Positive().Contains(0.0));
}

TEST(YamlMap, ReadsTypedValuesWithDefaults) {
  const YAML::Node n = ParseYamlText("a: 1.5\nb: [1, 2, 3]\nc: cubic\nd: {e: 4}\nf: true\n", "t.yaml");
  YamlMap m(n, "t.yaml", "");
  EXPECT_EQ(m.Number("a", 0, Range::Any()), 1.5);
  EXPECT_EQ(m.Triple("b", Eigen::Vector3d::Zero(), Range::Any()), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(m.Choice("c", "quintic", {"quintic", "cubic"}), "cubic");
  YamlMap d = m.Child("d");
  EXPECT_EQ(d.Integer("e", 0, 0, 10), 4);
  d.Finish();
  EXPECT_TRUE(m.Boolean("f", false));
  EXPECT_EQ(m.Number("missing", 7.0, Range::Any()), 7.0);
  EXPECT_EQ(m.NumberOrTriple("b", Eigen::Vector3d::Zero(), Range::Any()), Eigen::Vector3d(1, 2, 3));
  m.Finish();
}

TEST(YamlMap, MessagesNameFileLineKeyValueAndRange) {
  const YAML::Node n = ParseYamlText("x: 1\nsub:\n  k: -2\n  kk: 3\n", "s.yaml");
  YamlMap m(n, "s.yaml", "");
  YamlMap sub = m.Child("sub");
  EXPECT_EQ(ErrorOf([&] { sub.Number("k", 1, Range::Positive("N*s/m")); }),
            "s.yaml:3: key 'sub.k': value '-2' is out of range; allowed: a finite number > 0 (N*s/m)");
  EXPECT_EQ(ErrorOf([&] { sub.Finish(); }),
            "s.yaml:4: key 'sub.kk' is not a known key; allowed: one of k");
  EXPECT_EQ(ErrorOf([&] { m.Finish(); }), "s.yaml:1: key 'x' is not a known key; allowed: one of sub");
}

TEST(YamlMap, TypeErrors) {
  const YAML::Node n = ParseYamlText("a: hello\nb: [1, 2]\nc: [1, x, 3]\nd: 2.5\ne: maybe\nf: {g: 1}\n", "f.yaml");
  YamlMap m(n, "f.yaml", "");
  EXPECT_EQ(ErrorOf([&] { m.Number("a", 0, Range::Any()); }),
            "f.yaml:1: key 'a': value 'hello' is not a finite number; allowed: a finite number");
  EXPECT_NE(ErrorOf([&] { m.Triple("b", Eigen::Vector3d::Zero(), Range::Any()); }).find("f.yaml:2: key 'b': value '[1, 2]' is not a list of 3"),
            std::string::npos);
  EXPECT_EQ(ErrorOf([&] { m.Triple("c", Eigen::Vector3d::Zero(), Range::Any()); }),
            "f.yaml:3: key 'c[1]': value 'x' is not a finite number; allowed: a finite number");
  EXPECT_NE(ErrorOf([&] { m.Integer("d", 0, 0, 5); }).find("is not a whole number"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { m.Boolean("e", false); }).find("allowed: true or false"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { m.Number("f", 0, Range::Any()); }).find("f.yaml:6: key 'f': value '{g: 1}' is not a number"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { m.Choice("a", "x", {"x", "y"}); }).find("allowed: one of x, y"), std::string::npos);
}

TEST(YamlMap, SyntaxErrorHasLine) {
  const std::string e = ErrorOf([] { ParseYamlText("a: 1\nb: [1, 2\nc: 3\n", "bad.yaml"); });
  EXPECT_EQ(e.rfind("bad.yaml:", 0), 0u) << e;
  EXPECT_NE(e.find("YAML syntax error"), std::string::npos) << e;
}

TEST(YamlMap, MissingFile) {
  EXPECT_EQ(ErrorOf([] { LoadYamlFile("/nonexistent/p.yaml"); }), "/nonexistent/p.yaml: does not exist");
}

TEST(YamlMap, OversizeFilesAndNonFilesAreRefusedBeforeReading) {
  namespace fs = std::filesystem;
  const fs::path big = fs::temp_directory_path() / ("refshape_big_" + std::to_string(::getpid()) + ".yaml");
  { std::ofstream(big) << "a: 1\n"; }
  fs::resize_file(big, limits::kMaxYamlBytes + 1);  // sparse: nothing is written
  const std::string e = ErrorOf([&] { LoadYamlFile(big); });
  fs::remove(big);
  EXPECT_EQ(e, big.string() + ": is 4 MiB; allowed: a YAML file of at most 4 MiB");
  EXPECT_EQ(ErrorOf([] { LoadYamlFile("/dev/zero"); }),
            "/dev/zero: is not a regular file (a device, pipe or socket); allowed: a YAML file");
  EXPECT_EQ(ErrorOf([] { LoadYamlFile("/"); }), "/: is not a regular file (a folder); allowed: a YAML file");
}

TEST(YamlMap, DeepNestingAndHugeValuesGiveReadableMessages) {
  // yaml-cpp's depth guard said only "bad file".
  const std::string deep = "seed: " + std::string(5000, '[') + std::string(5000, ']') + "\n";
  const std::string e = ErrorOf([&] { ParseYamlText(deep, "deep.yaml"); });
  EXPECT_EQ(e.rfind("deep.yaml:1: YAML syntax error: collections nested too deeply", 0), 0u) << e;
  // A megabyte-long value is quoted by its first 120 characters and its length.
  const YAML::Node n = ParseYamlText("k: " + std::string(1 << 20, 'x') + "\n", "long.yaml");
  YamlMap m(n, "long.yaml", "");
  const std::string v = ErrorOf([&] { m.Number("k", 1.0, Range::Any()); });
  EXPECT_EQ(v, "long.yaml:1: key 'k': value '" + std::string(120, 'x') +
                   "... (1048576 characters)' is not a finite number; allowed: a finite number")
      << v.substr(0, 300);
}

TEST(YamlMap, NonMappingDocument) {
  EXPECT_NE(ErrorOf([] { YamlMap(ParseYamlText("[1, 2]", "l.yaml"), "l.yaml", ""); }).find("is not a mapping"),
            std::string::npos);
}

}  // namespace
}  // namespace refshape::io

namespace refshape::io {
namespace {

::testing::AssertionResult StartsWith(const std::string& text, const std::string& prefix) {
  if (text.rfind(prefix, 0) == 0) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not start with '" << prefix << "'";
}

// yaml-cpp keeps both pairs of a repeated key and finds the first: the second value was ignored.
TEST(StrictYaml, AKeyGivenTwiceIsAnErrorNamingThePathAndBothLines) {
  EXPECT_EQ(ErrorOf([] { ParseYamlText("a: 1\nb: 2\na: 3\n", "d.yaml"); }),
            "d.yaml:3: key 'a' is given twice (lines 1 and 3); allowed: each key once in a mapping "
            "(YAML would silently keep one of the two values)");
  // At any depth, in a list, and in flow style; a quoted key is the same key.
  EXPECT_TRUE(StartsWith(
      ErrorOf([] { ParseYamlText("physics:\n  dt: 0.001\n  substeps: 2\n  dt: 0.002\n", "p.yaml"); }),
      "p.yaml:4: key 'physics.dt' is given twice (lines 2 and 4)"));
  EXPECT_TRUE(StartsWith(ErrorOf([] {
                           ParseYamlText("axes:\n  - key: seed\n    values: [1]\n  - key: k\n"
                                         "    values: [2]\n    key: ko\n",
                                         "s.yaml");
                         }),
                         "s.yaml:6: key 'axes[1].key' is given twice (lines 4 and 6)"));
  EXPECT_TRUE(StartsWith(
      ErrorOf([] { ParseYamlText("t: {start: [1, 2, 3], start: [4, 5, 6]}\n", "f.yaml"); }),
      "f.yaml:1: key 't.start' is given twice (lines 1 and 1)"));
  EXPECT_TRUE(StartsWith(ErrorOf([] { ParseYamlText("a: 1\n'a': 2\n", "q.yaml"); }),
                         "q.yaml:2: key 'a' is given twice (lines 1 and 2)"));
  // A --set value is checked too (its origin names it).
  EXPECT_TRUE(StartsWith(ErrorOf([] { ParseYamlText("{k: 1, k: 2}", "--set strategy.shaper"); }),
                         "--set strategy.shaper:1: key 'k' is given twice (lines 1 and 1)"));
}

TEST(StrictYaml, TheSameKeyInDifferentMappingsAndAliasesAreFine) {
  const YAML::Node n = ParseYamlText(
      "a: {x: 1}\nb: {x: 2}\nl: [{x: 1}, {x: 2}]\nr: &r {y: 1}\ns: *r\nt: *r\n", "ok.yaml");
  EXPECT_EQ(n["b"]["x"].as<int>(), 2);
  EXPECT_EQ(n["t"]["y"].as<int>(), 1);
  // A duplicate inside an anchored mapping is found, at its own lines.
  EXPECT_TRUE(StartsWith(ErrorOf([] { ParseYamlText("r: &r {y: 1, y: 2}\ns: *r\n", "a.yaml"); }),
                         "a.yaml:1: key 'r.y' is given twice (lines 1 and 1)"));
}

// This thread's CPU seconds: what a parse costs, which a loaded host does not stretch as it
// stretches the wall clock.
double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

TEST(StrictYaml, AnAliasBombIsWalkedOncePerCollection) {
  // 9 levels of 9 aliases: 9^9 (387 million) leaves if every alias were walked again.
  std::string text = "l0: &l0 [x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i <= 9; ++i) {  // appended in steps: GCC 12 warns falsely on a "+" chain
    const std::string n = std::to_string(i), p = "*l" + std::to_string(i - 1);
    text += "l";
    text += n;
    text += ": &l";
    text += n;
    text += " [";
    text += p;
    for (int k = 1; k < 9; ++k) text += ", " + p;
    text += "]\n";
  }
  const double start = ThreadCpuSeconds();
  const YAML::Node n = ParseYamlText(text, "bomb.yaml");
  const double seconds = ThreadCpuSeconds() - start;
  EXPECT_TRUE(n["l9"].IsSequence());
  EXPECT_LT(seconds, 1.0);
}

TEST(StrictYaml, ASecondDocumentIsAnErrorNamingBothLines) {
  EXPECT_EQ(ErrorOf([] { ParseYamlText("a: 1\n---\nb: 2\n", "m.yaml"); }),
            "m.yaml:2: a second YAML document starts at line 2 (the first at line 1); allowed: one "
            "document (remove the '---' or '...' line and what follows, or merge the two)");
  EXPECT_TRUE(StartsWith(
      ErrorOf([] { ParseYamlText("# c\n--- \na: 1\nb: 2\n---\nc: 3\n", "m.yaml"); }),
      "m.yaml:5: a second YAML document starts at line 5 (the first at line 2)"));
  // An empty second document counts: the text after '---' was meant for something.
  EXPECT_TRUE(StartsWith(ErrorOf([] { ParseYamlText("a: 1\n---\n", "e.yaml"); }),
                         "e.yaml:2: a second YAML document starts at line 2"));
  // After a "...", and an empty first document: yaml-cpp's Load returned the empty one.
  EXPECT_TRUE(StartsWith(ErrorOf([] { ParseYamlText("...\na: 1\n", "d.yaml"); }),
                         "d.yaml:2: a second YAML document starts at line 2 (the first at line 1)"));
  EXPECT_TRUE(StartsWith(ErrorOf([] { ParseYamlText("---\n---\na: 1\n", "d.yaml"); }),
                         "d.yaml:2: a second YAML document starts at line 2 (the first at line 1)"));
  // Text after a flow value was ignored too ("[1, 2] x" read as [1, 2]).
  for (const char* text : {"[1, 2] x", "{a: 1} b", "\"q\" junk", "[1],"})
    EXPECT_TRUE(StartsWith(ErrorOf([&] { ParseYamlText(text, "--set k"); }),
                           "--set k:1: text follows the end of the YAML value"))
        << text;
  // One document with its explicit markers, a directive, an empty text and only comments are fine.
  EXPECT_EQ(ParseYamlText("%YAML 1.2\n---\na: 1\n... # end\n", "one.yaml")["a"].as<int>(), 1);
  EXPECT_EQ(ParseYamlText("[1, 2]  # a comment\n", "flow.yaml").size(), 2u);
  EXPECT_EQ(ParseYamlText("\xEF\xBB\xBF---\r\na: 1\r\n", "bom.yaml")["a"].as<int>(), 1);
  EXPECT_EQ(ParseYamlText("---\na: 1\n...\n", "one.yaml")["a"].as<int>(), 1);
  EXPECT_TRUE(ParseYamlText("", "empty.yaml").IsNull());
  EXPECT_TRUE(ParseYamlText("# nothing\n", "comment.yaml").IsNull());
}

// yaml-cpp 0.7's LoadAll never ends on text after a flow collection: its parser reports one more
// empty document forever (found by fuzz_scenario in a --set value: all memory, then killed).
TEST(StrictYaml, TextAfterAFlowCollectionEndsQuickly) {
  const double start = ThreadCpuSeconds();
  EXPECT_TRUE(StartsWith(
      ErrorOf([] { ParseYamlText("[ko:05],, ISO/TS 15066 lower arm K = 40 N/mm", "--set v"); }),
      "--set v:1: text follows the end of the YAML value"));
  EXPECT_LT(ThreadCpuSeconds() - start, 1.0);
}

TEST(StrictYaml, EveryFileLoadedGoesThroughTheChecks) {
  namespace fs = std::filesystem;
  const fs::path f =
      fs::temp_directory_path() / ("refshape_dup_" + std::to_string(::getpid()) + ".yaml");
  { std::ofstream(f) << "fth: 0.5\nk: 50\nk: 20\n"; }
  const std::string e = ErrorOf([&] { LoadYamlFile(f); });
  { std::ofstream(f) << "fth: 0.5\n---\nk: 20\n"; }
  const std::string m = ErrorOf([&] { LoadYamlFile(f); });
  fs::remove(f);
  EXPECT_TRUE(StartsWith(e, f.string() + ":3: key 'k' is given twice (lines 2 and 3)"));
  EXPECT_TRUE(StartsWith(m, f.string() + ":2: a second YAML document starts at line 2"));
}

TEST(ParseWholeNumber, AcceptsDigitsOnly) {
  EXPECT_EQ(ParseWholeNumber("14"), 14);
  EXPECT_EQ(ParseWholeNumber("-3"), -3);
  EXPECT_FALSE(ParseWholeNumber("1.5"));
  EXPECT_FALSE(ParseWholeNumber("14.000000000000002"));
  EXPECT_FALSE(ParseWholeNumber("1e3"));
  EXPECT_FALSE(ParseWholeNumber(""));
  EXPECT_FALSE(ParseWholeNumber("99999999999999999999"));
}

}  // namespace
}  // namespace refshape::io
