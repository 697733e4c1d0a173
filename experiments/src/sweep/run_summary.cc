#include "refshape/experiments/sweep/run_summary.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "refshape/io/file_read.h"
#include "refshape/io/yaml_reader.h"

namespace refshape::experiments {
namespace {

void Flatten(const YAML::Node& node, const std::string& name, FlatMetrics& out) {
  if (node.IsNull()) {
    out.values.emplace_back(name, "");
  } else if (node.IsScalar()) {
    const std::string& s = node.Scalar();
    if (s == "true" || s == "false") {
      out.values.emplace_back(name, s == "true" ? "1" : "0");
    } else if (io::ParseFiniteNumber(s)) {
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

}  // namespace

bool IsTimingColumn(const std::string& name) {
  for (const char* t : kTimingColumns)
    if (name == t) return true;
  return false;
}

std::string ShortestNumberText(const std::string& text) {
  if (text.find_first_of(".eE") == std::string::npos) return text;
  double v = 0.0;
  const char* first = text.data();
  const char* last = first + text.size();
  if (first != last && *first == '+') ++first;  // from_chars takes no '+'
  const auto [end, ec] = std::from_chars(first, last, v);
  if (ec != std::errc() || end != last) return text;
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return r.ec == std::errc() ? std::string(buf, r.ptr) : text;
}

std::string CsvCell(const std::string& cell) {
  std::string out;
  AppendCsvCell(out, cell);
  return out;
}

void AppendCsvCell(std::string& out, const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) {
    out += s;
    return;
  }
  out += '"';
  for (char c : s) {
    if (c == '"') out += '"';
    out += (c == '\n' || c == '\r') ? ' ' : c;
  }
  out += '"';
}

namespace {
void AppendCell(std::string& out, const std::string& s) { AppendCsvCell(out, s); }
}  // namespace

FlatMetrics ReadFlatMetrics(const std::filesystem::path& file) {
  const std::optional<std::string> text = io::ReadFileIfReadable(file);
  if (!text) throw std::runtime_error(file.string() + ": cannot be read");
  YAML::Node root;
  try {
    root = YAML::Load(*text);  // JSON is YAML (flow style)
  } catch (const YAML::Exception& e) {
    const std::string at = e.mark.line >= 0 ? ":" + std::to_string(e.mark.line + 1) : "";
    throw std::runtime_error(file.string() + at + ": is not valid JSON (" + e.msg +
                             "; truncated or corrupt?)");
  }
  if (!root.IsMap())
    throw std::runtime_error(file.string() + ": is not a JSON object (" +
                             (root.IsNull() ? std::string("empty") : "not {...}") +
                             "; truncated or corrupt?)");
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

void WriteSummaryCsv(std::ostream& stream, const std::vector<std::string>& axis_keys,
                     std::size_t n, const std::function<const SummaryRow&(std::size_t)>& row_at,
                     const std::vector<const SummaryRow*>& with_results) {
  std::vector<std::string> columns;
  std::map<std::string, std::size_t> column_of;
  // A metric named as an axis (`seed`: a run's input, echoed in its metrics.json) is the axis's
  // value: one column, the axis's, not two of the same name.
  const auto is_axis = [&axis_keys](const std::string& name) {
    return std::find(axis_keys.begin(), axis_keys.end(), name) != axis_keys.end();
  };
  for (const SummaryRow* r : with_results)
    for (std::size_t m = 0; m < r->metrics.values.size(); ++m) {
      const std::string& name = r->metrics.values[m].first;
      if (IsTimingColumn(name) || is_axis(name)) continue;     // timing.csv; the axis's column
      if (m < columns.size() && columns[m] == name) continue;  // the usual case: same order
      if (column_of.emplace(name, columns.size()).second) columns.push_back(name);
    }

  std::string out = "index,run,status";
  for (const std::string& k : axis_keys) AppendCell(out += ',', k);
  for (const std::string& c : columns) AppendCell(out += ',', c);
  out += '\n';
  std::vector<const std::string*> cells(columns.size());
  const std::string empty;
  for (std::size_t i = 0; i < n; ++i) {
    const SummaryRow& r = row_at(i);
    out += std::to_string(i);
    AppendCell(out += ',', r.run);
    AppendCell(out += ',', r.status);
    for (std::size_t a = 0; a < axis_keys.size(); ++a)
      AppendCell(out += ',', a < r.axis_values.size() ? r.axis_values[a] : empty);
    std::fill(cells.begin(), cells.end(), &empty);
    for (std::size_t m = 0; m < r.metrics.values.size(); ++m) {
      const auto& [name, value] = r.metrics.values[m];
      // Usually every run has the same metrics in the same order: skip the lookup then.
      const std::size_t c = m < columns.size() && columns[m] == name ? m
                            : IsTimingColumn(name) || is_axis(name)  ? columns.size()
                                                                     : column_of.at(name);
      if (c < columns.size()) cells[c] = &value;
    }
    for (const std::string* c : cells) AppendCell(out += ',', ShortestNumberText(*c));
    out += '\n';
    if (out.size() >= (1u << 16)) {  // streamed in 64 KiB pieces: memory independent of n
      stream << out;
      out.clear();
    }
  }
  stream << out;
}

void WriteTimingCsv(std::ostream& stream,
                    const std::vector<std::pair<std::size_t, const SummaryRow*>>& rows) {
  std::string out = "index,run";
  for (const char* t : kTimingColumns) out.append(",").append(t);
  out += '\n';
  for (const auto& [i, row] : rows) {
    const SummaryRow& r = *row;
    out += std::to_string(i);
    AppendCell(out += ',', r.run);
    for (const char* t : kTimingColumns) {
      out += ',';
      for (const auto& [name, value] : r.metrics.values)
        if (name == t) {
          AppendCell(out, value);
          break;
        }
    }
    out += '\n';
    if (out.size() >= (1u << 16)) {
      stream << out;
      out.clear();
    }
  }
  stream << out;
}

std::string SummaryCsv(const std::vector<std::string>& axis_keys,
                       const std::vector<SummaryRow>& rows) {
  std::vector<const SummaryRow*> all;
  for (const SummaryRow& r : rows) all.push_back(&r);
  std::ostringstream out;
  WriteSummaryCsv(
      out, axis_keys, rows.size(), [&](std::size_t i) -> const SummaryRow& { return rows[i]; },
      all);
  return out.str();
}

}  // namespace refshape::experiments
