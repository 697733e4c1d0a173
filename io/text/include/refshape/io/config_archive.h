// The config pattern of the project (after Drake's `Serialize(Archive*)`): each config struct is
// declared beside its component with ONE member template that visits every field once, with its
// range or its names:
//
//   struct ShaperParams {
//     double fth = 0.5;
//     Vec3 k = Vec3::Constant(50.0);
//     template <class Archive>
//     void Serialize(Archive* a) {
//       a->Visit("fth", &fth, kFthRange);                       // a number
//       a->VisitPerAxis("k", &k, io::Range::Positive("N*s/m")); // a number for x, y, z, or [x, y, z]
//     }
//   };
//
// The same function serves every use of the config, so that a key, its default and its range are
// written once:
//   - the strict YAML reader, `--set` overrides and the resolved text (io/yaml_archive.h, refshape::io)
//   - ValidateConfig below: a config built in code, checked against the same ranges by the
//     component's constructor (header-only, std only: usable by the real-time shaper library).
//
// What an archive offers (every archive has all of these):
//   Visit(key, double*, Range)            Visit(key, int*, Range::Whole)   Visit(key, uint64_t*, Whole)
//   Visit(key, Vec3*, Range)              a list of exactly three numbers
//   VisitPerAxis(key, Vec3*, Range)       a number (the same on every axis) or three
//   Visit(key, Enum*, ChoiceNames)        one of the names (range.h)
//   Visit(key, Config*)                   a nested config (its own Serialize)
//   VisitEither(key1, optional<double>*, Range, key2, optional<double>*, Range)
//                                         exactly one of two keys; giving one replaces the other
//   VisitPath(key, path*, allowed)        a file, relative to the file that names it
//   Visit(key, string*)  Visit(key, bool*)  a text value; true or false
//   Visit(key, vector<double>*, Range)    a list of numbers, each in range
//   Visit(key, vector<string>*, ListRule) a list of names (ListRule: its least length and description;
//                                         any_value: of YAML values, each as its flow text)
//   Visit(key, vector<Config>*, ListRule) a list of mappings, each read by Config::Serialize (key[i])
//   Visit(key, map<string, double>*, Range, allowed)
//                                         a mapping of names to numbers (key.name), each in range
//   Visit(key, map<string, Config>*)      a mapping of names to configs (key.name); sorted by name
//   Visit(key, OrderedMap<Config>*)       the same, in the order written (when order matters)
//   Visit(key, optional<Config>*)         an optional section: absent stays empty, written if present
//   Visit(key, OrderedMap<double>*, Range, allowed)
//   Visit(key, OrderedMap<vector<double>>*, Range, allowed)
//                                         the same, in the order written; to lists of numbers
//   Visit(key, OrderedMap<string>*, allowed)
//                                         a mapping of key paths to YAML values, each kept as its
//                                         flow text (a sweep's `set`: overrides as `--set` takes them)
//   VisitEntries(OrderedMap<string>*, allowed)
//                                         the same for this whole mapping (its keys are free: a case)
//   RequireGiven(key, allowed)            the key must be given (a field without a default)
//   VisitLines(SourceLines*)              where this mapping and the keys below it are in the file,
//                                         for the checks across fields made after reading
//   Require(ok, key, value, problem, allowed)
//                                         a check across fields, reported at `key`
// A list or mapping given in a file replaces the whole default; absent, the default is kept.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "refshape/io/number_text.h"
#include "refshape/io/range.h"

namespace refshape::io {

// A list's least length and its description in messages: `allowed` the whole list (e.g.
// "[joint_a, joint_b, ...]"), `element` one entry of a list of names (e.g. "a joint name").
struct ListRule {
  std::size_t min_size = 0;
  std::string_view allowed;
  std::string_view element = "a name";
  // Each entry any YAML value but null (a number, a name, a list), kept as its flow text: e.g. a
  // sweep axis' values.
  bool any_value = false;
};

// A mapping of names to configs kept in the order the file gives them.
template <class T>
using OrderedMap = std::vector<std::pair<std::string, T>>;

// Where a config read from a file is (VisitLines): the line of its mapping and a look-up of the key
// paths below it, for the messages of the checks across fields that run after the whole file is
// read. Key paths are relative to the mapping: "sweep", "values[2]", "cases.a.strategy.type" (a key
// holding dots is matched whole). 1-based lines; 0 for a config not read from a file.
struct SourceSpot {
  bool given = false;
  int line = 0;      // of the value (of its key when the value has no line: a null)
  int key_line = 0;  // of the key (a list entry: of the entry)
  std::string text;  // the value as written (a collection in flow style)
};
struct SourceLines {
  int line = 0;  // the mapping's own line
  std::function<SourceSpot(std::string_view)> find;  // set by the reading archive

