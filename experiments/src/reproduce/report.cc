#include "refshape/experiments/reproduce/report.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <optional>
#include <sstream>

#include "refshape/experiments/analysis/compare.h"
#include "refshape/io/atomic_file.h"
#include "refshape/io/stop_signal.h"
#include "refshape/io/csv.h"
#include "refshape/io/input_error.h"
#include "refshape/run_folder/schema.h"
#include "refshape/sim/scenario.h"
#include "refshape/experiments/reproduce/claims.h"

namespace refshape::experiments {
namespace fs = std::filesystem;

std::string ReportNumber(double v, const char* fmt) {
  if (!std::isfinite(v)) return "n/a";
  char buf[48];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

namespace {


// `|` inside a Markdown table cell.

std::vector<double> Ranks(const std::vector<double>& v) {
  std::vector<std::size_t> idx(v.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  std::vector<double> r(v.size());
  for (std::size_t i = 0; i < idx.size();) {
    std::size_t j = i;
    while (j + 1 < idx.size() && v[idx[j + 1]] == v[idx[i]]) ++j;
    const double mean = 0.5 * static_cast<double>(i + j) + 1.0;
    for (std::size_t k = i; k <= j; ++k) r[idx[k]] = mean;
    i = j + 1;
  }
  return r;
}

}  // namespace

double Spearman(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> x, y;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i)
    if (std::isfinite(a[i]) && std::isfinite(b[i])) {
      x.push_back(a[i]);
      y.push_back(b[i]);
    }
  if (x.size() < 3) return kNaN;
  const std::vector<double> rx = Ranks(x), ry = Ranks(y);
  const double n = static_cast<double>(x.size());
  const double mx = std::accumulate(rx.begin(), rx.end(), 0.0) / n;
  const double my = std::accumulate(ry.begin(), ry.end(), 0.0) / n;
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < rx.size(); ++i) {
    sxy += (rx[i] - mx) * (ry[i] - my);
    sxx += (rx[i] - mx) * (rx[i] - mx);
    syy += (ry[i] - my) * (ry[i] - my);
  }
  if (sxx == 0 || syy == 0) return kNaN;
  return sxy / std::sqrt(sxx * syy);
}

int MarkParetoFront(std::vector<ParetoPoint>& pts) {
  std::vector<std::size_t> front;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    pts[i].on_front = std::isfinite(pts[i].force) && std::isfinite(pts[i].displacement);
    for (std::size_t j = 0; j < pts.size() && pts[i].on_front; ++j) {
      if (i == j || !std::isfinite(pts[j].force) || !std::isfinite(pts[j].displacement)) continue;
      const bool no_worse = pts[j].force <= pts[i].force && pts[j].displacement <= pts[i].displacement;
      const bool better = pts[j].force < pts[i].force || pts[j].displacement < pts[i].displacement;
      if (no_worse && better) pts[i].on_front = false;
    }
    if (pts[i].on_front) front.push_back(i);
  }
  if (front.empty()) return -1;
  double f0 = 1e300, f1 = -1e300, d0 = 1e300, d1 = -1e300;
  for (std::size_t i : front) {
    f0 = std::min(f0, pts[i].force);
    f1 = std::max(f1, pts[i].force);
    d0 = std::min(d0, pts[i].displacement);
    d1 = std::max(d1, pts[i].displacement);
  }
  auto nf = [&](double f) { return f1 > f0 ? (f - f0) / (f1 - f0) : 0.0; };
  auto nd = [&](double d) { return d1 > d0 ? (d - d0) / (d1 - d0) : 0.0; };
  // The extremes: least force (largest displacement) and least displacement (largest force); the
  // line between them in normalised coordinates runs from (0, 1) to (1, 0): x + y = 1.
  int knee = static_cast<int>(front.front());
  double best = -1.0;
  for (std::size_t i : front) {
    const double dist = (1.0 - nf(pts[i].force) - nd(pts[i].displacement)) / std::sqrt(2.0);
    if (dist > best) {
      best = dist;
      knee = static_cast<int>(i);
    }
  }
  return knee;
}

