#include "refshape/experiments/analysis/compare.h"
#include "refshape/experiments/sweep/run_summary.h"

#include <algorithm>
#include <map>

#include "refshape/io/input_error.h"
#include "refshape/io/number_text.h"
#include "refshape/io/yaml_reader.h"

namespace refshape::experiments {

std::string MarkdownCell(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

namespace {

struct Row {
  std::string name, unit;
  std::vector<std::string> cells;  // per run; formatted for the table's format
};

std::string Cell(const std::string& value, bool present, TableFormat f) {
  if (!present || value.empty()) return f == TableFormat::kCsv ? "" : "n/a";
  const std::optional<double> v = io::ParseFiniteNumber(value);
  if (!v) return value;
  return f == TableFormat::kCsv ? ShortestNumberText(*v) : io::ShortNumberText(*v);
}


// Display width of UTF-8 text (code points; the units hold "·").
std::size_t Width(const std::string& s) {
  return static_cast<std::size_t>(
      std::count_if(s.begin(), s.end(), [](char c) { return (static_cast<unsigned char>(c) & 0xC0) != 0x80; }));
}

// The value of `name` in a run's metrics ("" when absent or null).
std::string MetricText(const AnalysedRun& r, const std::string& name) {
  for (const auto& [n, v] : r.metrics.values)
    if (n == name) return v;
  return "";
}

// The row "latch": whether the shaper's latch completed without stopping (metrics.h), so that a
// stalled latch is seen at the top of the table: "stalled <latch_stall_time> s" (the nominal reference
// kept pulling with no force to latch on), "complete", "incomplete" (detected, never complete, never
// stopped: the run ended), or missing (no latch: another strategy, no detection, or a folder written
// before these metrics existed). The row is left out when no run has a latch.
Row LatchRow(const std::vector<AnalysedRun>& runs, TableFormat f) {
  Row latch{"latch", "", {}};
  for (const AnalysedRun& r : runs) {
    const std::optional<double> stalled = io::ParseFiniteNumber(MetricText(r, "latch_stalled"));
    const std::optional<double> progress = io::ParseFiniteNumber(MetricText(r, "latch_progress_max"));
    const std::optional<double> stall = io::ParseFiniteNumber(MetricText(r, "latch_stall_time"));
    std::string cell;
    if (stalled && *stalled != 0)
      cell = "stalled" + (stall ? " " + (f == TableFormat::kCsv ? ShortestNumberText(*stall) : io::ShortNumberText(*stall)) + " s" : "");
    else if (stalled)
      cell = progress && *progress >= 1 ? "complete" : "incomplete";
    latch.cells.push_back(Cell(cell, !cell.empty(), f));
  }
  return latch;
}

// The rows "run" (the folders), "status" and "latch", one cell per run.
std::vector<Row> RunAndStatusRows(const std::vector<AnalysedRun>& runs, TableFormat f) {
  Row run{"run", "", {}};
  Row status{"status", "", {}};
  for (const AnalysedRun& r : runs) {
    run.cells.push_back(r.dir.string());
    status.cells.push_back(r.metrics.status.empty() ? Cell("", false, f) : r.metrics.status);
  }
  std::vector<Row> rows = {run, status};
  // The latch row only where some run has a latch (a shaper run written with the latch metrics).
  Row latch = LatchRow(runs, f);
  const std::string missing = Cell("", false, f);
  if (std::any_of(latch.cells.begin(), latch.cells.end(), [&](const std::string& c) { return c != missing; }))
    rows.push_back(std::move(latch));
  return rows;
}

// One row per metric: the union over the runs, in order of first appearance; a run without the
// metric gets a missing cell.
std::vector<Row> MetricRows(const std::vector<AnalysedRun>& runs, TableFormat f) {
  std::vector<std::string> names;
  std::vector<std::map<std::string, std::string>> values(runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i)
    for (const auto& [name, value] : runs[i].metrics.values) {
      if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
      values[i].emplace(name, value);
    }
  std::vector<Row> rows;
  for (const std::string& name : names) {
    const run_folder::MetricInfo* m = run_folder::FindMetric(name);
    // A dimensionless metric ("1": a count, a ratio, a flag) shows "-": a "1" reads as a value.
    const std::string unit = m ? std::string(m->unit) : std::string();
    Row row{name, unit == "1" ? "-" : unit, {}};
    for (std::size_t i = 0; i < runs.size(); ++i) {
      auto it = values[i].find(name);
      row.cells.push_back(Cell(it == values[i].end() ? "" : it->second, it != values[i].end(), f));
    }
    rows.push_back(row);
  }
  return rows;
}

// A row's cells as a table line has them: name, unit, then one per run.
std::vector<std::string> LineCells(const Row& r) {
  std::vector<std::string> cells = {r.name, r.unit};
  cells.insert(cells.end(), r.cells.begin(), r.cells.end());
  return cells;
}

std::string CsvTable(const std::vector<std::string>& header, const std::vector<Row>& rows) {
  std::string out;
  auto line = [&](const std::vector<std::string>& cells) {
    for (std::size_t c = 0; c < cells.size(); ++c) {
      if (c) out += ',';
      out += CsvCell(cells[c]);
    }
    out += '\n';
  };
  line(header);
  for (const Row& r : rows) line(LineCells(r));
  return out;
}

std::string MarkdownTable(const std::vector<std::string>& header, const std::vector<Row>& rows,
                          std::size_t run_count) {
  std::string out;
  auto line = [&](const std::vector<std::string>& cells) {
    out += "|";
    for (const std::string& c : cells) out.append(" ").append(MarkdownCell(c)).append(" |");
    out += '\n';
  };
  line(header);
  out += "|---|---|";
  for (std::size_t i = 0; i < run_count; ++i) out += "---:|";
  out += '\n';
  for (const Row& r : rows) line(LineCells(r));
  return out;
}

// Every column as wide as its widest cell; names left, values right aligned.
std::string TextTable(const std::vector<std::string>& header, const std::vector<Row>& rows) {
  std::vector<std::size_t> width(header.size());
  for (std::size_t c = 0; c < header.size(); ++c) width[c] = Width(header[c]);
  for (const Row& r : rows) {
    width[0] = std::max(width[0], Width(r.name));
    width[1] = std::max(width[1], Width(r.unit));
    for (std::size_t i = 0; i < r.cells.size(); ++i) width[i + 2] = std::max(width[i + 2], Width(r.cells[i]));
  }
  auto pad = [](const std::string& s, std::size_t w, bool right) {
    const std::string fill(w > Width(s) ? w - Width(s) : 0, ' ');
    return right ? fill + s : s + fill;
  };
  std::string out;
  auto line = [&](const std::vector<std::string>& cells) {
    std::string l;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      if (c) l += "  ";
      l += pad(cells[c], width[c], c >= 2);
    }
    while (!l.empty() && l.back() == ' ') l.pop_back();
    out += l + '\n';
  };
  line(header);
  for (const Row& r : rows) line(LineCells(r));
  return out;
}

}  // namespace

TableFormat ParseTableFormat(const std::string& name) {
  if (name == "text") return TableFormat::kText;
  if (name == "markdown") return TableFormat::kMarkdown;
  if (name == "csv") return TableFormat::kCsv;
  throw io::InputError({}, "--format", name, "is not a table format", "text, markdown, csv");
}

std::string CompareTable(const std::vector<AnalysedRun>& runs, TableFormat f) {
  std::vector<Row> rows = RunAndStatusRows(runs, f);
  for (Row& r : MetricRows(runs, f)) rows.push_back(std::move(r));
  std::vector<std::string> header = {"metric", "unit"};
  for (const AnalysedRun& r : runs) header.push_back(r.label);
  if (f == TableFormat::kCsv) return CsvTable(header, rows);
  if (f == TableFormat::kMarkdown) return MarkdownTable(header, rows, runs.size());
  return TextTable(header, rows);
}

}  // namespace refshape::experiments
