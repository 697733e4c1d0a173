// summary_stats.csv: for a sweep with `replicates: R` > 1 (sweep_spec.h), the statistics of every
// numeric metric over the R replicates of each point (a point here: a case and its axis values).
//
//   <case>, <axis keys>, metric, n, mean, sd, ci95_low, ci95_high, ok, diverged, failed, pending
//
// Only `ok` runs enter: n is the number of the point's ok runs whose metric is a finite number
// (a null metric, e.g. no contact, is left out), mean the arithmetic mean, sd the sample standard
// deviation (divisor n - 1), and the interval mean -+ t sd / sqrt(n), t the 0.975 quantile of
// Student's t with n - 1 degrees of freedom (a two-sided 95 % confidence interval of the mean,
// assuming the replicates are independent and roughly normal). sd and the interval are empty for
// n < 2, the mean for n = 0. A diverged run's metrics describe a broken simulation: they are not
// averaged, but counted (diverged), as are failed runs (failed) and runs not made yet (pending).
// The metrics are those of summary.csv, in its order, but `seed` (the run's input, different in
// every replicate by design) and the timing (wall_time, real_time_factor: they measure the
// machine), so that identical sweeps give byte-identical files; one row per point and metric,
// points in index order. Numbers are the shortest text that reads back exactly.
#pragma once

#include <cstddef>
#include <functional>
#include <ostream>
#include <vector>

#include "refshape/experiments/sweep/run_summary.h"
#include "refshape/experiments/sweep/sweep_spec.h"

namespace refshape::experiments {

// The 0.975 quantile of Student's t distribution with `dof` >= 1 degrees of freedom (12.7062 for
// 1, 4.3027 for 2, -> 1.95996 as dof grows), to within 1e-12: P(|T| <= t) from its closed form for
// whole dof (Abramowitz & Stegun 26.7.3 and 26.7.4), solved by bisection.
double StudentT975(int dof);

struct SampleStats {
  std::size_t n = 0;
  double mean = 0, sd = 0, ci95_low = 0, ci95_high = 0;  // meaningful as documented above
};

// The statistics of `x` as defined above.
SampleStats DescribeSample(const std::vector<double>& x);

// The CSV text of summary_stats.csv for `spec` (its CountPoints rows given by `row_at(i)`, a
// reference valid until the next call; `with_results` the rows with metrics, in index order, as
// for WriteSummaryCsv). Header only when no run has metrics yet.
void WriteSummaryStatsCsv(std::ostream& out, const SweepSpec& spec,
                          const std::function<const SummaryRow&(std::size_t)>& row_at,
                          const std::vector<const SummaryRow*>& with_results);

}  // namespace refshape::experiments
