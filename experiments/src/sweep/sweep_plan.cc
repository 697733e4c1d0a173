#include "refshape/experiments/sweep/sweep_plan.h"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "refshape/experiments/sweep/slurm_engine.h"
#include "refshape/experiments/sweep/folder_lock.h"
#include "refshape/experiments/sweep/sweep_engine.h"
#include "refshape/io/atomic_file.h"
#include "refshape/io/file_read.h"
#include "refshape/io/input_error.h"
#include "refshape/io/yaml_reader.h"
#include "refshape/run_folder/manifest.h"

namespace refshape::experiments {
namespace fs = std::filesystem;
using io::InputError;

namespace {

std::string OverridesText(const std::vector<sim::Override>& o) {
  std::string s;
  for (std::size_t k = 0; k < o.size(); ++k) s += (k ? " " : "") + o[k].path + "=" + o[k].value;
  return s;
}

std::string PlanDigestText(const std::string& text) {
  const run_folder::FileDigest d = run_folder::DigestBytes(text);
  char buf[48];
  std::snprintf(buf, sizeof buf, "crc32:%08x bytes:%ju", static_cast<unsigned>(d.crc32), d.bytes);
  return buf;
}

}  // namespace

void CheckSweepOptionValues(const SweepOptions& o) {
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
}

int RunNameWidth(std::size_t points) {
  int width = 4;
  for (std::size_t n = points; n > 9999; n /= 10) ++width;
  return width;
}

std::string RunName(std::size_t i, int width) {
  std::string s = std::to_string(i);
  return std::string(s.size() < static_cast<std::size_t>(width) ? width - s.size() : 0, '0') + s;
}

std::string BaseDigest(const SweepSpec& spec, bool check_every_value) {
  if (check_every_value) return PlanDigestText(ValidateAxes(spec));
  SweepPoint base;
  base.value_index.assign(spec.axes.size(), 0);
  base.overrides = spec.set;
  return PlanDigestText(ResolvePoint(spec, base));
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
  e << YAML::Key << "format" << YAML::Value << kSweepFormat;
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

namespace {

// The refusals of a record that holds another sweep, each naming the record, the first difference
// and what is allowed.
struct PlanRecordCheck {
  const fs::path& file;
  const SweepSpec& spec;
  std::string what;  // "DIR holds a different sweep: "
  std::size_t n = CountPoints(spec);
  static constexpr const char* kAllowed =
      "allowed: the same sweep to resume it, or another --out folder for a different sweep";

  InputError Refused(const std::string& why) const {
    return InputError({file.string(), 0}, why + "; " + kAllowed);
  }
  void PointDiffers(std::size_t i, const std::string& was) const {
    const std::string now = OverridesText(PointAt(spec, i).overrides);
    if (was != now)
      throw Refused(what + "point " + std::to_string(i) + " was '" + was + "', in this sweep it is '" + now + "'");
  }
  void CountDiffers(std::size_t was) const {
    if (was != n)
      throw Refused(what + "it has " + std::to_string(was) + " points, this sweep has " + std::to_string(n));
  }
  // A record of an earlier refshape (every point listed): accepted if its points are this plan's
  // points (the point files of its complete runs are then what this sweep resolves to, unless the
  // base was edited, which the new record's digest catches from now on).
  void OldFormatPoints(const YAML::Node& old) const {
    const YAML::Node pts = old["points"];
    if (!pts.IsSequence()) throw Refused("is not a refshape sweep record");
    CountDiffers(pts.size());
    for (std::size_t i = 0; i < n; ++i) {
      std::string was;
      const YAML::Node o = pts[i]["overrides"];
      for (std::size_t k = 0; o.IsSequence() && k < o.size(); ++k)
        was += (k ? " " : "") + o[k].as<std::string>("");
      PointDiffers(i, was);
    }
  }
  // The recorded plan rebuilt (mode, set, axes, cases), checked for consistency.
  SweepSpec RecordedPlan(const YAML::Node& old) const {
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
    if (!consistent) throw Refused("is not a consistent refshape sweep record");
    return was;
  }
  // The same fields are the same sweep; otherwise the points are compared one by one (each from
  // its index: O(axes) memory) to name the first difference (plans may differ in form yet give
  // the same points).
  void SamePoints(const SweepSpec& was) const {
    bool same_plan = was.mode == spec.mode && OverridesText(was.set) == OverridesText(spec.set) &&
                     was.axes.size() == spec.axes.size() && SamePlanCases(was, spec);
    for (std::size_t a = 0; same_plan && a < spec.axes.size(); ++a)
      same_plan = was.axes[a].key == spec.axes[a].key && was.axes[a].values == spec.axes[a].values;
    if (same_plan) return;
    constexpr std::size_t kScan = 1000000;
    for (std::size_t i = 0; i < n && i < kScan; ++i) PointDiffers(i, OverridesText(PointAt(was, i).overrides));
    if (n > kScan)
      throw Refused(what + "its mode, set or axis values differ (the first " + std::to_string(kScan) +
                    " points are the same)");
  }
};

}  // namespace

bool CheckSameSweep(const fs::path& file, const SweepSpec& spec, const std::string& base_digest,
                    const fs::path& dir) {
  const PlanRecordCheck check{file, spec, dir.string() + " holds a different sweep: "};
  YAML::Node old;
  try {
    old = YAML::LoadFile(file.string());
  } catch (const YAML::Exception& e) {
    throw check.Refused("is not a readable sweep record (" + e.msg + ")");
  }
  const std::string format =
      old.IsMap() && old["format"] && old["format"].IsScalar() ? old["format"].Scalar() : "";
  if (format != kSweepFormat && format != kSweepOldFormat) throw check.Refused("is not a refshape sweep record");
  try {
    if (format == kSweepOldFormat) {
      check.OldFormatPoints(old);
      return true;
    }
    check.CountDiffers(old["points"].as<std::size_t>(0));
    check.SamePoints(check.RecordedPlan(old));
  } catch (const YAML::Exception& e) {
    throw check.Refused("is not a readable sweep record (" + e.msg + ")");
  }
  const std::string was_digest = old["base_digest"].as<std::string>("");
  if (was_digest != base_digest)
    throw check.Refused(check.what + "its base scenario (with 'set') resolved to " + was_digest +
                        ", now it resolves to " + base_digest +
                        " (was the base scenario or a file it names edited?)");
  return false;
}

std::string ReadWholeFile(const fs::path& file) { return io::ReadFileIfReadable(file).value_or(std::string()); }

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
    if (ReadWholeFile(point_file) != ResolvePoint(spec, PointAt(spec, i)))
      throw InputError({point_file.string(), 0},
                       "run " + name +
                           " was made from a different scenario than this sweep now resolves to "
                           "(was the base scenario edited?); allowed: the same sweep to resume it, "
                           "or another --out folder");
  }
}

