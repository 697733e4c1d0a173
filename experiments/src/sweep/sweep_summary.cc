#include "refshape/experiments/sweep/sweep_summary.h"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "refshape/experiments/sweep/summary_stats.h"
#include "refshape/io/atomic_file.h"
#include "refshape/io/file_read.h"

namespace refshape::experiments {
namespace fs = std::filesystem;

namespace {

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

}  // namespace

void WriteSweepTables(const fs::path& dir, const SweepSpec& spec, const std::vector<std::string>& axis_keys,
                      const std::function<const SummaryRow&(std::size_t)>& row_at,
                      const std::vector<std::pair<std::size_t, const SummaryRow*>>& with_results) {
  std::vector<const SummaryRow*> rows;
  rows.reserve(with_results.size());
  for (const auto& [i, row] : with_results) rows.push_back(row);
  const std::size_t n = CountPoints(spec);
  io::AtomicFile summary(dir / "summary.csv");
  WriteSummaryCsv(summary.stream(), axis_keys, n, row_at, rows);
  summary.Commit();
  io::AtomicFile timing(dir / "timing.csv");
  WriteTimingCsv(timing.stream(), with_results);
  timing.Commit();
  if (spec.replicates > 1) {
    io::AtomicFile stats(dir / "summary_stats.csv");
    WriteSummaryStatsCsv(stats.stream(), spec, row_at, rows);
    stats.Commit();
  }
}

std::string ShardRowLine(std::size_t i, const std::string& status,
                         const std::chrono::system_clock::time_point* started,
                         std::chrono::system_clock::time_point ended) {
  std::string line = std::to_string(i) + ",";
  AppendCsvCell(line, status);
  line += "," + (started ? EpochText(*started) : std::string()) + "," + EpochText(ended);
  return line;
}

std::map<std::size_t, std::string> ReadShardFailures(const fs::path& dir, std::size_t n,
                                                     const std::function<bool(std::size_t)>& has_result,
                                                     const std::function<std::string(std::size_t)>& name) {
  // A failure has no folder: its reason is in the row of the shard that ran it (the latest, by
  // modification time, when several attempts ran the point).
  std::vector<std::pair<fs::file_time_type, fs::path>> files;
  std::error_code ec;
  for (fs::directory_iterator it(dir / "shards", ec), end; !ec && it != end; it.increment(ec))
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
    std::istringstream in(io::ReadFileIfReadable(file).value_or(std::string()));
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
      const ShardRow row = ParseShardRow(line);
      const std::size_t i = row.index;
      if (i >= n) continue;
      if (row.started > 0 && row.ended >= row.started)
        attempts[i].push_back({row.started, row.ended, file.filename().string()});
      if (has_result(i)) continue;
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
                     name(i).c_str(), list[k - 1].shard_file.c_str(), list[k].shard_file.c_str());
      break;
    }
  }
  if (concurrent > 20)
    std::fprintf(stderr, "refshape sweep --merge: %zu runs in all were computed twice at once\n", concurrent);
  return failures;
}

void ResultCounts::Add(const std::string& status) {
  if (status == "ok")
    ++ok;
  else if (status.rfind("diverged", 0) == 0)
    ++diverged;
  else
    ++failed;
}

}  // namespace refshape::experiments
