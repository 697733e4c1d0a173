// Strict YAML reading for every user file (shaper params, scenarios, sweeps, robot profiles).
//
// A YamlMap reads one mapping: every value is type- and range-checked where it is read, and Finish()
// rejects any key that was never asked for (a misspelt key is an error, never silently ignored).
// Errors are InputError with the file, the 1-based line, the full key path and the allowed values.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "refshape/io/input_error.h"
#include "refshape/io/range.h"

namespace refshape::io {

// Parses a whole string as a finite decimal number (leading/trailing blanks allowed).
std::optional<double> ParseFiniteNumber(std::string_view text);
// Parses a whole string as a whole number in decimal digits with an optional '-' (what
// YamlMap::Integer accepts: not "1.0", "1e3" or "+1").
std::optional<long> ParseWholeNumber(std::string_view text);
// NumberText (number_text.h): shortest round-trip, the one form of a number in messages.
std::string FormatNumber(double v);

// Loads a YAML file (at most limits::kMaxYamlBytes, a regular file) through ParseYamlText; a
// missing file or a syntax error is an InputError with the line. Every user YAML file goes
// through here.
YAML::Node LoadYamlFile(const std::filesystem::path& path);
// Parses YAML text strictly; `origin` names it in messages (e.g. "--set trajectory.end"). Besides
// syntax errors, an InputError for what yaml-cpp would accept silently: a key given twice in one
// mapping at any depth (the message names the key path and both lines), a second document (naming
// the line of its '---' or of what follows a '...', and the first's line) and text after a flow
// value ("[1, 2] x"). An empty text is a null document.
YAML::Node ParseYamlText(const std::string& text, const std::string& origin);

class YamlMap {
 public:
  // `node` must be a mapping (an absent/null node reads as an empty mapping). `path` is the key path
  // of the node ("" for the document root).
  YamlMap(const YAML::Node& node, std::string file, std::string path);

  bool Has(const std::string& key);  // also declares the key as known
  std::string KeyPath(const std::string& key) const;
  int LineOf(const std::string& key) const;  // 1-based line of the value, 0 if absent
  InputLocation Where(const std::string& key) const { return Loc(KeyPath(key), RawConst(key)); }

  double Number(const std::string& key, double fallback, const Range& range);
  double RequiredNumber(const std::string& key, const Range& range);
  int Integer(const std::string& key, int fallback, long lo, long hi);
  bool Boolean(const std::string& key, bool fallback);
  std::string Choice(const std::string& key, const std::string& fallback,
                     std::initializer_list<std::string_view> allowed);
  std::string Choice(const std::string& key, const std::string& fallback,
                     std::span<const std::string_view> allowed);
  std::string String(const std::string& key, const std::string& fallback);
  // A number (broadcast to all three) or a list of exactly three numbers.
  Eigen::Vector3d NumberOrTriple(const std::string& key, const Eigen::Vector3d& fallback,
                                 const Range& range);
  // A list of exactly three numbers.
  Eigen::Vector3d Triple(const std::string& key, const Eigen::Vector3d& fallback, const Range& range);
  std::vector<double> NumberList(const std::string& key, const std::vector<double>& fallback,
                                 const Range& range);
  YamlMap Child(const std::string& key);
  // A mapping found inside this one's values (a list entry, a mapping's value) at `key_path`, with
  // this map's file and origins.
  YamlMap Nested(const YAML::Node& node, const std::string& key_path) const;
  YAML::Node Raw(const std::string& key);  // declares the key; the caller checks the value

  // Throws for the first key that was never asked for, listing the known keys.
  void Finish() const;

  const std::string& file() const { return file_; }
  const YAML::Node& node() const { return node_; }
  const std::string& path() const { return path_; }

  // Checks one scalar node as a number in range; `key_path` for messages.
  static double ScalarNumber(const YAML::Node& value, const InputLocation& where,
                             const std::string& key_path, const Range& range);
  double NumberAt(const YAML::Node& value, const std::string& key_path, const Range& range) const;

  // Key paths whose values came from elsewhere (e.g. "--set strategy.shaper.k"): errors under such a
  // path name that origin instead of a file line. Inherited by Child().
  void SetOrigins(std::shared_ptr<const std::map<std::string, std::string>> origins);
  // Where a value at `key_path` is reported.
  InputLocation Loc(const std::string& key_path, const YAML::Node& value) const;

 private:
  YAML::Node Value(const std::string& key);
  YAML::Node RawConst(const std::string& key) const;

  YAML::Node node_;
  std::string file_;
  std::string path_;
  std::vector<std::string> known_;
  std::shared_ptr<const std::map<std::string, std::string>> origins_;
};

// The text of a node for messages: scalars as written, collections in flow style.
std::string NodeText(const YAML::Node& node);
int NodeLine(const YAML::Node& node);  // 1-based, 0 if unknown

}  // namespace refshape::io
