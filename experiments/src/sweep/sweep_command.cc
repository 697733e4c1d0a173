#include "refshape/experiments/sweep/sweep_command.h"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <thread>
#include <vector>

#include "refshape/experiments/sweep/child_process.h"
#include "refshape/experiments/sweep/folder_lock.h"
#include "refshape/io/atomic_file.h"
#include "refshape/io/input_error.h"
#include "refshape/io/output_path.h"
#include "refshape/io/stop_signal.h"
#include "refshape/io/yaml_reader.h"
#include "refshape/run_folder/writer.h"
#include "refshape/io/temporary.h"
#include "refshape/sim/robot_cache.h"
#include "refshape/sim/scenario.h"
#include "refshape/experiments/sweep/run_summary.h"
#include "refshape/experiments/sweep/summary_stats.h"
#include "refshape/experiments/sweep/slurm_engine.h"
#include "refshape/experiments/sweep/sweep_spec.h"

namespace refshape::experiments {
namespace fs = std::filesystem;
using io::InputError;
using Clock = std::chrono::steady_clock;

namespace {

constexpr const char* kFormat = "refshape-sweep-2";
constexpr auto kPollPeriod = std::chrono::milliseconds(10);

void SleepPoll() { std::this_thread::sleep_for(kPollPeriod); }

// ---- formatting

std::string Clock2(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--:--";
  const long s = std::lround(seconds);
  char buf[32];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  else
    std::snprintf(buf, sizeof buf, "%ld:%02ld", s / 60, s % 60);
  return buf;
}

std::string Padded(std::size_t i, int width) {
  std::string s = std::to_string(i);
  return std::string(s.size() < static_cast<std::size_t>(width) ? width - s.size() : 0, '0') + s;
}

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

// A run's log that holds nothing (a run stopped before its first line) says nothing: not kept.
void RemoveIfEmpty(const fs::path& file) {
  std::error_code ec;
  if (fs::is_regular_file(file, ec) && fs::file_size(file, ec) == 0 && !ec) fs::remove(file, ec);
}

// ---- sweep.resolved.yaml: the plan, not the points (its size is independent of their number)

constexpr const char* kOldFormat = "refshape-sweep-1";  // every point listed (before streaming)

std::string OverridesText(const std::vector<sim::Override>& o) {
  std::string s;
  for (std::size_t k = 0; k < o.size(); ++k) s += (k ? " " : "") + o[k].path + "=" + o[k].value;
  return s;
}

std::string DigestText(const std::string& text) {
  const run_folder::FileDigest d = run_folder::DigestBytes(text);
  char buf[48];
  std::snprintf(buf, sizeof buf, "crc32:%08x bytes:%ju", static_cast<unsigned>(d.crc32), d.bytes);
  return buf;
}

std::string SweepResolvedYaml(const SweepSpec& spec, const std::string& base_digest) {
  const std::size_t n = CountPoints(spec);
  auto overrides = [](YAML::Emitter& e, const std::vector<sim::Override>& o) {
    e << YAML::Flow << YAML::BeginSeq;
    for (const sim::Override& x : o) e << YAML::DoubleQuoted << (x.path + "=" + x.value);
    e << YAML::EndSeq;
  };
  YAML::Emitter e;
  e << YAML::BeginMap;
  e << YAML::Key << "format" << YAML::Value << kFormat;
  e << YAML::Key << "sweep" << YAML::Value << fs::absolute(spec.file).lexically_normal().string();
  e << YAML::Key << "base" << YAML::Value << fs::absolute(spec.base).lexically_normal().string();
  e << YAML::Key << "base_digest" << YAML::Value << base_digest;
  e << YAML::Key << "mode" << YAML::Value << (spec.mode == SweepMode::kZip ? "zip" : "grid");
  e << YAML::Key << "set" << YAML::Value;
  overrides(e, spec.set);
  e << YAML::Key << "axes" << YAML::Value << YAML::BeginSeq;
  for (const SweepAxis& a : spec.axes) {
    e << YAML::BeginMap << YAML::Key << "key" << YAML::Value << a.key;
    e << YAML::Key << "values" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (const std::string& v : a.values) e << YAML::DoubleQuoted << v;
    e << YAML::EndSeq << YAML::EndMap;
  }
  e << YAML::EndSeq;
  EmitPlanCases(e, spec);  // only with cases or replicates
  e << YAML::Key << "points" << YAML::Value << n;
  e << YAML::Key << "first_point" << YAML::Value;
  overrides(e, PointAt(spec, 0).overrides);
  e << YAML::Key << "last_point" << YAML::Value;
  overrides(e, PointAt(spec, n - 1).overrides);
  e << YAML::EndMap;
  const char* cases_note =
      spec.cases.empty() && spec.replicates == 1
          ? ""
          : "# With cases and replicates: i = (case * axis points + axis point) * replicates +\n"
            "# replicate; the case's overrides follow `set`, the seed (first_seed + replicate) last.\n";
  return std::string(
             "# refshape sweep plan: point i is the base scenario with `set`, then the axis values\n"
             "# of index i (grid: mixed radix, the last axis fastest; zip: value i of every axis).\n"
             "# A sweep started on this folder again must have exactly this plan.\n") +
         cases_note + e.c_str() + "\n";
}

// Throws if the folder holds a different sweep, naming the first difference. Returns true if the
// record is of the old format (every point listed) and its points equal this plan's: it is then
// rewritten in the new one.
bool CheckSameSweep(const fs::path& file, const SweepSpec& spec, const std::string& base_digest,
                    const fs::path& dir) {
  const std::string allowed =
      "allowed: the same sweep to resume it, or another --out folder for a different sweep";
  YAML::Node old;
  try {
    old = YAML::LoadFile(file.string());
  } catch (const YAML::Exception& e) {
    throw InputError({file.string(), 0},
                     "is not a readable sweep record (" + e.msg + "); " + allowed);
  }
  const std::string format =
      old.IsMap() && old["format"] && old["format"].IsScalar() ? old["format"].Scalar() : "";
  if (format != kFormat && format != kOldFormat)
    throw InputError({file.string(), 0}, "is not a refshape sweep record; " + allowed);
  const std::string what = dir.string() + " holds a different sweep: ";
  const std::size_t n = CountPoints(spec);
  auto differs = [&](std::size_t i, const std::string& was) {
    const std::string now = OverridesText(PointAt(spec, i).overrides);
    if (was != now)
      throw InputError({file.string(), 0}, what + "point " + std::to_string(i) + " was '" + was +
                                               "', in this sweep it is '" + now + "'; " + allowed);
  };
  auto count_differs = [&](std::size_t was) {
    if (was != n)
      throw InputError({file.string(), 0}, what + "it has " + std::to_string(was) +
                                               " points, this sweep has " + std::to_string(n) +
                                               "; " + allowed);
  };
  try {
    if (format == kOldFormat) {
      // Written by an earlier refshape: accepted if its points are this plan's points (the point
      // files of its complete runs are then what this sweep resolves to, unless the base was
      // edited, which the new record's digest catches from now on).
      const YAML::Node pts = old["points"];
      if (!pts.IsSequence())
        throw InputError({file.string(), 0}, "is not a refshape sweep record; " + allowed);
      count_differs(pts.size());
      for (std::size_t i = 0; i < n; ++i) {
        std::string was;
        const YAML::Node o = pts[i]["overrides"];
        for (std::size_t k = 0; o.IsSequence() && k < o.size(); ++k)
          was += (k ? " " : "") + o[k].as<std::string>("");
        differs(i, was);
      }
      return true;
    }
    count_differs(old["points"].as<std::size_t>(0));
    // Rebuild the recorded plan. The same fields are the same sweep; otherwise the points are
    // compared one by one (each from its index: O(axes) memory) to name the first difference.
    SweepSpec was = spec;
    was.mode = old["mode"].as<std::string>("") == "zip" ? SweepMode::kZip : SweepMode::kGrid;
    was.set.clear();
    for (const YAML::Node& o : old["set"]) {
      const std::string t = o.as<std::string>("");
      const std::size_t eq = t.find('=');
      was.set.push_back({t.substr(0, eq), eq == std::string::npos ? "" : t.substr(eq + 1)});
    }
    was.axes.clear();
    for (const YAML::Node& a : old["axes"]) {
      SweepAxis axis;
      axis.key = a["key"].as<std::string>("");
      for (const YAML::Node& v : a["values"]) axis.values.push_back(v.as<std::string>(""));
      if (axis.values.empty()) axis.values.push_back("");
      was.axes.push_back(std::move(axis));
    }
    ReadPlanCases(old, was);
    bool consistent = (!was.axes.empty() || !was.cases.empty()) && CountPoints(was) == n;
    for (const SweepAxis& a : was.axes)
      if (was.mode == SweepMode::kZip && a.values.size() != was.axes.front().values.size())
        consistent = false;
    if (!consistent)
      throw InputError({file.string(), 0}, "is not a consistent refshape sweep record; " + allowed);
    bool same_plan = was.mode == spec.mode && OverridesText(was.set) == OverridesText(spec.set) &&
                     was.axes.size() == spec.axes.size() && SamePlanCases(was, spec);
    for (std::size_t a = 0; same_plan && a < spec.axes.size(); ++a)
      same_plan = was.axes[a].key == spec.axes[a].key && was.axes[a].values == spec.axes[a].values;
    if (!same_plan) {
      // Name the first point that differs (plans may differ in form yet give the same points).
      constexpr std::size_t kScan = 1000000;
      for (std::size_t i = 0; i < n && i < kScan; ++i)
        differs(i, OverridesText(PointAt(was, i).overrides));
      if (n > kScan)
        throw InputError({file.string(), 0},
                         what + "its mode, set or axis values differ (the first " +
                             std::to_string(kScan) + " points are the same); " + allowed);
    }
  } catch (const YAML::Exception& e) {
    throw InputError({file.string(), 0},
                     "is not a readable sweep record (" + e.msg + "); " + allowed);
  }
  const std::string was_digest = old["base_digest"].as<std::string>("");
  if (was_digest != base_digest)
    throw InputError({file.string(), 0},
                     what + "its base scenario (with 'set') resolved to " + was_digest +
                         ", now it resolves to " + base_digest +
                         " (was the base scenario or a file it names edited?); " + allowed);
  return false;
}

std::string ReadText(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return {};
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// For a record of the old format, which carried no digest of the base: a complete run must have
// been made from the scenario its point resolves to now (the base was not edited since). One load
// per complete run, once (the record is then rewritten with the digest).
void CheckOldPointFiles(const SweepSpec& spec, const fs::path& dir) {
  const std::size_t n = CountPoints(spec);
  std::size_t width = 4;
  for (std::size_t k = n; k > 9999; k /= 10) ++width;
  std::error_code ec;
  for (fs::directory_iterator it(dir / "runs", ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() != width || name.find_first_not_of("0123456789") != std::string::npos) continue;
    const std::size_t i = std::stoull(name);
    const fs::path point_file = dir / "points" / (name + ".yaml");
    if (i >= n || !fs::exists(it->path() / "manifest.json", ec) || !fs::exists(point_file, ec))
      continue;
    if (ReadText(point_file) != ResolvePoint(spec, PointAt(spec, i)))
      throw InputError({point_file.string(), 0},
                       "run " + name +
                           " was made from a different scenario than this sweep now resolves to "
                           "(was the base scenario edited?); allowed: the same sweep to resume it, "
                           "or another --out folder");
  }
}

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
KeptTemporaries RemovePartials(const fs::path& runs) {
  KeptTemporaries kept;
  std::error_code ec;
  std::vector<fs::path> dead;
  for (fs::directory_iterator it(runs, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string f = it->path().filename().string();
    if (f.empty() || f.front() != '.') continue;
    if (const std::optional<io::ParsedTemporary> t = io::ParseTemporaryName(f)) {
      switch (io::StateOf(t->owner)) {
        case io::OwnerState::kDead:
          dead.push_back(it->path());
          break;
        case io::OwnerState::kUnknown:
          ++kept.other_host;
          ++kept.by_host_token[t->owner.host];
          break;
        case io::OwnerState::kAlive:
        case io::OwnerState::kThisProcess:
          ++kept.alive;
          break;
      }
    } else if (f.find(".partial-") != std::string::npos) {
      dead.push_back(it->path());  // .NNNN.partial-PID of an earlier refshape (same host only)
    }
  }
  for (const fs::path& p : dead) fs::remove_all(p, ec);
  return kept;
}

// What `refshape run` writes into a run folder: a damaged one is removed (to run it again) only if
// it holds nothing else. Returns "" or the InputError to throw.
std::optional<InputError> ForeignInRunFolder(const fs::path& run, const std::string& name,
                                             const std::string& damage) {
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(run, ec);
  const std::string allowed =
      "; allowed: move it out of the sweep folder, then run the same command again (refshape "
      "replaces only what it wrote)";
  if (fs::is_symlink(st))
    return InputError({run.string(), 0}, "is a symbolic link, not a run folder refshape wrote" + allowed);
  if (!fs::is_directory(st))
    return InputError({run.string(), 0}, "is not a run folder refshape wrote (not a folder)" + allowed);
  std::set<std::string> names(run_folder::RunFolderFiles().begin(), run_folder::RunFolderFiles().end());
  names.insert("manifest.json");
  names.insert("video.mp4");  // `refshape run --video`
  for (fs::directory_iterator it(run, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string entry = it->path().filename().string();
    const fs::file_status est = fs::symlink_status(it->path(), ec);
    if (names.count(entry) && fs::is_regular_file(est)) continue;
    if (const std::optional<io::ParsedTemporary> t = io::ParseTemporaryName(entry)) {
      const io::OwnerState owner = io::StateOf(t->owner);
      if (owner == io::OwnerState::kDead) continue;
      return InputError({it->path().string(), 0},
                        std::string("is a temporary of a refshape process that may still be running (") +
                            (owner == io::OwnerState::kUnknown ? "on another host" : "pid " + std::to_string(t->owner.pid)) +
                            "); run " + name + " is not intact (" + damage +
                            ") and would be replaced; allowed: wait for that process to end, or "
                            "--clean-host HOST if its host is down");
    }
    return InputError({it->path().string(), 0},
                      std::string(fs::is_directory(est) ? "is a folder" : fs::is_symlink(est) ? "is a symbolic link" : "is a file") +
                          " refshape did not write; run " + name + " is not intact (" + damage +
                          ") and would be replaced with it" + allowed);
  }
  return std::nullopt;
}

// Streams `write` into a temporary beside `file` (a host-unique name, io/temporary.h) and renames
// it over `file`: a reader sees the old or the new table, never a part.
void WriteStreamed(const fs::path& file, const std::function<void(std::ostream&)>& write) {
  const fs::path tmp = file.parent_path() / io::TemporaryName(file.filename().string(), "tmp");
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    write(out);
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw std::runtime_error(file.string() + ": cannot be written");
    }
  }
  std::error_code ec;
  fs::rename(tmp, file, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error(file.string() + ": cannot be written (" + ec.message() + ")");
  }
}

// unfinished.txt: the points a shard shares out, one index a line, ascending. Throws InputError
// naming the file and line for anything else.
std::vector<std::size_t> ReadUnfinished(const fs::path& file, std::size_t n) {
  std::ifstream in(file);
  std::vector<std::size_t> out;
  int line_no = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    std::size_t i = 0;
    const auto [end, ec] = std::from_chars(line.data(), line.data() + line.size(), i);
    if (ec != std::errc() || end != line.data() + line.size() || i >= n ||
        (!out.empty() && i <= out.back()))
      throw InputError({file.string(), line_no}, "point '" + line + "' is not valid; allowed: " +
                                                     "point indices below " + std::to_string(n) +
                                                     ", ascending, one a line (as --plan writes them)");
    out.push_back(i);
  }
  return out;
}

// ---- submissions: DIR/submissions/K.txt, the list of points a --plan shared out (K = 1, 2, ...)

constexpr const char* kSubmissionsDir = "submissions";

struct Submission {
  int id = 0;
  fs::path file;
};

// Submission `id` of the folder (0: the latest), or nullopt if there is none.
std::optional<Submission> FindSubmission(const fs::path& dir, int id) {
  std::optional<Submission> found;
  std::error_code ec;
  for (fs::directory_iterator it(dir / kSubmissionsDir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string stem = it->path().stem().string();
    if (it->path().extension() != ".txt" || stem.empty() || stem.size() > 9 ||
        stem.find_first_not_of("0123456789") != std::string::npos)
      continue;
    const int k = std::stoi(stem);
    if ((id == 0 && (!found || k > found->id)) || k == id) found = Submission{k, it->path()};
  }
  return found;
}

std::string LatestSubmissionText(const fs::path& dir) {
  const std::optional<Submission> latest = FindSubmission(dir, 0);
  return latest ? "a submission made by --plan (1 to " + std::to_string(latest->id) + ")"
                : std::string("none: run --plan first (this folder has no submission yet)");
}

// Wall-clock time as seconds since the epoch with milliseconds ("1766651234.567").
std::string EpochText(std::chrono::system_clock::time_point t) {
  const long long ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(t.time_since_epoch()).count();
  char buf[32];
  std::snprintf(buf, sizeof buf, "%lld.%03lld", ms / 1000, ms % 1000);
  return buf;
}

// A CSV line as cells (quoted cells with "" for a quote).
std::vector<std::string> SplitShardCsv(const std::string& line) {
  std::vector<std::string> cells(1);
  bool quoted = false;
  for (std::size_t k = 0; k < line.size(); ++k) {
    const char c = line[k];
    if (quoted && c == '"' && k + 1 < line.size() && line[k + 1] == '"') {
      cells.back() += '"';
      ++k;
    } else if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      cells.emplace_back();
    } else {
      cells.back() += c;
    }
  }
  return cells;
}

// A row of a shard's file: "index,status[,started,ended]" (the times since this refshape).
struct ShardRow {
  std::size_t index = static_cast<std::size_t>(-1);
  std::string status;
  double started = 0, ended = 0;  // epoch seconds; 0 if not recorded
};

ShardRow ParseShardRow(const std::string& line) {
  const std::vector<std::string> cells = SplitShardCsv(line);
  ShardRow r;
  if (cells.size() < 2) return r;
  std::size_t i = 0;
  const auto [end, ec] = std::from_chars(cells[0].data(), cells[0].data() + cells[0].size(), i);
  if (ec != std::errc() || end != cells[0].data() + cells[0].size() || cells[0].empty()) return r;
  r.index = i;
  r.status = cells[1];
  if (cells.size() >= 4) {
    r.started = std::atof(cells[2].c_str());
    r.ended = std::atof(cells[3].c_str());
  }
  return r;
}

// ---- the engine
//
// The engine holds only the points that have a result or are running (`known_`); a pending point
// is derived from its index when it is needed (PointAt), so planning and running take memory
// independent of the number of points.

struct PointState {
  SummaryRow row;         // its summary row
  bool complete = false;  // has a result (ok, diverged or failed) from this or an earlier sweep
};

struct Running {
  std::size_t point = 0;
  std::unique_ptr<ChildProcess> child;
  Clock::time_point started;
  std::optional<Clock::time_point> terminated;  // when SIGTERM was sent
  bool timed_out = false;
};

// What a Sweep does with its folder (see sweep_command.h).
enum class Role { kLocal, kPlan, kShard, kMerge };

// A finished run counts only if its folder verifies against its manifest (every file's size and
// CRC-32) and its metrics read with a status: "" and `metrics` filled, else what is wrong.
std::string CheckFinishedRun(const fs::path& run, FlatMetrics* metrics) {
  std::string damage = run_folder::VerifyRunFolder(run);
  if (!damage.empty()) return damage;
  try {
    *metrics = ReadFlatMetrics(run / "metrics.json");
    if (metrics->status.empty()) return (run / "metrics.json").string() + ": has no status";
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

class Sweep {
 public:
  Sweep(const SweepCommandOptions& o, SweepSpec spec, fs::path dir, std::string exe,
        Role role = Role::kLocal)
      : options_(o),
        role_(role),
        spec_(std::move(spec)),
        n_(CountPoints(spec_)),
        dir_(std::move(dir)),
        exe_(std::move(exe)),
        tty_(::isatty(STDERR_FILENO) == 1) {
    axis_keys_ = SummaryKeys(spec_);  // case, axes, replicate
    timeout_ = options_.run_timeout >= 0 ? options_.run_timeout : spec_.run_timeout;
    jobs_ =
        options_.jobs > 0 ? options_.jobs : static_cast<int>(std::thread::hardware_concurrency());
    if (jobs_ < 1) jobs_ = 1;
    for (std::size_t n = n_; n > 9999; n /= 10) ++width_;
    count_ = n_;
  }

  int Run();
  // --shard I/N: this shard's points (entries of unfinished.txt, or every point), its own file.
  void AssignShard(std::size_t shard, std::size_t shards, int submission);
  std::size_t Plan();  // returns the number of unfinished points
  int SubmissionId() const { return submission_; }  // of Plan() or AssignShard(); 0 if none
  int Merge();  // exit code: 0 every point ok, 1 otherwise
  std::size_t Unfinished() const;

 private:
  void Prepare();
  void PrepareShard();
  void Recorded(std::size_t point);  // a point got its result: summary (local) or shard row
  void OpenShardFile();
  void ReportKeptTemporaries(const char* who) const;
  // A shard, before running point i: another shard may have finished it since this one started,
  // or may be computing it now (a requeued task beside its original). True if it must not run.
  bool TakenByAnother(std::size_t i);
  void WriteUnfinished();
  std::size_t PointOfSlot(std::size_t k) const { return role_ == Role::kShard ? assigned_[k] : k; }
  void Launch(std::size_t point);
  void Finish(Running& r, const ChildExit& exit);
  void Terminate(bool kill_now);
  void WriteSummary();
  void WriteStats(const std::vector<const SummaryRow*>& with_results);  // summary_stats.csv
  const SummaryRow& RowAt(std::size_t i);  // a point's row (a pending one derived from its index)
  void Progress(std::size_t finished, double run_seconds);
  std::string Name(std::size_t i) const { return Padded(i, width_); }
  PointState& Known(std::size_t i);  // the point's state, created as pending
  bool IsComplete(std::size_t i) const {
    const auto it = known_.find(i);
    return it != known_.end() && it->second.complete;
  }
  void Complete(PointState& s) {  // marks a point as having a result
    if (!s.complete) ++done_;
    s.complete = true;
  }
  std::size_t CountNotOk() const;

  SweepCommandOptions options_;
  Role role_ = Role::kLocal;
  SweepSpec spec_;
  std::size_t n_ = 0;      // points
  std::size_t count_ = 0;  // points this process is for (n_, or the shard's)
  std::vector<std::size_t> assigned_;  // the shard's points, ascending
  fs::path shard_file_;
  std::string shard_label_;  // "I/N"
  std::ofstream shard_out_;
  int submission_ = 0;
  std::map<std::size_t, std::chrono::system_clock::time_point> started_at_;  // shard: run starts
  std::size_t taken_ = 0;  // shard: points another process had or was computing
  // shard: runs/.claim-NNNN.claim-<this process> while it runs point NNNN, so that another shard
  // of the same points (a requeued task beside its original) leaves it alone (TakenByAnother).
  std::map<std::size_t, io::ScopedTemporary> claims_;
  KeptTemporaries kept_;   // temporaries Prepare could not prove dead
  int width_ = 4;      // digits of a run's name
  fs::path dir_;
  std::string exe_;
  // The fork runner (SweepCommandOptions::runner): children forked from this process.
  bool fork_ = options_.runner == "fork" && static_cast<bool>(options_.run_point);
  bool preloaded_ = false;  // fork runner: the robot is loaded (once, before the first fork)
  bool tty_;
  double timeout_ = 0.0;
  int jobs_ = 1;
  std::vector<std::string> axis_keys_;
  std::map<std::size_t, PointState> known_;  // points with a result or running, by index
  SummaryRow pending_row_;                   // scratch: the row of a pending point
  SweepPoint pending_point_;                 // scratch: where that point is (LocatePoint)
  std::size_t done_ = 0;                     // points with a result
  std::vector<Running> running_;
  std::size_t skipped_ = 0, damaged_ = 0, finished_now_ = 0;
  std::size_t interrupted_ = 0;  // runs stopped by the sweep's interrupt before writing their folder
  Clock::time_point t0_ = Clock::now();
  std::size_t drawn_state_ = static_cast<std::size_t>(-1);
  Clock::time_point drawn_at_{};
  std::size_t logged_done_ = 0;  // non-terminal progress: done_ at the last line
  Clock::time_point logged_at_ = Clock::now();
};

PointState& Sweep::Known(std::size_t i) {
  auto [it, added] = known_.try_emplace(i);
  if (added) {
    SummaryRow& row = it->second.row;
    row.run = "runs/" + Name(i);
    row.status = "pending";
    row.axis_values = SummaryValues(spec_, PointAt(spec_, i));
  }
  return it->second;
}

// One scan of DIR/runs (its size is what earlier sweeps wrote, not the number of points): keeps
// the runs that verify, removes the others and what killed runs left.
void Sweep::Prepare() {
  if (role_ == Role::kShard) return PrepareShard();
  const fs::path runs = dir_ / "runs", pts = dir_ / "points";
  fs::create_directories(runs);
  fs::create_directories(pts);
  kept_ = RemovePartials(runs);
  std::vector<std::size_t> found, logs;
  auto index_of = [&](const std::string& name) -> std::optional<std::size_t> {
    if (name.size() != static_cast<std::size_t>(width_)) return std::nullopt;
    std::size_t i = 0;
    for (char c : name) {
      if (c < '0' || c > '9') return std::nullopt;
      i = i * 10 + static_cast<std::size_t>(c - '0');
    }
    if (i >= n_) return std::nullopt;
    return i;
  };
  std::error_code ec;
  for (fs::directory_iterator it(runs, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path f = it->path();
    if (f.extension() == ".log") {
      if (auto i = index_of(f.stem().string())) logs.push_back(*i);
    } else if (auto i = index_of(f.filename().string())) {
      found.push_back(*i);
    }
  }
  std::sort(found.begin(), found.end());
  // An earlier run counts only if its folder verifies against its manifest (every file's size
  // and CRC-32) and its metrics read; anything else is reported, removed and run again, but only if
  // refshape wrote everything in it: every folder is checked before any is removed.
  std::vector<std::pair<std::size_t, std::string>> to_redo;  // point, damage ("" without manifest)
  for (std::size_t i : found) {
    const std::string name = Name(i);
    const fs::path run = runs / name;
    const bool done = fs::is_directory(fs::symlink_status(run, ec)) && fs::exists(run / "manifest.json", ec);
    std::string damage;
    FlatMetrics metrics;
    if (done) damage = CheckFinishedRun(run, &metrics);
    if (done && damage.empty()) {
      PointState& s = Known(i);
      s.row.metrics = std::move(metrics);
      s.row.status = s.row.metrics.status;
      Complete(s);
      ++skipped_;
      continue;
    }
    if (!done) damage = (run / "manifest.json").string() + ": does not exist";
    if (std::optional<InputError> e = ForeignInRunFolder(run, name, damage)) throw *e;
    to_redo.emplace_back(i, done ? damage : std::string());
  }
  for (const auto& [i, damage] : to_redo) {
    const std::string name = Name(i);
    const fs::path run = runs / name;
    if (!damage.empty()) {
      std::fprintf(stderr, "refshape sweep: run %s is not intact, it runs again: %s\n",
                   name.c_str(), damage.c_str());
      ++damaged_;
    }
    fs::remove_all(run, ec);  // not a complete run: redo it
    if (ec) throw std::runtime_error(run.string() + ": cannot be removed (" + ec.message() + ")");
  }
  for (std::size_t i : logs)
    if (!IsComplete(i)) RemoveIfEmpty(runs / (Name(i) + ".log"));  // of a run stopped early
}

// A shard looks only at its own points: other shards may be writing theirs at the same time (on
// this host or another), so nothing else in runs/ is touched.
void Sweep::PrepareShard() {
  const fs::path runs = dir_ / "runs";
  fs::create_directories(runs);
  fs::create_directories(dir_ / "points");
  std::error_code ec;
  std::vector<std::pair<std::size_t, std::string>> to_redo;  // point, damage
  for (std::size_t i : assigned_) {
    const std::string name = Name(i);
    const fs::path run = runs / name;
    // A dead process's leftovers go; a point a live process (or another host) is writing is left
    // to it when its turn comes (TakenByAnother).
    io::RemoveStaleTemporaries(runs, name);
    if (!fs::exists(fs::symlink_status(run, ec))) {
      RemoveIfEmpty(runs / (name + ".log"));
      continue;
    }
    FlatMetrics metrics;
    std::string damage = CheckFinishedRun(run, &metrics);
    if (damage.empty()) {
      PointState& s = Known(i);
      s.row.metrics = std::move(metrics);
      s.row.status = s.row.metrics.status;
      Complete(s);
      ++skipped_;
      continue;
    }
    if (std::optional<InputError> e = ForeignInRunFolder(run, name, damage)) throw *e;
    to_redo.emplace_back(i, damage);
  }
  for (const auto& [i, damage] : to_redo) {
    const std::string name = Name(i);
    const fs::path run = runs / name;
    std::fprintf(stderr, "refshape sweep: run %s is not intact, it runs again: %s\n", name.c_str(),
                 damage.c_str());
    ++damaged_;
    fs::remove_all(run, ec);
    if (ec) throw std::runtime_error(run.string() + ": cannot be removed (" + ec.message() + ")");
  }
  OpenShardFile();  // at once: the file the shard names at its end exists even if it runs nothing
}

void Sweep::AssignShard(std::size_t shard, std::size_t shards, int submission) {
  // The submission's own list (written once by its --plan, never by a merge): the split of a
  // submission does not change whatever runs between its shards.
  const std::optional<Submission> sub = FindSubmission(dir_, submission);
  if (submission > 0 && !sub)
    throw InputError({(dir_ / kSubmissionsDir).string(), 0}, "argument '--submission'",
                     std::to_string(submission), "is not a submission of this folder",
                     LatestSubmissionText(dir_));
  if (sub) {
    const std::vector<std::size_t> all = ReadUnfinished(sub->file, n_);
    for (std::size_t k = shard; k < all.size(); k += shards) assigned_.push_back(all[k]);
    submission_ = sub->id;
  } else {
    for (std::size_t i = shard; i < n_; i += shards) assigned_.push_back(i);
  }
  count_ = assigned_.size();
  shard_label_ = std::to_string(shard) + "/" + std::to_string(shards);
  // One file per shard process: two attempts at the same shard (a requeue, a rerun, on this host or
  // another, in this PID namespace or another) never share one.
  shard_file_ = dir_ / "shards" /
                ("shard-" + std::to_string(shard) + "-of-" + std::to_string(shards) + "-" +
                 FolderLock::ProcessToken() + ".csv");
}

void Sweep::OpenShardFile() {
  fs::create_directories(dir_ / "shards");
  std::error_code ec;
  const bool fresh = !fs::exists(shard_file_, ec);  // (the name is the process's: a second shard run
                                                    // in one process, as in tests, appends)
  shard_out_.open(shard_file_, std::ios::binary | std::ios::app);
  if (fresh) shard_out_ << "index,status,started,ended\n";
  shard_out_.flush();
  if (!shard_out_) throw std::runtime_error(shard_file_.string() + ": cannot be written");
}

void Sweep::Recorded(std::size_t i) {
  if (role_ != Role::kShard) return WriteSummary();
  std::string line = std::to_string(i) + ",";
  AppendCsvCell(line, Known(i).row.status);
  const auto started = started_at_.find(i);
  line += "," + (started != started_at_.end() ? EpochText(started->second) : std::string()) + "," +
          EpochText(std::chrono::system_clock::now());
  shard_out_ << line << '\n';
  shard_out_.flush();  // a cancelled shard keeps the rows of what it finished
  if (!shard_out_) throw std::runtime_error(shard_file_.string() + ": cannot be written");
}

std::size_t Sweep::Unfinished() const {
  std::size_t complete = 0;
  for (const auto& [i, s] : known_)
    if (s.complete && !s.row.metrics.values.empty()) ++complete;
  return n_ - complete;
}

// The points without a result that verifies (pending or failed): what shards share out next.
void Sweep::WriteUnfinished() {
  WriteStreamed(dir_ / "unfinished.txt", [&](std::ostream& out) {
    std::string text;
    for (std::size_t i = 0; i < n_; ++i) {
      const auto it = known_.find(i);
      if (it != known_.end() && it->second.complete && !it->second.row.metrics.values.empty())
        continue;
      text += std::to_string(i);
      text += '\n';
      if (text.size() >= (1u << 16)) {
        out << text;
        text.clear();
      }
    }
    out << text;
  });
}

std::size_t Sweep::Plan() {
  Prepare();
  WriteStreamed(dir_ / "plan.csv", [&](std::ostream& out) {
    std::string text = "index,run";
    for (const std::string& k : axis_keys_) AppendCsvCell(text += ',', k);
    text += '\n';
    SweepPoint p;
    std::vector<std::string> cells;
    for (std::size_t i = 0; i < n_; ++i) {
      LocatePoint(spec_, i, &p);
      SummaryValuesInto(spec_, p, &cells);
      text += std::to_string(i);
      AppendCsvCell(text += ',', "runs/" + Name(i));
      for (const std::string& v : cells) AppendCsvCell(text += ',', v);  // case, axes, replicate
      text += '\n';
      if (text.size() >= (1u << 16)) {
        out << text;
        text.clear();
      }
    }
    out << text;
  });
  WriteUnfinished();
  const std::size_t left = Unfinished();
  // A new submission: this list, fixed, is what --shard I/N of it shares out, whatever a merge
  // writes into unfinished.txt meanwhile. Numbered after the latest (the plan holds the lock).
  const std::optional<Submission> last = FindSubmission(dir_, 0);
  submission_ = last ? last->id + 1 : 1;
  fs::create_directories(dir_ / kSubmissionsDir);
  const fs::path sub = dir_ / kSubmissionsDir / (std::to_string(submission_) + ".txt");
  WriteStreamed(sub, [&](std::ostream& out) {
    out << "# submission " << submission_ << ": the points without a result when it was planned; "
        << "--shard I/N --submission " << submission_ << " runs the entries k with k mod N = I\n";
    out << ReadText(dir_ / "unfinished.txt");
  });
  std::fprintf(stderr, "refshape sweep: %zu points, %zu with a result, %zu unfinished -> %s (submission %d)\n",
               n_, n_ - left, left, sub.c_str(), submission_);
  return left;
}

int Sweep::Merge() {
  Prepare();  // every folder verified, damaged ones and what killed runs left removed
  // A failure has no folder: its reason is in the row of the shard that ran it (the latest, by
  // modification time, when several attempts ran the point).
  std::vector<std::pair<fs::file_time_type, fs::path>> files;
  std::error_code ec;
  for (fs::directory_iterator it(dir_ / "shards", ec), end; !ec && it != end; it.increment(ec))
    if (it->path().extension() == ".csv") files.emplace_back(fs::last_write_time(it->path(), ec), it->path());
  std::sort(files.begin(), files.end());
  std::map<std::size_t, std::string> failures;
  // Every attempt at a point with its times: two attempts of different processes whose times overlap
  // computed the point at once (e.g. a requeued task beside its original on a host whose slurmd
  // died). Named below; the result is not affected: each attempt ran the same resolved scenario,
  // put its folder into place whole (renamed), and the one in place is verified like any other.
  struct Attempt {
    double started, ended;
    std::string shard_file;
  };
  std::map<std::size_t, std::vector<Attempt>> attempts;
  for (const auto& [time, file] : files) {
    std::ifstream in(file);
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
      const ShardRow row = ParseShardRow(line);
      const std::size_t i = row.index;
      if (i >= n_) continue;
      if (row.started > 0 && row.ended >= row.started)
        attempts[i].push_back({row.started, row.ended, file.filename().string()});
      if (IsComplete(i)) continue;
      if (row.status.rfind("failed", 0) == 0)
        failures[i] = row.status;
      else
        failures.erase(i);  // a later attempt wrote a result; its folder is gone or damaged now
    }
  }
  std::size_t concurrent = 0;
  for (auto& [i, list] : attempts) {
    std::sort(list.begin(), list.end(), [](const Attempt& a, const Attempt& b) { return a.started < b.started; });
    for (std::size_t k = 1; k < list.size(); ++k) {
      if (list[k].started >= list[k - 1].ended || list[k].shard_file == list[k - 1].shard_file) continue;
      if (++concurrent <= 20)
        std::fprintf(stderr,
                     "refshape sweep --merge: run %s was computed twice at once (shards/%s and "
                     "shards/%s: a requeued task beside its original?); the folder in place "
                     "verifies and is the result (both ran the same scenario)\n",
                     Name(i).c_str(), list[k - 1].shard_file.c_str(), list[k].shard_file.c_str());
      break;
    }
  }
  if (concurrent > 20)
    std::fprintf(stderr, "refshape sweep --merge: %zu runs in all were computed twice at once\n", concurrent);
  for (auto& [i, status] : failures) {
    PointState& s = Known(i);
    s.row.status = std::move(status);
    Complete(s);
  }
  WriteSummary();
  WriteUnfinished();
  std::size_t ok = 0, diverged = 0, failed = 0;
  std::vector<std::size_t> missing;
  for (std::size_t i = 0; i < n_ && missing.size() <= 20; ++i)
    if (!IsComplete(i)) missing.push_back(i);
  for (const auto& [i, s] : known_) {
    if (!s.complete) continue;
    if (s.row.status == "ok")
      ++ok;
    else if (s.row.status.rfind("diverged", 0) == 0)
      ++diverged;
    else
      ++failed;
  }
  const std::size_t pending = n_ - done_;
  std::fprintf(stderr, "refshape sweep --merge: %zu ok, %zu diverged, %zu failed, %zu not run -> %s\n",
               ok, diverged, failed, pending, (dir_ / "summary.csv").c_str());
  ReportKeptTemporaries("refshape sweep --merge");
  for (const auto& [i, s] : known_)
    if (s.complete && s.row.status.rfind("failed", 0) == 0)
      std::fprintf(stderr, "refshape sweep --merge: run %s %s\n", Name(i).c_str(), s.row.status.c_str());
  if (pending > 0) {
    std::string list;
    for (std::size_t k = 0; k < missing.size() && k < 20; ++k) list += (k ? ", " : "") + Name(missing[k]);
    std::fprintf(stderr, "refshape sweep --merge: not run: %s%s (all in %s)\n", list.c_str(),
                 pending > 20 ? ", ..." : "", (dir_ / "unfinished.txt").c_str());
  }
  return ok == n_ ? kSweepExitOk : kSweepExitRunsFailed;
}

// The host names the holder records give for temporaries' host tokens (io/temporary.h).
std::map<std::string, std::string> HostNamesByToken(const fs::path& dir) {
  std::map<std::string, std::string> names;
  for (const FolderLock::Record& r : FolderLock::RecordsIn(dir))
    names[io::HostToken(r.host, r.pid_namespace)] = r.host;
  return names;
}

void Sweep::ReportKeptTemporaries(const char* who) const {
  if (kept_.other_host == 0) return;
  const std::map<std::string, std::string> names = HostNamesByToken(dir_);
  std::string hosts;
  for (const auto& [token, count] : kept_.by_host_token) {
    const auto it = names.find(token);
    hosts += (hosts.empty() ? "" : ", ") + std::to_string(count) + " of host " +
             (it != names.end() ? it->second + " (" + token + ")" : token);
  }
  std::fprintf(stderr,
               "%s: kept %zu temporaries in %s made on other hosts (%s): they may still be "
               "written; if such a host is down, `refshape sweep SWEEP --out DIR --clean-host "
               "HOST` removes what it left\n",
               who, kept_.other_host, (dir_ / "runs").c_str(), hosts.c_str());
}

bool Sweep::TakenByAnother(std::size_t i) {
  const std::string name = Name(i);
  const fs::path runs = dir_ / "runs";
  std::error_code ec;
  FlatMetrics metrics;
  if (fs::exists(runs / name / "manifest.json", ec) && CheckFinishedRun(runs / name, &metrics).empty()) {
    PointState& s = Known(i);  // finished by another shard since this one started: its result
    s.row.metrics = std::move(metrics);
    s.row.status = s.row.metrics.status;
    Complete(s);
    ++skipped_;
    return true;
  }
  // Its run's temporaries, and claims (another shard running it). readdir and a prefix test, no
  // path objects: runs/ may hold 100 000 entries.
  const std::string prefix = "." + name + ".", claim = ".claim-" + name + ".";
  std::vector<std::string> candidates;
  if (DIR* d = ::opendir(runs.c_str())) {
    while (const dirent* e = ::readdir(d))
      if (std::strncmp(e->d_name, prefix.c_str(), prefix.size()) == 0 ||
          std::strncmp(e->d_name, claim.c_str(), claim.size()) == 0)
        candidates.emplace_back(e->d_name);
    ::closedir(d);
  }
  for (const std::string& entry : candidates) {
    const std::optional<io::ParsedTemporary> t = io::ParseTemporaryName(entry);
    if (!t) continue;
    const io::OwnerState owner = io::StateOf(t->owner);
    if (owner != io::OwnerState::kAlive && owner != io::OwnerState::kUnknown) continue;
    ++taken_;
    std::fprintf(stderr,
                 "%srefshape sweep: run %s is being computed by another process (%s: %s); not "
                 "started here (the merge names it if that process does not finish it)\n",
                 tty_ ? "\r\033[K" : "", name.c_str(),
                 owner == io::OwnerState::kAlive ? ("pid " + std::to_string(t->owner.pid)).c_str()
                                                 : "on another host",
                 entry.c_str());
    return true;
  }
  return false;
}

void Sweep::Launch(std::size_t i) {
  if (role_ == Role::kShard) {
    if (TakenByAnother(i)) return;
    // Claimed before anything of the point is written; released when its run has ended (Finish),
    // and by the stop handler on an interrupt. A SIGKILLed shard's claim is a dead process's
    // temporary: removed by the next sweep or merge on its host, or by --clean-host.
    const fs::path file = dir_ / "runs" / io::TemporaryName("claim-" + Name(i), "claim");
    io::ScopedTemporary claim(file);
    std::ofstream(file, std::ios::binary) << "point " << i << " of shard " << shard_label_ << "\n";
    claims_[i] = std::move(claim);
  }
  PointState& s = Known(i);
  const std::string name = Name(i);
  const fs::path run = dir_ / "runs" / name, point_file = dir_ / "points" / (name + ".yaml");
  // Resolved just before it runs: the axis values were each checked up front, so what fails here
  // is a combination (a cross-field constraint). It is this point's failure; the sweep goes on.
  try {
    const std::string resolved = ResolvePoint(spec_, PointAt(spec_, i));
    if (ReadText(point_file) != resolved) io::WriteFileAtomically(point_file, resolved);
  } catch (const InputError& e) {
    claims_.erase(i);
    Complete(s);
    s.row.status = std::string("failed: invalid point: ") + e.what();
    ++finished_now_;
    Recorded(i);
    Progress(i, 0.0);
    return;
  }
  const std::vector<std::string> argv = {exe_, "run", point_file.string(), "--out", run.string()};
  Running r;
  r.point = i;
  r.started = Clock::now();
  if (role_ == Role::kShard) started_at_[i] = std::chrono::system_clock::now();
  try {
    const fs::path log = dir_ / "runs" / (name + ".log");
    if (fork_) {
      // The model every point shares is loaded here once, before the first fork; a point whose
      // scenario cannot be loaded fails in its own child, with the message in its log.
      if (!preloaded_) {
        preloaded_ = true;
        try {
          sim::PreloadRobot(sim::LoadScenario(point_file).robot);
        } catch (const std::exception&) {
        }
      }
      r.child = std::make_unique<ChildProcess>([this, &argv] { return options_.run_point(argv); }, log);
    } else {
      r.child = std::make_unique<ChildProcess>(argv, log);
    }
  } catch (const std::exception& e) {
    claims_.erase(i);
    Complete(s);
    s.row.status = std::string("failed: ") + e.what();
    ++finished_now_;
    Recorded(i);
    Progress(i, 0.0);
    return;
  }
  running_.push_back(std::move(r));
}

void Sweep::Finish(Running& r, const ChildExit& exit) {
  claims_.erase(r.point);  // its run has ended: its folder, if any, is in place for others to see
  PointState& s = Known(r.point);
  const std::string name = Name(r.point);
  const fs::path run = dir_ / "runs" / name;
  const fs::path log = dir_ / "runs" / (name + ".log");
  const double seconds = Seconds(Clock::now() - r.started);
  std::error_code ec;
  // The run assembles its folder under a temporary name (io/temporary.h): remove a leftover of
  // the run that just ended (its owner is dead now), and one of the older .NNNN.partial-<pid> form.
  io::RemoveStaleTemporaries(dir_ / "runs", name);
  fs::remove_all(dir_ / "runs" / ("." + name + ".partial-" + std::to_string(r.child->pid())), ec);
  const bool folder = fs::exists(run / "manifest.json", ec);
  if (io::StopRequested() && !folder) {
    // Stopped by the sweep's interrupt before it wrote its folder: not a failure, redone on resume;
    // a log it left empty says nothing. (A failed run keeps its log, even empty: its row says why.)
    s.row.status = "pending";
    ++interrupted_;
    RemoveIfEmpty(log);
    return;
  }
  Complete(s);
  ++finished_now_;
  s.row.metrics = {};
  const std::string damage = folder ? run_folder::VerifyRunFolder(run) : std::string();
  if (folder && !damage.empty()) {
    s.row.status = "failed: its run folder is not intact: " + damage;  // redone on resume
  } else if (folder) {
    try {
      s.row.metrics = ReadFlatMetrics(run / "metrics.json");
      s.row.status = s.row.metrics.status;
      if (s.row.status.empty()) s.row.status = "failed: metrics.json has no status";
      // A folder that verifies is the run's complete result (manifest.json is written last): a
      // signal that came after it (the sweep's own SIGTERM on Ctrl-C or a timeout, while the run
      // was exiting) does not undo it, and resume keeps it too. Only a non-zero exit the run chose
      // itself, unasked, makes an "ok" folder a failure.
      const bool stopped_by_sweep = r.terminated.has_value();
      if (s.row.status == "ok" && !exit.signaled && exit.code != 0 && !stopped_by_sweep)
        s.row.status = "failed: " + exit.Describe() + " after writing its run folder";
      else if (exit.signaled && !stopped_by_sweep)
        std::fprintf(stderr,
                     "%srefshape sweep: run %s ended by %s after writing a complete run folder; "
                     "its result is kept\n",
                     tty_ ? "\r\033[K" : "", name.c_str(), exit.Describe().c_str());
    } catch (const std::exception& e) {
      s.row.status = std::string("failed: ") + e.what();
    }
  } else {
    char limit[32];
    std::snprintf(limit, sizeof limit, "%g", timeout_);
    std::string reason =
        r.timed_out ? std::string("timeout after ") + limit + " s" : exit.Describe();
    if (!exit.signaled && exit.code == 0) reason += " without writing its run folder";
    const std::string last = LastLine(log);
    s.row.status = "failed: " + reason + (last.empty() ? "" : ": " + last);
  }
  Recorded(r.point);
  Progress(r.point, seconds);
}

void Sweep::Terminate(bool kill_now) {
  for (Running& r : running_) {
    if (kill_now) {
      r.child->Signal(SIGKILL);
    } else if (!r.terminated) {
      r.child->Signal(SIGTERM);
      r.terminated = Clock::now();
    }
  }
}

// Streamed to a temporary file and renamed over summary.csv (and timing.csv): the table of every
// point is never held (a pending row is derived from its index).
void Sweep::WriteSummary() {
  std::vector<const SummaryRow*> with_results;
  std::vector<std::pair<std::size_t, const SummaryRow*>> timed;
  for (const auto& [i, s] : known_)
    if (!s.row.metrics.values.empty()) {
      with_results.push_back(&s.row);
      timed.emplace_back(i, &s.row);
    }
  WriteStreamed(dir_ / "summary.csv", [&](std::ostream& out) {
    WriteSummaryCsv(out, axis_keys_, n_, [&](std::size_t i) -> const SummaryRow& { return RowAt(i); },
                    with_results);
  });
  WriteStreamed(dir_ / "timing.csv", [&](std::ostream& out) { WriteTimingCsv(out, timed); });
  if (spec_.replicates > 1) WriteStats(with_results);
  // A folder that was planned for shards keeps its unfinished.txt true to summary.csv.
  std::error_code ec;
  if (role_ == Role::kLocal && fs::exists(dir_ / "unfinished.txt", ec)) WriteUnfinished();
}

const SummaryRow& Sweep::RowAt(std::size_t i) {
  const auto it = known_.find(i);
  if (it != known_.end()) return it->second.row;
  pending_row_.run = "runs/" + Name(i);
  pending_row_.status = "pending";
  LocatePoint(spec_, i, &pending_point_);  // no override strings: this runs for every pending point
  SummaryValuesInto(spec_, pending_point_, &pending_row_.axis_values);
  return pending_row_;
}

// With replicates: the statistics over each point's replicates (summary_stats.h), streamed to a
// temporary file and renamed into place, like summary.csv.
void Sweep::WriteStats(const std::vector<const SummaryRow*>& with_results) {
  io::AtomicFile file(dir_ / "summary_stats.csv");
  WriteSummaryStatsCsv(
      file.stream(), spec_, [&](std::size_t i) -> const SummaryRow& { return RowAt(i); },
      with_results);
  file.Commit();
}

std::size_t Sweep::CountNotOk() const {
  std::size_t n = 0;
  for (const auto& [i, s] : known_)
    if (s.complete && s.row.status != "ok") ++n;
  return n;
}

// `finished`: the point whose run just ended, or n_ for a redraw.
void Sweep::Progress(std::size_t finished, double run_seconds) {
  const std::size_t done = done_;
  const PointState* f = finished < n_ ? &Known(finished) : nullptr;
  const std::string fname = finished < n_ ? Name(finished) : std::string();
  const double elapsed = Seconds(Clock::now() - t0_);
  const std::size_t left = count_ - done;
  const double eta = finished_now_ > 0
                         ? elapsed / static_cast<double>(finished_now_) * static_cast<double>(left)
                         : -1.0;  // unknown until a run has finished
  char line[512];
  if (tty_) {
    // Redrawn when something changed, or once a second for the clock.
    const Clock::time_point now = Clock::now();
    const std::size_t state = done * 1000003u + running_.size();
    if (!f && state == drawn_state_ && now - drawn_at_ < std::chrono::seconds(1)) return;
    drawn_state_ = state;
    drawn_at_ = now;
    if (f && f->row.status != "ok")  // a failure keeps a line of its own
      std::fprintf(stderr, "\r\033[Ksweep: run %s %s\n", fname.c_str(), f->row.status.c_str());
    std::snprintf(
        line, sizeof line,
        "\rsweep: %zu/%zu done, %zu failed or diverged, %zu running, %s elapsed, ETA %s\033[K",
        done, count_, CountNotOk(), running_.size(), Clock2(elapsed).c_str(),
        left == 0 ? "0:00" : Clock2(eta).c_str());
    std::fputs(line, stderr);
  } else if (f) {
    // Not a terminal (a log file, a batch job's output): a line for each failed or diverged run, and
    // a progress line every tenth of the runs or every progress_seconds, whichever comes first.
    const bool not_ok = f->row.status != "ok";
    const std::size_t step = std::max<std::size_t>(1, count_ / 10);
    const Clock::time_point now = Clock::now();
    const bool due = done >= logged_done_ + step || left == 0 ||
                     Seconds(now - logged_at_) >= options_.progress_seconds;
    if (!not_ok && !due) return;
    if (due) {
      logged_done_ = done;
      logged_at_ = now;
    }
    std::snprintf(line, sizeof line,
                  "sweep: [%zu/%zu] run %s %s (%.1f s), %zu failed or diverged, ETA %s\n", done,
                  count_, fname.c_str(), f->row.status.c_str(), run_seconds, CountNotOk(),
                  left == 0 ? "0:00" : Clock2(eta).c_str());
    std::fputs(line, stderr);
  }
  std::fflush(stderr);
}

int Sweep::Run() {
  Prepare();
  if (role_ == Role::kLocal) ReportKeptTemporaries("refshape sweep");
  std::fprintf(stderr, "refshape sweep: %zu runs%s (%zu already complete%s), %d at a time -> %s\n",
               count_, role_ == Role::kShard ? (" of shard " + shard_label_).c_str() : "",
               skipped_,
               damaged_ > 0 ? (", " + std::to_string(damaged_) + " damaged, run again").c_str() : "",
               jobs_, dir_.c_str());
  std::size_t next = 0;
  bool interrupted = false;
  bool summary_written = false;  // first written once the first runs are started
  std::optional<Clock::time_point> kill_at;
  for (;;) {
    if (io::StopRequested() && !interrupted) {
      interrupted = true;
      if (tty_) std::fputs("\n", stderr);
      std::fprintf(stderr, "refshape sweep: %s received: stopping %zu running run(s)\n",
                   SignalName(io::LastStopSignal()).c_str(), running_.size());
      Terminate(false);
      kill_at = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                   std::chrono::duration<double>(options_.grace_period));
    }
    if (interrupted && (io::StopSignalCount() > 1 || Clock::now() >= *kill_at)) Terminate(true);

    while (!interrupted && static_cast<int>(running_.size()) < jobs_ && next < count_) {
      if (!IsComplete(PointOfSlot(next))) Launch(PointOfSlot(next));
      ++next;
    }
    if (!summary_written && role_ != Role::kShard) {
      WriteSummary();
      summary_written = true;
    }
    if (tty_) Progress(n_, 0.0);
    if (running_.empty() && (interrupted || next >= count_)) break;

    SleepPoll();
    for (std::size_t k = 0; k < running_.size();) {
      Running& r = running_[k];
      if (std::optional<ChildExit> e = r.child->Poll()) {
        Running ended = std::move(r);
        running_.erase(running_.begin() + static_cast<std::ptrdiff_t>(k));
        Finish(ended, *e);
        continue;
      }
      const Clock::time_point now = Clock::now();
      if (timeout_ > 0 && !r.terminated && Seconds(now - r.started) > timeout_) {
        r.timed_out = true;
        r.child->Signal(SIGTERM);
        r.terminated = now;
      } else if (r.terminated && Seconds(now - *r.terminated) > options_.grace_period) {
        r.child->Signal(SIGKILL);
      }
      ++k;
    }
  }
  if (interrupted && role_ != Role::kShard) {
    RemovePartials(dir_ / "runs");  // also any a run's own children left
  } else if (interrupted) {
    for (std::size_t i : assigned_)  // only its own: other shards may be writing theirs
      if (!IsComplete(i)) io::RemoveStaleTemporaries(dir_ / "runs", Name(i));
  }
  if (role_ != Role::kShard) WriteSummary();
  if (tty_) std::fputs("\n", stderr);

  std::size_t ok = 0, diverged = 0, failed = 0, pending = count_ - done_ - taken_;
  for (const auto& [i, s] : known_) {
    if (!s.complete)
      continue;
    else if (s.row.status == "ok")
      ++ok;
    else if (s.row.status.rfind("diverged", 0) == 0)
      ++diverged;
    else
      ++failed;
  }
  // Interrupted runs are among the pending ones (not run to the end; they run on resume).
  std::fprintf(stderr,
               "refshape sweep: %zu ok, %zu diverged, %zu failed, %zu not run%s%s, in %s -> %s\n",
               ok, diverged, failed, pending,
               interrupted_ > 0 ? (" (" + std::to_string(interrupted_) + " interrupted)").c_str() : "",
               taken_ > 0 ? (", " + std::to_string(taken_) + " left to the process computing them").c_str() : "",
               Clock2(Seconds(Clock::now() - t0_)).c_str(),
               (role_ == Role::kShard ? shard_file_ : dir_ / "summary.csv").c_str());
  if (interrupted) {
    std::fprintf(stderr, "refshape sweep: interrupted; run the same command again to resume\n");
    return kSweepExitInterrupted;
  }
  // A shard's task succeeds when every run it made has a result: a diverged run is one (rerunning
  // it would diverge again), a failed run is not.
  if (role_ == Role::kShard) return failed > 0 ? kSweepExitRunsFailed : kSweepExitOk;
  return diverged + failed > 0 ? kSweepExitRunsFailed : kSweepExitOk;
}

const char* RoleName(const SweepCommandOptions& o) {
  if (o.engine == "slurm") return "slurm submission";
  switch (o.action) {
    case SweepAction::kPlan: return "plan";
    case SweepAction::kMerge: return "merge";
    case SweepAction::kShard: return "shard";
    case SweepAction::kCleanHost: return "clean-host";
    case SweepAction::kRun: break;
  }
  return "sweep";
}

// Takes DIR's lock as the command needs it (sweep_command.h) and records this process as a holder
// (folder_lock.h). Throws InputError naming every holder that may be alive; waits for the runs of
// a killed sweep (every recorded holder provably dead, the lock still held). 0, or the exit code.
int TakeFolderLock(FolderLock& lock, const SweepCommandOptions& o, const fs::path& dir) {
  const bool shard = o.action == SweepAction::kShard;
  const std::string role = shard ? "shard " + o.shard : RoleName(o);
  // The holders that may be alive, by the records: the same list on every host (one of another
  // host, or of another PID namespace, cannot be checked and counts as alive). --clean-host HOST
  // does not count HOST's (the user says it is down).
  auto live_holders = [&]() {
    std::vector<FolderLock::Record> live;
    for (const FolderLock::Record& r : lock.Records()) {
      const FolderLock::Liveness state = FolderLock::StateOf(r);
      if (state == FolderLock::Liveness::kDead) continue;
      if (o.action == SweepAction::kCleanHost && r.host == o.clean_host) continue;
      live.push_back(r);
    }
    return live;
  };
  auto holders_text = [&](const std::vector<FolderLock::Record>& live) {
    std::string text;
    for (const FolderLock::Record& r : live)
      text += (text.empty() ? "" : ", ") + FolderLock::Describe(r) +
              (FolderLock::StateOf(r) == FolderLock::Liveness::kUnknown
                   ? std::string(" [another host: not checked from here]")
                   : std::string());
    return text;
  };
  if (shard) {
    // Shared: shards run beside each other, never beside a local sweep, a plan or a merge. A plan,
    // a merge or a --clean-host ends by itself in seconds (a user's merge while an array's tasks
    // start, say): the shard waits for it rather than lose its task. A local sweep may run for
    // hours: refused.
    bool told = false;
    int unrecorded = 0;  // polls that found the lock busy without a live record
    while (lock.TryLockShared() == FolderLock::Shared::kBusy) {
      std::vector<FolderLock::Record> live = live_holders();
      // A holder removes its record just before it lets go of the lock: a second's grace.
      if (live.empty() && ++unrecorded < 100) {
        SleepPoll();
        continue;
      }
      std::erase_if(live, [](const FolderLock::Record& r) { return r.role.rfind("shard", 0) == 0; });
      const bool brief = !live.empty() && std::all_of(live.begin(), live.end(), [](const FolderLock::Record& r) {
        return r.role == "merge" || r.role == "plan" || r.role == "clean-host" || r.role == "slurm submission";
      });
      std::string who = holders_text(live);
      if (who.empty()) {
        const FolderLock::HolderId h = lock.Holder();  // recorded by an older refshape
        who = "a sweep, plan or merge (pid " + std::to_string(h.pid) + (h.host.empty() ? "" : " on " + h.host) + ")";
      }
      if (!brief)
        throw InputError({dir.string(), 0}, "is in use by " + who +
                                                "; allowed: shards of this folder while no sweep, "
                                                "plan or merge runs on it");
      if (!told)
        std::fprintf(stderr, "refshape sweep: %s: in use by %s; waiting for it to end\n", dir.c_str(), who.c_str());
      told = true;
      if (io::StopRequested()) return kSweepExitInterrupted;
      SleepPoll();
    }
    lock.Register(role);
    return 0;
  }
  bool told = false;
  int unrecorded = 0;
  while (!lock.TryLock()) {
    // Held: by live holders (refused, all named), or, when every recorded holder is provably dead,
    // by the runs of a sweep that was killed: those are left to finish (their results are kept)
    // rather than compute their points twice.
    const std::vector<FolderLock::Record> live = live_holders();
    if (!live.empty())
      throw InputError({dir.string(), 0}, "is in use by " + holders_text(live) +
                                              "; allowed: wait for them to end, or another --out folder");
    if (FolderLock::RecordsIn(dir).empty() && ++unrecorded < 100) {
      SleepPoll();  // a holder removes its record just before it lets go of the lock
      continue;
    }
    if (FolderLock::RecordsIn(dir).empty()) {
      // No records: a lock of an older refshape, its holder in .sweep.lock.
      const FolderLock::HolderId h = lock.Holder();
      if (!h.host.empty() && h.host != FolderLock::HostName())
        throw InputError({dir.string(), 0}, "is in use by a sweep on host " + h.host + " (pid " +
                                                std::to_string(h.pid) +
                                                "); allowed: wait for it, or another --out folder");
      if (h.pid > 0 && ::kill(static_cast<pid_t>(h.pid), 0) == 0)
        throw InputError({dir.string(), 0}, "is in use by another sweep (pid " + std::to_string(h.pid) +
                                                "); allowed: wait for it, or another --out folder");
    }
    if (!told)
      std::fprintf(stderr,
                   "refshape sweep: %s: runs left by an earlier sweep whose process is gone are still "
                   "running; waiting for them to end\n",
                   dir.c_str());
    told = true;
    if (io::StopRequested()) return kSweepExitInterrupted;
    SleepPoll();
  }
  lock.RemoveDeadRecords();
  lock.Register(role);
  lock.WritePid();
  return 0;
}

// Temporaries in `folder` (not recursive) made by host `token`; removed. Returns how many.
std::size_t RemoveTemporariesOfHost(const fs::path& folder, const std::set<std::string>& tokens) {
  std::size_t n = 0;
  std::error_code ec;
  std::vector<fs::path> found;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec))
    if (const auto t = io::ParseTemporaryName(it->path().filename().string()); t && tokens.count(t->owner.host))
      found.push_back(it->path());
  for (const fs::path& p : found) n += fs::remove_all(p, ec) > 0 ? 1 : 0;
  return n;
}

// --clean-host HOST: what a host that is down left in the folder (its temporaries, which no other
// host can prove dead, and its holder records). The user vouches that none of its processes will
// write here again (e.g. `scontrol show node` says DOWN, or it was rebooted or removed).
int CleanHost(const fs::path& dir, const std::string& host) {
  std::set<std::string> tokens = {io::HostToken(host)};
  if (host.size() == 8 && host.find_first_not_of("0123456789abcdef") == std::string::npos)
    tokens.insert(host);  // a host token as the merge prints it
  std::size_t records = 0;
  for (const FolderLock::Record& r : FolderLock::RecordsIn(dir))
    if (r.host == host) tokens.insert(io::HostToken(r.host, r.pid_namespace));
  std::size_t temporaries = 0;
  for (const char* sub : {"", "runs", "points", "shards", "submissions", "slurm", ".sweep.holders"})
    temporaries += RemoveTemporariesOfHost(*sub ? dir / sub : dir, tokens);
  std::error_code ec;
  for (const FolderLock::Record& r : FolderLock::RecordsIn(dir))
    if (r.host == host && fs::remove(r.file, ec)) ++records;
  std::fprintf(stderr, "refshape sweep --clean-host %s: removed %zu temporaries and %zu holder records from %s\n",
               host.c_str(), temporaries, records, dir.c_str());
  return kSweepExitOk;
}

}  // namespace

