#include "refshape/experiments/reproduce/reproduce.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <thread>
#include <vector>

#include "refshape/io/csv.h"
#include "refshape/io/atomic_file.h"
#include "refshape/io/file_read.h"
#include "refshape/io/input_error.h"
#include "refshape/io/output_path.h"
#include "refshape/io/stop_signal.h"
#include "refshape/io/yaml_reader.h"
#include "refshape/render/run_renderer.h"
#include "refshape/run_folder/manifest.h"
#include "refshape/sim/scenario.h"
#include "refshape/experiments/analysis/plot_python.h"
#include "refshape/experiments/reproduce/claims.h"
#include "refshape/experiments/reproduce/figure_data.h"
#include "refshape/experiments/reproduce/protocol.h"
#include "refshape/experiments/reproduce/report.h"
#include "refshape/experiments/sweep/child_process.h"
#include "refshape/experiments/sweep/sweep_engine.h"
#include "refshape/experiments/sweep/sweep_spec.h"

namespace refshape::experiments {
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

constexpr const char* kRecord = "reproduce.json";

// The names reproduce.json lists ("entries"); nullopt if it is not a record refshape wrote.
std::optional<std::vector<std::string>> ReadRecord(const fs::path& dir) {
  YAML::Node root;
  try {
    root = YAML::LoadFile((dir / kRecord).string());
  } catch (const YAML::Exception&) {
    return std::nullopt;
  }
  if (!root.IsMap() || !root["tool"] || !root["tool"].IsScalar() || root["tool"].Scalar() != "refshape" ||
      !root["kind"] || !root["kind"].IsScalar() || root["kind"].Scalar() != "reproduce" ||
      !root["entries"] || !root["entries"].IsSequence())
    return std::nullopt;
  std::vector<std::string> names;
  for (const YAML::Node& n : root["entries"])
    if (n.IsScalar()) names.push_back(n.Scalar());
  return names;
}

// The scope reproduce.json records ("default" | "full"); "" if it records none.
std::string ReadRecordScope(const fs::path& dir) {
  try {
    const YAML::Node root = YAML::LoadFile((dir / kRecord).string());
    if (root.IsMap() && root["scope"] && root["scope"].IsScalar()) return root["scope"].Scalar();
  } catch (const YAML::Exception&) {
  }
  return {};
}

// The reproduce folder and its record of every name it has written (or is about to write).
class ReproduceFolder {
 public:
  ReproduceFolder(fs::path dir, std::string version, std::string scope)
      : dir_(std::move(dir)), version_(std::move(version)), scope_(std::move(scope)) {
    std::error_code ec;
    fs::create_directories(dir_, ec);
    if (ec) throw io::InputError({dir_.string(), 0}, "cannot be created (" + ec.message() + ")");
    if (std::optional<std::vector<std::string>> old = ReadRecord(dir_)) names_ = *old;
    io::RemoveStaleTemporaries(dir_);  // what an interrupted or killed earlier reproduce left
    Save();  // claims a new or empty folder at once: a later run may resume in it
  }
  // Before `name` is written into the folder.
  void Note(const std::string& name) {
    for (const std::string& n : names_)
      if (n == name) return;
    names_.push_back(name);
    Save();
  }
  const fs::path& path() const { return dir_; }

