#include "refshape/experiments/reproduce/claims.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "refshape/experiments/analysis/run_set.h"
#include "refshape/io/atomic_file.h"
#include "refshape/io/csv.h"
#include "refshape/io/input_error.h"
#include "refshape/io/stop_signal.h"
#include "refshape/io/yaml_reader.h"
#include "refshape/run_folder/manifest.h"
#include "refshape/run_folder/schema.h"
#include "refshape/experiments/sweep/summary_stats.h"

namespace refshape::experiments {
namespace fs = std::filesystem;

namespace {


std::string Percent(double relative, const char* fmt = "%+.1f") { return ReportNumber(100.0 * relative, fmt) + " %"; }

// The axis values of a summary and of the protocol are the same doubles written as their shortest
// text; the slack only absorbs a value typed with more digits than it has.
bool SameValue(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(b)); }

bool Contains(const std::vector<double>& values, double v) {
  return std::any_of(values.begin(), values.end(), [&](double x) { return SameValue(x, v); });
}

// A stage folder's summary.csv, read once; absent when the stage has not run.
struct Table {
  fs::path file;
  std::optional<io::CsvText> csv;
};

class Tables {
 public:
  const Table& Get(const fs::path& file) {
    auto it = tables_.find(file.string());
    if (it != tables_.end()) return it->second;
    Table t;
    t.file = file;
    std::error_code ec;
    if (fs::exists(file, ec)) t.csv = io::ReadCsvText(file);
    return tables_.emplace(file.string(), std::move(t)).first->second;
  }