namespace {

// The strategy table's quantities (schema.h names): the true force on the whole robot (not the
// sensors' force of the claims) and the 3-D displacement from detection.
const std::string kDisp = "disp_3d_from_detect";
const std::string kRobotForce = "peak_force_true_robot";

// The first cells of a run's row in the Fig. 6 tables: the speed, and the replicate when the stage
// has replicates (summary.csv's `replicate` column), and the status when it is not ok.
std::string RunCells(const io::CsvText& t, std::size_t r) {
  std::string s = t.Text(r, kVelocityKey);
  if (t.Column("replicate") >= 0) s += " | " + t.Text(r, "replicate");
  if (t.Text(r, "status") != "ok") s += " (" + MarkdownCell(t.Text(r, "status")) + ")";
  return s;
}
std::string RunHead(const io::CsvText& t) { return t.Column("replicate") >= 0 ? "v (m/s) | replicate" : "v (m/s)"; }
std::string RunRule(const io::CsvText& t) { return t.Column("replicate") >= 0 ? "---|---" : "---"; }

// ---- ISO/TS 15066 ------------------------------------------------------------------------------
// The worse margin of the two phases (transient, quasi-static) a run has, of "force" or "pressure";
// NaN when the run has neither (no contact, or no body region). `phase` gets the phase's name.
double WorseIsoMargin(const io::CsvText& t, std::size_t r, const std::string& what, std::string* phase) {
  double worst = kNaN;
  for (const char* p : {"transient", "quasi_static"}) {
    const double m = t.Number(r, std::string("iso15066.") + p + "_" + what + "_margin");
    if (std::isfinite(m) && !(m >= worst)) {
      worst = m;
      *phase = p;
    }
  }
  return worst;
}

std::string MarginPercent(double margin) { return std::isfinite(margin) ? ReportNumber(100 * margin, "%.1f") + " %" : "-"; }

// The human-contact runs against ISO/TS 15066 (lower arm): each phase's force and pressure with its
// limit and margin.
std::string IsoTable(const io::CsvText& t) {
  std::ostringstream md;
  md << "| " << RunHead(t) << " | phase | force (N) | force limit (N) | force margin | pressure (kPa) | "
        "pressure limit (kPa) | pressure margin |\n|" << RunRule(t) << "|---|---|---|---|---|---|---|\n";
  for (std::size_t r = 0; r < t.rows.size(); ++r)
    for (const char* p : {"transient", "quasi_static"}) {
      const std::string k = std::string("iso15066.") + p;
      if (!std::isfinite(t.Number(r, k + "_force"))) continue;  // no contact in this phase
      md << "| " << RunCells(t, r) << " | " << (std::string(p) == "transient" ? "transient" : "quasi-static") << " | "
         << ReportNumber(t.Number(r, k + "_force"), "%.3f") << " | " << ReportNumber(t.Number(r, k + "_force_limit"), "%.0f") << " | "
         << MarginPercent(t.Number(r, k + "_force_margin")) << " | " << ReportNumber(1e-3 * t.Number(r, k + "_pressure"), "%.1f")
         << " | " << ReportNumber(1e-3 * t.Number(r, k + "_pressure_limit"), "%.0f") << " | "
         << MarginPercent(t.Number(r, k + "_pressure_margin")) << " |\n";
    }
  return md.str();
}

// ---- Fig. 6: human contact ---------------------------------------------------------------------
// Every reading of the paper's "maximum after contact displacement" for each human-contact run
// [mm] (the claims' tables have their means over seeds).
std::string DisplacementReadings(const io::CsvText& t) {
  const std::vector<std::string> readings = {kDisp, "disp_normal_from_detect", "disp_normal_from_touch",
                                             "disp_lateral_from_detect", "penetration_max"};
  std::ostringstream md;
  md << "| " << RunHead(t) << " |";
  for (const std::string& r : readings) {
    const run_folder::MetricInfo* m = run_folder::FindMetric(r);
    md << " " << MarkdownCell(std::string(m ? m->label : r)) << " [mm] (`" << r << "`) |";
  }
  md << "\n|" << RunRule(t) << "|";
  for (std::size_t i = 0; i < readings.size(); ++i) md << "---|";
  md << "\n";
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    md << "| " << RunCells(t, r) << " |";
    for (const std::string& name : readings)  // a sign only where the reading has one
      md << " " << ReportNumber(1e3 * t.Number(r, name), name.find("_normal_") != std::string::npos ? "%+.2f" : "%.2f") << " |";
    md << "\n";
  }
  return md.str();
}

