// `refshape compare RUN_DIR...`: the metrics of several runs side by side. One column per run,
// headed by its label (the scenario keys in which the runs differ, run_set.h); one row per metric
// with its unit: `run` (the folder as given), `status`, `latch` (when some run has the shaper's
// latch: "stalled <s> s", "complete" or "incomplete"; a stalled latch is the first thing to see),
// then every metric of metrics.json as summary.csv flattens it (the union over the runs, in order
// of first appearance).
#pragma once

#include <string>
#include <vector>

#include "refshape/experiments/analysis/run_set.h"

namespace refshape::experiments {

enum class TableFormat {
  kText,      // aligned columns; numbers with 6 significant digits, n/a for a missing value
  kMarkdown,  // a pipe table, numbers as in text
  kCsv,       // RFC 4180; numbers in their shortest round-trip form, empty for a missing value
};

// "text", "markdown" or "csv"; anything else is an io::InputError naming --format.
TableFormat ParseTableFormat(const std::string& name);

std::string CompareTable(const std::vector<AnalysedRun>& runs, TableFormat format);

// A Markdown table cell: `|` escaped.
std::string MarkdownCell(const std::string& s);

}  // namespace refshape::experiments