 private:
  std::map<std::string, Table> tables_;
};

// The rows of `t` whose columns `where` hold the given values (every row for an empty `where`).
// An axis the summary lacks is a protocol that does not describe this folder: an input error.
std::vector<std::size_t> MatchRows(const Table& t, const std::vector<KeyValue>& where) {
  std::vector<std::size_t> rows;
  for (const KeyValue& kv : where)
    if (t.csv->Column(kv.first) < 0)
      throw io::InputError({t.file.string(), 1}, kv.first, "(no such column)",
                           "is an axis of the claim's `where` that this summary does not have",
                           "a summary.csv of the stage the protocol names (its axes as columns)");
  for (std::size_t r = 0; r < t.csv->rows.size(); ++r) {
    bool ok = true;
    for (const KeyValue& kv : where) ok = ok && SameValue(t.csv->Number(r, kv.first), kv.second);
    if (ok) rows.push_back(r);
  }
  return rows;
}

// The values of `metric` over the ok rows among `rows` (|value| for a magnitude reading); a row
// that is not ok is counted in *excluded, a null value (e.g. no contact) left out.
std::vector<double> Values(const Table& t, const std::vector<std::size_t>& rows, const std::string& metric,
                           bool magnitude, int* excluded) {
  std::vector<double> v;
  for (std::size_t r : rows) {
    if (t.csv->Text(r, "status") != "ok") {
      if (excluded) ++*excluded;
      continue;
    }
    const double x = t.csv->Number(r, metric);
    if (std::isfinite(x)) v.push_back(magnitude ? std::abs(x) : x);
  }
  return v;
}

double Mean(const std::vector<double>& v) {
  if (v.empty()) return kNaN;
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

// The band cases of a band summary: case name -> its rows (in file order of first appearance).
std::vector<std::pair<std::string, std::vector<std::size_t>>> BandCases(const Table& t,
                                                                        const std::vector<std::size_t>& rows) {
  std::vector<std::pair<std::string, std::vector<std::size_t>>> cases;
  for (std::size_t r : rows) {
    const std::string& c = t.csv->Text(r, "case");
    auto it = std::find_if(cases.begin(), cases.end(), [&](const auto& p) { return p.first == c; });
    if (it == cases.end()) cases.push_back({c, {r}});
    else it->second.push_back(r);
  }
  return cases;
}

// The unknown of a band case: an unknown's name has no '.', a value may ("sensor_delay.0.01").
std::string UnknownOf(const std::string& case_name) {
  const std::size_t dot = case_name.find('.');
  return dot == std::string::npos ? case_name : case_name.substr(0, dot);
}

// The band cases the protocol puts in `stage`'s band in this scope.
std::vector<std::string> ExpectedBandCases(const Protocol& p, const std::string& stage, ProtocolScope scope) {
  std::vector<std::string> names;
  for (const ProtocolUnknown& u : p.unknowns)
    if ((scope == ProtocolScope::kFull || u.in_default) &&
        std::find(u.stages.begin(), u.stages.end(), stage) != u.stages.end())
      for (const UnknownCase& uc : BandCases(u)) names.push_back(uc.name);
  return names;
}

const ProtocolStage* StageOf(const Protocol& p, const std::string& name) {
  for (const ProtocolStage& s : p.stages)
    if (s.name == name) return &s;
  return nullptr;
}

std::string Unit(const std::string& metric) {
  const run_folder::MetricInfo* m = run_folder::FindMetric(metric);
  return m ? std::string(m->unit) : std::string();
}

std::string WithUnit(double v, const std::string& unit) {
  return ReportNumber(v) + (unit.empty() || unit == "1" ? "" : " " + unit);
}

std::string WhereText(const std::vector<KeyValue>& where) {
  std::string s;
  for (const KeyValue& kv : where) s += (s.empty() ? "" : ", ") + kv.first + " = " + ReportNumber(kv.second, "%.6g");
  return s.empty() ? "every point" : s;
}

std::string ValuesText(const std::vector<double>& v) {
  std::string s;
  for (double x : v) s += (s.empty() ? "" : ", ") + ReportNumber(x, "%.6g");
  return "{" + s + "}";
}

// A band: the value (or difference) of each case, judged alone; what band_low/high, band_unknowns
// and holds_across_band are made of.
struct BandCase {
  std::string name;
  double value = kNaN;  // NaN: no ok run with a value
  bool holds = false;
};

void ApplyBand(const std::vector<BandCase>& cases, const std::vector<std::string>& expected, double nominal,
               ClaimResult* c) {
  double lo = nominal, hi = nominal;
  std::vector<std::string> missing, failed, broken;
  bool holds = true;
  std::set<std::string> seen;
  for (const BandCase& b : cases) {
    seen.insert(b.name);
    const std::string u = UnknownOf(b.name);
    if (std::find(c->band_unknowns.begin(), c->band_unknowns.end(), u) == c->band_unknowns.end())
      c->band_unknowns.push_back(u);
    c->band_cases.push_back({b.name, std::isfinite(b.value) ? std::optional<double>(b.value) : std::nullopt,
                             std::isfinite(b.value) && b.holds});
    if (!std::isfinite(b.value)) {
      failed.push_back(b.name);
      holds = false;
      continue;
    }
    lo = std::isfinite(lo) ? std::min(lo, b.value) : b.value;
    hi = std::isfinite(hi) ? std::max(hi, b.value) : b.value;
    if (!b.holds) {
      broken.push_back(b.name);
      holds = false;
    }
  }
  for (const std::string& name : expected)
    if (!seen.count(name)) {
      missing.push_back(name);
      holds = false;
    }
  if (std::isfinite(lo)) {
    c->band_low = lo;
    c->band_high = hi;
  }
  c->holds_across_band = holds;
  auto list = [](const std::vector<std::string>& v) {
    std::string s;
    for (const std::string& x : v) s += (s.empty() ? "" : ", ") + x;
    return s;
  };
  std::string note;
  // A categorical unknown's cases are named by value (NAME.VALUE): the note names them all.
  const bool by_value = std::any_of(expected.begin(), expected.end(), [](const std::string& name) {
    return !name.ends_with(".low") && !name.ends_with(".high");
  });
  if (holds) note = by_value ? "; holds in every band case (" + list(expected) + ")"
                             : "; holds at both ends of every unknown of the band";
  if (!broken.empty()) note += "; does not hold in the band case(s) " + list(broken);
  if (!failed.empty()) note += "; band case(s) without an ok run: " + list(failed);
  if (!missing.empty()) note += "; band case(s) not run: " + list(missing);
  c->rule += note;
}

// The band summary of a stage, or null (with the reason in the rule) when the stage has none.
const Table* BandTable(const Protocol& p, const ProtocolClaim& claim, const ReportInputs& in, Tables& tables,
                       ClaimResult* c) {
  const ProtocolStage* s = StageOf(p, claim.stage);
  if (!s || !s->band) return nullptr;
  const Table& t = tables.Get(in.out / (claim.stage + ".band") / "summary.csv");
  if (!t.csv) {
    c->rule += "; the band (" + claim.stage + ".band) was not run";
    return nullptr;
  }
  if (t.csv->Column("case") < 0)
    throw io::InputError({t.file.string(), 1}, "case", "(no such column)", "is missing from a band summary",
                         "a band sweep with cases UNKNOWN.low / UNKNOWN.high");
  return &t;
}

ClaimResult Base(const ProtocolClaim& claim, const Reading& reading) {
  ClaimResult c;
  c.id = claim.id;
  c.figure = claim.figure;
  c.claim = claim.claim;
  c.quantity = claim.quantity;
  c.reading = reading.metric;
  c.primary = reading.primary;
  c.role = claim.role;
  c.paper = claim.paper;
  c.tolerance = claim.tolerance;
  c.magnitude = reading.magnitude;
  c.unit = Unit(reading.metric);
  c.at_most = reading.at_most;
  c.at_least = reading.at_least;
  return c;
}

std::string ReadingText(const Reading& r) { return r.magnitude ? "|" + r.metric + "|" : r.metric; }

// ---- value claims (calibration, prediction) -----------------------------------------------------
bool WithinTolerance(double v, double paper, double tolerance) {
  return std::abs(v - paper) <= tolerance * std::abs(paper);
}

void EvaluateValue(const Protocol& p, const ProtocolClaim& claim, const Reading& reading, const ReportInputs& in,
                   Tables& tables, ClaimResult* c) {
  const double paper = claim.paper.value_or(kNaN);
  const double tol = claim.tolerance.value_or(kNaN);
  c->rule = "PASS iff |ours - paper| <= " + ReportNumber(100 * tol, "%.4g") + " % of |paper| (ours: the mean over seeds of " +
            ReadingText(reading) + " at " + WhereText(claim.where) + ")";
  const Table& t = tables.Get(in.out / claim.stage / "summary.csv");
  if (!t.csv) {
    c->rule += "; FAIL: the stage " + claim.stage + " has no summary.csv (not run)";
    return;
  }
  const std::vector<std::size_t> rows = MatchRows(t, claim.where);
  const std::vector<double> v = Values(t, rows, reading.metric, reading.magnitude, &c->excluded);
  const SampleStats s = DescribeSample(v);
  c->n = static_cast<int>(s.n);
  if (s.n == 0) {
    c->rule += "; FAIL: no ok run with a value (" + std::to_string(rows.size()) + " run(s), " +
               std::to_string(c->excluded) + " failed, diverged or pending)";
    return;
  }
  c->ours = s.mean;
  if (s.n >= 2) {
    c->ours_low = s.ci95_low;
    c->ours_high = s.ci95_high;
  }
  if (paper != 0) c->signed_error = (s.mean - paper) / paper;
  c->pass = WithinTolerance(s.mean, paper, tol);
  c->rule += "; " + std::to_string(s.n) + " seed(s)";
  if (c->excluded) c->rule += " (" + std::to_string(c->excluded) + " run(s) not ok, left out)";
  if (c->signed_error) c->rule += "; ours " + Percent(*c->signed_error) + " from the paper";
  if (const Table* band = BandTable(p, claim, in, tables, c)) {
    std::vector<BandCase> cases;
    for (const auto& [name, case_rows] : BandCases(*band, MatchRows(*band, claim.where))) {
      BandCase b{name, Mean(Values(*band, case_rows, reading.metric, reading.magnitude, nullptr)), false};
      b.holds = std::isfinite(b.value) && WithinTolerance(b.value, paper, tol);
      cases.push_back(b);
    }
    ApplyBand(cases, ExpectedBandCases(p, claim.stage, in.scope), s.mean, c);
  }
}

// ---- behaviour claims ---------------------------------------------------------------------------
std::string BoundText(const Reading& r, const std::string& unit) {
  std::string s;
  if (r.at_least) s += ">= " + WithUnit(*r.at_least, unit);
  if (r.at_most) s += (s.empty() ? "<= " : " and <= ") + WithUnit(*r.at_most, unit);
  return s;
}

// The runs at a behaviour claim's point(s), judged one by one against the reading's bound.
struct BehaviourRuns {
  int ok = 0, not_ok = 0, failing = 0;  // failing: ok runs without a value or outside the bound
  double worst = kNaN;                  // the largest value (at_most), else the smallest
  std::size_t worst_row = 0;
  std::size_t first_failing = 0;
};

BehaviourRuns JudgeRuns(const Table& t, const std::vector<std::size_t>& rows, const Reading& reading) {
  BehaviourRuns b;
  const BoundTest bound = BoundOf(reading);
  for (std::size_t r : rows) {
    if (t.csv->Text(r, "status") != "ok") {
      ++b.not_ok;
      continue;
    }
    ++b.ok;
    double v = t.csv->Number(r, reading.metric);
    if (reading.magnitude) v = std::abs(v);
    if (!bound.Holds(v) && b.failing++ == 0) b.first_failing = r;
    if (std::isnan(v)) continue;
    const bool worse = std::isnan(b.worst) || (reading.at_most ? v > b.worst : v < b.worst);
    if (worse) {
      b.worst = v;
      b.worst_row = r;
    }
  }
  return b;
}

// The axis values (and seed) of a row, for the rule text.
std::string RowText(const Table& t, std::size_t row, const std::vector<std::string>& axes) {
  std::string s;
  for (const std::string& a : axes) {
    if (t.csv->Column(a) < 0) continue;
    const std::string& text = t.csv->Text(row, a);
    const std::optional<double> v = io::ParseFiniteNumber(text);
    s += (s.empty() ? "" : ", ") + a + " = " + (v ? ReportNumber(*v, "%.6g") : text);
  }
  return s.empty() ? "row " + std::to_string(row + 2) : s;
}

// The point's columns of a summary: those between `status` and the first metric (the axes, case,
// replicate; run_summary.h).
std::vector<std::string> RowKeys(const Table& t, const std::string& metric) {
  std::vector<std::string> keys;
  bool after_status = false;
  for (const std::string& h : t.csv->header) {
    if (after_status && (h == metric || run_folder::FindMetric(h))) break;
    if (after_status) keys.push_back(h);
    after_status = after_status || h == "status";
  }
  return keys;
}

void EvaluateBehaviour(const Protocol& p, const ProtocolClaim& claim, const Reading& reading, const ReportInputs& in,
                       Tables& tables, ClaimResult* c) {
  c->rule = "PASS iff every run at " + WhereText(claim.where) + " (every seed) is ok and has " + ReadingText(reading) +
            " " + BoundText(reading, c->unit) + " (a null value does not meet a bound); ours: the " +
            (reading.at_most ? "largest" : "smallest") + " value over the runs";
  const Table& t = tables.Get(in.out / claim.stage / "summary.csv");
  if (!t.csv) {
    c->rule += "; FAIL: the stage " + claim.stage + " has no summary.csv (not run)";
    return;
  }
  const std::vector<std::size_t> rows = MatchRows(t, claim.where);
  const BehaviourRuns b = JudgeRuns(t, rows, reading);
  c->n = b.ok;
  c->excluded = b.not_ok;
  if (std::isfinite(b.worst)) c->ours = b.worst;
  c->pass = b.ok > 0 && b.not_ok == 0 && b.failing == 0;
  c->rule += "; " + std::to_string(b.ok) + " ok run(s)";
  const std::vector<std::string> keys = RowKeys(t, reading.metric);
  if (std::isfinite(b.worst)) c->rule += "; the worst at " + RowText(t, b.worst_row, keys);
  if (b.ok == 0) c->rule += "; FAIL: no ok run";
  if (b.not_ok) c->rule += "; FAIL: " + std::to_string(b.not_ok) + " run(s) not ok (failed, diverged or pending)";
  if (b.failing) {
    const double v = t.csv->Number(b.first_failing, reading.metric);
    c->rule += "; FAIL: " + std::to_string(b.failing) + " run(s) outside the bound, first at " +
               RowText(t, b.first_failing, keys) + " (" + (std::isnan(v) ? std::string("null") : WithUnit(v, c->unit)) + ")";
  }
  if (const Table* band = BandTable(p, claim, in, tables, c)) {
    std::vector<BandCase> cases;
    for (const auto& [name, case_rows] : BandCases(*band, MatchRows(*band, claim.where))) {
      const BehaviourRuns bb = JudgeRuns(*band, case_rows, reading);
      cases.push_back({name, bb.worst, bb.ok > 0 && bb.not_ok == 0 && bb.failing == 0});
    }
    ApplyBand(cases, ExpectedBandCases(p, claim.stage, in.scope), b.worst, c);
    c->rule += " (a band case: its worst run, one seed, against the same bound)";
  }
}

// ---- trends -------------------------------------------------------------------------------------
struct Difference {
  double low_mean = kNaN, plateau_mean = kNaN, d = kNaN;
  std::optional<double> ci_low, ci_high;
  std::size_t n_low = 0, n_plateau = 0;
};

// The difference of the means plateau - low end and its Welch 95 % interval (Student's t at the
// Welch-Satterthwaite degrees of freedom, rounded down: the wider interval). Two identical groups
// without spread give the degenerate interval [d, d]; a group of one run gives none.
Difference WelchDifference(const std::vector<double>& low, const std::vector<double>& plateau) {
  Difference r;
  r.n_low = low.size();
  r.n_plateau = plateau.size();
  if (low.empty() || plateau.empty()) return r;
  const SampleStats a = DescribeSample(low), b = DescribeSample(plateau);
  r.low_mean = a.mean;
  r.plateau_mean = b.mean;
  r.d = b.mean - a.mean;
  if (a.n < 2 || b.n < 2) return r;
  const double va = a.sd * a.sd / static_cast<double>(a.n), vb = b.sd * b.sd / static_cast<double>(b.n);
  const double se = std::sqrt(va + vb);
  double half = 0.0;
  if (se > 0) {
    const double dof = (va + vb) * (va + vb) /
                       (va * va / static_cast<double>(a.n - 1) + vb * vb / static_cast<double>(b.n - 1));
    half = StudentT975(std::max(1, static_cast<int>(std::floor(dof)))) * se;
  }
  r.ci_low = r.d - half;
  r.ci_high = r.d + half;
  return r;
}

bool LargeEnough(double d, double low_mean, double min_effect) {
  return std::abs(d) >= min_effect * std::abs(low_mean);
}

void EvaluateTrend(const Protocol& p, const ProtocolClaim& claim, const Reading& reading, const ReportInputs& in,
                   Tables& tables, ClaimResult* c) {
  const TrendTest& tr = *claim.trend;
  const std::string dir = tr.direction > 0 ? "larger" : "smaller";
  c->tolerance.reset();
  c->paper.reset();
  c->rule = "d = mean of " + ReadingText(reading) + " over the plateau " + tr.axis + " " + ValuesText(tr.plateau) +
            " minus over the low end " + ValuesText(tr.low_end) + " (every seed; " + WhereText(claim.where) +
            "); PASS iff d is " + dir + " than 0 with its Welch 95 % interval excluding 0 and |d| >= " +
            ReportNumber(100 * tr.min_effect, "%.4g") + " % of |low-end mean|";
  const Table& t = tables.Get(in.out / claim.stage / "summary.csv");
  if (!t.csv) {
    c->rule += "; FAIL: the stage " + claim.stage + " has no summary.csv (not run)";
    return;
  }
  if (t.csv->Column(tr.axis) < 0)
    throw io::InputError({t.file.string(), 1}, tr.axis, "(no such column)", "is the trend's axis but not a column",
                         "a summary.csv of the stage the protocol names (its axes as columns)");
  auto groups = [&](const Table& tab, const std::vector<std::size_t>& rows, int* excluded) {
    std::vector<std::size_t> lo, pl;
    for (std::size_t r : rows) {
      const double x = tab.csv->Number(r, tr.axis);
      if (Contains(tr.low_end, x)) lo.push_back(r);
      else if (Contains(tr.plateau, x)) pl.push_back(r);
    }
    return WelchDifference(Values(tab, lo, reading.metric, reading.magnitude, excluded),
                           Values(tab, pl, reading.metric, reading.magnitude, excluded));
  };
  const Difference d = groups(t, MatchRows(t, claim.where), &c->excluded);
  c->n = static_cast<int>(d.n_low + d.n_plateau);
  if (!std::isfinite(d.d)) {
    c->rule += "; FAIL: no ok run with a value at the " + std::string(d.n_low == 0 ? "low end" : "plateau") +
               " (" + std::to_string(c->excluded) + " run(s) failed, diverged or pending)";
    return;
  }
  c->ours = d.d;
  c->ours_low = d.ci_low;
  c->ours_high = d.ci_high;
  c->low_end_mean = d.low_mean;
  c->plateau_mean = d.plateau_mean;
  const bool sign = tr.direction * d.d > 0;
  const bool excludes = d.ci_low && (*d.ci_low > 0 || *d.ci_high < 0);
  const bool effect = LargeEnough(d.d, d.low_mean, tr.min_effect);
  c->pass = sign && excludes && effect;
  c->rule += "; " + std::to_string(d.n_low) + " low-end and " + std::to_string(d.n_plateau) + " plateau run(s)";
  if (c->excluded) c->rule += " (" + std::to_string(c->excluded) + " not ok, left out)";
  c->rule += "; d = " + WithUnit(d.d, c->unit) + " (" +
             (d.low_mean != 0 ? Percent(d.d / std::abs(d.low_mean)) + " of the low end" : "low end 0") + ")";
  if (!sign) c->rule += "; FAIL: d has the wrong sign";
  else if (!d.ci_low) c->rule += "; FAIL: no interval (fewer than 2 runs in a group)";
  else if (!excludes) c->rule += "; FAIL: the interval contains 0 (d is within the spread over seeds)";
  else if (!effect) c->rule += "; FAIL: |d| is below the minimum effect";
  if (const Table* band = BandTable(p, claim, in, tables, c)) {
    if (band->csv->Column(tr.axis) < 0)
      throw io::InputError({band->file.string(), 1}, tr.axis, "(no such column)",
                           "is the trend's axis but not a column", "the band sweep of the stage");
    std::vector<BandCase> cases;
    for (const auto& [name, case_rows] : BandCases(*band, MatchRows(*band, claim.where))) {
      const Difference bd = groups(*band, case_rows, nullptr);
      // One seed per band case: the sign and the minimum effect, no interval.
      cases.push_back({name, bd.d,
                       std::isfinite(bd.d) && tr.direction * bd.d > 0 && LargeEnough(bd.d, bd.low_mean, tr.min_effect)});
    }
    ApplyBand(cases, ExpectedBandCases(p, claim.stage, in.scope), d.d, c);
    c->rule += " (a band case: its own d, one seed, sign and minimum effect)";
  }
}

// ---- the Pareto test ----------------------------------------------------------------------------
// Distance of `q` to the front, each objective in units of its range over the grid.
double DistanceToFront(const std::vector<ParetoPoint>& pts, const ParetoPoint& q) {
  double fmin = 1e300, fmax = -1e300, dmin = 1e300, dmax = -1e300;
  for (const ParetoPoint& p : pts)
    if (std::isfinite(p.force) && std::isfinite(p.displacement)) {
      fmin = std::min(fmin, p.force);
      fmax = std::max(fmax, p.force);
      dmin = std::min(dmin, p.displacement);
      dmax = std::max(dmax, p.displacement);
    }
  double gap = kNaN;
  for (const ParetoPoint& p : pts)
    if (p.on_front) {
      const double g = std::hypot((q.force - p.force) / std::max(fmax - fmin, 1e-12),
                                  (q.displacement - p.displacement) / std::max(dmax - dmin, 1e-12));
      if (!(g >= gap)) gap = g;
    }
  return gap;
}

void EvaluatePareto(const ProtocolClaim& claim, const ReportInputs& in, Tables& tables, ClaimResult* c) {
  const ParetoTest& pt = *claim.pareto;
  c->tolerance.reset();
  c->paper.reset();
  c->magnitude = false;
  c->unit = "1";
  c->rule = "PASS iff " + WhereText(pt.point) + " is within " + ReportNumber(pt.max_distance, "%.4g") +
            " of the Pareto front of the grid in (" + pt.force_metric + ", " + pt.displacement_metric +
            ") (both minimised, each normalised by its range over the grid; the mean over seeds at each point)";
  const Table& t = tables.Get(in.out / claim.stage / "summary.csv");
  if (!t.csv) {
    c->rule += "; FAIL: the stage " + claim.stage + " has no summary.csv (not run)";
    return;
  }
  const std::vector<std::size_t> rows = MatchRows(t, claim.where);
  for (const KeyValue& kv : pt.point)
    if (t.csv->Column(kv.first) < 0)
      throw io::InputError({t.file.string(), 1}, kv.first, "(no such column)",
                           "is a key of the Pareto point but not a column", "the grid's axes");
  // The grid's points: the values of the point's keys; their replicates averaged.
  std::vector<std::vector<double>> keys;
  std::vector<std::vector<std::size_t>> members;
  for (std::size_t r : rows) {
    std::vector<double> k;
    for (const KeyValue& kv : pt.point) k.push_back(t.csv->Number(r, kv.first));
    std::size_t i = 0;
    for (; i < keys.size(); ++i)
      if (std::equal(k.begin(), k.end(), keys[i].begin(), SameValue)) break;
    if (i == keys.size()) {
      keys.push_back(k);
      members.emplace_back();
    }
    members[i].push_back(r);
  }
  std::vector<ParetoPoint> pts;
  int target = -1;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    ParetoPoint q;
    q.k = keys[i].empty() ? 0 : keys[i][0];
    q.ko = keys[i].size() < 2 ? 0 : keys[i][1];
    q.force = Mean(Values(t, members[i], pt.force_metric, false, &c->excluded));
    q.displacement = Mean(Values(t, members[i], pt.displacement_metric, false, nullptr));
    if (std::isfinite(q.force) && std::isfinite(q.displacement)) ++c->n;
    bool is_target = true;
    for (std::size_t j = 0; j < pt.point.size(); ++j) is_target = is_target && SameValue(keys[i][j], pt.point[j].second);
    if (is_target) target = static_cast<int>(i);
    pts.push_back(q);
  }
  const int knee = MarkParetoFront(pts);
  if (target < 0 || !std::isfinite(pts[static_cast<std::size_t>(target)].force) ||
      !std::isfinite(pts[static_cast<std::size_t>(target)].displacement)) {
    c->rule += target < 0 ? "; FAIL: the point is not in the grid" : "; FAIL: no ok run with a value at the point";
    return;
  }
  const double gap = DistanceToFront(pts, pts[static_cast<std::size_t>(target)]);
  c->ours = gap;
  c->pass = std::isfinite(gap) && gap <= pt.max_distance;
  c->rule += "; " + std::to_string(c->n) + " grid point(s) with values";
  if (c->excluded) c->rule += " (" + std::to_string(c->excluded) + " run(s) not ok, left out)";
  c->rule += pts[static_cast<std::size_t>(target)].on_front ? "; the point is on the front" : "; the point is off the front";
  if (knee >= 0) {
    std::string at, edge;
    for (std::size_t j = 0; j < pt.point.size(); ++j) {
      const double v = keys[static_cast<std::size_t>(knee)][j];
      double lo = v, hi = v;
      for (const std::vector<double>& k : keys) {
        lo = std::min(lo, k[j]);
        hi = std::max(hi, k[j]);
      }
      at += (at.empty() ? "" : ", ") + pt.point[j].first + " = " + ReportNumber(v, "%.6g");
      if (lo < hi && (v == lo || v == hi))
        edge += (edge.empty() ? "" : ", ") + pt.point[j].first + (v == lo ? " at its smallest" : " at its largest");
    }
    c->rule += "; the front's knee is at " + at;
    if (!edge.empty()) c->rule += ", on the grid's edge (" + edge + " value): the grid may not hold the true knee";
  }
  c->rule += "; no band for a Pareto test";
}

}  // namespace

