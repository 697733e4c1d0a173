// Summary (sweep_engine.h): the sweep folder's tables of results. summary.csv and timing.csv
// (run_summary.h) and, with replicates, summary_stats.csv (summary_stats.h), each streamed into a
// temporary and renamed into place (io/atomic_file.h): a reader sees the old or the new table,
// never a part; the shards' own rows (DIR/shards/*.csv) and what a merge reads from them; the
// counts of the last line.
#pragma once

#include <chrono>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "refshape/experiments/sweep/run_summary.h"
#include "refshape/experiments/sweep/sweep_spec.h"

namespace refshape::experiments {

// summary.csv, timing.csv and (with replicates) summary_stats.csv of a sweep of `spec`: `row_at(i)`
// gives any point's row (a pending one derived from its index), `with_results` the points that have
// metrics, ascending by index.
void WriteSweepTables(const std::filesystem::path& dir, const SweepSpec& spec,
                      const std::vector<std::string>& axis_keys,
                      const std::function<const SummaryRow&(std::size_t)>& row_at,
                      const std::vector<std::pair<std::size_t, const SummaryRow*>>& with_results);

// A shard's row of a point: "index,status,started,ended" (epoch seconds with milliseconds;
// `started` empty if not recorded).
std::string ShardRowLine(std::size_t i, const std::string& status,
                         const std::chrono::system_clock::time_point* started,
                         std::chrono::system_clock::time_point ended);

// What the merge takes from the shards' files: the reason of each point without a result whose
// latest attempt failed (by the files' modification times), and the attempts of different
// processes at one point whose times overlap, named on stderr (at most 20, then a count).
std::map<std::size_t, std::string> ReadShardFailures(const std::filesystem::path& dir, std::size_t n,
                                                     const std::function<bool(std::size_t)>& has_result,
                                                     const std::function<std::string(std::size_t)>& name);

// The counts of the results: ok, diverged (the run's own status), failed (anything else).
struct ResultCounts {
  std::size_t ok = 0, diverged = 0, failed = 0;
  void Add(const std::string& status);
};

}  // namespace refshape::experiments