std::string SweepFolderOwnership(const fs::path& dir) {
  std::error_code ec;
  const bool record = fs::exists(dir / "sweep.resolved.yaml", ec);
  if (!record && !fs::exists(dir / ".sweep.lock", ec))
    return "is not a sweep folder (no sweep.resolved.yaml)";
  if (record) {
    // refshape's record names its format near the top (after its header comment): refshape-sweep-2,
    // or refshape-sweep-1 from before the plan was streamed.
    std::ifstream in(dir / "sweep.resolved.yaml");
    bool ours = false;
    std::string line;
    for (int i = 0; i < 8 && !ours && std::getline(in, line); ++i)
      ours = line == std::string("format: ") + kFormat || line == std::string("format: ") + kOldFormat;
    if (!ours)
      return "is not a sweep folder (its sweep.resolved.yaml was not written by refshape)";
  }
  const std::string foreign = io::FirstForeignEntry(
      dir, {"sweep.resolved.yaml", ".sweep.lock", ".sweep.holders", "points", "runs", "summary.csv",
            "summary_stats.csv", "timing.csv", "plan.csv", "unfinished.txt", "submissions", "shards",
            "slurm"});
  if (!foreign.empty()) return "is not only a sweep folder: it " + foreign;
  return {};
}

io::OutputRequest SweepFolderOutput(std::vector<fs::path> inputs) {
  return {.type = io::OutputType::kFolder,
          .proof = SweepFolderOwnership,
          .inputs = std::move(inputs),
          .in_place = true,
          .allowed = "a new or empty folder, or an earlier sweep's folder"};
}

