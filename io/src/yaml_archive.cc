#include "refshape/io/yaml_archive.h"

#include <cctype>

#include "refshape/io/number_text.h"

namespace refshape::io {
namespace fs = std::filesystem;

void YamlReadArchive::VisitEither(const char* key1, std::optional<double>* v1, const Range& r1,
                                  const char* key2, std::optional<double>* v2, const Range& r2) {
  const bool has1 = map_.Has(key1), has2 = map_.Has(key2);
  if (has1 && has2)
    throw InputError(map_.Where(key2), "keys '" + map_.KeyPath(key1) + "' and '" + map_.KeyPath(key2) +
                                           "' are both given; allowed: exactly one of them");
  if (has2) {
    v1->reset();
    *v2 = map_.Number(key2, 0.0, r2);
  } else if (has1) {
    v2->reset();
    *v1 = map_.Number(key1, 0.0, r1);
  }
}

void YamlReadArchive::VisitPath(const char* key, fs::path* v, std::string_view allowed) {
  const std::string text = map_.String(key, "");
  if (!text.empty()) {
    const fs::path p(text);
    *v = p.is_absolute() ? p : fs::path(map_.file()).parent_path() / p;
    std::error_code ec;
    if (!fs::exists(*v, ec))
      throw InputError(map_.Where(key), "key '" + map_.KeyPath(key) + "'", text,
                       "does not name an existing file", std::string(allowed));
  }
  if (!v->empty()) *v = fs::absolute(*v).lexically_normal();  // an optional path may stay empty
}

YAML::Node YamlReadArchive::ListNode(const char* key, std::size_t kept, const ListRule& rule,
                                     std::string_view noun) {
  const YAML::Node node = map_.Raw(key);
  if (!node.IsDefined() && kept >= rule.min_size) return node;
  if (!node.IsDefined() || !node.IsSequence() || node.size() < rule.min_size) {
    const std::string what = rule.min_size == 0   ? "a " + std::string(noun)
                             : rule.min_size == 1 ? "a non-empty " + std::string(noun)
                                                  : "a " + std::string(noun) + " of at least " +
                                                        std::to_string(rule.min_size) + " entries";
    throw InputError(map_.Where(key), "key '" + map_.KeyPath(key) + "'", NodeText(node), "is not " + what,
                     std::string(rule.allowed));
  }
  return node;
}

void YamlReadArchive::Visit(const char* key, std::vector<std::string>* v, const ListRule& rule) {
  const YAML::Node node = ListNode(key, v->size(), rule, rule.any_value ? "list" : "list of names");
  if (!node.IsDefined()) return;
  std::vector<std::string> out;
  for (std::size_t i = 0; i < node.size(); ++i) {
    if (rule.any_value) {
      if (!node[i].IsDefined() || node[i].IsNull())
        throw InputError({map_.file(), NodeLine(node[i]) > 0 ? NodeLine(node[i]) : NodeLine(node)},
                         "key '" + map_.KeyPath(key) + "'", "", "holds an empty value", std::string(rule.element));
      out.push_back(NodeText(node[i]));
      continue;
    }
    if (!node[i].IsScalar())
      throw InputError(map_.Where(key), "key '" + map_.KeyPath(key) + "[" + std::to_string(i) + "]'",
                       NodeText(node[i]), "is not a name", std::string(rule.element));
    out.push_back(node[i].Scalar());
  }
  *v = std::move(out);
}

YAML::Node YamlReadArchive::MappingNode(const char* key, std::string_view allowed) {
  const YAML::Node node = map_.Raw(key);
  if (!node.IsDefined()) return node;
  if (node.IsNull()) return YAML::Node(YAML::NodeType::Map);
  if (!node.IsMap())
    throw InputError(map_.Where(key), "key '" + map_.KeyPath(key) + "'", NodeText(node), "is not a mapping",
                     std::string(allowed));
  return node;
}

void YamlReadArchive::Visit(const char* key, std::map<std::string, double>* v, const Range& r,
                            std::string_view allowed) {
  const YAML::Node node = MappingNode(key, allowed);
  if (!node.IsDefined()) return;
  std::map<std::string, double> out;
  for (auto it = node.begin(); it != node.end(); ++it) {
    const std::string name = NodeText(it->first);
    out[name] = map_.NumberAt(it->second, map_.KeyPath(key) + "." + name, r);
  }
  *v = std::move(out);
}

namespace {

// The spot of `path` below `node` (SourceLines::find): a mapping's key is matched whole, the longest
// one that the path starts with followed by '.', '[' or its end (a key may hold dots); a list entry
// is `[i]`.
SourceSpot SpotOf(const YAML::Node& key, const YAML::Node& value) {
  SourceSpot spot;
  spot.given = true;
  spot.key_line = NodeLine(key);
  spot.line = NodeLine(value) > 0 ? NodeLine(value) : spot.key_line;
  spot.text = NodeText(value);
  return spot;
}

SourceSpot SpotBelow(const YAML::Node& node, std::string_view path) {
  if (node.IsMap()) {
    SourceSpot best;
    std::size_t best_size = 0;
    for (auto it = node.begin(); it != node.end(); ++it) {
      if (!it->first.IsScalar()) continue;
      const std::string& k = it->first.Scalar();
      if (path.size() < k.size() || path.compare(0, k.size(), k) != 0 || (best.given && k.size() <= best_size))
        continue;
      const std::string_view rest = path.substr(k.size());
      SourceSpot spot;
      if (rest.empty()) {
        spot = SpotOf(it->first, it->second);
      } else if (rest.front() == '.' || rest.front() == '[') {
        spot = SpotBelow(it->second, rest.front() == '.' ? rest.substr(1) : rest);
      }
      if (spot.given) {
        best = std::move(spot);
        best_size = k.size();
      }
    }
    return best;
  }
  if (node.IsSequence() && !path.empty() && path.front() == '[') {
    const std::size_t close = path.find(']');
    if (close == std::string_view::npos) return {};
    const std::optional<long> i = ParseWholeNumber(path.substr(1, close - 1));
    if (!i || *i < 0 || static_cast<std::size_t>(*i) >= node.size()) return {};
    const YAML::Node entry = node[static_cast<std::size_t>(*i)];
    std::string_view rest = path.substr(close + 1);
    if (rest.empty()) return SpotOf(entry, entry);
    if (rest.front() == '.') rest.remove_prefix(1);
    return SpotBelow(entry, rest);
  }
  return {};
}

}  // namespace

void YamlReadArchive::VisitLines(SourceLines* lines) {
  const YAML::Node node = map_.node();
  lines->line = NodeLine(node);
  lines->find = [node](std::string_view path) { return SpotBelow(node, path); };
}

void YamlReadArchive::RequireGiven(const char* key, std::string_view allowed) {
  if (!map_.Has(key))
    throw InputError({map_.file(), NodeLine(map_.node())},
                     "key '" + map_.KeyPath(key) + "' is missing; allowed: " + std::string(allowed));
}

namespace {

// Each entry of the mapping `node` as (key, flow text); `path` names it in messages.
OrderedMap<std::string> FlowEntries(const YamlMap& map, const YAML::Node& node, const std::string& path,
                                    std::string_view allowed) {
  OrderedMap<std::string> out;
  for (auto it = node.begin(); it != node.end(); ++it) {
    const std::string name = NodeText(it->first);
    const std::string key_path = path.empty() ? name : path + "." + name;
    if (!it->first.IsScalar())
      throw InputError({map.file(), NodeLine(it->first)}, "key '" + path + "'", name, "is not a key path",
                       std::string(allowed));
    if (!it->second.IsDefined() || it->second.IsNull())
      throw InputError({map.file(), NodeLine(it->first)}, "key '" + key_path + "'", "", "is empty",
                       "a YAML value");
    out.emplace_back(name, NodeText(it->second));
  }
  return out;
}

}  // namespace

void YamlReadArchive::Visit(const char* key, OrderedMap<double>* v, const Range& r, std::string_view allowed) {
  const YAML::Node node = MappingNode(key, allowed);
  if (!node.IsDefined()) return;
  OrderedMap<double> out;
  for (auto it = node.begin(); it != node.end(); ++it) {
    const std::string name = NodeText(it->first);
    out.emplace_back(name, map_.NumberAt(it->second, map_.KeyPath(key) + "." + name, r));
  }
  *v = std::move(out);
}

void YamlReadArchive::Visit(const char* key, OrderedMap<std::vector<double>>* v, const Range& r,
                            std::string_view allowed) {
  const YAML::Node node = MappingNode(key, allowed);
  if (!node.IsDefined()) return;
  OrderedMap<std::vector<double>> out;
  for (auto it = node.begin(); it != node.end(); ++it) {
    const std::string name = NodeText(it->first);
    const std::string path = map_.KeyPath(key) + "." + name;
    if (!it->second.IsSequence())
      throw InputError(map_.Loc(path, it->second), "key '" + path + "'", NodeText(it->second),
                       "is not a list of numbers", "[a, b, ...], each " + r.Describe());
    std::vector<double> list;
    for (std::size_t i = 0; i < it->second.size(); ++i)
      list.push_back(map_.NumberAt(it->second[i], path + "[" + std::to_string(i) + "]", r));
    out.emplace_back(name, std::move(list));
  }
  *v = std::move(out);
}

void YamlReadArchive::Visit(const char* key, OrderedMap<std::string>* v, std::string_view allowed) {
  const YAML::Node node = MappingNode(key, allowed);
  if (node.IsDefined()) *v = FlowEntries(map_, node, map_.KeyPath(key), allowed);
}

void YamlReadArchive::VisitEntries(OrderedMap<std::string>* v, std::string_view allowed) {
  const YAML::Node node = map_.node();
  for (auto it = node.begin(); node.IsMap() && it != node.end(); ++it)
    if (it->first.IsScalar()) map_.Has(it->first.Scalar());  // every key is an entry, none unknown
  *v = node.IsMap() ? FlowEntries(map_, node, map_.path(), allowed) : OrderedMap<std::string>{};
}

std::string YamlReadArchive::ValueText(double v) { return NumberText(v); }

std::string YamlReadArchive::ValueText(const Eigen::Vector3d& v) {
  std::string s = "[";  // appended, not "[" + ...: GCC 12 warns falsely (-Wrestrict) on the latter
  for (int i = 0; i < 3; ++i) s += (i ? ", " : "") + NumberText(v[i]);
  return s + "]";
}

void YamlReadArchive::Fail(const char* key, const std::string& value, std::string_view problem,
                           const std::string& allowed) {
  // The value as the user wrote it, where the file gives it.
  const std::string text = map_.Has(key) ? NodeText(map_.Raw(key)) : value;
  failed_.emplace(map_.Where(key), "key '" + map_.KeyPath(key) + "'", text, std::string(problem), allowed);
}

void YamlReadArchive::Finish() {
  map_.Finish();
  if (failed_) throw *failed_;
}

YAML::Node YamlWriteArchive::Sequence(const Eigen::Vector3d& v) {
  YAML::Node s(YAML::NodeType::Sequence);
  s.SetStyle(YAML::EmitterStyle::Flow);
  for (int i = 0; i < 3; ++i) s.push_back(v[i]);
  return s;
}

YAML::Node YamlWriteArchive::FlowMap(const OrderedMap<std::string>& v) {
  YAML::Node map(YAML::NodeType::Map);
  for (const auto& [name, text] : v) map[name] = YAML::Load(text);
  return map;
}

Override ParseOverride(const std::string& argument) {
  const std::size_t eq = argument.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == argument.size())
    throw InputError({"--set", 0}, "argument", argument, "is not of the form key.path=VALUE",
                     "e.g. --set strategy.shaper.k=20 or --set trajectory.end=[-0.852,-0.1,0.501]");
  const std::string path = argument.substr(0, eq);
  for (char c : path)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.'))
      throw InputError({"--set", 0}, "key path", path, "has a character that is not allowed",
                       "letters, digits, '_' and '.'");
  return {path, argument.substr(eq + 1)};
}

