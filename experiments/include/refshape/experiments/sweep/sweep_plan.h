// The plan of a sweep and its check (sweep_engine.h): the options checked before anything is
// written, sweep.resolved.yaml (the plan, not the points: its size does not depend on their number)
// and the check that a folder holds this plan, plan.csv, unfinished.txt and the submissions
// (DIR/submissions/K.txt: the list of points a --plan shared out, K = 1, 2, ...).
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "refshape/experiments/sweep/sweep_spec.h"

namespace refshape::experiments {

struct SweepOptions;

inline constexpr const char* kSweepFormat = "refshape-sweep-2";
inline constexpr const char* kSweepOldFormat = "refshape-sweep-1";  // every point listed (before streaming)
inline constexpr const char* kSubmissionsDir = "submissions";

// Throws io::InputError naming the option for a bad value of the sweep's own options (not the
// sweep file's): before anything is read or written.
void CheckSweepOptionValues(const SweepOptions& o);

// Digits of a run's name: 4, more for > 9999 points; the zero-padded name of point i.
int RunNameWidth(std::size_t points);
std::string RunName(std::size_t i, int width);

// The digest of the resolved base scenario with `set` ("crc32:... bytes:..."): what the record
// keeps so that an edit of the base (or of a file it names) is caught on resume. With
// `check_every_value`, each axis value is validated once first (ValidateAxes); a shard or a merge
// resolves the base only.
std::string BaseDigest(const SweepSpec& spec, bool check_every_value);

// sweep.resolved.yaml's text for this plan.
std::string SweepResolvedYaml(const SweepSpec& spec, const std::string& base_digest);

// Throws if the folder holds a different sweep, naming the first difference. Returns true if the
// record is of the old format (every point listed) and its points equal this plan's: it is then
// rewritten in the new one.
bool CheckSameSweep(const std::filesystem::path& file, const SweepSpec& spec,
                    const std::string& base_digest, const std::filesystem::path& dir);

// For a record of the old format, which carried no digest of the base: a complete run must have
// been made from the scenario its point resolves to now.
void CheckOldPointFiles(const SweepSpec& spec, const std::filesystem::path& dir);

// The record in place (checked, or written for a new folder or rewritten from the old format).
void WritePlanRecord(const std::filesystem::path& dir, const SweepSpec& spec,
                     const std::string& base_digest);

// plan.csv: index, run and the case, axis values and replicate of every point, streamed.
void WritePlanCsv(const std::filesystem::path& file, const SweepSpec& spec, int width);

// unfinished.txt: the points i < n with !has_result(i), one index a line, streamed atomically.
void WriteUnfinishedList(const std::filesystem::path& file, std::size_t n,
                         const std::function<bool(std::size_t)>& has_result);
// unfinished.txt (or a submission): the points a shard shares out, ascending. Throws InputError
// naming the file and line for anything else.
std::vector<std::size_t> ReadUnfinished(const std::filesystem::path& file, std::size_t n);

struct Submission {
  int id = 0;
  std::filesystem::path file;
};
// Submission `id` of the folder (0: the latest), or nullopt if there is none.
std::optional<Submission> FindSubmission(const std::filesystem::path& dir, int id);
std::string LatestSubmissionText(const std::filesystem::path& dir);
// A new submission, numbered after the latest: DIR/unfinished.txt as it is now, after a comment.
Submission WriteNewSubmission(const std::filesystem::path& dir);

// The whole text of a file ("" if it cannot be read).
std::string ReadWholeFile(const std::filesystem::path& file);

}  // namespace refshape::experiments
