#include "refshape/io/yaml_reader.h"

#include "refshape/io/number_text.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string_view>

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>

#include "refshape/io/limits.h"

namespace refshape::io {

std::optional<double> ParseFiniteNumber(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
  if (text.empty()) return std::nullopt;
  if (text.front() == '+') text.remove_prefix(1);  // from_chars does not take a leading '+'
  double v = 0.0;
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, v, std::chars_format::general);
  if (ec != std::errc() || ptr != end || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<long> ParseWholeNumber(std::string_view text) {
  long out = 0;
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, out);
  if (text.empty() || ec != std::errc() || ptr != end) return std::nullopt;
  return out;
}

std::string FormatNumber(double v) { return NumberText(v); }

std::string NodeText(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "";
  if (node.IsScalar()) return node.Scalar();
  YAML::Emitter e;
  e << YAML::Flow << node;
  return e.c_str();
}

int NodeLine(const YAML::Node& node) {
  if (!node.IsDefined()) return 0;
  const YAML::Mark m = node.Mark();
  return m.line >= 0 ? m.line + 1 : 0;
}

YAML::Node LoadYamlFile(const std::filesystem::path& path) {
  return ParseYamlText(limits::ReadInputFile(path, limits::kMaxYamlBytes, "a YAML file"), path.string());
}

namespace {

// Where the documents of a YAML text start, from its marker lines: "---" (a document starts) and
// "..." (one ends), each at column 0 and followed by a blank, a tab or the end of the line -- in YAML
// such a line is a marker wherever it stands (it cannot continue a scalar). A second document is a
// "---" after a first one or after content, or content after a "...". 1-based lines; second = 0 if
// there is none.
struct DocumentLines {
  int first = 1;
  int second = 0;
};

DocumentLines FindDocuments(const std::string& text) {
  auto is_content = [](std::string_view l) {
    const std::size_t at = l.find_first_not_of(" \t\r");
    return at != std::string_view::npos && l[at] != '#';
  };
  DocumentLines d;
  bool started = false, content = false, ended = false;
  int line = 1;
  for (std::size_t pos = 0; pos < text.size(); ++line) {
    const std::size_t end = std::min(text.find('\n', pos), text.size());
    std::string_view l(text.data() + pos, end - pos);
    pos = end + 1;
    if (line == 1 && l.substr(0, 3) == "\xEF\xBB\xBF") l.remove_prefix(3);  // a UTF-8 byte order mark
    auto marker = [&](std::string_view m) {
      return l.substr(0, 3) == m && (l.size() == 3 || l[3] == ' ' || l[3] == '\t' || l[3] == '\r');
    };
    if (marker("---")) {
      if (started || content || ended) {
        d.second = line;
        return d;
      }
      started = true;
      d.first = line;
      content = is_content(l.substr(3));
    } else if (marker("...")) {
      ended = true;  // yaml-cpp ends a document here even before any content
    } else if (is_content(l)) {
      if (ended) {
        d.second = line;
        return d;
      }
      if (!started && !content && l[0] != '%') d.first = line;  // not a directive (%YAML 1.2)
      content = content || l[0] != '%';
    }
  }
  return d;
}

// yaml-cpp's Load reads the first document and ignores the rest of the text; LoadAll cannot be used
// instead: on text after a flow collection ("[1], x") its parser reports a new empty document
// forever (yaml-cpp 0.7; found by fuzz_scenario: LoadAll took all memory). Marker lines are found by
// FindDocuments; text after a flow or scalar root (no marker needed: "[1, 2] x") by parsing once
// more, event by event, at most two documents. Only for such roots (--set values, flow-style
// files), so a block-style file is parsed once.
class DocumentCounter : public YAML::EventHandler {
 public:
  int second_line = 0;  // 1-based line of the second document, 0 if none
  bool in_second = false;
  void OnDocumentStart(const YAML::Mark& m) override {
    if (in_second && second_line == 0) second_line = m.line >= 0 ? m.line + 1 : 1;
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

// The 1-based line where text follows the end of a flow or scalar root, 0 if nothing does.
int TextAfterFlowRoot(const std::string& text) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  DocumentCounter counter;
  try {
    if (!parser.HandleNextDocument(counter)) return 0;
    counter.in_second = true;
    if (!parser.HandleNextDocument(counter)) return 0;
    return std::max(counter.second_line, 1);
  } catch (const YAML::Exception& e) {
    // The first document loaded: what fails to parse comes after it.
    return e.mark.line >= 0 ? e.mark.line + 1 : 1;
  }
}

void CheckOneDocument(const std::string& text, const YAML::Node& root, const std::string& origin) {
  const DocumentLines d = FindDocuments(text);
  if (d.second > 0)
    throw InputError({origin, d.second},
                     "a second YAML document starts at line " + std::to_string(d.second) +
                         " (the first at line " + std::to_string(d.first) +
                         "); allowed: one document (remove the '---' or '...' line and what "
                         "follows, or merge the two)");
  const bool flow_root =
      root.IsScalar() || ((root.IsMap() || root.IsSequence()) && root.Style() == YAML::EmitterStyle::Flow);
  if (!flow_root) return;
  if (const int line = TextAfterFlowRoot(text); line > 0)
    throw InputError({origin, line},
                     "text follows the end of the YAML value (a second document, at line " +
                         std::to_string(line) +
                         "); allowed: one value (nothing after a closing bracket, brace or quote)");
}

// yaml-cpp keeps both pairs of a key given twice in one mapping, and operator[] finds the first: the
// later value would be ignored without a word. Walks every mapping at any depth once and throws for
// a key given twice, naming its key path and both lines. A collection reached again through an
// alias is not walked again (marked by its position in the text), so an alias bomb costs no more
// than its text. Recursive: yaml-cpp's parser has already refused nesting deeper than 2000.
// A duplicate inside a value is found before one among the keys around it.
// Cost: about 3 % of yaml-cpp's own Load, in instructions (sim/README.md).
class DuplicateKeyCheck {
 public:
  DuplicateKeyCheck(const std::string& origin, std::size_t text_size)
      : origin_(origin), walked_(text_size + 1, false) {}

