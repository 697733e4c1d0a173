// The YAML archives of the config pattern (config_archive.h): one config's Serialize is run by
//   YamlReadArchive   strict YAML -> config: every value type- and range-checked where it is read, an
//                     unknown key is an error; messages name the file (or the `--set` argument),
//                     the line, the key path, the value and what is allowed;
//   YamlWriteArchive  config -> YAML: the resolved text (every key, defaults included);
// and LoadYamlConfig reads a file with `--set key.path=VALUE` overrides applied first.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "refshape/io/config_archive.h"
#include "refshape/io/input_error.h"
#include "refshape/io/override.h"
#include "refshape/io/range.h"
#include "refshape/io/yaml_reader.h"

namespace refshape::io {

class YamlReadArchive {
 public:
  explicit YamlReadArchive(YamlMap map) : map_(std::move(map)) {}

  void Visit(const char* key, double* v, const Range& r) { *v = map_.Number(key, *v, r); }
  void Visit(const char* key, int* v, const Range& r) {
    *v = map_.Integer(key, *v, static_cast<long>(r.lo), static_cast<long>(r.hi));
  }
  void Visit(const char* key, std::uint64_t* v, const Range& r) {
    if (map_.Has(key))
      *v = static_cast<std::uint64_t>(map_.Integer(key, 0, static_cast<long>(r.lo), static_cast<long>(r.hi)));
  }
  void Visit(const char* key, Eigen::Vector3d* v, const Range& r) { *v = map_.Triple(key, *v, r); }
  void VisitPerAxis(const char* key, Eigen::Vector3d* v, const Range& r) {
    *v = map_.NumberOrTriple(key, *v, r);
  }
  template <class E>
    requires std::is_enum_v<E>
  void Visit(const char* key, E* v, ChoiceNames<std::type_identity_t<E>> names) {
    std::vector<std::string_view> allowed;
    for (const auto& [value, name] : names) allowed.push_back(name);
    const std::string text = map_.Choice(key, std::string(ChoiceName(names, *v)), allowed);
    *v = *ParseChoice(names, text);
  }
  template <class T>
    requires requires(T& t, YamlReadArchive* a) { t.Serialize(a); }
  void Visit(const char* key, T* config) {
    YamlReadArchive child(map_.Child(key));
    config->Serialize(&child);
    child.Finish();
  }
  // Exactly one of the two may be given; the one given replaces the other. Neither: both keep their
  // values (the config's default choice).
  void VisitEither(const char* key1, std::optional<double>* v1, const Range& r1, const char* key2,
                   std::optional<double>* v2, const Range& r2);
  // A file named relative to this YAML file; it must exist. Absent or empty: *v is kept. Either
  // way *v is made absolute and normal (an empty *v stays empty: an optional file).
  void VisitPath(const char* key, std::filesystem::path* v, std::string_view allowed);
  void Visit(const char* key, std::string* v) { *v = map_.String(key, *v); }
  void Visit(const char* key, bool* v) { *v = map_.Boolean(key, *v); }
  void Visit(const char* key, std::vector<double>* v, const Range& r) { *v = map_.NumberList(key, *v, r); }
  // A list of names, e.g. [a, b]: "key 'k': value '..' is not a non-empty list of names".
  void Visit(const char* key, std::vector<std::string>* v, const ListRule& rule);
  // A list of mappings: element i is read at key path `key[i]` (its own unknown keys refused),
  // starting from a default-constructed element.
  template <class T>
    requires requires(T& t, YamlReadArchive* a) { t.Serialize(a); }
  void Visit(const char* key, std::vector<T>* v, const ListRule& rule) {
    const YAML::Node node = ListNode(key, v->size(), rule, "list");
    if (!node.IsDefined()) return;
    std::vector<T> out(node.size());
    for (std::size_t i = 0; i < node.size(); ++i)
      ReadNested(map_.Nested(node[i], map_.KeyPath(key) + "[" + std::to_string(i) + "]"), &out[i]);
    *v = std::move(out);
  }
  // A mapping of names to numbers: each at key path `key.name`. A null value is an empty mapping.
  void Visit(const char* key, std::map<std::string, double>* v, const Range& r, std::string_view allowed);
  template <class T>
    requires requires(T& t, YamlReadArchive* a) { t.Serialize(a); }
  void Visit(const char* key, std::map<std::string, T>* v) {
    OrderedMap<T> ordered;
    if (!ReadMapping(key, &ordered)) return;
    v->clear();
    for (auto& [name, x] : ordered) (*v)[name] = std::move(x);
  }
  template <class T>
    requires requires(T& t, YamlReadArchive* a) { t.Serialize(a); }
  void Visit(const char* key, OrderedMap<T>* v) {
    OrderedMap<T> ordered;
    if (ReadMapping(key, &ordered)) *v = std::move(ordered);
  }
  // An optional section: given (even empty), *v holds it, read over its current value or a
  // default-constructed one; absent, *v is kept.
  template <class T>
    requires requires(T& t, YamlReadArchive* a) { t.Serialize(a); }
  void Visit(const char* key, std::optional<T>* v) {
    if (!map_.Has(key)) return;
    if (!v->has_value()) v->emplace();
    ReadNested(map_.Child(key), &**v);
  }
  // A mapping of names to numbers, or to lists of numbers, in the order written (key.name,
  // key.name[i]). A null value is an empty mapping.
  void Visit(const char* key, OrderedMap<double>* v, const Range& r, std::string_view allowed);
  void Visit(const char* key, OrderedMap<std::vector<double>>* v, const Range& r, std::string_view allowed);
  // A mapping of key paths to YAML values (a null value is an empty mapping): each value, which may
  // not be empty, kept as its flow text in file order. The key paths are the caller's to check.
  void Visit(const char* key, OrderedMap<std::string>* v, std::string_view allowed);
  // The same for every key of this mapping (its keys are free); absent or null: no entries.
  void VisitEntries(OrderedMap<std::string>* v, std::string_view allowed);
  // Throws "key 'K' is missing; allowed: <allowed>" at this mapping's line when `key` is not given
  // (the form of every missing key: YamlMap::RequiredNumber's).
  void RequireGiven(const char* key, std::string_view allowed);
  // This mapping's line and a look-up of the lines below it (SourceLines).
  void VisitLines(SourceLines* lines);
  // Checked once this mapping has been read (after its unknown keys): reported at `key`.
  template <class V>
  void Require(bool condition, const char* key, const V& value, std::string_view problem,
               const std::string& allowed) {
    if (!condition && !failed_) Fail(key, ValueText(value), problem, allowed);
  }

