// KeyRangeLister: an archive of the config pattern (config_archive.h) that reads nothing and checks
// nothing; it lists every number key of a config, by its path from the root ("strategy.shaper.k"),
// with the range its Serialize declares. What a key's range says -- its unit, whether it is a whole
// number -- is then read from the one place the key is declared (the units of a plot's axes, the
// integer keys a sweep may not range over).
//
//   std::map<std::string, std::string> units;
//   io::ListKeyRanges(scenario, [&](const std::string& key, const io::Range& r, bool scalar) { ... });
//
// `scalar` is true for a double, int or uint64 field, false for a list of numbers, a per-axis
// triple and each key of an either-of-two pair. Names, texts, paths and checks across fields are
// passed over.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

#include "refshape/io/range.h"

namespace refshape::io {

template <class F>
class KeyRangeLister {
 public:
  KeyRangeLister(std::string prefix, F* add) : prefix_(std::move(prefix)), add_(add) {}
  void Visit(const char* key, const double*, const Range& r) { Add(key, r, true); }
  void Visit(const char* key, const int*, const Range& r) { Add(key, r, true); }
  void Visit(const char* key, const std::uint64_t*, const Range& r) { Add(key, r, true); }
  template <class V>
    requires requires(const V& v) { v.size(); v[0] + 0.0; }
  void Visit(const char* key, const V*, const Range& r) { Add(key, r, false); }
  template <class V>
  void VisitPerAxis(const char* key, const V*, const Range& r) { Add(key, r, false); }
  template <class E>
    requires std::is_enum_v<E>
  void Visit(const char*, const E*, ChoiceNames<std::type_identity_t<E>>) {}
  template <class T>
    requires requires(T& t, KeyRangeLister* a) { t.Serialize(a); }
  void Visit(const char* key, T* config) {
    KeyRangeLister child(prefix_ + key + ".", add_);
    config->Serialize(&child);
  }
  void VisitEither(const char* k1, const std::optional<double>*, const Range& r1, const char* k2,
                   const std::optional<double>*, const Range& r2) {
    Add(k1, r1, false);
    Add(k2, r2, false);
  }
  void VisitPath(const char*, const std::filesystem::path*, std::string_view) {}
  template <class V>
  void Require(bool, const char*, const V&, std::string_view, const std::string&) {}

 private:
  void Add(const char* key, const Range& r, bool scalar) { (*add_)(prefix_ + key, r, scalar); }
  std::string prefix_;
  F* add_;
};

// Visits `config` (a default-constructed one lists the schema) with a KeyRangeLister calling `add`.
template <class T, class F>
void ListKeyRanges(T& config, F add) {
  KeyRangeLister<F> lister("", &add);
  config.Serialize(&lister);
}

}  // namespace refshape::io
