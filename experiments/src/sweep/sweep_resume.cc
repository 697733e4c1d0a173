#include "refshape/experiments/sweep/sweep_resume.h"

#include <algorithm>
#include <cstdio>
#include <set>
#include <stdexcept>

#include "refshape/experiments/sweep/folder_lock.h"
#include "refshape/experiments/sweep/sweep_plan.h"
#include "refshape/io/temporary.h"
#include "refshape/run_folder/manifest.h"
#include "refshape/run_folder/writer.h"

namespace refshape::experiments {
namespace fs = std::filesystem;
using io::InputError;

namespace {

// The host names the holder records give for temporaries' host tokens (io/temporary.h).
std::map<std::string, std::string> HostNamesByToken(const fs::path& dir) {
  std::map<std::string, std::string> names;
  for (const FolderLock::Record& r : FolderLock::RecordsIn(dir))
    names[io::HostToken(r.host, r.pid_namespace)] = r.host;
  return names;
}

// The point a name of DIR/runs stands for ("0042" of 100 points), if any.
std::optional<std::size_t> PointOfRunName(const std::string& name, std::size_t points, int width) {
  if (name.size() != static_cast<std::size_t>(width)) return std::nullopt;
  std::size_t i = 0;
  for (char c : name) {
    if (c < '0' || c > '9') return std::nullopt;
    i = i * 10 + static_cast<std::size_t>(c - '0');
  }
  if (i >= points) return std::nullopt;
  return i;
}

}  // namespace

void RemoveIfEmpty(const fs::path& file) {
  std::error_code ec;
  if (fs::is_regular_file(file, ec) && fs::file_size(file, ec) == 0 && !ec) fs::remove(file, ec);
}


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

ResumedRuns ResumeRuns(const fs::path& dir, std::size_t points, int width,
                       const std::vector<std::size_t>* own) {
  const fs::path runs = dir / "runs";
  fs::create_directories(runs);
  fs::create_directories(dir / "points");
  ResumedRuns out;
  std::error_code ec;
  std::vector<std::size_t> found, logs;
  if (!own) {
    out.kept = RemovePartials(runs);
    for (fs::directory_iterator it(runs, ec), end; !ec && it != end; it.increment(ec)) {
      const fs::path f = it->path();
      if (f.extension() == ".log") {
        if (auto i = PointOfRunName(f.stem().string(), points, width)) logs.push_back(*i);
      } else if (auto i = PointOfRunName(f.filename().string(), points, width)) {
        found.push_back(*i);
      }
    }
    std::sort(found.begin(), found.end());
  } else {
    for (std::size_t i : *own) {
      const std::string name = RunName(i, width);
      // A dead process's leftovers go; a point a live process (or another host) is writing is left
      // to it when its turn comes (the shard's check before each run).
      io::RemoveStaleTemporaries(runs, name);
      if (fs::exists(fs::symlink_status(runs / name, ec)))
        found.push_back(i);
      else
        RemoveIfEmpty(runs / (name + ".log"));
    }
  }
  // An earlier run counts only if its folder verifies against its manifest (every file's size
  // and CRC-32) and its metrics read; anything else is reported, removed and run again, but only if
  // refshape wrote everything in it: every folder is checked before any is removed.
  std::vector<std::pair<std::size_t, std::string>> to_redo;  // point, damage ("" without manifest)
  for (std::size_t i : found) {
    const std::string name = RunName(i, width);
    const fs::path run = runs / name;
    const bool done = own || (fs::is_directory(fs::symlink_status(run, ec)) && fs::exists(run / "manifest.json", ec));
    std::string damage;
    FlatMetrics metrics;
    if (done) damage = CheckFinishedRun(run, &metrics);
    if (done && damage.empty()) {
      out.complete.emplace_back(i, std::move(metrics));
      continue;
    }
    if (!done) damage = (run / "manifest.json").string() + ": does not exist";
    if (std::optional<InputError> e = ForeignInRunFolder(run, name, damage)) throw *e;
    to_redo.emplace_back(i, done ? damage : std::string());
  }
  for (const auto& [i, damage] : to_redo) {
    const std::string name = RunName(i, width);
    const fs::path run = runs / name;
    if (!damage.empty()) {
      std::fprintf(stderr, "refshape sweep: run %s is not intact, it runs again: %s\n",
                   name.c_str(), damage.c_str());
      ++out.damaged;
    }
    fs::remove_all(run, ec);  // not a complete run: redo it
    if (ec) throw std::runtime_error(run.string() + ": cannot be removed (" + ec.message() + ")");
  }
  std::set<std::size_t> complete;
  for (const auto& [i, metrics] : out.complete) complete.insert(i);
  for (std::size_t i : logs)
    if (!complete.count(i)) RemoveIfEmpty(runs / (RunName(i, width) + ".log"));  // of a run stopped early
  return out;
}

void ReportKeptTemporaries(const fs::path& dir, const KeptTemporaries& kept, const char* who) {
  if (kept.other_host == 0) return;
  const std::map<std::string, std::string> names = HostNamesByToken(dir);
  std::string hosts;
  for (const auto& [token, count] : kept.by_host_token) {
    const auto it = names.find(token);
    hosts += (hosts.empty() ? "" : ", ") + std::to_string(count) + " of host " +
             (it != names.end() ? it->second + " (" + token + ")" : token);
  }
  std::fprintf(stderr,
               "%s: kept %zu temporaries in %s made on other hosts (%s): they may still be "
               "written; if such a host is down, `refshape sweep SWEEP --out DIR --clean-host "
               "HOST` removes what it left\n",
               who, kept.other_host, (dir / "runs").c_str(), hosts.c_str());
}

}  // namespace refshape::experiments