  void Walk(const YAML::Node& node, std::size_t depth = 0) {
    const int pos = node.Mark().pos;
    if (pos >= 0 && static_cast<std::size_t>(pos) < walked_.size()) {
      if (walked_[static_cast<std::size_t>(pos)]) return;
      walked_[static_cast<std::size_t>(pos)] = true;
    }
    if (node.IsSequence()) {
      std::size_t i = 0;
      for (const YAML::Node& child : node) {
        if (IsCollection(child)) {
          path_.push_back({nullptr, i});
          Walk(child, depth + 1);
          path_.pop_back();
        }
        ++i;
      }
      return;
    }
    // One pass over the pairs (yaml-cpp's iteration is the cost): keys are collected, values
    // walked, then the keys compared.
    if (keys_.size() <= depth) keys_.resize(depth + 1);
    keys_[depth].clear();
    for (auto it = node.begin(); it != node.end(); ++it) {
      // Dereferenced once, into a value: `it->` gives a temporary proxy, so a pointer into it
      // would dangle (and every `it->` copies the pair again).
      const auto pair = *it;
      const bool scalar_key = pair.first.IsScalar();
      const std::string* key = scalar_key ? &pair.first.Scalar() : &kComplexKey;  // in the tree
      if (scalar_key) keys_[depth].push_back({key, NodeLine(pair.first), keys_[depth].size()});
      for (const YAML::Node* child : {&pair.first, &pair.second}) {  // a collection as a key too
        if (!IsCollection(*child)) continue;
        path_.push_back({key, 0});
        Walk(*child, depth + 1);
        path_.pop_back();
      }
    }
    CheckKeys(keys_[depth]);
  }

 private:
  struct Segment {
    const std::string* key;  // nullptr: a list index
    std::size_t index;
  };
  struct Key {
    const std::string* text;
    int line;
    std::size_t order;
  };