// ---- The strategy comparison -------------------------------------------------------------------
// The comparison as a markdown table (its data, strategies.csv, is figure_data.h's).
std::string StrategyTable(const io::CsvText& t) {
  std::ostringstream table;
  table << "| obstacle | v (m/s) | strategy | " << MarkdownCell(run_folder::MetricLabel(kRobotForce)) << " | "
        << run_folder::MetricLabel("impulse") << " | " << run_folder::MetricLabel(kDisp) << " | "
        << run_folder::MetricLabel("disp_normal_from_touch") << " | " << run_folder::MetricLabel("recontacts")
        << " | " << run_folder::MetricLabel("time_to_rest")
        << " | ISO/TS 15066 force margin | ISO/TS 15066 pressure margin |\n"
           "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    std::string force_phase, pressure_phase;
    const double force_margin = WorseIsoMargin(t, r, "force", &force_phase);
    const double pressure_margin = WorseIsoMargin(t, r, "pressure", &pressure_phase);
    auto with_phase = [](double m, const std::string& phase) {
      return std::isfinite(m) ? MarginPercent(m) + (phase == "transient" ? " (transient)" : " (quasi-static)")
                              : std::string("-");
    };
    table << "| " << t.Text(r, "obstacle.type") << " | " << t.Text(r, kVelocityKey) << " | "
          << t.Text(r, "strategy.type") << " | " << ReportNumber(t.Number(r, kRobotForce), "%.2f") << " | "
          << ReportNumber(t.Number(r, "impulse"), "%.3f") << " | " << ReportNumber(t.Number(r, kDisp), "%.4f") << " | "
          << ReportNumber(t.Number(r, "disp_normal_from_touch"), "%+.4f") << " | " << t.Text(r, "recontacts") << " | "
          << ReportNumber(t.Number(r, "time_to_rest"), "%.2f") << " | " << with_phase(force_margin, force_phase) << " | "
          << with_phase(pressure_margin, pressure_phase)
          << (t.Text(r, "status") == "ok" ? "" : " (" + t.Text(r, "status") + ")") << " |\n";
  }
  return table.str();
}

// The plant of the runs, read from the resolved scenario of the first Fig. 6 run (every stage uses
// the same controller, hand and sensor settings unless its scenario says otherwise).
std::string PlantDescription(const fs::path& sweep_dir) {
  const fs::path resolved = sweep_dir / "runs" / "0000" / "scenario.resolved.yaml";
  sim::Scenario sc;
  try {
    sc = sim::LoadScenario(resolved);
  } catch (const std::exception& e) {
    return std::string("(the resolved scenario could not be read: ") + e.what() + ")";
  }
  std::ostringstream o;
  o << "Bullet multibody (double precision) of the robot profile `" << sc.robot.filename().string()
    << "` in `" << sc.robot.parent_path().filename().string() << "` (hand: rigid parts "
    << (sc.hand.rigid == sim::RigidParts::kLumped ? "lumped into one body" : "one body per link") << ", fingers "
    << (sc.hand.fingers == sim::FingerMode::kFrozen ? "frozen" : "compliant") << "); the embedded controller `"
    << sc.controller.name() << "` at " << ReportNumber(1.0 / sc.physics.dt, "%.0f")
    << " Hz on its own KDL model, differential IK; sensors sampled at " << ReportNumber(sc.sensor.rate, "%g") << " Hz, "
    << (sc.sensor.filter > 0 ? "a first-order " + ReportNumber(sc.sensor.filter, "%g") + " Hz filter" : std::string("no filter"))
    << ", " << ReportNumber(sc.sensor.delay * 1e3, "%g") << " ms delay, " << ReportNumber(sc.sensor.resolution * 1e3, "%g")
    << " mN resolution and " << ReportNumber(sc.sensor.noise * 1e3, "%g") << " mN noise (`" << resolved.filename().string()
    << "` of each run has every value).";
  return o.str();
}

// A stage's summary.csv, or nullopt when the stage has not run (the report says so).
std::optional<io::CsvText> StageSummary(const fs::path& out, const std::string& stage) {
  std::error_code ec;
  const fs::path f = out / stage / "summary.csv";
  if (!fs::exists(f, ec)) return std::nullopt;
  return io::ReadCsvText(f);
}

std::string WithUnit(const std::optional<double>& v, const std::string& unit) {
  if (!v) return "-";
  return ReportNumber(*v) + (unit.empty() || unit == "1" ? "" : " " + unit);
}

