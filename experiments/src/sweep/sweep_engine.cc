#include "refshape/experiments/sweep/sweep_engine.h"

#include <signal.h>
#include <unistd.h>
#include <dirent.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <thread>
#include <vector>

#include "refshape/experiments/sweep/child_process.h"
#include "refshape/experiments/sweep/folder_lock.h"
#include "refshape/experiments/sweep/run_summary.h"
#include "refshape/experiments/sweep/slurm_engine.h"
#include "refshape/experiments/sweep/sweep_launch.h"
#include "refshape/experiments/sweep/sweep_plan.h"
#include "refshape/experiments/sweep/sweep_resume.h"
#include "refshape/experiments/sweep/sweep_spec.h"
#include "refshape/experiments/sweep/sweep_summary.h"
#include "refshape/io/atomic_file.h"
#include "refshape/io/file_read.h"
#include "refshape/io/input_error.h"
#include "refshape/io/output_path.h"
#include "refshape/io/stop_signal.h"
#include "refshape/io/temporary.h"
#include "refshape/sim/robot_cache.h"
#include "refshape/sim/scenario.h"

namespace refshape::experiments {
namespace fs = std::filesystem;
using io::InputError;

namespace {

using Clock = std::chrono::steady_clock;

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

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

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

// What a SweepEngine does with its folder (see sweep_engine.h).
enum class Role { kLocal, kPlan, kShard, kMerge };

class SweepEngine {
 public:
  SweepEngine(const SweepOptions& o, SweepSpec spec, fs::path dir, std::string exe,
        Role role = Role::kLocal)
      : options_(o),
        role_(role),
        spec_(std::move(spec)),
        n_(CountPoints(spec_)),
        width_(RunNameWidth(n_)),
        dir_(std::move(dir)),
        exe_(std::move(exe)),
        tty_(::isatty(STDERR_FILENO) == 1) {
    axis_keys_ = SummaryKeys(spec_);  // case, axes, replicate
    timeout_ = options_.run_timeout >= 0 ? options_.run_timeout : spec_.run_timeout;
    jobs_ =
        options_.jobs > 0 ? options_.jobs : static_cast<int>(std::thread::hardware_concurrency());
    if (jobs_ < 1) jobs_ = 1;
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
  void Recorded(std::size_t point);  // a point got its result: summary (local) or shard row
  void OpenShardFile();
  // A shard, before running point i: another shard may have finished it since this one started,
  // or may be computing it now (a requeued task beside its original). True if it must not run.
  bool TakenByAnother(std::size_t i);
  bool HasResult(std::size_t i) const;  // complete with metrics (not failed)
  void WriteUnfinished();
  std::size_t PointOfSlot(std::size_t k) const { return role_ == Role::kShard ? assigned_[k] : k; }
  void Launch(std::size_t point);
  void FailedToStart(std::size_t point, const std::string& status);
  void Finish(Running& r, const ChildExit& exit);
  void Terminate(bool kill_now);
  // The steps of Run(): a stop request seen, the runs due started, the running ones polled (and
  // stopped over their limit), the last line.
  void OnStopRequest();
  void LaunchDue();
  void PollRunning();
  int ReportEnd();
  void WriteSummary();
  const SummaryRow& RowAt(std::size_t i);  // a point's row (a pending one derived from its index)
  void Progress(std::size_t finished, double run_seconds);
  std::string Name(std::size_t i) const { return RunName(i, width_); }
  PointState& Known(std::size_t i);  // the point's state, created as pending
  bool IsComplete(std::size_t i) const {
    const auto it = known_.find(i);
    return it != known_.end() && it->second.complete;
  }
  void Complete(PointState& s) {  // marks a point as having a result
    if (!s.complete) ++done_;
    s.complete = true;
  }
  void KeepResult(std::size_t i, FlatMetrics metrics);  // an earlier (or another's) run that verifies
  std::size_t CountNotOk() const;
  ResultCounts CountResults() const;

  SweepOptions options_;
  Role role_ = Role::kLocal;
  SweepSpec spec_;
  std::size_t n_ = 0;      // points
  int width_ = 4;          // digits of a run's name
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
  fs::path dir_;
  std::string exe_;
  // The fork runner (SweepOptions::runner): children forked from this process.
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
  // Run()'s state: the next slot to launch, whether a stop request was seen and when its runs are
  // killed.
  std::size_t next_ = 0;
  bool interrupted_now_ = false;
  Clock::time_point kill_at_{};
  Clock::time_point t0_ = Clock::now();
  std::size_t drawn_state_ = static_cast<std::size_t>(-1);
  Clock::time_point drawn_at_{};
  std::size_t logged_done_ = 0;  // non-terminal progress: done_ at the last line
  Clock::time_point logged_at_ = Clock::now();
};

PointState& SweepEngine::Known(std::size_t i) {
  auto [it, added] = known_.try_emplace(i);
  if (added) {
    SummaryRow& row = it->second.row;
    row.run = "runs/" + Name(i);
    row.status = "pending";
    row.axis_values = SummaryValues(spec_, PointAt(spec_, i));
  }
  return it->second;
}

void SweepEngine::KeepResult(std::size_t i, FlatMetrics metrics) {
  PointState& s = Known(i);
  s.row.metrics = std::move(metrics);
  s.row.status = s.row.metrics.status;
  Complete(s);
  ++skipped_;
}

// The folder as earlier sweeps left it (sweep_resume.h): the whole of DIR/runs, or a shard's own
// points only.
void SweepEngine::Prepare() {
  ResumedRuns resumed = ResumeRuns(dir_, n_, width_, role_ == Role::kShard ? &assigned_ : nullptr);
  for (auto& [i, metrics] : resumed.complete) KeepResult(i, std::move(metrics));
  damaged_ += resumed.damaged;
  kept_ = std::move(resumed.kept);
  if (role_ == Role::kShard) OpenShardFile();  // at once: the file the shard names at its end exists even if it runs nothing
}

void SweepEngine::AssignShard(std::size_t shard, std::size_t shards, int submission) {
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

void SweepEngine::OpenShardFile() {
  fs::create_directories(dir_ / "shards");
  std::error_code ec;
  const bool fresh = !fs::exists(shard_file_, ec);  // (the name is the process's: a second shard run
                                                    // in one process, as in tests, appends)
  shard_out_.open(shard_file_, std::ios::binary | std::ios::app);
  if (fresh) shard_out_ << "index,status,started,ended\n";
  shard_out_.flush();
  if (!shard_out_) throw std::runtime_error(shard_file_.string() + ": cannot be written");
}

void SweepEngine::Recorded(std::size_t i) {
  if (role_ != Role::kShard) return WriteSummary();
  const auto started = started_at_.find(i);
  shard_out_ << ShardRowLine(i, Known(i).row.status, started != started_at_.end() ? &started->second : nullptr,
                             std::chrono::system_clock::now())
             << '\n';
  shard_out_.flush();  // a cancelled shard keeps the rows of what it finished
  if (!shard_out_) throw std::runtime_error(shard_file_.string() + ": cannot be written");
}

bool SweepEngine::HasResult(std::size_t i) const {
  const auto it = known_.find(i);
  return it != known_.end() && it->second.complete && !it->second.row.metrics.values.empty();
}

std::size_t SweepEngine::Unfinished() const {
  std::size_t complete = 0;
  for (const auto& [i, s] : known_)
    if (s.complete && !s.row.metrics.values.empty()) ++complete;
  return n_ - complete;
}

// The points without a result that verifies (pending or failed): what shards share out next.
void SweepEngine::WriteUnfinished() {
  WriteUnfinishedList(dir_ / "unfinished.txt", n_, [this](std::size_t i) { return HasResult(i); });
}

std::size_t SweepEngine::Plan() {
  Prepare();
  WritePlanCsv(dir_ / "plan.csv", spec_, width_);
  WriteUnfinished();
  const std::size_t left = Unfinished();
  const Submission sub = WriteNewSubmission(dir_);
  submission_ = sub.id;
  std::fprintf(stderr, "refshape sweep: %zu points, %zu with a result, %zu unfinished -> %s (submission %d)\n",
               n_, n_ - left, left, sub.file.c_str(), submission_);
  return left;
}

ResultCounts SweepEngine::CountResults() const {
  ResultCounts c;
  for (const auto& [i, s] : known_)
    if (s.complete) c.Add(s.row.status);
  return c;
}

int SweepEngine::Merge() {
  Prepare();  // every folder verified, damaged ones and what killed runs left removed
  std::map<std::size_t, std::string> failures = ReadShardFailures(
      dir_, n_, [this](std::size_t i) { return IsComplete(i); }, [this](std::size_t i) { return Name(i); });
  for (auto& [i, status] : failures) {
    PointState& s = Known(i);
    s.row.status = std::move(status);
    Complete(s);
  }
  WriteSummary();
  WriteUnfinished();
  std::vector<std::size_t> missing;
  for (std::size_t i = 0; i < n_ && missing.size() <= 20; ++i)
    if (!IsComplete(i)) missing.push_back(i);
  const auto [ok, diverged, failed] = CountResults();
  const std::size_t pending = n_ - done_;
  std::fprintf(stderr, "refshape sweep --merge: %zu ok, %zu diverged, %zu failed, %zu not run -> %s\n",
               ok, diverged, failed, pending, (dir_ / "summary.csv").c_str());
  ReportKeptTemporaries(dir_, kept_, "refshape sweep --merge");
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

bool SweepEngine::TakenByAnother(std::size_t i) {
  const std::string name = Name(i);
  const fs::path runs = dir_ / "runs";
  std::error_code ec;
  FlatMetrics metrics;
  if (fs::exists(runs / name / "manifest.json", ec) && CheckFinishedRun(runs / name, &metrics).empty()) {
    KeepResult(i, std::move(metrics));  // finished by another shard since this one started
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

void SweepEngine::Launch(std::size_t i) {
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
  const std::string name = Name(i);
  const fs::path run = dir_ / "runs" / name, point_file = dir_ / "points" / (name + ".yaml");
  // Resolved just before it runs: the axis values were each checked up front, so what fails here
  // is a combination (a cross-field constraint). It is this point's failure; the sweep goes on.
  try {
    const std::string resolved = ResolvePoint(spec_, PointAt(spec_, i));
    if (ReadWholeFile(point_file) != resolved) io::WriteFileAtomically(point_file, resolved);
  } catch (const InputError& e) {
    claims_.erase(i);
    FailedToStart(i, std::string("failed: invalid point: ") + e.what());
    return;
  }
  PointRun point{point_file, run, {exe_, "run", point_file.string(), "--out", run.string()}};
  Running r;
  r.point = i;
  r.started = Clock::now();
  if (role_ == Role::kShard) started_at_[i] = std::chrono::system_clock::now();
  try {
    const fs::path log = dir_ / "runs" / (name + ".log");
    if (fork_ && !preloaded_) {
      // The model every point shares is loaded here once, before the first fork; a point whose
      // scenario cannot be loaded fails in its own child, with the message in its log.
      preloaded_ = true;
      try {
        sim::PreloadRobot(sim::LoadScenario(point_file).robot);
      } catch (const std::exception&) {
      }
    }
    r.child = StartPointRun(point, log, fork_ ? &options_.run_point : nullptr);
  } catch (const std::exception& e) {
    claims_.erase(i);
    FailedToStart(i, std::string("failed: ") + e.what());
    return;
  }
  running_.push_back(std::move(r));
}

// A point that never got a process (an invalid combination, a failed fork): its result is its
// failure; the sweep goes on.
void SweepEngine::FailedToStart(std::size_t i, const std::string& status) {
  PointState& s = Known(i);
  Complete(s);
  s.row.status = status;
  ++finished_now_;
  Recorded(i);
  Progress(i, 0.0);
}

void SweepEngine::Finish(Running& r, const ChildExit& exit) {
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
  EndedRun ended = ClassifyEndedRun(
      run, folder, log, {exit, r.timed_out, r.terminated.has_value(), timeout_}, name, tty_);
  s.row.status = std::move(ended.status);
  s.row.metrics = std::move(ended.metrics);
  Recorded(r.point);
  Progress(r.point, seconds);
}

void SweepEngine::Terminate(bool kill_now) {
  for (Running& r : running_) {
    if (kill_now) {
      r.child->Signal(SIGKILL);
    } else if (!r.terminated) {
      r.child->Signal(SIGTERM);
      r.terminated = Clock::now();
    }
  }
}

// summary.csv and timing.csv (and summary_stats.csv with replicates: sweep_summary.h): the table
// of every point is never held (a pending row is derived from its index).
void SweepEngine::WriteSummary() {
  std::vector<std::pair<std::size_t, const SummaryRow*>> with_results;
  for (const auto& [i, s] : known_)
    if (!s.row.metrics.values.empty()) with_results.emplace_back(i, &s.row);
  WriteSweepTables(dir_, spec_, axis_keys_, [&](std::size_t i) -> const SummaryRow& { return RowAt(i); },
                   with_results);
  // A folder that was planned for shards keeps its unfinished.txt true to summary.csv.
  std::error_code ec;
  if (role_ == Role::kLocal && fs::exists(dir_ / "unfinished.txt", ec)) WriteUnfinished();
}

const SummaryRow& SweepEngine::RowAt(std::size_t i) {
  const auto it = known_.find(i);
  if (it != known_.end()) return it->second.row;
  pending_row_.run = "runs/" + Name(i);
  pending_row_.status = "pending";
  LocatePoint(spec_, i, &pending_point_);  // no override strings: this runs for every pending point
  SummaryValuesInto(spec_, pending_point_, &pending_row_.axis_values);
  return pending_row_;
}

std::size_t SweepEngine::CountNotOk() const {
  std::size_t n = 0;
  for (const auto& [i, s] : known_)
    if (s.complete && s.row.status != "ok") ++n;
  return n;
}

// `finished`: the point whose run just ended, or n_ for a redraw.
void SweepEngine::Progress(std::size_t finished, double run_seconds) {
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

void SweepEngine::OnStopRequest() {
  interrupted_now_ = true;
  if (tty_) std::fputs("\n", stderr);
  std::fprintf(stderr, "refshape sweep: %s received: stopping %zu running run(s)\n",
               SignalName(io::LastStopSignal()).c_str(), running_.size());
  Terminate(false);
  kill_at_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                std::chrono::duration<double>(options_.grace_period));
}

void SweepEngine::LaunchDue() {
  while (!interrupted_now_ && static_cast<int>(running_.size()) < jobs_ && next_ < count_) {
    if (!IsComplete(PointOfSlot(next_))) Launch(PointOfSlot(next_));
    ++next_;
  }
}

void SweepEngine::PollRunning() {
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

int SweepEngine::Run() {
  Prepare();
  if (role_ == Role::kLocal) ReportKeptTemporaries(dir_, kept_, "refshape sweep");
  std::fprintf(stderr, "refshape sweep: %zu runs%s (%zu already complete%s), %d at a time -> %s\n",
               count_, role_ == Role::kShard ? (" of shard " + shard_label_).c_str() : "",
               skipped_,
               damaged_ > 0 ? (", " + std::to_string(damaged_) + " damaged, run again").c_str() : "",
               jobs_, dir_.c_str());
  bool summary_written = false;  // first written once the first runs are started
  for (;;) {
    if (io::StopRequested() && !interrupted_now_) OnStopRequest();
    if (interrupted_now_ && (io::StopSignalCount() > 1 || Clock::now() >= kill_at_)) Terminate(true);
    LaunchDue();
    if (!summary_written && role_ != Role::kShard) {
      WriteSummary();
      summary_written = true;
    }
    if (tty_) Progress(n_, 0.0);
    if (running_.empty() && (interrupted_now_ || next_ >= count_)) break;
    SleepPoll();
    PollRunning();
  }
  if (interrupted_now_ && role_ != Role::kShard) {
    RemovePartials(dir_ / "runs");  // also any a run's own children left
  } else if (interrupted_now_) {
    for (std::size_t i : assigned_)  // only its own: other shards may be writing theirs
      if (!IsComplete(i)) io::RemoveStaleTemporaries(dir_ / "runs", Name(i));
  }
  if (role_ != Role::kShard) WriteSummary();
  if (tty_) std::fputs("\n", stderr);
  return ReportEnd();
}

int SweepEngine::ReportEnd() {
  const auto [ok, diverged, failed] = CountResults();
  const std::size_t pending = count_ - done_ - taken_;
  // Interrupted runs are among the pending ones (not run to the end; they run on resume).
  std::fprintf(stderr,
               "refshape sweep: %zu ok, %zu diverged, %zu failed, %zu not run%s%s, in %s -> %s\n",
               ok, diverged, failed, pending,
               interrupted_ > 0 ? (" (" + std::to_string(interrupted_) + " interrupted)").c_str() : "",
               taken_ > 0 ? (", " + std::to_string(taken_) + " left to the process computing them").c_str() : "",
               Clock2(Seconds(Clock::now() - t0_)).c_str(),
               (role_ == Role::kShard ? shard_file_ : dir_ / "summary.csv").c_str());
  if (interrupted_now_) {
    std::fprintf(stderr, "refshape sweep: interrupted; run the same command again to resume\n");
    return kSweepExitInterrupted;
  }
  // A shard's task succeeds when every run it made has a result: a diverged run is one (rerunning
  // it would diverge again), a failed run is not.
  if (role_ == Role::kShard) return failed > 0 ? kSweepExitRunsFailed : kSweepExitOk;
  return diverged + failed > 0 ? kSweepExitRunsFailed : kSweepExitOk;
}

const char* RoleName(const SweepOptions& o) {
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

// The holders of DIR's lock that may be alive, by the records: the same list on every host (one of
// another host, or of another PID namespace, cannot be checked and counts as alive). --clean-host
// HOST does not count HOST's (the user says it is down).
std::vector<FolderLock::Record> LiveHolders(const FolderLock& lock, const SweepOptions& o) {
  std::vector<FolderLock::Record> live;
  for (const FolderLock::Record& r : lock.Records()) {
    const FolderLock::Liveness state = FolderLock::StateOf(r);
    if (state == FolderLock::Liveness::kDead) continue;
    if (o.action == SweepAction::kCleanHost && r.host == o.clean_host) continue;
    live.push_back(r);
  }
  return live;
}

std::string HoldersText(const std::vector<FolderLock::Record>& live) {
  std::string text;
  for (const FolderLock::Record& r : live)
    text += (text.empty() ? "" : ", ") + FolderLock::Describe(r) +
            (FolderLock::StateOf(r) == FolderLock::Liveness::kUnknown
                 ? std::string(" [another host: not checked from here]")
                 : std::string());
  return text;
}

// A shard's lock is shared: shards run beside each other, never beside a local sweep, a plan or a
// merge. A plan, a merge or a --clean-host ends by itself in seconds (a user's merge while an
// array's tasks start, say): the shard waits for it rather than lose its task. A local sweep may
// run for hours: refused.
int TakeSharedFolderLock(FolderLock& lock, const SweepOptions& o, const fs::path& dir) {
  bool told = false;
  int unrecorded = 0;  // polls that found the lock busy without a live record
  while (lock.TryLockShared() == FolderLock::Shared::kBusy) {
    std::vector<FolderLock::Record> live = LiveHolders(lock, o);
    // A holder removes its record just before it lets go of the lock: a second's grace.
    if (live.empty() && ++unrecorded < 100) {
      SleepPoll();
      continue;
    }
    std::erase_if(live, [](const FolderLock::Record& r) { return r.role.rfind("shard", 0) == 0; });
    const bool brief = !live.empty() && std::all_of(live.begin(), live.end(), [](const FolderLock::Record& r) {
      return r.role == "merge" || r.role == "plan" || r.role == "clean-host" || r.role == "slurm submission";
    });
    std::string who = HoldersText(live);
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
  lock.Register("shard " + o.shard);
  return 0;
}

// Held: by live holders (refused, all named), or, when every recorded holder is provably dead, by
// the runs of a sweep that was killed: those are left to finish (their results are kept) rather
// than compute their points twice.
int TakeExclusiveFolderLock(FolderLock& lock, const SweepOptions& o, const fs::path& dir) {
  bool told = false;
  int unrecorded = 0;
  while (!lock.TryLock()) {
    const std::vector<FolderLock::Record> live = LiveHolders(lock, o);
    if (!live.empty())
      throw InputError({dir.string(), 0}, "is in use by " + HoldersText(live) +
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
  lock.Register(RoleName(o));
  lock.WritePid();
  return 0;
}

// Takes DIR's lock as the command needs it (sweep_engine.h) and records this process as a holder
// (folder_lock.h). Throws InputError naming every holder that may be alive; waits for the runs of
// a killed sweep (every recorded holder provably dead, the lock still held). 0, or the exit code.
int TakeFolderLock(FolderLock& lock, const SweepOptions& o, const fs::path& dir) {
  return o.action == SweepAction::kShard ? TakeSharedFolderLock(lock, o, dir)
                                         : TakeExclusiveFolderLock(lock, o, dir);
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

// The program that runs a point as a process of its own: --executable, or this program.
std::string PointExecutable(const SweepOptions& o) {
  std::string exe = o.executable;
  if (exe.empty()) {
    std::error_code ec;
    exe = fs::read_symlink("/proc/self/exe", ec).string();
    if (ec) throw InputError({"sweep", 0}, "cannot find its own executable (" + ec.message() + ")");
  }
  if (::access(exe.c_str(), X_OK) != 0)
    throw InputError({exe, 0}, "is not an executable program; allowed: the refshape executable");
  return exe;
}

// The sweep's folder, created if new; refused if it holds something else (io/output_path.h).
fs::path OpenSweepFolder(const SweepOptions& o, const fs::path& file) {
  const fs::path dir = o.out.empty() ? fs::path("sweeps") / file.stem() : fs::path(o.out);
  std::error_code ec;
  // Never scatter a sweep into a folder that holds something else (io/output_path.h).
  io::CheckOutput(dir, SweepFolderOutput({file}));
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw InputError({dir.string(), 0}, "cannot be created (" + ec.message() +
                                            "); allowed: a folder in a writable location");
  return dir;
}

// What the command does with the folder once it holds its lock and its plan is in place.
int RunSweepAction(const SweepOptions& o, SweepSpec spec, const fs::path& dir, const std::string& exe,
                   const fs::path& file, std::optional<FolderLock>& lock) {
  if (o.engine == "slurm") {
    if (!o.dry_run || !FindProgramOnPath("squeue").empty()) CheckNoActiveSlurmJobs(dir);
    SweepEngine plan(o, spec, dir, exe, Role::kPlan);
    const std::size_t unfinished = plan.Plan();
    if (unfinished == 0) {
      std::fprintf(stderr, "refshape sweep: every point has a result; nothing to submit\n");
      SweepEngine merge(o, std::move(spec), dir, exe, Role::kMerge);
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
      SweepEngine(o, std::move(spec), dir, exe, Role::kPlan).Plan();
      return kSweepExitOk;
    case SweepAction::kMerge:
      return SweepEngine(o, std::move(spec), dir, exe, Role::kMerge).Merge();
    case SweepAction::kShard: {
      const auto [shard, shards] = ParseShard(o.shard);
      SweepEngine sweep(o, std::move(spec), dir, exe, Role::kShard);
      sweep.AssignShard(shard, shards, o.submission);
      return sweep.Run();
    }
    case SweepAction::kRun:
      break;
  }
  SweepEngine sweep(o, std::move(spec), dir, exe);
  return sweep.Run();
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
    std::istringstream in(io::ReadFileHead(dir / "sweep.resolved.yaml", 4096));
    bool ours = false;
    std::string line;
    for (int i = 0; i < 8 && !ours && std::getline(in, line); ++i)
      ours = line == std::string("format: ") + kSweepFormat || line == std::string("format: ") + kSweepOldFormat;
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

int RunSweep(const SweepOptions& o) {
  CheckSweepOptionValues(o);
  const fs::path file = o.sweep_file;
  SweepSpec spec = LoadSweepSpec(file);
  CheckPointCount(spec, o.yes);
  // Independent of the number of points: the base, then each axis value once. A shard and a merge
  // load the base (with `set`) only: the plan checked every value, and a shard resolves each of its
  // points before running it anyway; checking 10,000 values in each of 50 tasks would cost more
  // than a task's runs.
  const std::string base_digest =
      BaseDigest(spec, o.action != SweepAction::kShard && o.action != SweepAction::kMerge);
  const std::string exe = PointExecutable(o);
  const fs::path dir = OpenSweepFolder(o, file);
  io::StopSignalGuard signals(io::SecondSignal::kCount);  // a second signal: SIGKILL the runs
  std::optional<FolderLock> lock(std::in_place, dir);
  if (const int rc = TakeFolderLock(*lock, o, dir); rc != 0) return rc;
  WritePlanRecord(dir, spec, base_digest);
  return RunSweepAction(o, std::move(spec), dir, exe, file, lock);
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