  static bool IsCollection(const YAML::Node& n) { return n.IsMap() || n.IsSequence(); }

  // A collection as a key (`? [a, b]`) is compared with nothing: no refshape file has one (every
  // reader refuses it as an unknown key), and printing it could expand an alias bomb.
  void CheckKeys(std::vector<Key>& keys) const {
    const Key* first = nullptr;
    const Key* second = nullptr;
    if (keys.size() <= 16) {  // the usual mapping: a few keys, compared pairwise
      for (std::size_t j = 1; j < keys.size() && !second; ++j)
        for (std::size_t i = 0; i < j; ++i)
          if (*keys[i].text == *keys[j].text) {
            first = &keys[i];
            second = &keys[j];
            break;
          }
    } else {
      std::stable_sort(keys.begin(), keys.end(),
                       [](const Key& a, const Key& b) { return *a.text < *b.text; });
      for (std::size_t i = 1; i < keys.size(); ++i)  // the repeat that comes first in the text
        if (*keys[i].text == *keys[i - 1].text && (!second || keys[i].order < second->order)) {
          first = &keys[i - 1];
          second = &keys[i];
        }
      // The first occurrence of that key (sorted stably: the first of its run).
      while (first && first != keys.data() && *(first - 1)->text == *first->text) --first;
    }
    if (!second) return;
    std::string path;  // appended in steps: GCC 12 warns falsely (-Wrestrict) on "+" chains
    for (const Segment& seg : path_) {
      if (seg.key) {
        if (!path.empty()) path += '.';
        path += *seg.key;
      } else {
        path += '[';
        path += std::to_string(seg.index);
        path += ']';
      }
    }
    if (!path.empty()) path += '.';
    path += *second->text;
    throw InputError({origin_, second->line},
                     "key '" + path + "' is given twice (lines " + std::to_string(first->line) +
                         " and " + std::to_string(second->line) +
                         "); allowed: each key once in a mapping (YAML would silently keep one of "
                         "the two values)");
  }