// One claim x reading as a row of its role's table.
std::string ClaimRow(const ClaimResult& c) {
  std::ostringstream r;
  std::string ours = WithUnit(c.ours, c.unit);
  if (c.ours_low && c.ours_high) ours += " [" + ReportNumber(*c.ours_low) + ", " + ReportNumber(*c.ours_high) + "]";
  std::string band = "-";
  if (c.band_low && c.band_high) {
    band = "[" + ReportNumber(*c.band_low) + ", " + ReportNumber(*c.band_high) + "]";
    std::string unknowns;
    for (const std::string& u : c.band_unknowns) unknowns += (unknowns.empty() ? "" : ", ") + u;
    if (!unknowns.empty()) band += " over " + unknowns;
  }
  const std::string holds = !c.holds_across_band ? "-" : *c.holds_across_band ? "yes" : "**no**";
  std::string tolerance = c.tolerance ? "±" + ReportNumber(100 * *c.tolerance, "%.4g") + " %" : "-";
  if (c.at_least || c.at_most) {
    tolerance = c.at_least ? ">= " + WithUnit(c.at_least, c.unit) : "";
    if (c.at_most) tolerance += (tolerance.empty() ? "<= " : ", <= ") + WithUnit(c.at_most, c.unit);
  }
  r << "| " << c.id << " | " << (c.primary ? "**primary**" : "") << " | `" << c.reading << "`"
    << (c.magnitude ? " (magnitude)" : "") << " | " << WithUnit(c.paper, c.unit) << " | " << ours << " | "
    << (c.signed_error ? ReportNumber(100 * *c.signed_error, "%+.1f") + " %" : "-") << " | "
    << tolerance << " | " << band << " | " << holds
    << " | " << c.n << " | " << (c.pass ? "PASS" : "**FAIL**") << " | " << MarkdownCell(c.rule) << " |\n";
  return r.str();
}

// The band cases named by value rather than by end (a categorical unknown's, e.g. engine.mujoco), in
// the order they first appear.
std::vector<std::string> ValueCases(const std::vector<ClaimResult>& claims) {
  std::vector<std::string> names;
  for (const ClaimResult& c : claims)
    for (const ClaimResult::BandCaseValue& b : c.band_cases)
      if (!b.name.ends_with(".low") && !b.name.ends_with(".high") &&
          std::find(names.begin(), names.end(), b.name) == names.end())
        names.push_back(b.name);
  return names;
}

// Every claim x reading with the nominal's value beside each categorical case's (the same rule judged
// in each: `yes` where it holds); nothing when the protocol has no categorical unknown.
void SideBySideSection(std::ostringstream& md, const std::vector<ClaimResult>& claims) {
  const std::vector<std::string> cases = ValueCases(claims);
  if (cases.empty()) return;
  md << "\n## Side by side: every claim in each value of a categorical unknown\n\n"
        "`ours` as above (the nominal: the mean over seeds; its result is the one counted), then each "
        "categorical band case's value (one seed, the first) and whether the claim's rule holds in it; "
        "`-`: the claim's stage does not run that case.\n\n| claim | | reading | ours (nominal) | result |";
  for (const std::string& n : cases) md << " `" << n << "` | holds |";
  md << "\n|---|---|---|---|---|";
  for (std::size_t i = 0; i < cases.size(); ++i) md << "---|---|";
  md << "\n";
  for (const ClaimResult& c : claims) {
    md << "| " << c.id << " | " << (c.primary ? "**primary**" : "") << " | `" << c.reading << "` | "
       << WithUnit(c.ours, c.unit) << " | " << (c.pass ? "PASS" : "**FAIL**") << " |";
    for (const std::string& n : cases) {
      const auto it = std::find_if(c.band_cases.begin(), c.band_cases.end(),
                                   [&](const ClaimResult::BandCaseValue& b) { return b.name == n; });
      if (it == c.band_cases.end()) md << " - | - |";
      else md << " " << WithUnit(it->value, c.unit) << " | " << (it->holds ? "yes" : "**no**") << " |";
    }
    md << "\n";
  }
}

// The table of one role, and each claim's words and quantity under it.
void RoleSection(std::ostringstream& md, const std::vector<ClaimResult>& claims, ClaimRole role,
                 const std::string& title, const std::string& intro) {
  md << "\n## " << title << "\n\n" << intro << "\n\n";
  bool any = false;
  for (const ClaimResult& c : claims) any = any || c.role == role;
  if (!any) {
    md << "(none in the protocol)\n";
    return;
  }
  md << "| claim | | reading | paper | ours [95 % interval over seeds] | signed error | tolerance | "
        "band over the unknowns | holds across the band | n | result | rule |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const ClaimResult& c : claims)
    if (c.role == role) md << ClaimRow(c);
  md << "\n";
  std::string last;
  for (const ClaimResult& c : claims)
    if (c.role == role && c.id != last) {
      last = c.id;
      md << "- **" << c.id << "** (" << c.figure << "): \"" << c.claim << "\"; compared: " << c.quantity << ".\n";
    }
}