 private:
  void Save() {
    std::string json = "{\n  \"tool\": \"refshape\",\n  \"kind\": \"reproduce\",\n  \"version\": ";
    json += run_folder::JsonString(version_);
    json += ",\n  \"scope\": " + run_folder::JsonString(scope_);
    json += ",\n  \"entries\": [";
    for (std::size_t i = 0; i < names_.size(); ++i) json += (i ? ", " : "") + run_folder::JsonString(names_[i]);
    json += "]\n}\n";
    io::WriteFileAtomically(dir_ / kRecord, json);
  }
  fs::path dir_;
  std::string version_;
  std::string scope_;  // "default" | "full": a folder runs one scope (Reproduce refuses the other)
  std::vector<std::string> names_;
};

// Runs the plotting script with its figures going to a temporary folder beside the CSVs, then
// moves them into `out` (each noted first). Returns false (with a message) if the script failed.
// A stop request kills the script and throws io::Interrupted (the temporary folder goes).
bool PlotFigures(const std::string& py, const fs::path& script, ReproduceFolder& folder) {
  const fs::path& out = folder.path();
  io::ScopedTemporary figures(out / io::TemporaryName("figures", "partial"));
  std::error_code ec;
  fs::create_directory(figures.path(), ec);
  if (ec) throw std::runtime_error(figures.path().string() + ": cannot be created: " + ec.message());
  const fs::path log = figures.path() / "plot.log";
  ChildProcess child({py, script.string(), out.string(), figures.path().string()}, log);
  io::NoteChildProcess(child.pid());
  std::optional<ChildExit> exit;
  while (!(exit = child.Poll())) {
    if (io::StopRequested()) {
      child.Signal(SIGKILL);
      while (!child.Poll()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
      io::ForgetChildProcess(child.pid());
      io::ThrowInterrupted();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  io::ForgetChildProcess(child.pid());
  if (exit->signaled || exit->code != 0) {
    std::fprintf(stderr, "refshape reproduce: the plotting script failed (%s: %s); the data is in %s\n",
                 exit->Describe().c_str(), LastLine(log).c_str(), out.c_str());
    return false;
  }
  for (fs::directory_iterator it(figures.path(), ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const std::string ext = it->path().extension().string();
    if (ext != ".png" && ext != ".svg") continue;
    io::ThrowIfStopRequested();
    folder.Note(name);
    io::RefuseNonRegularTarget(out / name);
    fs::rename(it->path(), out / name);
  }
  return true;
}

// The video of the 0.3 m/s human contact, from 0.4 s before the first touch to 1.2 s after, at half
// speed, through the renderer's library.
void RenderHumanContactVideo(ReproduceFolder& folder) {
  const fs::path& out = folder.path();
  const io::CsvText t = io::ReadCsvText(out / "fig6_human" / "summary.csv");
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    if (std::abs(t.Number(r, "trajectory.contact_velocity") - 0.3) > 1e-12) continue;
    render::RenderRunOptions v;
    v.run_dir = out / "fig6_human" / t.Text(r, "run");
    v.out_mp4 = out / "human_contact_0.3.mp4";
    folder.Note(v.out_mp4.filename().string());
    v.width = 640;
    v.height = 480;
    v.camera = "contact";  // framed on the touch (render/README.md)
    const double tc = t.Number(r, "t_contact");
    if (std::isfinite(tc)) {
      v.from = std::max(0.0, tc - 0.4);
      v.to = tc + 1.2;
      v.slow_motion = 2.0;
    }
    const render::RenderRunSummary s = render::RenderRecordedRun(v);
    for (const std::string& w : s.warnings) std::fprintf(stderr, "refshape reproduce: warning: %s\n", w.c_str());
    std::fprintf(stderr, "refshape reproduce: video: %d frames in %.2f s -> %s\n", s.frames,
                 s.wall_seconds, v.out_mp4.c_str());
    break;  // the first replicate's run (the nominal seed)
  }
}

}  // namespace

std::string ReproduceFolderOwnership(const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir / kRecord, ec)) return "is not a reproduce folder (no reproduce.json)";
  const std::optional<std::vector<std::string>> names = ReadRecord(dir);
  if (!names) return "is not a reproduce folder (its reproduce.json was not written by refshape)";
  std::set<std::string> known(names->begin(), names->end());
  known.insert(kRecord);
  const std::string foreign = io::FirstForeignEntry(dir, known);
  if (!foreign.empty()) return "is not only a reproduce folder: it " + foreign;
  return {};
}

io::OutputRequest ReproduceFolderOutput(std::vector<fs::path> inputs) {
  return {.type = io::OutputType::kFolder,
          .proof = ReproduceFolderOwnership,
          .inputs = std::move(inputs),
          .in_place = true,
          .allowed = "a new or empty folder, or an earlier reproduce folder to resume"};
}


namespace {

const char* ScopeName(ProtocolScope s) { return s == ProtocolScope::kFull ? "full" : "default"; }

// The shortest text that reads back as exactly `v` (JSON numbers of calibration.json).
std::string NumberJson(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[40];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}


// One generated sweep file (its text): what a stage runs, complete, so that `refshape sweep FILE`
// reruns it. Values are the sweep loader's YAML flow texts, written back unchanged.
struct GeneratedSweep {
  std::string name;      // "fig4_k", "fig4_k.band", "calibration": the folder OUT/<name>
  std::string comment;   // the header: where it comes from
  const SweepSpec* spec = nullptr;
  std::vector<io::Override> set;  // the sweep's set (+ the calibration's values)
  std::vector<SweepCase> cases;
  std::vector<SweepAxis> axes;
  int replicates = 1;
};

std::string SweepText(const GeneratedSweep& g) {
  std::string t;
  for (std::size_t b = 0, e; b < g.comment.size(); b = e + 1) {
    e = g.comment.find('\n', b);
    if (e == std::string::npos) e = g.comment.size();
    t += "# " + g.comment.substr(b, e - b) + "\n";
  }
  t += "base: " + run_folder::JsonString(fs::absolute(g.spec->base).lexically_normal().string()) + "\n";
  t += std::string("mode: ") + (g.spec->mode == SweepMode::kZip ? "zip" : "grid") + "\n";
  t += "runs_limit: " + std::to_string(g.spec->runs_limit) + "\n";
  if (g.spec->run_timeout > 0) t += "timeout: " + NumberJson(g.spec->run_timeout) + "\n";
  if (!g.set.empty()) {
    t += "set:\n";
    for (const io::Override& o : g.set) t += "  " + o.path + ": " + o.value + "\n";
  }
  t += "replicates: " + std::to_string(g.replicates) + "\n";
  if (!g.cases.empty()) {
    t += "cases:\n";
    for (const SweepCase& c : g.cases) {
      t += "  " + c.name + ":\n";
      for (const sim::Override& o : c.overrides) t += "    " + o.path + ": " + o.value + "\n";
    }
  }
  if (!g.axes.empty()) {
    t += "axes:\n";
    for (const SweepAxis& a : g.axes) {
      t += "  - key: " + a.key + "\n    values: [";
      for (std::size_t i = 0; i < a.values.size(); ++i) t += (i ? ", " : "") + a.values[i];
      t += "]\n";
    }
  }
  return t;
}

bool SameValue(const std::string& text, double v) {
  const std::optional<double> x = io::ParseFiniteNumber(text);
  return x && std::abs(*x - v) <= 1e-9 * std::max(1.0, std::abs(v));
}

// The nominal sweep of a stage: its sweep file with the scope's replicates and, for a calibrated
// stage, the calibration's chosen values appended to `set`.
GeneratedSweep NominalSweep(const Protocol& p, const ProtocolStage& st, const SweepSpec& spec, ProtocolScope scope,
                            const std::vector<io::Override>& calibrated) {
  GeneratedSweep g;
  g.name = st.name;
  g.spec = &spec;
  g.set = spec.set;
  if (st.calibrated) g.set.insert(g.set.end(), calibrated.begin(), calibrated.end());
  g.axes = spec.axes;
  g.replicates = scope == ProtocolScope::kFull ? st.full_replicates : st.replicates;
  g.comment = "Generated by `refshape reproduce` (" + std::string(ScopeName(scope)) + " scope) from " +
              p.file.string() + ", stage " + st.name + "\n(sweep " + st.sweep.string() + ", " +
              std::to_string(g.replicates) + " replicates" +
              (st.calibrated ? ", the calibration's values in set" : "") +
              "): what ran in the folder of this name; rerun it with `refshape sweep THIS_FILE`.";
  return g;
}

// The band sweep of a stage: a case per end of every unknown in scope that lists the stage (its
// key and `with`), the axes restricted to the band values (default scope), one replicate (the
// stage's first seed). nullopt when the stage runs no band.
std::optional<GeneratedSweep> BandSweep(const Protocol& p, const ProtocolStage& st, const SweepSpec& spec,
                                        ProtocolScope scope, const std::vector<io::Override>& calibrated) {
  if (!st.band) return std::nullopt;
  GeneratedSweep g = NominalSweep(p, st, spec, scope, calibrated);
  g.name = st.name + ".band";
  g.replicates = 1;
  for (const ProtocolUnknown& u : p.unknowns) {
    if (std::find(u.stages.begin(), u.stages.end(), st.name) == u.stages.end()) continue;
    if (scope == ProtocolScope::kDefault && !u.in_default) continue;
    for (const UnknownCase& uc : BandCases(u)) {
      SweepCase c;
      c.name = uc.name;
      c.overrides.push_back({u.key, uc.value});
      for (const io::Override& o : u.with) c.overrides.push_back({o.path, o.value});
      g.cases.push_back(std::move(c));
    }
  }
  if (g.cases.empty()) return std::nullopt;
  // A key a case sets may not be in `set` too (the sweep loader refuses it): such a nominal value
  // moves into every case that does not set the key itself (everything else stays nominal).
  std::vector<io::Override> kept;
  for (const io::Override& o : g.set) {
    bool in_a_case = false;
    for (const SweepCase& c : g.cases)
      for (const sim::Override& co : c.overrides) in_a_case = in_a_case || co.path == o.path;
    if (!in_a_case) {
      kept.push_back(o);
      continue;
    }
    for (SweepCase& c : g.cases) {
      bool sets = false;
      for (const sim::Override& co : c.overrides) sets = sets || co.path == o.path;
      if (!sets) c.overrides.push_back({o.path, o.value});
    }
  }
  g.set = std::move(kept);
  if (scope == ProtocolScope::kDefault) {
    for (SweepAxis& a : g.axes)
      for (const auto& [key, values] : st.band_axes) {
        if (key != a.key) continue;
        std::vector<std::string> only;
        for (const std::string& v : a.values)
          for (double b : values)
            if (SameValue(v, b)) {
              only.push_back(v);
              break;
            }
        a.values = std::move(only);
      }
  }
  g.comment = "Generated by `refshape reproduce` (" + std::string(ScopeName(scope)) + " scope) from " +
              p.file.string() + ", the band of stage " + st.name +
              "\n(sweep " + st.sweep.string() + "): one case per end of each declared unknown, one replicate; "
              "rerun it with `refshape sweep THIS_FILE`.";
  return g;
}

// The calibration grid as it runs: its sweep file, one run per point.
GeneratedSweep CalibrationSweep(const Protocol& p, const SweepSpec& grid) {
  GeneratedSweep g;
  g.name = "calibration";
  g.spec = &grid;
  g.set = grid.set;
  g.axes = grid.axes;
  g.comment = "Generated by `refshape reproduce` from " + p.file.string() + ": the calibration grid\n(sweep " +
              p.calibration->sweep.string() + "); rerun it with `refshape sweep THIS_FILE`.";
  return g;
}

// Writes OUT/stages/<name>.yaml, or checks that an earlier reproduce wrote the same text there: a
// folder resumes only the protocol (and scope) it was started with, so that no sweep folder holds
// runs of two plans (the sweep engine refuses a changed plan too, but only once it is reached).
void CheckGenerated(const fs::path& file, const std::string& text) {
  std::error_code ec;
  if (!fs::exists(file, ec)) return;
  if (io::ReadFileIfReadable(file).value_or(std::string()) != text)
    throw io::InputError({file.string(), 0},
                         "was generated by an earlier reproduce from another protocol, suite or scope "
                         "(its text differs from what this one would run); allowed: the same protocol "
                         "and scope to resume this folder, or a new --out");
}

void WriteGenerated(ReproduceFolder& folder, const fs::path& file, const std::string& text) {
  CheckGenerated(file, text);
  std::error_code ec;
  if (fs::exists(file, ec)) return;  // the same text
  folder.Note("stages");
  fs::create_directories(file.parent_path(), ec);
  if (ec) throw std::runtime_error(file.parent_path().string() + ": cannot be created: " + ec.message());
  io::WriteFileAtomically(file, text);
}

// The calibration's choice from its grid's summary.csv (calibration.json; protocol.h).
struct CalibrationResult {
  bool found = false;
  std::size_t points = 0, skipped = 0, inadmissible = 0, index = 0;
  std::vector<std::string> on_range_end;  // the parameters whose chosen value is an end of their axis
  std::string run;
  double objective = 0;
  std::vector<std::pair<std::string, std::string>> parameters;  // key, value text (as the axis lists it)
  std::vector<std::pair<std::string, double>> readings;         // claim id, primary reading
};

CalibrationResult ChooseCalibration(const Protocol& p, const SweepSpec& grid, const fs::path& summary) {
  const ProtocolCalibration& cal = *p.calibration;
  const io::CsvText t = io::ReadCsvText(summary);
  CalibrationResult best;
  best.points = t.rows.size();
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    if (t.Text(r, "status") != "ok") {  // failed, diverged or pending: skipped
      ++best.skipped;
      continue;
    }
    // Admissible only where the behaviour claims hold in this run (protocol.h).
    bool admissible = true;
    for (const std::string& id : cal.admissible)
      for (const Reading& rd : p.FindClaim(id)->readings) {
        double v = t.Column(rd.metric) >= 0 ? t.Number(r, rd.metric) : std::nan("");
        if (rd.magnitude) v = std::abs(v);
        admissible = admissible && BoundOf(rd).Holds(v);
      }
    if (!admissible) {
      ++best.inadmissible;
      continue;
    }
    double objective = 0;
    std::vector<std::pair<std::string, double>> readings;
    bool valid = true;
    for (const std::string& id : cal.targets) {
      const ProtocolClaim& c = *p.FindClaim(id);
      const Reading* primary = nullptr;
      for (const Reading& rd : c.readings)
        if (rd.primary) primary = &rd;
      double ours = t.Column(primary->metric) >= 0 ? t.Number(r, primary->metric) : std::nan("");
      if (primary->magnitude) ours = std::abs(ours);
      const double ratio = ours / *c.paper;
      if (!std::isfinite(ratio) || ratio <= 0) {
        valid = false;
        break;
      }
      objective += std::log(ratio) * std::log(ratio);
      readings.emplace_back(id, ours);
    }
    if (!valid) {
      ++best.skipped;
      continue;
    }
    if (best.found && !(objective < best.objective)) continue;  // a tie keeps the lower index
    best.found = true;
    best.index = r;
    best.run = fs::path(t.Text(r, "run")).filename().string();  // "runs/0003" -> "0003"
    best.objective = objective;
    best.readings = std::move(readings);
    best.parameters.clear();
    for (const SweepAxis& a : grid.axes) best.parameters.emplace_back(a.key, t.Text(r, a.key));
  }
  if (best.found)
    for (const SweepAxis& a : grid.axes) {
      // An end of the axis (its smallest or largest value): the optimum may lie beyond the range.
      const std::optional<double> v = io::ParseFiniteNumber(t.Text(best.index, a.key));
      double lo = INFINITY, hi = -INFINITY;
      for (const std::string& x : a.values)
        if (const std::optional<double> y = io::ParseFiniteNumber(x)) lo = std::min(lo, *y), hi = std::max(hi, *y);
      if (v && a.values.size() > 1 && (*v == lo || *v == hi)) best.on_range_end.push_back(a.key);
    }
  return best;
}

std::string CalibrationJson(const Protocol& p, const CalibrationResult& c) {
  std::string j = "{\n  \"objective\": " + run_folder::JsonString(p.calibration->objective) +
                  ",\n  \"sweep\": \"calibration\",\n  \"points\": " + std::to_string(c.points) +
                  ",\n  \"skipped\": " + std::to_string(c.skipped) +
                  ",\n  \"inadmissible\": " + std::to_string(c.inadmissible) + ",\n  \"admissible\": [";
  for (std::size_t i = 0; i < p.calibration->admissible.size(); ++i)
    j += (i ? ", " : "") + run_folder::JsonString(p.calibration->admissible[i]);
  j += "],\n  \"on_range_end\": [";
  for (std::size_t i = 0; i < c.on_range_end.size(); ++i) j += (i ? ", " : "") + run_folder::JsonString(c.on_range_end[i]);
  j += "],\n  \"targets\": [";
  for (std::size_t i = 0; i < p.calibration->targets.size(); ++i)
    j += (i ? ", " : "") + run_folder::JsonString(p.calibration->targets[i]);
  j += "],\n  \"chosen\": {\"index\": " + std::to_string(c.index) + ", \"run\": " + run_folder::JsonString(c.run) +
       ", \"objective\": " + NumberJson(c.objective) + ",\n             \"parameters\": {";
  for (std::size_t i = 0; i < c.parameters.size(); ++i) {
    const std::optional<double> v = io::ParseFiniteNumber(c.parameters[i].second);
    j += (i ? ", " : "") + run_folder::JsonString(c.parameters[i].first) + ": " +
         (v ? NumberJson(*v) : run_folder::JsonString(c.parameters[i].second));
  }
  j += "},\n             \"readings\": {";
  for (std::size_t i = 0; i < c.readings.size(); ++i)
    j += (i ? ", " : "") + run_folder::JsonString(c.readings[i].first) + ": " + NumberJson(c.readings[i].second);
  j += "}}\n}\n";
  return j;
}

}  // namespace