std::vector<ClaimResult> EvaluateClaims(const Protocol& p, const ReportInputs& in) {
  Tables tables;
  std::vector<ClaimResult> out;
  for (const ProtocolClaim& claim : p.claims)
    for (const Reading& reading : claim.readings) {
      io::ThrowIfStopRequested();
      ClaimResult c = Base(claim, reading);
      if (claim.pareto) EvaluatePareto(claim, in, tables, &c);
      else if (claim.trend) EvaluateTrend(p, claim, reading, in, tables, &c);
      else if (claim.role == ClaimRole::kBehaviour) EvaluateBehaviour(p, claim, reading, in, tables, &c);
      else EvaluateValue(p, claim, reading, in, tables, &c);
      out.push_back(std::move(c));
    }
  return out;
}

std::string Headline::Text() const {
  return std::to_string(pass) + " of " + std::to_string(counted) +
         " predictions, trends and behaviour claims PASS (primary readings)";
}

Headline HeadlineCount(const std::vector<ClaimResult>& claims) {
  Headline h;
  for (const ClaimResult& c : claims)
    if (c.primary && c.role != ClaimRole::kCalibration) {
      ++h.counted;
      h.pass += c.pass ? 1 : 0;
    }
  return h;
}

// ---- claims.json ----------------------------------------------------------------------------------
namespace {

std::string JsonNumber(const std::optional<double>& v) {
  return v && std::isfinite(*v) ? ShortestNumberText(*v) : std::string("null");
}

// A YAML node (read from a JSON file) as JSON: a plain scalar that is a number, true, false or null
// stays one; any other scalar (a quoted one: "0001") is a string; maps keep their order.
std::string NodeJson(const YAML::Node& n, const std::string& indent) {
  if (!n || n.IsNull()) return "null";
  if (n.IsScalar()) {
    const std::string& s = n.Scalar();
    if (n.Tag() != "!") {
      if (s == "true" || s == "false" || s == "null") return s;
      double v = 0;
      const std::from_chars_result r = std::from_chars(s.data(), s.data() + s.size(), v);
      if (r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(v)) return ShortestNumberText(v);
    }
    return run_folder::JsonString(s);
  }
  const std::string inner = indent + "  ";
  std::string out;
  if (n.IsSequence()) {
    out = "[";
    bool first = true;
    for (const YAML::Node& e : n) {
      out += (first ? "" : ", ") + NodeJson(e, inner);
      first = false;
    }
    return out + "]";
  }
  out = "{";
  bool first = true;
  for (const auto& kv : n) {
    out += (first ? "\n" : ",\n") + inner + run_folder::JsonString(kv.first.Scalar()) + ": " + NodeJson(kv.second, inner);
    first = false;
  }
  return out + (first ? "}" : "\n" + indent + "}");
}

// calibration.json as a node; null when absent. A file that is not JSON is an input error.
YAML::Node LoadCalibration(const fs::path& out) {
  const fs::path file = out / "calibration.json";
  std::error_code ec;
  if (!fs::exists(file, ec)) return YAML::Node();
  try {
    YAML::Node n = YAML::LoadFile(file.string());
    if (!n.IsMap()) throw io::InputError({file.string(), 1}, "is not a JSON object (calibration.json)");
    return n;
  } catch (const YAML::Exception& e) {
    throw io::InputError({file.string(), e.mark.line + 1}, std::string("is not valid JSON: ") + e.msg);
  }
}

std::string ScopeText(ProtocolScope s) { return s == ProtocolScope::kFull ? "full" : "default"; }

}  // namespace

