#include "reproduce/reproduce.h"

#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <thread>
#include <vector>

#include "refshape/io/csv.h"
#include "refshape/io/atomic_file.h"
#include "refshape/io/input_error.h"
#include "refshape/io/output_path.h"
#include "refshape/io/stop_signal.h"
#include "refshape/render/run_renderer.h"
#include "refshape/run_folder/manifest.h"
#include "refshape/sim/scenario.h"
#include "analysis/plot_python.h"
#include "reproduce/claims.h"
#include "reproduce/report.h"
#include "sweep/child_process.h"
#include "sweep/sweep_command.h"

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

// The reproduce folder and its record of every name it has written (or is about to write).
class ReproduceFolder {
 public:
  ReproduceFolder(fs::path dir, std::string version) : dir_(std::move(dir)), version_(std::move(version)) {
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
    json += ",\n  \"entries\": [";
    for (std::size_t i = 0; i < names_.size(); ++i) json += (i ? ", " : "") + run_folder::JsonString(names_[i]);
    json += "]\n}\n";
    io::WriteFileAtomically(dir_ / kRecord, json);
  }
  fs::path dir_;
  std::string version_;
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

int Reproduce(const ReproduceOptions& a) {
  const auto t0 = Clock::now();
  const fs::path out = a.out.empty() ? fs::path("reproduce") : fs::path(a.out);
  const fs::path data = sim::DataDir();
  const fs::path suite = a.suite.empty() ? data / "scenarios" / "paper" : fs::path(a.suite);
  // Before anything is written: the folder must be new, empty or this command's own (io/output_path.h).
  io::CheckOutput(out, ReproduceFolderOutput({suite}));
  ReproduceFolder folder(out, a.tool_version);

  ReportInputs report;
  report.out = out;
  report.tool_version = a.tool_version;
  report.note = [&folder](const std::string& name) { folder.Note(name); };
  bool any_failed = false;
  for (const char* stage : {"fig4_k", "fig5_ko", "fig6_human", "strategies", "pareto"}) {
    const auto ts = Clock::now();
    std::fprintf(stderr, "refshape reproduce: %s\n", stage);
    SweepCommandOptions o;
    folder.Note(stage);
    o.sweep_file = (suite / (std::string(stage) + ".yaml")).string();
    o.jobs = a.jobs;
    o.out = (out / stage).string();
    o.executable = a.executable;
    o.run_point = a.run_point;
    const int rc = RunSweepCommand(o);
    if (rc == kSweepExitInterrupted) io::ThrowInterrupted();  // exit 130/143; resumable
    any_failed = any_failed || rc != kSweepExitOk;
    report.stage_times.emplace_back(stage, Since(ts));
  }

  const auto tr = Clock::now();
  // The claims (claims.h) of the protocol; until LoadProtocol (protocol.cc) and WriteFigureData
  // (figure_data.h) are wired in here, the protocol is empty and no figure data is written.
  const Protocol protocol;
  const std::vector<ClaimResult> claims = EvaluateClaims(protocol, report);
  WriteClaimsJson(claims, report);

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

  if (a.video) {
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
