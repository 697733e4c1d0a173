// The figures' data of `refshape reproduce`: CSVs beside the stage folders, read
// by scripts/plot_reproduce.py, from the reproduce folder's layout (protocol.h):
//   OUT/<stage>/summary.csv (a row per run; replicates: a `replicate` column), sweep.resolved.yaml
//   (its axes), OUT/<stage>.band/summary.csv (cases "<unknown>.low" / "<unknown>.high").
//
// Columns keep the sweep summaries' names: axes by key path, metrics as run_folder/schema.h names
// them, each metric M of a point (an axis tuple) as
//   M_mean, M_ci95_low, M_ci95_high, M_n   over the point's ok runs whose M is a number
//                                          (sweep/summary_stats.h DescribeSample: the numbers of
//                                          summary_stats.csv; the interval is empty for n < 2, so
//                                          R = 1 gives the mean alone)
//   M_band_low, M_band_high                min / max of M_mean and of M in every ok run of the band
//                                          sweep at that point; empty where no band ran
// A failed, diverged or pending run is never averaged (`runs` and `ok` count them).
//
//   fig4.csv, fig5.csv   per point of the Fig. 4 / Fig. 5 stage: <axes>, runs, ok, then the columns
//                        above for every reading the protocol's claims on those stages list
//   fig6_<v>.csv         v the contact velocity ("0.1"): the traces of the first ok replicate's run
//                        from 0.1 s before to 1 s after the first touch (t_since_contact):
//                        f_x,f_y,f_z the measured force, f_any_axis = max_i |f_i| (what the claim
//                        compares), f_norm; ft_x,ft_y,ft_z,ft_norm the true force on the sensors;
//                        disp_3d_from_detect, disp_normal_from_detect, disp_normal_from_touch,
//                        disp_lateral_from_detect: the metrics' displacements as traces (empty before
//                        t_detect / t_contact); penetration
//   fig6_summary.csv     a row per Fig. 6 claim x reading: claim, role, trajectory.contact_velocity,
//                        metric, primary, magnitude, paper, mean, ci95_low, ci95_high, n, band_low,
//                        band_high (magnitude readings: |M| per run before the statistics, as the
//                        claim compares them)
//   strategies.csv       the strategy sweep's rows (one run per point)
//   pareto.csv           per (k, ko): the Pareto claim's force and displacement metrics (M_mean,
//                        M_ci95_low, M_ci95_high), on_front, knee, knee_on_edge (the knee's k or ko
//                        is the grid's smallest or largest value: the grid does not bracket it),
//                        paper_point (the claim's point)
//   metrics_schema.json  the metrics' names, units, labels and meanings (schema.h MetricSchemaJson)
//
// The contact normal of the normal traces: the run folder does not record it per tick, so it is
// the direction of the actual approach over the 10 ms before the first touch; the traces are
// written only when their extremes over the whole run equal the run's own disp_normal_from_touch
// and disp_normal_from_detect (metrics.json, computed from the recorded normal) to 1 % + 1 um, and
// are left empty otherwise (with a warning on stderr).
#pragma once

#include "refshape/experiments/reproduce/protocol.h"
#include "refshape/experiments/reproduce/report.h"

namespace refshape::experiments {

// Writes the files above into in.out, each name passed to in.note first, each atomically. A stage
// folder that is missing is an io::InputError naming it; a figure whose stage the protocol lacks is
// skipped.
void WriteFigureData(const Protocol& protocol, const ReportInputs& in);

}  // namespace refshape::experiments