std::string ClaimsJson(const std::vector<ClaimResult>& claims, const ReportInputs& in) {
  const Headline h = HeadlineCount(claims);
  std::ostringstream j;
  j << "{\n  \"format\": \"refshape-claims-1\",\n  \"tool_version\": " << run_folder::JsonString(in.tool_version)
    << ",\n  \"scope\": \"" << ScopeText(in.scope) << "\",\n  \"headline\": {\"pass\": " << h.pass
    << ", \"counted\": " << h.counted << ", \"text\": " << run_folder::JsonString(h.Text())
    << "},\n  \"calibration\": " << NodeJson(LoadCalibration(in.out), "  ") << ",\n  \"claims\": [";
  for (std::size_t i = 0; i < claims.size(); ++i) {
    const ClaimResult& c = claims[i];
    auto s = [](const std::string& x) { return run_folder::JsonString(x); };
    j << (i ? ",\n" : "\n") << "    {\"id\": " << s(c.id) << ", \"figure\": " << s(c.figure)
      << ", \"claim\": " << s(c.claim) << ", \"quantity\": " << s(c.quantity) << ", \"reading\": " << s(c.reading)
      << ", \"primary\": " << (c.primary ? "true" : "false") << ", \"role\": " << s(ClaimRoleName(c.role))
      << ", \"paper\": " << JsonNumber(c.paper) << ", \"ours\": " << JsonNumber(c.ours)
      << ", \"ours_low\": " << JsonNumber(c.ours_low) << ", \"ours_high\": " << JsonNumber(c.ours_high)
      << ", \"band_low\": " << JsonNumber(c.band_low) << ", \"band_high\": " << JsonNumber(c.band_high)
      << ", \"signed_error\": " << JsonNumber(c.signed_error) << ", \"tolerance\": " << JsonNumber(c.tolerance)
      << ", \"rule\": " << s(c.rule) << ", \"result\": " << (c.pass ? "\"PASS\"" : "\"FAIL\"")
      << ", \"unit\": " << s(c.unit) << ", \"magnitude\": " << (c.magnitude ? "true" : "false")
      << ", \"n\": " << c.n << ", \"excluded\": " << c.excluded << ", \"band_unknowns\": [";
    for (std::size_t u = 0; u < c.band_unknowns.size(); ++u) j << (u ? ", " : "") << s(c.band_unknowns[u]);
    j << "], \"holds_across_band\": "
      << (c.holds_across_band ? (*c.holds_across_band ? "true" : "false") : "null") << ", \"band_cases\": [";
    for (std::size_t b = 0; b < c.band_cases.size(); ++b)
      j << (b ? ", " : "") << "{\"case\": " << s(c.band_cases[b].name) << ", \"value\": "
        << JsonNumber(c.band_cases[b].value) << ", \"holds\": " << (c.band_cases[b].holds ? "true" : "false") << "}";
    j << "]"
      << ", \"low_end_mean\": " << JsonNumber(c.low_end_mean) << ", \"plateau_mean\": " << JsonNumber(c.plateau_mean)
      << ", \"at_most\": " << JsonNumber(c.at_most) << ", \"at_least\": " << JsonNumber(c.at_least) << "}";
  }
  j << (claims.empty() ? "]\n}\n" : "\n  ]\n}\n");
  return j.str();
}