void WritePlanRecord(const fs::path& dir, const SweepSpec& spec, const std::string& base_digest) {
  const fs::path record = dir / "sweep.resolved.yaml";
  std::error_code ec;
  const bool is_new = !fs::exists(record, ec);
  if (is_new || CheckSameSweep(record, spec, base_digest, dir)) {
    if (!is_new) CheckOldPointFiles(spec, dir);  // an old-format record of the same points
    // Shards may write it at the same time: the same bytes, each renamed into place whole.
    io::WriteFileAtomically(record, SweepResolvedYaml(spec, base_digest));
  }
}

// Text is handed to the stream in blocks of 64 KiB: memory independent of the number of points.
void WritePlanCsv(const fs::path& file, const SweepSpec& spec, int width) {
  const std::size_t n = CountPoints(spec);
  io::AtomicFile table(file);
  std::ostream& out = table.stream();
  std::string text = "index,run";
  for (const std::string& k : SummaryKeys(spec)) AppendCsvCell(text += ',', k);
  text += '\n';
  SweepPoint p;
  std::vector<std::string> cells;
  for (std::size_t i = 0; i < n; ++i) {
    LocatePoint(spec, i, &p);
    SummaryValuesInto(spec, p, &cells);
    text += std::to_string(i);
    AppendCsvCell(text += ',', "runs/" + RunName(i, width));
    for (const std::string& v : cells) AppendCsvCell(text += ',', v);  // case, axes, replicate
    text += '\n';
    if (text.size() >= (1u << 16)) {
      out << text;
      text.clear();
    }
  }
  out << text;
  table.Commit();
}

void WriteUnfinishedList(const fs::path& file, std::size_t n,
                         const std::function<bool(std::size_t)>& has_result) {
  io::AtomicFile list(file);
  std::ostream& out = list.stream();
  std::string text;
  for (std::size_t i = 0; i < n; ++i) {
    if (has_result(i)) continue;
    text += std::to_string(i);
    text += '\n';
    if (text.size() >= (1u << 16)) {
      out << text;
      text.clear();
    }
  }
  out << text;
  list.Commit();
}


std::vector<std::size_t> ReadUnfinished(const fs::path& file, std::size_t n) {
  std::istringstream in(io::ReadFileIfReadable(file).value_or(std::string()));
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

Submission WriteNewSubmission(const fs::path& dir) {
  // This list, fixed, is what --shard I/N of it shares out, whatever a merge writes into
  // unfinished.txt meanwhile. Numbered after the latest (the plan holds the lock).
  const std::optional<Submission> last = FindSubmission(dir, 0);
  Submission sub{last ? last->id + 1 : 1, {}};
  fs::create_directories(dir / kSubmissionsDir);
  sub.file = dir / kSubmissionsDir / (std::to_string(sub.id) + ".txt");
  io::AtomicFile file(sub.file);
  file.stream() << "# submission " << sub.id << ": the points without a result when it was planned; "
                << "--shard I/N --submission " << sub.id << " runs the entries k with k mod N = I\n";
  file.stream() << ReadWholeFile(dir / "unfinished.txt");
  file.Commit();
  return sub;
}

}  // namespace refshape::experiments