int RunSweepCommand(const SweepCommandOptions& o) {
  if (o.sweep_file.empty())
    throw InputError({"sweep", 0}, "argument 'SWEEP.yaml'", "", "is missing", "a sweep file");
  if (o.jobs < 0)
    throw InputError({"--jobs", 0}, "argument '--jobs'", std::to_string(o.jobs), "is out of range",
                     "a whole number >= 1 (0 = one per hardware thread)");
  CheckScaleOutOptions(o);
  if (o.runner != "fork" && o.runner != "exec")
    throw InputError({"--runner", 0}, "argument '--runner'", o.runner, "is not a runner",
                     "fork (a forked child per run, the default) or exec (a new process per run)");
  if (o.action == SweepAction::kShard) ParseShard(o.shard);  // before anything is written
  if (o.submission < 0 || (o.submission > 0 && o.action != SweepAction::kShard))
    throw InputError({"--submission", 0}, "argument '--submission'", std::to_string(o.submission),
                     o.submission < 0 ? "is out of range" : "needs --shard (it picks the list a shard shares out)",
                     "a submission number >= 1 (as --plan prints it) together with --shard I/N");
  if (o.action == SweepAction::kCleanHost &&
      (o.clean_host.empty() || o.clean_host == FolderLock::HostName() ||
       o.clean_host.find_first_of("/ \t\n") != std::string::npos))
    throw InputError({"--clean-host", 0}, "argument '--clean-host'", o.clean_host,
                     o.clean_host == FolderLock::HostName() && !o.clean_host.empty()
                         ? "is this host (whose leftovers every sweep, plan or merge removes once their process is gone)"
                         : "is not a host name",
                     "the name of another host that is down (as the merge names it)");
  if (!(o.progress_seconds > 0) || !std::isfinite(o.progress_seconds))
    throw InputError({"--progress-seconds", 0}, "argument '--progress-seconds'",
                     io::FormatNumber(o.progress_seconds), "is out of range", "a finite number > 0 (s)");
  if (!(o.grace_period >= 0.0) || !std::isfinite(o.grace_period))
    throw InputError({"sweep", 0}, "grace period", io::FormatNumber(o.grace_period),
                     "is out of range", "a finite number >= 0 (s)");
  const fs::path file = o.sweep_file;
  SweepSpec spec = LoadSweepSpec(file);
  CheckPointCount(spec, o.yes);
  // Independent of the number of points: the base, then each axis value once. A shard and a merge
  // load the base (with `set`) only: the plan checked every value, and a shard resolves each of its
  // points before running it anyway; checking 10,000 values in each of 50 tasks would cost more
  // than a task's runs.
  std::string base_digest;
  if (o.action == SweepAction::kShard || o.action == SweepAction::kMerge) {
    SweepPoint base;
    base.value_index.assign(spec.axes.size(), 0);
    base.overrides = spec.set;
    base_digest = DigestText(ResolvePoint(spec, base));
  } else {
    base_digest = DigestText(ValidateAxes(spec));
  }

  std::string exe = o.executable;
  if (exe.empty()) {
    std::error_code ec;
    exe = fs::read_symlink("/proc/self/exe", ec).string();
    if (ec) throw InputError({"sweep", 0}, "cannot find its own executable (" + ec.message() + ")");
  }
  if (::access(exe.c_str(), X_OK) != 0)
    throw InputError({exe, 0}, "is not an executable program; allowed: the refshape executable");

  const fs::path dir = o.out.empty() ? fs::path("sweeps") / file.stem() : fs::path(o.out);
  std::error_code ec;
  // Never scatter a sweep into a folder that holds something else (io/output_path.h).
  io::CheckOutput(dir, SweepFolderOutput({file}));
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw InputError({dir.string(), 0}, "cannot be created (" + ec.message() +
                                            "); allowed: a folder in a writable location");

  io::StopSignalGuard signals(io::SecondSignal::kCount);  // a second signal: SIGKILL the runs
  std::optional<FolderLock> lock(std::in_place, dir);
  if (const int rc = TakeFolderLock(*lock, o, dir); rc != 0) return rc;

  const fs::path record = dir / "sweep.resolved.yaml";
  const bool is_new = !fs::exists(record, ec);
  if (is_new || CheckSameSweep(record, spec, base_digest, dir)) {
    if (!is_new) CheckOldPointFiles(spec, dir);  // an old-format record of the same points
    // Shards may write it at the same time: the same bytes, each renamed into place whole.
    io::WriteFileAtomically(record, SweepResolvedYaml(spec, base_digest));
  }

  if (o.engine == "slurm") {
    if (!o.dry_run || !FindProgramOnPath("squeue").empty()) CheckNoActiveSlurmJobs(dir);
    Sweep plan(o, spec, dir, exe, Role::kPlan);
    const std::size_t unfinished = plan.Plan();
    if (unfinished == 0) {
      std::fprintf(stderr, "refshape sweep: every point has a result; nothing to submit\n");
      Sweep merge(o, std::move(spec), dir, exe, Role::kMerge);
      return merge.Merge();
    }
    lock.reset();  // released before sbatch starts (it would inherit it): the merge job takes it
    return SubmitSweepToSlurm(o, dir, fs::absolute(file).lexically_normal(), exe, unfinished,
                              plan.SubmissionId());
  }
  switch (o.action) {
    case SweepAction::kCleanHost:
      return CleanHost(dir, o.clean_host);
    case SweepAction::kPlan:
      Sweep(o, std::move(spec), dir, exe, Role::kPlan).Plan();
      return kSweepExitOk;
    case SweepAction::kMerge:
      return Sweep(o, std::move(spec), dir, exe, Role::kMerge).Merge();
    case SweepAction::kShard: {
      const auto [shard, shards] = ParseShard(o.shard);
      Sweep sweep(o, std::move(spec), dir, exe, Role::kShard);
      sweep.AssignShard(shard, shards, o.submission);
      return sweep.Run();
    }
    case SweepAction::kRun:
      break;
  }
  Sweep sweep(o, std::move(spec), dir, exe);
  return sweep.Run();
}

std::pair<std::size_t, std::size_t> ParseShard(const std::string& text) {
  const std::string allowed = "I/N with whole numbers 0 <= I < N (0-based), e.g. 0/4";
  const std::size_t slash = text.find('/');
  std::size_t i = 0, n = 0;
  const char* b = text.data();
  const char* e = b + text.size();
  bool good = slash != std::string::npos;
  if (good) {
    const auto r1 = std::from_chars(b, b + slash, i);
    const auto r2 = std::from_chars(b + slash + 1, e, n);
    good = r1.ec == std::errc() && r1.ptr == b + slash && r2.ec == std::errc() && r2.ptr == e &&
           slash > 0 && n > 0 && i < n;
  }
  if (!good)
    throw InputError({"--shard", 0}, "argument '--shard'", text, "is not a shard", allowed);
  return {i, n};
}

}  // namespace refshape::experiments