// The calibration, from calibration.json: what was fitted, over which grid, to what, and the choice.
std::string CalibrationSection(const fs::path& out, const Protocol& protocol) {
  std::ostringstream md;
  const fs::path file = out / "calibration.json";
  std::error_code ec;
  if (protocol.calibration)
    md << "The one fit of the protocol: the grid `" << protocol.calibration->sweep.filename().string()
       << "` against the primary readings of the calibration targets, applied to the stage(s)";
  if (protocol.calibration)
    for (const std::string& s : protocol.calibration->applies_to) md << " `" << s << "`";
  if (protocol.calibration) md << "; their other runs are predictions.\n\n";
  if (!fs::exists(file, ec)) {
    md << "No calibration.json: no calibration was run.\n";
    return md.str();
  }
  YAML::Node c;
  try {
    c = YAML::LoadFile(file.string());
  } catch (const YAML::Exception& e) {
    throw io::InputError({file.string(), e.mark.line + 1}, std::string("is not valid JSON: ") + e.msg);
  }
  auto text = [](const YAML::Node& n) { return n && n.IsScalar() ? n.Scalar() : std::string("-"); };
  md << "- objective: `" << text(c["objective"]) << "` over the grid `" << text(c["sweep"]) << "` of "
     << text(c["points"]) << " points; targets:";
  if (c["targets"] && c["targets"].IsSequence())
    for (const YAML::Node& t : c["targets"]) md << " `" << text(t) << "`";
  md << "\n";
  if (c["admissible"] && c["admissible"].IsSequence() && c["admissible"].size() > 0) {
    md << "- admissible points only: those where every reading of";
    for (const YAML::Node& t : c["admissible"]) md << " `" << text(t) << "`";
    md << " meets its bound; " << text(c["inadmissible"]) << " of " << text(c["points"])
       << " points were not admissible (" << text(c["skipped"]) << " skipped: failed, or a target not positive)\n";
  }
  if (c["on_range_end"] && c["on_range_end"].IsSequence()) {
    if (c["on_range_end"].size() == 0) {
      md << "- the chosen point is inside every parameter's range (no parameter at an end of its axis)\n";
    } else {
      md << "- **the chosen point is on the end of its range for**";
      for (const YAML::Node& t : c["on_range_end"]) md << " `" << text(t) << "`";
      md << ": the optimum may lie beyond the sourced range, which the grid does not leave\n";
    }
  }
  const YAML::Node chosen = c["chosen"];
  if (chosen && chosen.IsMap()) {
    md << "- chosen: grid point " << text(chosen["index"]) << " (run `" << text(chosen["run"]) << "`), objective "
       << text(chosen["objective"]) << "\n";
    if (chosen["parameters"] && chosen["parameters"].IsMap())
      for (const auto& kv : chosen["parameters"])
        md << "  - `" << kv.first.Scalar() << "` = " << text(kv.second) << "\n";
    if (chosen["readings"] && chosen["readings"].IsMap()) {
      md << "- the targets' readings at the chosen point (its first seed):";
      for (const auto& kv : chosen["readings"]) md << " `" << kv.first.Scalar() << "` = " << text(kv.second) << ";";
      md << "\n";
    }
  }
  return md.str();
}

}  // namespace