void WriteClaimsJson(const std::vector<ClaimResult>& claims, const ReportInputs& in) {
  const std::string text = ClaimsJson(claims, in);
  io::ThrowIfStopRequested();
  if (in.note) in.note("claims.json");
  io::WriteFileAtomically(in.out / "claims.json", text);
}

// ---- the README's summary -------------------------------------------------------------------------
namespace {

std::optional<double> NumberOf(const YAML::Node& n) {
  if (!n || !n.IsScalar() || n.Scalar() == "null") return std::nullopt;
  double v = 0;
  const std::string& s = n.Scalar();
  const std::from_chars_result r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

std::string TextOf(const YAML::Node& n) { return n && n.IsScalar() ? n.Scalar() : std::string(); }

std::string ValueCell(const std::optional<double>& v, const std::string& unit) {
  return v ? WithUnit(*v, unit) : std::string("-");
}

}  // namespace

std::string ReproductionSummaryMarkdown(const fs::path& claims_json) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(claims_json.string());
  } catch (const YAML::BadFile&) {
    throw io::InputError({claims_json.string(), 0}, "cannot be read");
  } catch (const YAML::Exception& e) {
    throw io::InputError({claims_json.string(), e.mark.line + 1}, std::string("is not valid JSON: ") + e.msg);
  }
  if (!root.IsMap() || !root["claims"] || !root["claims"].IsSequence() || !root["headline"])
    throw io::InputError({claims_json.string(), 1}, "claims", "", "is missing",
                         "a claims.json of `refshape reproduce` ({\"headline\": ..., \"claims\": [...]})");
  std::ostringstream md;
  md << "**" << TextOf(root["headline"]["text"]) << "** (scope: " << TextOf(root["scope"])
     << "; refshape " << TextOf(root["tool_version"]) << "). Generated from "
     << "[docs/reproduction/claims.json](docs/reproduction/claims.json) by `scripts/update_readme_summary.sh`; "
        "every reading, rule and band is in the report.md of a run.\n\n"
     << "| claim | role | reading (primary) | paper | ours (95 % interval over seeds) | signed error | "
        "tolerance | band over the unknowns | holds across the band | result |\n"
     << "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const char* role : {"prediction", "trend", "behaviour", "calibration"})
    for (const YAML::Node& c : root["claims"]) {
      if (TextOf(c["role"]) != role || TextOf(c["primary"]) != "true") continue;
      const std::string unit = TextOf(c["unit"]);
      std::string ours = ValueCell(NumberOf(c["ours"]), unit);
      if (NumberOf(c["ours_low"]) && NumberOf(c["ours_high"]))
        ours += " [" + ReportNumber(*NumberOf(c["ours_low"])) + ", " + ReportNumber(*NumberOf(c["ours_high"])) + "]";
      std::string band = "-";
      if (NumberOf(c["band_low"]) && NumberOf(c["band_high"]))
        band = "[" + ReportNumber(*NumberOf(c["band_low"])) + ", " + ReportNumber(*NumberOf(c["band_high"])) + "]";
      const std::string holds = TextOf(c["holds_across_band"]);
      const std::optional<double> err = NumberOf(c["signed_error"]), tol = NumberOf(c["tolerance"]);
      const std::optional<double> at_most = NumberOf(c["at_most"]), at_least = NumberOf(c["at_least"]);
      std::string tol_cell = tol ? "±" + ReportNumber(100 * *tol, "%.4g") + " %" : "-";
      if (at_least || at_most) {
        tol_cell = at_least ? "≥ " + WithUnit(*at_least, unit) : "";
        if (at_most) tol_cell += (tol_cell.empty() ? "≤ " : ", ≤ ") + WithUnit(*at_most, unit);
      }
      const bool pass = TextOf(c["result"]) == "PASS";
      md << "| " << TextOf(c["id"]) << " (" << TextOf(c["figure"]) << ") | "
         << (std::string(role) == "calibration" ? "calibration target (fitted, not counted)" : role) << " | `"
         << TextOf(c["reading"]) << "`" << (TextOf(c["magnitude"]) == "true" ? " (magnitude)" : "") << " | "
         << ValueCell(NumberOf(c["paper"]), unit) << " | " << ours << " | " << (err ? Percent(*err) : "-") << " | "
         << tol_cell << " | " << band << " | "
         << (holds == "true" ? "yes" : holds == "false" ? "no" : "-") << " | " << (pass ? "PASS" : "**FAIL**")
         << " |\n";
    }
  const YAML::Node cal = root["calibration"];
  if (cal && cal.IsMap() && cal["chosen"] && cal["chosen"].IsMap()) {
    md << "\nCalibration (" << TextOf(cal["objective"]) << " over " << TextOf(cal["points"])
       << " grid points, on the 0.1 m/s targets only): chosen";
    const YAML::Node params = cal["chosen"]["parameters"];
    bool first = true;
    if (params && params.IsMap())
      for (const auto& kv : params) {
        md << (first ? " " : ", ") << "`" << kv.first.Scalar() << "` = " << TextOf(kv.second);
        first = false;
      }
    md << " (objective " << TextOf(cal["chosen"]["objective"]) << ")";
    if (cal["admissible"] && cal["admissible"].IsSequence() && cal["admissible"].size() > 0)
      md << "; admissible points only (the behaviour claims hold): " << TextOf(cal["inadmissible"]) << " of "
         << TextOf(cal["points"]) << " were not";
    if (cal["on_range_end"] && cal["on_range_end"].IsSequence()) {
      if (cal["on_range_end"].size() == 0) {
        md << "; inside every range";
      } else {
        md << "; **on the end of its range for";
        for (const YAML::Node& t : cal["on_range_end"]) md << " `" << TextOf(t) << "`";
        md << "**";
      }
    }
    md << ".\n";
  } else {
    md << "\nCalibration: none recorded (no calibration.json).\n";
  }
  return md.str();
}

std::string ReplaceReadmeSummary(const std::string& readme, const std::string& summary,
                                 const std::string& readme_name) {
  const std::size_t b = readme.find(kReadmeSummaryBegin);
  const std::size_t e = readme.find(kReadmeSummaryEnd);
  if (b == std::string::npos || e == std::string::npos || e < b)
    throw io::InputError({readme_name, 0}, std::string("has no ") + kReadmeSummaryBegin + " ... " + kReadmeSummaryEnd +
                                               " block (the reproduction summary's markers, in that order)");
  const std::size_t body = b + std::string(kReadmeSummaryBegin).size();
  return readme.substr(0, body) + "\n" + summary + readme.substr(e);
}

}  // namespace refshape::experiments