  // Throws for a key that was never visited, then for the first failed Require.
  void Finish();

  YamlMap& map() { return map_; }

 private:
  template <class T>
  static void ReadNested(YamlMap map, T* config) {
    YamlReadArchive child(std::move(map));
    config->Serialize(&child);
    child.Finish();
  }
  // The sequence at `key`, checked against `rule` (`noun` names what it must be), or an undefined
  // node when the key is absent and the kept value (`kept` entries) is long enough.
  YAML::Node ListNode(const char* key, std::size_t kept, const ListRule& rule, std::string_view noun);
  // The mapping at `key` (undefined when absent, empty when null); throws for anything else.
  YAML::Node MappingNode(const char* key, std::string_view allowed);
  template <class T>
  bool ReadMapping(const char* key, OrderedMap<T>* out) {
    const YAML::Node node = MappingNode(key, "a mapping of names to mappings");
    if (!node.IsDefined()) return false;
    for (auto it = node.begin(); it != node.end(); ++it) {
      out->emplace_back(NodeText(it->first), T{});
      ReadNested(map_.Nested(it->second, map_.KeyPath(key) + "." + out->back().first), &out->back().second);
    }
    return true;
  }
  static std::string ValueText(double v);
  static std::string ValueText(const Eigen::Vector3d& v);
  void Fail(const char* key, const std::string& value, std::string_view problem, const std::string& allowed);

  YamlMap map_;
  std::optional<InputError> failed_;
};

class YamlWriteArchive {
 public:
  YamlWriteArchive() : node_(YAML::NodeType::Map) {}

