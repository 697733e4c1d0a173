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
  const YAML::Node node = ListNode(key, v->size(), rule, "list of names");
  if (!node.IsDefined()) return;
  std::vector<std::string> out;
  for (std::size_t i = 0; i < node.size(); ++i) {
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
