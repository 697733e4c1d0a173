#include "refshape/experiments/reproduce/figure_data.h"

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "refshape/io/atomic_file.h"
#include "refshape/io/csv.h"
#include "refshape/io/input_error.h"
#include "refshape/io/stop_signal.h"
#include "refshape/run_folder/manifest.h"
#include "refshape/run_folder/schema.h"
#include "refshape/experiments/sweep/run_summary.h"
#include "refshape/experiments/sweep/summary_stats.h"

namespace refshape::experiments {
namespace fs = std::filesystem;

namespace {


// The shortest text that reads back as the same double; "" for NaN or infinity (an empty cell).
std::string CellNumber(double v) {
  if (!std::isfinite(v)) return "";
  char buf[32];
  return std::string(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

// Axis values as summary.csv and the protocol write them (the same decimal text): equal to rounding.
bool Same(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max({1.0, std::abs(a), std::abs(b)}); }

// A summary cell as a CSV cell (quoted when it must be: a status may hold a comma).

struct Writer {
  std::ostringstream os;
  void Row(const std::vector<std::string>& cells) {
    for (std::size_t i = 0; i < cells.size(); ++i) os << (i ? "," : "") << cells[i];
    os << "\n";
  }
  // Into the reproduce folder: the name is noted in its reproduce.json first (ReportInputs::note).
  void Save(const ReportInputs& in, const std::string& name) const {
    io::ThrowIfStopRequested();
    if (in.note) in.note(name);
    io::WriteFileAtomically(in.out / name, os.str());
  }
};

// One stage folder: its summary (a row per run) and its axes (sweep.resolved.yaml, by key path).
struct Sweep {
  bool present = false;
  fs::path dir;
  io::CsvText t;
  std::vector<std::string> axes;
};

Sweep ReadSweep(const fs::path& dir, bool required) {
  Sweep s;
  s.dir = dir;
  std::error_code ec;
  if (!fs::exists(dir / "summary.csv", ec)) {
    if (required)
      throw io::InputError({(dir / "summary.csv").string(), 0}, "is missing: the stage did not run (run "
                           "`refshape reproduce` again on this folder to resume it)");
    return s;
  }
  s.present = true;
  s.t = io::ReadCsvText(dir / "summary.csv");
  const fs::path plan = dir / "sweep.resolved.yaml";
  try {
    const YAML::Node root = YAML::LoadFile(plan.string());
    if (root["axes"] && root["axes"].IsSequence())
      for (const YAML::Node& a : root["axes"])
        if (a["key"] && a["key"].IsScalar()) s.axes.push_back(a["key"].Scalar());
  } catch (const YAML::Exception& e) {
    throw io::InputError({plan.string(), 0}, std::string("cannot be read as the sweep's plan: ") + e.what());
  }
  for (const std::string& a : s.axes)
    if (s.t.Column(a) < 0)
      throw io::InputError({(dir / "summary.csv").string(), 1}, "has no column for the axis '" + a +
                           "' of " + plan.string());
  return s;
}

bool Ok(const io::CsvText& t, std::size_t r) { return t.Text(r, "status") == "ok"; }

bool Matches(const io::CsvText& t, std::size_t r, const std::vector<KeyValue>& where) {
  for (const auto& [key, value] : where)
    if (!Same(t.Number(r, key), value)) return false;
  return true;
}

// The distinct axis tuples of a sweep's rows, in row order.
std::vector<std::vector<KeyValue>> Points(const Sweep& s) {
  std::vector<std::vector<KeyValue>> points;
  for (std::size_t r = 0; r < s.t.rows.size(); ++r) {
    std::vector<KeyValue> p;
    for (const std::string& a : s.axes) p.emplace_back(a, s.t.Number(r, a));
    bool seen = false;
    for (const auto& q : points) {
      bool same = true;
      for (std::size_t i = 0; i < p.size() && same; ++i) same = Same(p[i].second, q[i].second);
      seen = seen || same;
    }
    if (!seen) points.push_back(std::move(p));
  }
  return points;
}

// A reading's statistics at a point (or any `where`): over the nominal sweep's ok runs, and its band.
struct Stat {
  int runs = 0, ok = 0;
  SampleStats s;
  double mean = kNaN;  // NaN for n = 0 (SampleStats leaves it 0)
  double band_low = kNaN, band_high = kNaN;
};

Stat Describe(const Sweep& nominal, const Sweep& band, const std::vector<KeyValue>& where, const std::string& metric,
              bool magnitude) {
  Stat st;
  std::vector<double> x;
  for (std::size_t r = 0; r < nominal.t.rows.size(); ++r) {
    if (!Matches(nominal.t, r, where)) continue;
    ++st.runs;
    if (!Ok(nominal.t, r)) continue;  // a failed or diverged run describes no plant
    ++st.ok;
    const double v = nominal.t.Number(r, metric);
    if (std::isfinite(v)) x.push_back(magnitude ? std::abs(v) : v);
  }
  st.s = DescribeSample(x);
  if (st.s.n == 0) return st;
  st.mean = st.s.mean;
  if (!band.present) return st;
  bool any = false;
  double lo = st.mean, hi = st.mean;
  for (std::size_t r = 0; r < band.t.rows.size(); ++r) {
    if (!Ok(band.t, r) || !Matches(band.t, r, where)) continue;
    double v = band.t.Number(r, metric);
    if (!std::isfinite(v)) continue;
    if (magnitude) v = std::abs(v);
    any = true;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  if (any) {
    st.band_low = lo;
    st.band_high = hi;
  }
  return st;
}

const char* const kStatSuffixes[] = {"_mean", "_ci95_low", "_ci95_high", "_n", "_band_low", "_band_high"};

void StatHeader(const std::string& metric, std::vector<std::string>* header) {
  for (const char* s : kStatSuffixes) header->push_back(metric + s);
}

void StatCells(const Stat& st, std::vector<std::string>* cells) {
  const bool interval = st.s.n >= 2;
  cells->push_back(CellNumber(st.mean));
  cells->push_back(interval ? CellNumber(st.s.ci95_low) : "");
  cells->push_back(interval ? CellNumber(st.s.ci95_high) : "");
  cells->push_back(std::to_string(st.s.n));
  cells->push_back(CellNumber(st.band_low));
  cells->push_back(CellNumber(st.band_high));
}

// The stage a figure's claims read (the first claim of `figure`), else the stage named `fallback`.
const ProtocolStage* FigureStage(const Protocol& p, const std::string& figure, const std::string& fallback) {
  for (const ProtocolClaim& c : p.claims)
    if (c.figure == figure)
      if (const ProtocolStage* s = p.FindStage(c.stage)) return s;
  return p.FindStage(fallback);
}

// The nominal sweep of a stage (required) and its band (if the stage has one and it ran).
std::pair<Sweep, Sweep> StageSweeps(const ProtocolStage& stage, const ReportInputs& in) {
  Sweep nominal = ReadSweep(in.out / stage.name, true);
  Sweep band;
  if (stage.band) {
    band = ReadSweep(in.out / (stage.name + ".band"), false);
    if (!band.present)
      std::fprintf(stderr, "refshape reproduce: warning: %s has no band sweep (%s.band/summary.csv): the "
                   "figures show no band\n", stage.name.c_str(), stage.name.c_str());
  }
  return {std::move(nominal), std::move(band)};
}

// ---- Figs. 4 and 5 ------------------------------------------------------------------------------
// Every reading of the claims on these stages, in the protocol's order: both figures show the same.
std::vector<std::string> SweepReadings(const Protocol& p, const std::vector<const ProtocolStage*>& stages) {
  std::vector<std::string> metrics;
  for (const ProtocolClaim& c : p.claims) {
    if (c.pareto || c.role == ClaimRole::kBehaviour) continue;  // the figures show the paper's quantities
    bool ours = false;
    for (const ProtocolStage* s : stages) ours = ours || (s && s->name == c.stage);
    if (!ours) continue;
    for (const Reading& r : c.readings)
      if (std::find(metrics.begin(), metrics.end(), r.metric) == metrics.end()) metrics.push_back(r.metric);
  }
  return metrics;
}

void WriteSweepFigure(const ProtocolStage& stage, const std::vector<std::string>& metrics, const ReportInputs& in,
                      const std::string& file) {
  const auto [nominal, band] = StageSweeps(stage, in);
  Writer w;
  std::vector<std::string> header = nominal.axes;
  header.push_back("runs");
  header.push_back("ok");
  for (const std::string& m : metrics) StatHeader(m, &header);
  w.Row(header);
  for (const std::vector<KeyValue>& point : Points(nominal)) {
    std::vector<std::string> cells;
    for (const KeyValue& kv : point) cells.push_back(CellNumber(kv.second));
    std::vector<Stat> stats;
    for (const std::string& m : metrics) stats.push_back(Describe(nominal, band, point, m, false));
    const Stat any = metrics.empty() ? Describe(nominal, band, point, "status", false) : stats.front();
    cells.push_back(std::to_string(any.runs));
    cells.push_back(std::to_string(any.ok));
    for (const Stat& st : stats) StatCells(st, &cells);
    w.Row(cells);
  }
  w.Save(in, file);
}

// ---- Fig. 6 -------------------------------------------------------------------------------------
// The extreme (signed, largest magnitude; the first wins a tie) of (s_i - s_i0) . n over i >= i0.
double NormalExtreme(const io::CsvTable& ts, std::size_t i0, const Eigen::Vector3d& n) {
  const Eigen::Vector3d s0(ts.data[7][i0], ts.data[8][i0], ts.data[9][i0]);
  double e = 0.0;
  for (std::size_t i = i0; i < ts.rows(); ++i) {
    const double v = (Eigen::Vector3d(ts.data[7][i], ts.data[8][i], ts.data[9][i]) - s0).dot(n);
    if (std::abs(v) > std::abs(e)) e = v;
  }
  return e;
}

bool Agrees(double ours, double metric) {
  return std::isfinite(metric) && std::abs(ours - metric) <= 0.01 * std::abs(metric) + 1e-6;
}

// The traces of one run (fig6_<v>.csv); `row` its summary row (t_contact, t_detect and the
// displacement metrics the traces are checked against).
void WriteTraces(const Sweep& nominal, std::size_t row, const ReportInputs& in, const std::string& file) {
  const fs::path run_dir = nominal.dir / nominal.t.Text(row, "run");
  run_folder::CheckRunFolder(run_dir);  // its time series only if the folder is intact
  const io::CsvTable ts = io::ReadCsvColumns(run_dir / "timeseries.csv",
                                             {"t", "f_x", "f_y", "f_z", "ft_x", "ft_y", "ft_z", "s_x", "s_y",
                                              "s_z", "penetration"});
  const std::size_t n = ts.rows();
  const double tc = nominal.t.Number(row, "t_contact"), td = nominal.t.Number(row, "t_detect");
  // The rows of the first touch and of the detection: the recorded tick at that time (1 us: t is
  // written with 6 decimals); none if the record is decimated past it.
  auto row_at = [&](double t) {
    if (!std::isfinite(t)) return n;
    for (std::size_t i = 0; i < n; ++i)
      if (std::abs(ts.data[0][i] - t) <= 1e-6) return i;
    return n;
  };
  const std::size_t ic = row_at(tc), id = row_at(td);
  auto s = [&](std::size_t i) { return Eigen::Vector3d(ts.data[7][i], ts.data[8][i], ts.data[9][i]); };
  // The contact normal (into the obstacle): the approach over the 10 ms before the first touch,
  // accepted only if it reproduces the run's own normal displacements (figure_data.h).
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  bool has_normal = false;
  if (ic < n) {
    std::size_t i0 = ic;
    while (i0 > 0 && ts.data[0][i0 - 1] >= tc - 0.010 - 1e-9) --i0;
    const Eigen::Vector3d approach = s(ic) - s(i0);
    if (approach.norm() > 0) {
      normal = approach.normalized();
      has_normal = Agrees(NormalExtreme(ts, ic, normal), nominal.t.Number(row, "disp_normal_from_touch")) &&
                   (id == n || Agrees(NormalExtreme(ts, id, normal), nominal.t.Number(row, "disp_normal_from_detect")));
    }
  }
  if (!has_normal)
    std::fprintf(stderr, "refshape reproduce: warning: %s: the contact normal is not recorded and the approach "
                 "does not reproduce the run's normal displacements: %s has no normal traces\n",
                 run_dir.c_str(), file.c_str());
  if (id == n && std::isfinite(td))
    std::fprintf(stderr, "refshape reproduce: warning: %s: no recorded row at t_detect (decimated record): %s has "
                 "no displacement traces\n", run_dir.c_str(), file.c_str());

  Writer w;
  w.Row({"t", "t_since_contact", "f_x", "f_y", "f_z", "f_any_axis", "f_norm", "ft_x", "ft_y", "ft_z", "ft_norm",
         "disp_3d_from_detect", "disp_normal_from_detect", "disp_normal_from_touch", "disp_lateral_from_detect",
         "penetration"});
  for (std::size_t i = 0; i < n && ic < n; ++i) {
    // To the microsecond the time series has (t is written with 6 decimals): no floating noise.
    const double since = std::round((ts.data[0][i] - tc) * 1e6) / 1e6;
    if (since < -0.1 - 1e-9 || since > 1.0 + 1e-9) continue;
    const Eigen::Vector3d f(ts.data[1][i], ts.data[2][i], ts.data[3][i]);
    const Eigen::Vector3d ft(ts.data[4][i], ts.data[5][i], ts.data[6][i]);
    std::vector<std::string> cells = {CellNumber(ts.data[0][i]), CellNumber(since), CellNumber(f.x()), CellNumber(f.y()), CellNumber(f.z()),
                                      CellNumber(f.cwiseAbs().maxCoeff()), CellNumber(f.norm()), CellNumber(ft.x()), CellNumber(ft.y()),
                                      CellNumber(ft.z()), CellNumber(ft.norm())};
    const bool after_detect = id < n && i >= id;
    const Eigen::Vector3d d = after_detect ? Eigen::Vector3d(s(i) - s(id)) : Eigen::Vector3d::Zero();
    const double along = d.dot(normal);
    cells.push_back(after_detect ? CellNumber(d.norm()) : "");
    cells.push_back(after_detect && has_normal ? CellNumber(along) : "");
    cells.push_back(i >= ic && has_normal ? CellNumber((s(i) - s(ic)).dot(normal)) : "");
    cells.push_back(after_detect && has_normal ? CellNumber((d - along * normal).norm()) : "");
    cells.push_back(CellNumber(ts.data[10][i]));
    w.Row(cells);
  }
  w.Save(in, file);
}

void WriteHumanContactFigure(const Protocol& p, const ProtocolStage& stage, const ReportInputs& in) {
  const auto [nominal, band] = StageSweeps(stage, in);
  // The traces: per contact velocity, the first ok replicate's run.
  std::vector<double> velocities;
  for (std::size_t r = 0; r < nominal.t.rows.size(); ++r) {
    const double v = nominal.t.Number(r, kVelocityKey);
    if (std::isfinite(v) && std::none_of(velocities.begin(), velocities.end(), [&](double u) { return Same(u, v); }))
      velocities.push_back(v);
  }
  for (double v : velocities) {
    std::size_t best = nominal.t.rows.size();
    for (std::size_t r = 0; r < nominal.t.rows.size(); ++r) {
      if (!Same(nominal.t.Number(r, kVelocityKey), v) || !Ok(nominal.t, r)) continue;
      // The lowest replicate (rows are in index order: without a replicate column, the first).
      if (best == nominal.t.rows.size() || nominal.t.Number(r, "replicate") < nominal.t.Number(best, "replicate"))
        best = r;
    }
    if (best == nominal.t.rows.size()) {
      std::fprintf(stderr, "refshape reproduce: warning: %s: no ok run at %s m/s: no fig6_%s.csv\n",
                   nominal.dir.c_str(), CellNumber(v).c_str(), CellNumber(v).c_str());
      continue;
    }
    WriteTraces(nominal, best, in, "fig6_" + CellNumber(v) + ".csv");
  }
  // The claims' readings at their points.
  Writer w;
  w.Row({"claim", "role", kVelocityKey, "metric", "primary", "magnitude", "paper", "tolerance", "mean", "ci95_low",
         "ci95_high", "n", "band_low", "band_high"});
  for (const ProtocolClaim& c : p.claims) {
    if (c.stage != stage.name || c.role == ClaimRole::kBehaviour) continue;  // Fig. 6's claims only
    double v = kNaN;
    for (const KeyValue& kv : c.where)
      if (kv.first == kVelocityKey) v = kv.second;
    for (const Reading& r : c.readings) {
      const Stat st = Describe(nominal, band, c.where, r.metric, r.magnitude);
      std::vector<std::string> cells = {CsvCell(c.id), ClaimRoleName(c.role), CellNumber(v), r.metric, r.primary ? "1" : "0",
                                        r.magnitude ? "1" : "0", c.paper ? CellNumber(*c.paper) : "",
                                        c.tolerance ? CellNumber(*c.tolerance) : ""};
      StatCells(st, &cells);  // mean, ci95_low, ci95_high, n, band_low, band_high (the header's order)
      w.Row(cells);
    }
  }
  w.Save(in, "fig6_summary.csv");
}

// ---- The strategy comparison --------------------------------------------------------------------
void WriteStrategies(const ProtocolStage& stage, const ReportInputs& in) {
  const Sweep s = ReadSweep(in.out / stage.name, true);
  const std::vector<std::string> names = {
      "obstacle.type", kVelocityKey, "strategy.type", "status", "peak_force_true_robot", "peak_force_measured", "impulse",
      "disp_3d_from_detect", "disp_normal_from_touch", "recontacts", "time_to_rest",
      "iso15066.transient_force_margin", "iso15066.transient_pressure_margin",
      "iso15066.quasi_static_force_margin", "iso15066.quasi_static_pressure_margin"};
  Writer w;
  w.Row(names);
  for (std::size_t r = 0; r < s.t.rows.size(); ++r) {
    std::vector<std::string> cells;
    for (const std::string& n : names) cells.push_back(CsvCell(s.t.Text(r, n)));
    w.Row(cells);
  }
  w.Save(in, "strategies.csv");
}

// ---- Pareto over (k, ko) ------------------------------------------------------------------------
void WritePareto(const ProtocolClaim& claim, const ProtocolStage& stage, const ReportInputs& in) {
  const ParetoTest& test = *claim.pareto;
  const auto [nominal, band] = StageSweeps(stage, in);
  std::string k_key = "strategy.shaper.k", ko_key = "strategy.shaper.ko";
  if (test.point.size() == 2) {
    k_key = test.point[0].first;
    ko_key = test.point[1].first;
  }
  std::vector<std::vector<KeyValue>> points;
  for (const std::vector<KeyValue>& p : Points(nominal)) {
    std::vector<KeyValue> q;
    for (const KeyValue& kv : p)
      if (kv.first == k_key || kv.first == ko_key) q.push_back(kv);
    if (q.size() == 2 && q[0].first != k_key) std::swap(q[0], q[1]);
    if (q.size() == 2) points.push_back(q);
  }
  std::vector<Stat> force, disp;
  std::vector<ParetoPoint> pts;
  std::vector<double> ks, kos;
  for (const auto& q : points) {
    force.push_back(Describe(nominal, band, q, test.force_metric, false));
    disp.push_back(Describe(nominal, band, q, test.displacement_metric, false));
    pts.push_back({q[0].second, q[1].second, force.back().mean, disp.back().mean, false});
    ks.push_back(q[0].second);
    kos.push_back(q[1].second);
  }
  const int knee = MarkParetoFront(pts);
  bool knee_on_edge = false;
  if (knee >= 0) {
    const ParetoPoint& kp = pts[static_cast<std::size_t>(knee)];
    knee_on_edge = Same(kp.k, *std::min_element(ks.begin(), ks.end())) ||
                   Same(kp.k, *std::max_element(ks.begin(), ks.end())) ||
                   Same(kp.ko, *std::min_element(kos.begin(), kos.end())) ||
                   Same(kp.ko, *std::max_element(kos.begin(), kos.end()));
  }
  Writer w;
  std::vector<std::string> header = {k_key, ko_key, "runs", "ok"};
  StatHeader(test.force_metric, &header);
  StatHeader(test.displacement_metric, &header);
  for (const char* h : {"on_front", "knee", "knee_on_edge", "paper_point"}) header.push_back(h);
  w.Row(header);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    std::vector<std::string> cells = {CellNumber(pts[i].k), CellNumber(pts[i].ko), std::to_string(force[i].runs),
                                      std::to_string(force[i].ok)};
    StatCells(force[i], &cells);
    StatCells(disp[i], &cells);
    cells.push_back(pts[i].on_front ? "1" : "0");
    cells.push_back(static_cast<int>(i) == knee ? "1" : "0");
    cells.push_back(knee_on_edge ? "1" : "0");
    const bool paper =
        test.point.size() == 2 && Same(pts[i].k, test.point[0].second) && Same(pts[i].ko, test.point[1].second);
    cells.push_back(paper ? "1" : "0");
    w.Row(cells);
  }
  w.Save(in, "pareto.csv");
}

}  // namespace

void WriteFigureData(const Protocol& p, const ReportInputs& in) {
  const ProtocolStage* fig4 = FigureStage(p, "Fig. 4", "fig4_k");
  const ProtocolStage* fig5 = FigureStage(p, "Fig. 5", "fig5_ko");
  const std::vector<std::string> readings = SweepReadings(p, {fig4, fig5});
  if (fig4) WriteSweepFigure(*fig4, readings, in, "fig4.csv");
  if (fig5) WriteSweepFigure(*fig5, readings, in, "fig5.csv");
  if (const ProtocolStage* fig6 = FigureStage(p, "Fig. 6", "fig6_human")) WriteHumanContactFigure(p, *fig6, in);
  if (const ProtocolStage* s = p.FindStage("strategies")) WriteStrategies(*s, in);
  for (const ProtocolClaim& c : p.claims)
    if (c.pareto)
      if (const ProtocolStage* s = p.FindStage(c.stage)) {
        WritePareto(c, *s, in);
        break;
      }
  // The names, units, labels and meanings of the metrics the CSVs hold (schema.h), for the
  // plotting script's labels.
  Writer schema;
  schema.os << run_folder::MetricSchemaJson();
  schema.Save(in, "metrics_schema.json");
}

}  // namespace refshape::experiments