  SourceSpot At(std::string_view key_path) const { return find ? find(key_path) : SourceSpot{}; }
  // The line of `key_path`'s value; the mapping's line when the key is not given.
  int Of(std::string_view key_path) const { return Or(At(key_path).line); }
  // The line where `key_path` is written, else the mapping's line.
  int KeyOf(std::string_view key_path) const { return Or(At(key_path).key_line); }
  bool Given(std::string_view key_path) const { return At(key_path).given; }
  std::string Text(std::string_view key_path) const { return At(key_path).text; }

 private:
  int Or(int l) const { return l > 0 ? l : line; }
};

// Checks a config against its declared ranges; remembers the first failure as one sentence naming
// the key path, the value and the range, e.g. "shaper.k[1] = -2 is out of range: must be a finite
// number > 0 (N*s/m)". Setup time only (it allocates).
class ValidateArchive {
 public:
  explicit ValidateArchive(std::string prefix = {}) : prefix_(std::move(prefix)) {}

  void Visit(const char* key, const double* v, const Range& r) {
    if (ok() && !r.Contains(*v)) Fail(Path(key), NumberText(*v), "is out of range", r.Describe());
  }
  void Visit(const char* key, const int* v, const Range& r) {
    if (ok() && !r.Contains(static_cast<double>(*v)))
      Fail(Path(key), std::to_string(*v), "is out of range", r.Describe());
  }
  void Visit(const char* key, const std::uint64_t* v, const Range& r) {
    if (ok() && !r.Contains(static_cast<double>(*v)))
      Fail(Path(key), std::to_string(*v), "is out of range", r.Describe());
  }
  // A fixed-size vector (Eigen::Vector3d): every entry, as key[i].
  template <class V>
    requires requires(const V& v) { v.size(); v[0] + 0.0; }
  void Visit(const char* key, const V* v, const Range& r) {
    for (int i = 0; ok() && i < static_cast<int>(v->size()); ++i)
      if (!r.Contains((*v)[i]))
        Fail(Path(key) + "[" + std::to_string(i) + "]", NumberText((*v)[i]), "is out of range",
             r.Describe());
  }
  template <class V>
  void VisitPerAxis(const char* key, const V* v, const Range& r) {
    Visit(key, v, r);
  }
  template <class E>
    requires std::is_enum_v<E>
  void Visit(const char* key, const E* v, ChoiceNames<std::type_identity_t<E>> names) {
    if (ok() && !ParseChoice(names, ChoiceName(names, *v)))
      Fail(Path(key), std::to_string(static_cast<long>(*v)), "is out of range", ChoiceList(names));
  }
  template <class T>
    requires requires(T& t, ValidateArchive* a) { t.Serialize(a); }
  void Visit(const char* key, T* config) {
    if (!ok()) return;
    ValidateArchive child(Path(key) + ".");
    config->Serialize(&child);
    if (!child.ok()) error_ = child.error_;
  }
  void VisitEither(const char* key1, const std::optional<double>* v1, const Range& r1,
                   const char* key2, const std::optional<double>* v2, const Range& r2) {
    if (!ok()) return;
    if (v1->has_value() == v2->has_value()) {
      error_ = Path(key1) + " and " + Path(key2) + " are " + (v1->has_value() ? "both" : "neither") +
               " given: must be exactly one of them";
      return;
    }
    if (v1->has_value()) Visit(key1, &**v1, r1);
    if (v2->has_value()) Visit(key2, &**v2, r2);
  }
  void VisitPath(const char*, const std::filesystem::path*, std::string_view) {}
  void Visit(const char*, const std::string*) {}
  void Visit(const char*, const bool*) {}
  void Visit(const char* key, const std::vector<std::string>* v, const ListRule& rule) {
    if (ok() && v->size() < rule.min_size) FailLength(Path(key), v->size(), rule);
  }
  template <class T>
    requires requires(T& t, ValidateArchive* a) { t.Serialize(a); }
  void Visit(const char* key, std::vector<T>* v, const ListRule& rule) {
    if (ok() && v->size() < rule.min_size) FailLength(Path(key), v->size(), rule);
    for (std::size_t i = 0; ok() && i < v->size(); ++i)
      Child(Path(key) + "[" + std::to_string(i) + "].", &(*v)[i]);
  }
  void Visit(const char* key, const std::map<std::string, double>* v, const Range& r, std::string_view) {
    for (const auto& [name, x] : *v)
      if (ok() && !r.Contains(x)) Fail(Path(key) + "." + name, NumberText(x), "is out of range", r.Describe());
  }
  template <class T>
    requires requires(T& t, ValidateArchive* a) { t.Serialize(a); }
  void Visit(const char* key, std::map<std::string, T>* v) {
    for (auto& [name, x] : *v)
      if (ok()) Child(Path(key) + "." + name + ".", &x);
  }
  template <class T>
    requires requires(T& t, ValidateArchive* a) { t.Serialize(a); }
  void Visit(const char* key, OrderedMap<T>* v) {
    for (auto& [name, x] : *v)
      if (ok()) Child(Path(key) + "." + name + ".", &x);
  }
  template <class T>
    requires requires(T& t, ValidateArchive* a) { t.Serialize(a); }
  void Visit(const char* key, std::optional<T>* v) {
    if (ok() && v->has_value()) Child(Path(key) + ".", &**v);
  }
  void Visit(const char* key, const OrderedMap<double>* v, const Range& r, std::string_view) {
    for (const auto& [name, x] : *v)
      if (ok() && !r.Contains(x)) Fail(Path(key) + "." + name, NumberText(x), "is out of range", r.Describe());
  }
  void Visit(const char* key, const OrderedMap<std::vector<double>>* v, const Range& r, std::string_view) {
    for (const auto& [name, list] : *v)
      for (std::size_t i = 0; ok() && i < list.size(); ++i)
        if (!r.Contains(list[i]))
          Fail(Path(key) + "." + name + "[" + std::to_string(i) + "]", NumberText(list[i]), "is out of range",
               r.Describe());
  }
  void Visit(const char*, const OrderedMap<std::string>*, std::string_view) {}
  void VisitEntries(const OrderedMap<std::string>*, std::string_view) {}
  void RequireGiven(const char*, std::string_view) {}  // a config built in code has every field
  void VisitLines(const SourceLines*) {}
  template <class V>
  void Require(bool condition, const char* key, const V& value, std::string_view problem,
               const std::string& allowed) {
    if (ok() && !condition) Fail(Path(key), ValueText(value), problem, allowed);
  }

  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }

