// The sweep's summary table: one row per point, rewritten (atomically) after every finished run.
//
//   index, run, status, <one column per axis, named by its key path>, <every numeric metric>
//
// Metrics come from the run's metrics.json, flattened: a number is one column; a list of three
// (peak_force_axis) becomes <name>_x, _y, _z (longer lists <name>_0, _1, ...); a nested object
// (iso15066) becomes <name>.<field>; true/false become 1/0; strings other than `status` are left
// out; null or missing is an empty cell. The metric columns are the union over the points that have
// results, in the order of their first appearance by point index, so every row has every column.
// A metric named as an axis (a `seed` axis: the run's metrics.json echoes its seed) is not repeated:
// the axis's column holds it.
//
// The table is a function of the results only: a number with a fraction or an exponent is written
// as the shortest text that reads back as the same double (std::to_chars), a whole number as
// written, and the timing columns (kTimingColumns: they differ between two runs of the same point)
// are left out, to timing.csv (WriteTimingCsv). Two sweeps of the same points give byte-identical
// summaries.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace refshape::experiments {

// The metrics that measure the machine, not the point: in timing.csv, never in summary.csv.
inline constexpr const char* kTimingColumns[] = {"wall_time", "real_time_factor"};
bool IsTimingColumn(const std::string& name);

// `text` (a number as metrics.json has it) as summary.csv writes it: the shortest round-trip text
// of the double if it has a fraction or an exponent ("-1e-3" -> "-0.001", "0.30000000000000004"
// stays), otherwise unchanged (whole numbers, such as a 64-bit seed, are not passed through a double).
std::string ShortestNumberText(const std::string& text);

// One CSV cell, quoted (RFC 4180) only when it has to be.
void AppendCsvCell(std::string& out, const std::string& cell);
// The same cell as a string.
std::string CsvCell(const std::string& cell);

// One run's metrics, flattened in file order; a value is the number as written, or "" for null.
struct FlatMetrics {
  std::string status;  // metrics.json "status" ("ok", "diverged: ..."); empty if absent
  std::vector<std::pair<std::string, std::string>> values;
};

// Reads and flattens a metrics.json; throws std::runtime_error naming the file if it cannot be
// read.
FlatMetrics ReadFlatMetrics(const std::filesystem::path& metrics_json);

struct SummaryRow {
  std::string run;     // run folder, relative to the sweep folder ("runs/0003")
  std::string status;  // ok | diverged: ... | failed: ... | pending
  std::vector<std::string> axis_values;
  FlatMetrics metrics;  // empty when the run has no results
};

// The CSV text (RFC 4180 quoting where a cell needs it, "\n" line ends).
// timing.csv: index, run, then kTimingColumns, one row per point that has results (`rows`: point
// index and row, in index order), so its cost is that of the results, not of the points.
void WriteTimingCsv(std::ostream& out,
                    const std::vector<std::pair<std::size_t, const SummaryRow*>>& rows);

std::string SummaryCsv(const std::vector<std::string>& axis_keys,
                       const std::vector<SummaryRow>& rows);

// The same table streamed to `out` without holding it: `n` rows, row i given by `row_at(i)` (a
// reference valid until the next call); the metric columns are the union over `with_results` (the
// rows that have metrics, in index order).
void WriteSummaryCsv(std::ostream& out, const std::vector<std::string>& axis_keys, std::size_t n,
                     const std::function<const SummaryRow&(std::size_t)>& row_at,
                     const std::vector<const SummaryRow*>& with_results);

}  // namespace refshape::experiments
