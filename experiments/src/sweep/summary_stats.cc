#include "refshape/experiments/sweep/summary_stats.h"

#include <charconv>
#include <cmath>
#include <map>
#include <numbers>
#include <string>
#include <utility>

#include "refshape/io/yaml_reader.h"
#include "refshape/experiments/sweep/run_summary.h"

namespace refshape::experiments {
namespace {

// P(|T| <= t) for Student's t with `dof` degrees of freedom, theta = atan(t / sqrt(dof)):
//   dof = 1:     2 theta / pi
//   dof odd:     (2 / pi) (theta + sin cos (1 + (2/3) cos^2 + (2 4)/(3 5) cos^4 + ... to cos^(dof-3)))
//   dof even:    sin (1 + (1/2) cos^2 + (1 3)/(2 4) cos^4 + ... to cos^(dof-2))
// A finite sum of positive terms: no cancellation.
double TwoSidedT(double t, int dof) {
  const double theta = std::atan(t / std::sqrt(static_cast<double>(dof)));
  const double s = std::sin(theta), c = std::cos(theta), c2 = c * c;
  if (dof == 1) return 2.0 * theta / std::numbers::pi;
  double term = 1.0, sum = 1.0;
  if (dof % 2 == 1) {
    for (int k = 1; 2 * k + 1 <= dof - 2; ++k) {
      term *= c2 * (2.0 * k) / (2.0 * k + 1.0);
      sum += term;
    }
    return 2.0 / std::numbers::pi * (theta + s * c * sum);
  }
  for (int k = 1; 2 * k <= dof - 2; ++k) {
    term *= c2 * (2.0 * k - 1.0) / (2.0 * k);
    sum += term;
  }
  return s * sum;
}

// Not a statistic of the point: `seed` (the run's input, different in every replicate by design)
// and the machine's timing (they differ between two runs of the same point; left out so that two
// identical sweeps give the same summary_stats.csv, as summary.csv leaves them out for timing.csv).
bool IsStatistic(const std::string& name) {
  return name != "seed" && !IsTimingColumn(name);  // the seed is what varies; timing is not a result
}

std::string Shortest(double v) {
  char buf[40];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace

double StudentT975(int dof) {
  if (dof < 1) dof = 1;
  // P(|T| <= t) grows with t; t_0.975 <= 12.71 (dof = 1).
  double lo = 0.0, hi = 16.0;
  for (int i = 0; i < 200 && hi - lo > 1e-14; ++i) {
    const double mid = 0.5 * (lo + hi);
    (TwoSidedT(mid, dof) < 0.95 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

SampleStats DescribeSample(const std::vector<double>& x) {
  SampleStats s;
  s.n = x.size();
  if (s.n == 0) return s;
  double sum = 0;
  for (double v : x) sum += v;
  s.mean = sum / static_cast<double>(s.n);
  if (s.n < 2) return s;
  double ss = 0;  // two passes: no cancellation for values far from zero
  for (double v : x) ss += (v - s.mean) * (v - s.mean);
  s.sd = std::sqrt(ss / static_cast<double>(s.n - 1));
  const double half = StudentT975(static_cast<int>(s.n - 1)) * s.sd / std::sqrt(static_cast<double>(s.n));
  s.ci95_low = s.mean - half;
  s.ci95_high = s.mean + half;
  return s;
}

void WriteSummaryStatsCsv(std::ostream& stream, const SweepSpec& spec,
                          const std::function<const SummaryRow&(std::size_t)>& row_at,
                          const std::vector<const SummaryRow*>& with_results) {
  // The metric columns of summary.csv, in its order (run_summary.cc).
  std::vector<std::string> columns;
  std::map<std::string, std::size_t> column_of;
  for (const SummaryRow* r : with_results)
    for (const auto& [name, value] : r->metrics.values)
      if (IsStatistic(name) && column_of.emplace(name, columns.size()).second)
        columns.push_back(name);

  // The point's keys: summary.csv's without replicate (what the replicates share).
  std::vector<std::string> keys = SummaryKeys(spec);
  const std::size_t point_keys = keys.size() - (spec.replicates > 1 ? 1 : 0);
  keys.resize(point_keys);

  std::string out;
  for (const std::string& k : keys) AppendCsvCell(out, k), out += ',';
  out += "metric,n,mean,sd,ci95_low,ci95_high,ok,diverged,failed,pending\n";
  const std::size_t replicates = static_cast<std::size_t>(std::max(spec.replicates, 1));
  const std::size_t points = CountPoints(spec) / replicates;
  std::vector<std::vector<double>> values(columns.size());
  for (std::size_t g = 0; g < points && !columns.empty(); ++g) {
    for (auto& v : values) v.clear();
    std::size_t ok = 0, diverged = 0, failed = 0, pending = 0;
    std::vector<std::string> cells;
    for (std::size_t r = 0; r < replicates; ++r) {
      const SummaryRow& row = row_at(g * replicates + r);
      if (r == 0) cells.assign(row.axis_values.begin(), row.axis_values.begin() + static_cast<std::ptrdiff_t>(std::min(point_keys, row.axis_values.size())));
      if (row.status == "ok") {
        ++ok;
      } else if (row.status.rfind("diverged", 0) == 0) {
        ++diverged;
        continue;
      } else if (row.status == "pending") {
        ++pending;
        continue;
      } else {
        ++failed;
        continue;
      }
      for (const auto& [name, value] : row.metrics.values)
        if (const auto c = column_of.find(name); c != column_of.end())
          if (const std::optional<double> x = io::ParseFiniteNumber(value))
            values[c->second].push_back(*x);
    }
    cells.resize(point_keys);
    const std::string counts = "," + std::to_string(ok) + "," + std::to_string(diverged) + "," +
                               std::to_string(failed) + "," + std::to_string(pending) + "\n";
    for (std::size_t m = 0; m < columns.size(); ++m) {
      for (const std::string& c : cells) AppendCsvCell(out, c), out += ',';
      AppendCsvCell(out, columns[m]);
      const SampleStats s = DescribeSample(values[m]);
      out += "," + std::to_string(s.n) + ",";
      if (s.n > 0) out += Shortest(s.mean);
      out += ',';
      if (s.n > 1) out += Shortest(s.sd) + "," + Shortest(s.ci95_low) + "," + Shortest(s.ci95_high);
      else out += ",,";
      out += counts;
    }
    if (out.size() >= (1u << 16)) {  // streamed in 64 KiB pieces
      stream << out;
      out.clear();
    }
  }
  stream << out;
}

}  // namespace refshape::experiments