std::vector<Override> ParseOverrides(const std::vector<std::string>& arguments) {
  std::vector<Override> out;
  for (const std::string& a : arguments) {
    Override o = ParseOverride(a);
    // A key set twice (or set and also inside a value set for a key above it) is refused, as a key
    // given twice in a YAML file is: which one was meant cannot be known.
    auto within = [](const std::string& inner, const std::string& outer) {
      return inner.size() > outer.size() && inner.compare(0, outer.size(), outer) == 0 && inner[outer.size()] == '.';
    };
    for (const Override& earlier : out) {
      if (earlier.path == o.path)
        throw InputError({"--set", 0}, "key path", o.path,
                         "is set twice (--set " + earlier.path + "=" + earlier.value + " and --set " + a + ")",
                         "each key once");
      if (within(o.path, earlier.path) || within(earlier.path, o.path))
        throw InputError({"--set", 0}, "key path", o.path,
                         "overlaps --set " + earlier.path + "=" + earlier.value + " (one key lies inside the other)",
                         "each key once: set the inner key alone, or give the whole value once");
    }
    out.push_back(std::move(o));
  }
  return out;
}

void ApplyOverride(YAML::Node root, const Override& o, const std::map<std::string, std::string>& partners) {
  std::vector<std::string> keys;
  std::size_t start = 0;
  for (;;) {
    const std::size_t dot = o.path.find('.', start);
    keys.push_back(o.path.substr(start, dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  YAML::Node value = ParseYamlText(o.value, "--set " + o.path);
  // yaml-cpp: `a = b` on nodes assigns the value; `a.reset(b)` rebinds the handle.
  YAML::Node node;
  node.reset(root);
  for (std::size_t i = 0; i + 1 < keys.size(); ++i) {
    YAML::Node next;
    next.reset(node[keys[i]]);
    if (!next.IsDefined() || next.IsNull()) {
      node[keys[i]] = YAML::Node(YAML::NodeType::Map);
      next.reset(node[keys[i]]);
    } else if (!next.IsMap()) {
      throw InputError({"--set " + o.path, 0},
                       "key '" + keys[i] + "' holds a value, not a mapping; allowed: a key path of mappings");
    }
    node.reset(next);
  }
  node[keys.back()] = value;
  // Keys that exclude each other (e.g. trajectory.duration / trajectory.contact_velocity): overriding
  // one replaces the other, whichever of them the file gives.
  if (const auto it = partners.find(o.path); it != partners.end()) node.remove(it->second);
}

}  // namespace refshape::io