  static inline const std::string kComplexKey = "?";
  const std::string& origin_;
  std::vector<bool> walked_;  // by Mark().pos: collections already walked
  std::vector<Segment> path_;
  std::vector<std::vector<Key>> keys_;  // by depth: the keys of the mapping being walked there
};

}  // namespace

YAML::Node ParseYamlText(const std::string& text, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::DeepRecursion& e) {
    // yaml-cpp's own guard against deep nesting; its message ("bad file") would mislead.
    throw InputError({origin, e.mark.line >= 0 ? e.mark.line + 1 : 0},
                     "YAML syntax error: collections nested too deeply (yaml-cpp stops at depth " +
                         std::to_string(e.depth()) + "); allowed: nesting a few levels deep");
  } catch (const YAML::Exception& e) {
    throw InputError({origin, e.mark.line >= 0 ? e.mark.line + 1 : 0}, "YAML syntax error: " + e.msg);
  }
  CheckOneDocument(text, root, origin);
  if (root.IsMap() || root.IsSequence()) DuplicateKeyCheck(origin, text.size()).Walk(root);
  return root;
}

YamlMap::YamlMap(const YAML::Node& node, std::string file, std::string path)
    : node_(node), file_(std::move(file)), path_(std::move(path)) {
  if (node_.IsDefined() && !node_.IsNull() && !node_.IsMap()) {
    throw InputError({file_, NodeLine(node_)}, path_.empty() ? "document" : "key '" + path_ + "'",
                     NodeText(node_), "is not a mapping", "a mapping of keys to values");
  }
}

std::string YamlMap::KeyPath(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

bool YamlMap::Has(const std::string& key) {
  if (std::find(known_.begin(), known_.end(), key) == known_.end()) known_.push_back(key);
  if (!node_.IsDefined() || !node_.IsMap()) return false;
  const YAML::Node& map = node_;  // const access: operator[] must not insert the key
  return map[key].IsDefined();
}

int YamlMap::LineOf(const std::string& key) const {
  if (!node_.IsDefined() || !node_.IsMap()) return 0;
  const YAML::Node& map = node_;
  return NodeLine(map[key]);
}

YAML::Node YamlMap::Value(const std::string& key) {
  if (!Has(key)) return YAML::Node(YAML::NodeType::Undefined);
  const YAML::Node& map = node_;
  return map[key];
}

YAML::Node YamlMap::Raw(const std::string& key) { return Value(key); }

YAML::Node YamlMap::RawConst(const std::string& key) const {
  if (!node_.IsDefined() || !node_.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
  const YAML::Node& map = node_;
  return map[key];
}

InputLocation YamlMap::Loc(const std::string& key_path, const YAML::Node& value) const {
  if (origins_) {
    // A value set on the command line (--set a.b=...) is reported there, not at a file line.
    for (const auto& [path, origin] : *origins_) {
      if (key_path == path || key_path.rfind(path + ".", 0) == 0 || key_path.rfind(path + "[", 0) == 0)
        return {origin, 0};
    }
  }
  return {file_, NodeLine(value)};
}

double YamlMap::NumberAt(const YAML::Node& value, const std::string& key_path,
                         const Range& range) const {
  return ScalarNumber(value, Loc(key_path, value), key_path, range);
}

double YamlMap::ScalarNumber(const YAML::Node& value, const InputLocation& where,
                             const std::string& key_path, const Range& range) {
  const std::string key = "key '" + key_path + "'";
  if (!value.IsScalar()) throw InputError(where, key, NodeText(value), "is not a number", range.Describe());
  const std::optional<double> v = ParseFiniteNumber(value.Scalar());
  if (!v) throw InputError(where, key, value.Scalar(), "is not a finite number", range.Describe());
  if (!range.Contains(*v)) throw InputError(where, key, value.Scalar(), "is out of range", range.Describe());
  return *v;
}

double YamlMap::Number(const std::string& key, double fallback, const Range& range) {
  const YAML::Node v = Value(key);
  if (!v.IsDefined()) return fallback;
  return NumberAt(v, KeyPath(key), range);
}

double YamlMap::RequiredNumber(const std::string& key, const Range& range) {
  if (!Has(key))
    throw InputError({file_, NodeLine(node_)},
                     "key '" + KeyPath(key) + "' is missing; allowed: " + range.Describe());
  return Number(key, 0.0, range);
}

int YamlMap::Integer(const std::string& key, int fallback, long lo, long hi) {
  const YAML::Node v = Value(key);
  if (!v.IsDefined()) return fallback;
  const std::string allowed =
      "a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  const InputLocation where = Loc(KeyPath(key), v);
  const std::string k = "key '" + KeyPath(key) + "'";
  if (!v.IsScalar()) throw InputError(where, k, NodeText(v), "is not a whole number", allowed);
  const std::string& s = v.Scalar();
  const std::optional<long> out = ParseWholeNumber(s);
  if (!out) throw InputError(where, k, s, "is not a whole number", allowed);
  if (*out < lo || *out > hi) throw InputError(where, k, s, "is out of range", allowed);
  return static_cast<int>(*out);
}

bool YamlMap::Boolean(const std::string& key, bool fallback) {
  const YAML::Node v = Value(key);
  if (!v.IsDefined()) return fallback;
  if (v.IsScalar()) {
    const std::string& s = v.Scalar();
    if (s == "true") return true;
    if (s == "false") return false;
  }
  throw InputError(Loc(KeyPath(key), v), "key '" + KeyPath(key) + "'", NodeText(v),
                   "is not a boolean", "true or false");
}

std::string YamlMap::Choice(const std::string& key, const std::string& fallback,
                            std::initializer_list<std::string_view> allowed) {
  return Choice(key, fallback, std::span<const std::string_view>(allowed.begin(), allowed.size()));
}

std::string YamlMap::Choice(const std::string& key, const std::string& fallback,
                            std::span<const std::string_view> allowed) {
  const YAML::Node v = Value(key);
  if (!v.IsDefined()) return fallback;
  std::string list;
  for (std::string_view a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
  if (v.IsScalar()) {
    for (std::string_view a : allowed)
      if (v.Scalar() == a) return v.Scalar();
  }
  throw InputError(Loc(KeyPath(key), v), "key '" + KeyPath(key) + "'", NodeText(v),
                   "is not a known choice", "one of " + list);
}

std::string YamlMap::String(const std::string& key, const std::string& fallback) {
  const YAML::Node v = Value(key);
  if (!v.IsDefined()) return fallback;
  if (!v.IsScalar())
    throw InputError(Loc(KeyPath(key), v), "key '" + KeyPath(key) + "'", NodeText(v),
                     "is not a string", "a single text value");
  return v.Scalar();
}

Eigen::Vector3d YamlMap::NumberOrTriple(const std::string& key, const Eigen::Vector3d& fallback,
                                        const Range& range) {
  const YAML::Node v = Value(key);
  if (!v.IsDefined()) return fallback;
  if (v.IsScalar()) return Eigen::Vector3d::Constant(NumberAt(v, KeyPath(key), range));
  if (v.IsSequence() && v.size() == 3) return Triple(key, fallback, range);
  throw InputError(Loc(KeyPath(key), v), "key '" + KeyPath(key) + "'", NodeText(v),
                   "is neither a number nor a list of 3 numbers",
                   range.Describe() + ", or a list of 3 such numbers");
}

Eigen::Vector3d YamlMap::Triple(const std::string& key, const Eigen::Vector3d& fallback,
                                const Range& range) {
  const YAML::Node v = Value(key);
  if (!v.IsDefined()) return fallback;
  if (!v.IsSequence() || v.size() != 3)
    throw InputError(Loc(KeyPath(key), v), "key '" + KeyPath(key) + "'", NodeText(v),
                     "is not a list of 3 numbers", "[x, y, z], each " + range.Describe());
  Eigen::Vector3d out;
  for (int i = 0; i < 3; ++i)
    out[i] = NumberAt(v[static_cast<std::size_t>(i)], KeyPath(key) + "[" + std::to_string(i) + "]",
                      range);
  return out;
}

std::vector<double> YamlMap::NumberList(const std::string& key, const std::vector<double>& fallback,
                                        const Range& range) {
  const YAML::Node v = Value(key);
  if (!v.IsDefined()) return fallback;
  if (!v.IsSequence())
    throw InputError(Loc(KeyPath(key), v), "key '" + KeyPath(key) + "'", NodeText(v),
                     "is not a list of numbers", "[a, b, ...], each " + range.Describe());
  std::vector<double> out;
  for (std::size_t i = 0; i < v.size(); ++i)
    out.push_back(NumberAt(v[i], KeyPath(key) + "[" + std::to_string(i) + "]", range));
  return out;
}

YamlMap YamlMap::Child(const std::string& key) {
  YamlMap child(Value(key), file_, KeyPath(key));
  child.origins_ = origins_;
  return child;
}

YamlMap YamlMap::Nested(const YAML::Node& node, const std::string& key_path) const {
  YamlMap nested(node, file_, key_path);
  nested.origins_ = origins_;
  return nested;
}

void YamlMap::SetOrigins(std::shared_ptr<const std::map<std::string, std::string>> origins) {
  origins_ = std::move(origins);
}

void YamlMap::Finish() const {
  if (!node_.IsDefined() || !node_.IsMap()) return;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const std::string name = it->first.IsScalar() ? it->first.Scalar() : NodeText(it->first);
    if (std::find(known_.begin(), known_.end(), name) != known_.end()) continue;
    std::string list;
    for (const std::string& k : known_) list += (list.empty() ? "" : ", ") + k;
    throw InputError(Loc(KeyPath(name), it->first),
                     "key '" + KeyPath(name) + "' is not a known key; allowed: " +
                         (list.empty() ? std::string("no keys here") : "one of " + list));
  }
}

}  // namespace refshape::io