  void Visit(const char* key, double* v, const Range&) { node_[key] = *v; }
  void Visit(const char* key, int* v, const Range&) { node_[key] = *v; }
  void Visit(const char* key, std::uint64_t* v, const Range&) { node_[key] = static_cast<long long>(*v); }
  void Visit(const char* key, Eigen::Vector3d* v, const Range&) { node_[key] = Sequence(*v); }
  // One number when the three are equal, else the list.
  void VisitPerAxis(const char* key, Eigen::Vector3d* v, const Range&) {
    if ((*v)[0] == (*v)[1] && (*v)[1] == (*v)[2]) {
      node_[key] = (*v)[0];
    } else {
      node_[key] = Sequence(*v);
    }
  }
  template <class E>
    requires std::is_enum_v<E>
  void Visit(const char* key, E* v, ChoiceNames<std::type_identity_t<E>> names) {
    node_[key] = std::string(ChoiceName(names, *v));
  }
  template <class T>
    requires requires(T& t, YamlWriteArchive* a) { t.Serialize(a); }
  void Visit(const char* key, T* config) {
    YamlWriteArchive child;
    config->Serialize(&child);
    node_[key] = child.node_;
  }
  void VisitEither(const char* key1, std::optional<double>* v1, const Range&, const char* key2,
                   std::optional<double>* v2, const Range&) {
    if (v2->has_value()) {
      node_[key2] = **v2;
    } else if (v1->has_value()) {
      node_[key1] = **v1;
    }
  }
  void VisitPath(const char* key, std::filesystem::path* v, std::string_view) { node_[key] = v->string(); }
  void Visit(const char* key, std::string* v) { node_[key] = *v; }
  void Visit(const char* key, bool* v) { node_[key] = *v; }
  void Visit(const char* key, std::vector<double>* v, const Range&) { node_[key] = FlowList(*v); }
  void Visit(const char* key, std::vector<std::string>* v, const ListRule&) { node_[key] = FlowList(*v); }
  template <class T>
    requires requires(T& t, YamlWriteArchive* a) { t.Serialize(a); }
  void Visit(const char* key, std::vector<T>* v, const ListRule&) {
    YAML::Node list(YAML::NodeType::Sequence);
    for (T& x : *v) list.push_back(Of(&x));
    node_[key] = list;
  }
  void Visit(const char* key, std::map<std::string, double>* v, const Range&, std::string_view) {
    YAML::Node map(YAML::NodeType::Map);
    for (const auto& [name, x] : *v) map[name] = x;
    node_[key] = map;
  }
  template <class T>
    requires requires(T& t, YamlWriteArchive* a) { t.Serialize(a); }
  void Visit(const char* key, std::map<std::string, T>* v) {
    YAML::Node map(YAML::NodeType::Map);
    for (auto& [name, x] : *v) map[name] = Of(&x);
    node_[key] = map;
  }
  template <class T>
    requires requires(T& t, YamlWriteArchive* a) { t.Serialize(a); }
  void Visit(const char* key, OrderedMap<T>* v) {
    YAML::Node map(YAML::NodeType::Map);
    for (auto& [name, x] : *v) map[name] = Of(&x);
    node_[key] = map;
  }
  template <class T>
    requires requires(T& t, YamlWriteArchive* a) { t.Serialize(a); }
  void Visit(const char* key, std::optional<T>* v) {
    if (v->has_value()) node_[key] = Of(&**v);
  }
  void Visit(const char* key, OrderedMap<double>* v, const Range&, std::string_view) {
    YAML::Node map(YAML::NodeType::Map);
    for (const auto& [name, x] : *v) map[name] = x;
    node_[key] = map;
  }
  void Visit(const char* key, OrderedMap<std::vector<double>>* v, const Range&, std::string_view) {
    YAML::Node map(YAML::NodeType::Map);
    for (const auto& [name, x] : *v) map[name] = FlowList(x);
    node_[key] = map;
  }
  void Visit(const char* key, OrderedMap<std::string>* v, std::string_view) { node_[key] = FlowMap(*v); }
  void VisitEntries(OrderedMap<std::string>* v, std::string_view) { node_ = FlowMap(*v); }
  void RequireGiven(const char*, std::string_view) {}
  void VisitLines(SourceLines*) {}
  template <class V>
  void Require(bool, const char*, const V&, std::string_view, const std::string&) {}

  const YAML::Node& node() const { return node_; }

