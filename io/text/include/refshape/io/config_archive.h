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
//   Require(ok, key, value, problem, allowed)
//                                         a check across fields, reported at `key`
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>

#include "refshape/io/number_text.h"
#include "refshape/io/range.h"

namespace refshape::io {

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
  template <class V>
  void Require(bool condition, const char* key, const V& value, std::string_view problem,
               const std::string& allowed) {
    if (ok() && !condition) Fail(Path(key), ValueText(value), problem, allowed);
  }

  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }

 private:
  std::string Path(const char* key) const { return prefix_ + key; }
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