void WriteReportMarkdown(const ReportInputs& in, const Protocol& protocol, const std::vector<ClaimResult>& claims) {
  const fs::path& out = in.out;
  const Headline h = HeadlineCount(claims);
  std::ostringstream md;
  md << "# refshape reproduce: the paper's claims against the simulation\n\n"
     << "refshape " << in.tool_version << "; **" << h.Text() << "**; calibration targets are fitted and "
     << "listed apart, never counted. Scope: " << (in.scope == ProtocolScope::kFull ? "full" : "default")
     << "; wall time " << ReportNumber(in.wall_time, "%.1f") << " s";
  for (std::size_t i = 0; i < in.stage_times.size(); ++i)
    md << (i ? ", " : " (") << in.stage_times[i].first << " " << ReportNumber(in.stage_times[i].second, "%.1f") << " s"
       << (i + 1 == in.stage_times.size() ? ")" : "");
  md << ". Every number of the claims below is in claims.json beside this file; the protocol ("
     << protocol.file.filename().string() << ", docs/protocol.md) declared every reading, tolerance and band "
        "before anything ran.\n\n"
     << "How to read the tables: one row per claim and reading, the primary reading (argued from the paper's "
        "words) marked and the only one counted. `ours` is the mean over the seeds of the sensor noise with "
        "its 95 % interval (Student's t); the band is the range of the value over the nominal run and every "
        "declared unknown at each end of its range (one at a time, the first seed); `holds across the band` "
        "says whether the rule holds in every band case. Runs that failed or diverged are never averaged "
        "(n counts the runs that entered).\n";
  if (std::any_of(protocol.unknowns.begin(), protocol.unknowns.end(),
                  [](const ProtocolUnknown& u) { return !u.values.empty(); }))
    md << "A categorical unknown (a list of values) runs each of its values other than the nominal instead "
          "of two ends: its band cases are named by value (`<unknown>.<value>`), and so are they in the rule.\n";
  RoleSection(md, claims, ClaimRole::kPrediction, "Predictions",
              "Numbers of the paper the simulation predicts (nothing fitted to them): PASS iff within the "
              "two-sided tolerance of the paper's value.");
  RoleSection(md, claims, ClaimRole::kTrend, "Trends",
              "The paper's qualitative claims: the difference between the plateau and the low end of the swept "
              "parameter (Welch's 95 % interval over the seeds; no rank test), or the Pareto compromise.");
  RoleSection(md, claims, ClaimRole::kBehaviour, "Behaviour after the detection (Sec. III, Remark 4, Corollary 1)",
              "What the law is said to do once it has detected a contact: yield along the force, stop once the "
              "force is below fth, latch for good, no creep into the obstacle, a C1 reference. PASS iff every "
              "run at the claim's point(s), every seed, meets the reading's bound (the tolerance column); "
              "`ours` is the worst run.");
  RoleSection(md, claims, ClaimRole::kCalibration, "Calibration targets (fitted: not confirmations)",
              "The values the calibration was fitted to: agreement here is by construction and is not "
              "evidence for the model.");
  SideBySideSection(md, claims);
  md << "\n## Calibration\n\n" << CalibrationSection(out, protocol);
  const std::optional<io::CsvText> human = StageSummary(out, "fig6_human");
  const std::optional<io::CsvText> strategies = StageSummary(out, "strategies");
  md << "\n## How the numbers were made\n\n"
     << "- Plant: " << PlantDescription(out / "fig6_human") << "\n"
     << "- Stages: each a sweep of its own (OUT/<stage>/summary.csv, summary_stats.csv with replicates), its "
        "band a sweep with cases `<unknown>.low` / `<unknown>.high` (OUT/<stage>.band). Every run folder "
        "(resolved scenario, time series, metrics) is kept under this folder.\n"
     << "- Strategies: the force there is " << MarkdownCell(run_folder::MetricLabel(kRobotForce)) << " (`"
     << kRobotForce << "`), not the sensors' force of the claims. ISO/TS 15066 (lower arm, forearm runs only): "
        "margin = 1 - value / limit of the force on the whole robot and of the dome's Hertz peak pressure, "
        "per phase (transient: the first 0.5 s of an episode, limits 320 N and 3600 kPa; quasi-static: longer "
        "or clamped, 160 N and 1800 kPa); the table shows the worse phase.\n"
     << "\n## Fig. 6: every reading of the after-contact displacement, per run\n\n"
     << "The paper does not say which displacement it measured: each reading is a row of the claims above "
        "(the primary one argued in the protocol). Along the normal: + into the arm, - away from it.\n\n"
     << (human ? DisplacementReadings(*human) : std::string("(fig6_human was not run)\n"))
     << "\n## ISO/TS 15066: the human-contact runs (lower arm)\n\n"
     << "Force: the true force on the whole robot; pressure: Hertz's peak pressure 3F / (2 pi R delta) of "
        "the sensor dome (radius R) at the indentation delta (the penetration), F the true force on the "
        "sensors. Transient: the first 0.5 s of each contact episode with the arm free to recoil; the rest "
        "is quasi-static.\n\n"
     << (human ? IsoTable(*human) : std::string("(fig6_human was not run)\n"))
     << "\n## Strategy comparison (obstacle left in place)\n\n"
     << (strategies ? StrategyTable(*strategies) : std::string("(strategies was not run)\n"));
  io::ThrowIfStopRequested();
  if (in.note) in.note("report.md");
  io::WriteFileAtomically(out / "report.md", md.str());
}

}  // namespace refshape::experiments