int Reproduce(const ReproduceOptions& a) {
  const auto t0 = Clock::now();
  const fs::path out = a.out.empty() ? fs::path("reproduce") : fs::path(a.out);
  const fs::path data = sim::DataDir();
  const fs::path suite = a.suite.empty() ? data / "scenarios" / "paper" : fs::path(a.suite);
  // Bad input before anything is written: the protocol (and every sweep it names), then the folder
  // (new, empty or this command's own: io/output_path.h) and its scope.
  const Protocol protocol = LoadProtocol(suite / "protocol.yaml");
  std::map<std::string, SweepSpec> specs;
  for (const ProtocolStage& st : protocol.stages) specs.emplace(st.name, LoadSweepSpec(st.sweep));
  std::optional<SweepSpec> grid;
  if (protocol.calibration) grid = LoadSweepSpec(protocol.calibration->sweep);
  io::CheckOutput(out, ReproduceFolderOutput({suite}));
  const std::string scope = ScopeName(a.scope);
  {
    std::error_code ec;
    const std::string was = fs::exists(out / kRecord, ec) ? ReadRecordScope(out) : std::string();
    if (!was.empty() && was != scope)
      throw io::InputError({(out / kRecord).string(), 0}, "key 'scope'", was,
                           "is not the scope asked for (" + scope + ")",
                           "the same scope to resume this folder (" +
                               std::string(was == "full" ? "--full" : "no --full") + "), or a new --out");
  }
  // The sweep files whose text is known now (all but the calibrated stages'): an earlier reproduce
  // of another protocol in this folder is refused before anything runs.
  const fs::path gen = out / "stages";
  if (grid) CheckGenerated(gen / "calibration.yaml", SweepText(CalibrationSweep(protocol, *grid)));
  for (const ProtocolStage& st : protocol.stages) {
    if (st.calibrated) continue;
    CheckGenerated(gen / (st.name + ".yaml"), SweepText(NominalSweep(protocol, st, specs.at(st.name), a.scope, {})));
    if (const auto band = BandSweep(protocol, st, specs.at(st.name), a.scope, {}))
      CheckGenerated(gen / (band->name + ".yaml"), SweepText(*band));
  }
  ReproduceFolder folder(out, a.tool_version, scope);
  std::fprintf(stderr, "refshape reproduce: protocol %s, %s scope\n", protocol.file.c_str(), scope.c_str());

  ReportInputs report;
  report.out = out;
  report.tool_version = a.tool_version;
  report.note = [&folder](const std::string& name) { folder.Note(name); };
  bool any_failed = false;
  // Runs one generated sweep into OUT/<name> (resumable: the sweep engine keeps finished runs).
  auto run = [&](const GeneratedSweep& g) {
    const auto ts = Clock::now();
    const fs::path file = gen / (g.name + ".yaml");
    WriteGenerated(folder, file, SweepText(g));
    std::fprintf(stderr, "refshape reproduce: %s\n", g.name.c_str());
    SweepOptions o;
    folder.Note(g.name);
    o.sweep_file = file.string();
    o.jobs = a.jobs;
    o.out = (out / g.name).string();
    o.executable = a.executable;
    o.run_point = a.run_point;
    const int rc = RunSweep(o);
    if (rc == kSweepExitInterrupted) io::ThrowInterrupted();  // exit 130/143; resumable
    any_failed = any_failed || rc != kSweepExitOk;
    report.stage_times.emplace_back(g.name, Since(ts));
    return rc;
  };

  // Calibration first: its grid, then the chosen point's values for the calibrated stages.
  std::vector<io::Override> calibrated;
  bool calibration_ok = true;
  if (protocol.calibration) {
    run(CalibrationSweep(protocol, *grid));
    const CalibrationResult c = ChooseCalibration(protocol, *grid, out / "calibration" / "summary.csv");
    if (!c.found) {
      std::fprintf(stderr,
                   "refshape reproduce: the calibration has no usable point (%zu of %zu skipped: a run "
                   "failed or a target's reading is not positive; %zu inadmissible: a behaviour claim of "
                   "calibration.admissible fails there); the calibrated stages do not run\n",
                   c.skipped, c.points, c.inadmissible);
      calibration_ok = false;
      any_failed = true;
    } else {
      folder.Note("calibration.json");
      io::WriteFileAtomically(out / "calibration.json", CalibrationJson(protocol, c));
      std::string chosen;
      for (const auto& [key, value] : c.parameters) {
        calibrated.push_back({key, value});
        chosen += (chosen.empty() ? "" : ", ") + key + " = " + value;
      }
      std::fprintf(stderr, "refshape reproduce: calibration: run %s (%s), objective %.4g\n", c.run.c_str(),
                   chosen.c_str(), c.objective);
    }
  }
  for (const ProtocolStage& st : protocol.stages) {
    if (st.calibrated && !calibration_ok) continue;
    const SweepSpec& spec = specs.at(st.name);
    run(NominalSweep(protocol, st, spec, a.scope, calibrated));
    if (const auto band = BandSweep(protocol, st, spec, a.scope, calibrated)) run(*band);
  }

  // ---- The report: the claims (claims.h) from the stage folders, claims.json, the figure data
  // (figure_data.h), the figures, the video; report.md last, from the claims.
  const auto tr = Clock::now();
  report.scope = a.scope;
  const std::vector<ClaimResult> claims = EvaluateClaims(protocol, report);
  WriteClaimsJson(claims, report);
  WriteFigureData(protocol, report);
  // Figures from the CSVs (the CSVs stay, so users can restyle).
  const std::string py = FindPlotPython();
  if (py.empty()) {
    std::fprintf(stderr,
                 "refshape reproduce: figures skipped: no python3 with matplotlib (Debian: apt-get "
                 "install python3-matplotlib, or run scripts/setup.sh); the data is in %s\n",
                 out.c_str());
  } else if (!PlotFigures(py, data / "scripts" / "plot_reproduce.py", folder)) {
    any_failed = true;
  }
  report.stage_times.emplace_back("report+figures", Since(tr));

  if (a.video && protocol.FindStage("fig6_human") && fs::exists(out / "fig6_human" / "summary.csv")) {
    const auto tv = Clock::now();
    try {
      RenderHumanContactVideo(folder);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "refshape reproduce: the video was not made: %s\n", e.what());
      any_failed = true;
    }
    report.stage_times.emplace_back("video", Since(tv));
  }
  // report.md last, with the complete timing breakdown.
  report.wall_time = Since(t0);
  WriteReportMarkdown(report, protocol, claims);
  std::fprintf(stderr, "refshape reproduce: %s; %.1f s; report: %s\n", HeadlineCount(claims).Text().c_str(),
               report.wall_time, (out / "report.md").c_str());
  return any_failed ? 1 : 0;
}

}  // namespace refshape::experiments
