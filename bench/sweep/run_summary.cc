#include "run_summary.h"

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "refshape/sim/io/yaml_reader.h"

namespace refshape::bench {
namespace {

void Flatten(const YAML::Node& node, const std::string& name, FlatMetrics& out) {
  if (node.IsNull()) {
    out.values.emplace_back(name, "");
  } else if (node.IsScalar()) {
    const std::string& s = node.Scalar();
    if (s == "true" || s == "false") {
      out.values.emplace_back(name, s == "true" ? "1" : "0");
    } else if (sim::ParseFiniteNumber(s)) {
      out.values.emplace_back(name, s);
    }
    // Other strings (strategy, ISO region) are not numeric metrics.
  } else if (node.IsSequence()) {
    static const char* const kXyz[] = {"_x", "_y", "_z"};
    for (std::size_t i = 0; i < node.size(); ++i) {
      std::string column = name;
      if (node.size() == 3) {
        column.append(kXyz[i]);
      } else {
        column.append("_").append(std::to_string(i));
      }
      Flatten(node[i], column, out);
    }
  } else if (node.IsMap()) {
    for (auto it = node.begin(); it != node.end(); ++it)
      Flatten(it->second, name + "." + it->first.Scalar(), out);
  }
}

std::string Cell(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return q + "\"";
}

}  // namespace

FlatMetrics ReadFlatMetrics(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error(file.string() + ": cannot be read");
  std::stringstream ss;
  ss << in.rdbuf();
  YAML::Node root;
  try {
    root = YAML::Load(ss.str());  // JSON is YAML (flow style)
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(file.string() + ": is not valid JSON (" + e.msg + ")");
  }
  if (!root.IsMap()) throw std::runtime_error(file.string() + ": is not a JSON object");
  FlatMetrics out;
  for (auto it = root.begin(); it != root.end(); ++it) {
    const std::string key = it->first.Scalar();
    if (key == "status") {
      out.status = it->second.IsScalar() ? it->second.Scalar() : "";
      continue;
    }
    Flatten(it->second, key, out);
  }
  return out;
}

std::string SummaryCsv(const std::vector<std::string>& axis_keys,
                       const std::vector<SummaryRow>& rows) {
  std::vector<std::string> columns;
  std::map<std::string, std::size_t> column_of;
  for (const SummaryRow& r : rows)
    for (const auto& [name, value] : r.metrics.values)
      if (column_of.emplace(name, columns.size()).second) columns.push_back(name);

  std::ostringstream os;
  os << "index,run,status";
  for (const std::string& k : axis_keys) os << ',' << Cell(k);
  for (const std::string& c : columns) os << ',' << Cell(c);
  os << '\n';
  std::vector<std::string> cells(columns.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const SummaryRow& r = rows[i];
    os << i << ',' << Cell(r.run) << ',' << Cell(r.status);
    for (std::size_t a = 0; a < axis_keys.size(); ++a)
      os << ',' << Cell(a < r.axis_values.size() ? r.axis_values[a] : "");
    for (std::string& c : cells) c.clear();
    for (const auto& [name, value] : r.metrics.values) cells[column_of.at(name)] = value;
    for (const std::string& c : cells) os << ',' << Cell(c);
    os << '\n';
  }
  return os.str();
}

}  // namespace refshape::bench