 private:
  static YAML::Node Sequence(const Eigen::Vector3d& v);
  static YAML::Node FlowMap(const OrderedMap<std::string>& v);  // each value parsed back from its text
  template <class T>
  static YAML::Node Of(T* config) {
    YamlWriteArchive child;
    config->Serialize(&child);
    return child.node_;
  }
  template <class V>
  static YAML::Node FlowList(const std::vector<V>& v) {
    YAML::Node s(YAML::NodeType::Sequence);
    s.SetStyle(YAML::EmitterStyle::Flow);
    for (const V& x : v) s.push_back(x);
    return s;
  }
  YAML::Node node_;
};

// The config as YAML text: every key, defaults included, numbers round-trip exact (17 digits).
template <class T>
std::string WriteYamlConfig(const T& config) {
  T copy = config;  // Serialize visits through non-const pointers; the writer only reads
  YamlWriteArchive archive;
  copy.Serialize(&archive);
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e << archive.node();
  return e.c_str();
}

// The key paths that exclude each other (VisitEither): path -> the other key of its pair.
class ExclusiveKeysArchive {
 public:
  explicit ExclusiveKeysArchive(std::string prefix = {}) : prefix_(std::move(prefix)) {}
  template <class V, class R>
  void Visit(const char*, V*, const R&) {}
  template <class V, class R>
  void VisitPerAxis(const char*, V*, const R&) {}
  template <class V, class R, class A>
  void Visit(const char*, V*, const R&, const A&) {}
  template <class V>
  void Visit(const char*, V*) {}  // a text, a boolean, a mapping of configs (not reached by --set pairs)
  template <class T>
    requires requires(T& t, ExclusiveKeysArchive* a) { t.Serialize(a); }
  void Visit(const char* key, T* config) {
    ExclusiveKeysArchive child(prefix_ + key + ".");
    config->Serialize(&child);
    partners_.merge(child.partners_);
  }
  template <class T>
    requires requires(T& t, ExclusiveKeysArchive* a) { t.Serialize(a); }
  void Visit(const char* key, std::optional<T>* config) {
    T copy = config->value_or(T{});
    Visit(key, &copy);
  }
  void VisitEither(const char* key1, std::optional<double>*, const Range&, const char* key2,
                   std::optional<double>*, const Range&) {
    partners_[prefix_ + key1] = key2;
    partners_[prefix_ + key2] = key1;
  }
  void VisitPath(const char*, std::filesystem::path*, std::string_view) {}
  void VisitEntries(OrderedMap<std::string>*, std::string_view) {}
  void RequireGiven(const char*, std::string_view) {}
  void VisitLines(SourceLines*) {}
  template <class V>
  void Require(bool, const char*, const V&, std::string_view, const std::string&) {}

  const std::map<std::string, std::string>& partners() const { return partners_; }

 private:
  std::string prefix_;
  std::map<std::string, std::string> partners_;
};

// Sets `o.path` (a.b.c) in `root` to the YAML flow value `o.value`, creating mappings on the way;
// a key with a partner in `partners` (ExclusiveKeysArchive) removes that partner.
void ApplyOverride(YAML::Node root, const Override& o, const std::map<std::string, std::string>& partners);

// Loads the YAML file `path`, applies `overrides` in order, and reads it into *config through its
// Serialize (values absent from the file keep *config's). Returns the document's mapping (with the
// overrides' origins), for checks across the whole config that name a key. Throws InputError.
template <class T>
YamlMap LoadYamlConfig(const std::filesystem::path& path, const std::vector<Override>& overrides, T* config) {
  YAML::Node root = LoadYamlFile(path);
  if (root.IsNull() || !root.IsDefined()) root = YAML::Node(YAML::NodeType::Map);
  ExclusiveKeysArchive exclusive;
  T schema = *config;
  schema.Serialize(&exclusive);
  auto origins = std::make_shared<std::map<std::string, std::string>>();
  for (const Override& o : overrides) {
    if (!root.IsMap()) break;  // YamlMap reports a non-mapping document below
    ApplyOverride(root, o, exclusive.partners());
    (*origins)[o.path] = "--set " + o.path;
  }
  YamlMap map(root, path.string(), "");
  map.SetOrigins(origins);
  YamlReadArchive archive(map);
  config->Serialize(&archive);
  archive.Finish();
  return archive.map();
}

}  // namespace refshape::io
