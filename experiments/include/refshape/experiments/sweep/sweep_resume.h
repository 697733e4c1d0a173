// Resume (sweep_engine.h): what a sweep, plan, merge or shard finds in DIR/runs when it starts on a
// folder. Earlier runs whose folders verify are kept; damaged ones are reported, removed and run
// again, but only if refshape wrote everything in them; what dead processes of this host left is
// removed, what other hosts (or live processes) left is kept and counted.
#pragma once

#include <cstddef>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "refshape/experiments/sweep/run_summary.h"
#include "refshape/io/input_error.h"

namespace refshape::experiments {

// The temporaries in a folder whose owner cannot be proven dead from here: another host's (or
// another PID namespace's, io/temporary.h), or a live process's. Never removed by a sweep, plan or
// merge; `--clean-host HOST` removes another host's once the user knows it is down.
struct KeptTemporaries {
  std::size_t other_host = 0;
  std::map<std::string, std::size_t> by_host_token;  // io::ProcessIdentity::host -> count
  std::size_t alive = 0;
};

// Removes every folder a run was being assembled in (DIR/runs/.NNNN.partial-..., io/temporary.h;
// and the older .NNNN.partial-PID form) that a killed run left behind, and every other temporary of
// a dead refshape process; keeps (and counts) those of live processes and of other hosts.
KeptTemporaries RemovePartials(const std::filesystem::path& runs);

// A finished run counts only if its folder verifies against its manifest (every file's size and
// CRC-32) and its metrics read with a status: "" and `metrics` filled, else what is wrong.
std::string CheckFinishedRun(const std::filesystem::path& run, FlatMetrics* metrics);

// What `refshape run` writes into a run folder: a damaged one is removed (to run it again) only if
// it holds nothing else. nullopt, or the InputError to throw (naming what refshape did not write).
std::optional<io::InputError> ForeignInRunFolder(const std::filesystem::path& run,
                                                 const std::string& name, const std::string& damage);

// A run's log that holds nothing (a run stopped before its first line) says nothing: removed.
void RemoveIfEmpty(const std::filesystem::path& file);

struct ResumedRuns {
  std::vector<std::pair<std::size_t, FlatMetrics>> complete;  // points whose folders verify, ascending
  std::size_t damaged = 0;                                    // folders removed to run again
  KeptTemporaries kept;  // the whole folder's (empty for a shard, which looks at its own points only)
};

// The one resume of a sweep folder DIR of `points` points (run names of `width` digits): creates
// DIR/runs and DIR/points, then
// - the whole folder (`own` null: a local sweep, a plan, a merge): one scan of DIR/runs (its size
//   is what earlier sweeps wrote, not the number of points), every dead temporary of this host
//   removed; a run name without manifest.json is a run stopped early, run again without a report;
// - or only the points in `own` (a shard: other shards may be writing theirs at the same time, on
//   this host or another, so nothing else in runs/ is touched): each point's dead temporaries
//   removed, and each of its folders verified;
// every folder is checked before any is removed (a user's file in one: io::InputError, nothing
// touched); a damaged one is reported on stderr ("run NNNN is not intact, it runs again: ...") and
// removed; an empty log of a point without a result is removed.
ResumedRuns ResumeRuns(const std::filesystem::path& dir, std::size_t points, int width,
                       const std::vector<std::size_t>* own);

// "kept N temporaries ... made on other hosts" on stderr, naming each host (from the holder
// records of DIR), if `kept` has any of another host; `who` starts the line.
void ReportKeptTemporaries(const std::filesystem::path& dir, const KeptTemporaries& kept,
                           const char* who);

}  // namespace refshape::experiments