 private:
  std::string Path(const char* key) const { return prefix_ + key; }
  template <class T>
  void Child(std::string prefix, T* config) {
    ValidateArchive child(std::move(prefix));
    config->Serialize(&child);
    if (!child.ok()) error_ = child.error_;
  }
  void FailLength(const std::string& path, std::size_t size, const ListRule& rule) {
    error_ = path + " has " + std::to_string(size) + " entries: must be a list of at least " +
             std::to_string(rule.min_size) + (rule.allowed.empty() ? "" : ", " + std::string(rule.allowed));
  }
  void Fail(const std::string& path, const std::string& value, std::string_view problem,
            const std::string& allowed) {
    error_ = path + " = " + value + " " + std::string(problem) + ": must be " + allowed;
  }
  static std::string ValueText(double v) { return NumberText(v); }
  template <class V>
  static std::string ValueText(const V& v) {
    std::string s = "[";
    for (int i = 0; i < static_cast<int>(v.size()); ++i) s += (i ? ", " : "") + NumberText(v[i]);
    return s + "]";
  }

  std::string prefix_;
  std::string error_;
};

// Empty when every field of `config` is in its declared range (and every Require holds); otherwise
// the first failure, its key path prefixed with `prefix` (e.g. "shaper.").
template <class T>
std::string ValidateConfig(const T& config, std::string prefix = {}) {
  T copy = config;  // Serialize visits through non-const pointers; the validate archive only reads
  ValidateArchive archive(std::move(prefix));
  copy.Serialize(&archive);
  return archive.error();
}

// Throws std::invalid_argument("<what>: <first failure>") for a config built in code.
template <class T>
void ValidateConfigOrThrow(const T& config, std::string_view what) {
  if (std::string e = ValidateConfig(config); !e.empty())
    throw std::invalid_argument(std::string(what) + (what.empty() ? "" : ": ") + e);
}

}  // namespace refshape::io
