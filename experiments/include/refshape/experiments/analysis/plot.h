// `refshape plot`: figures of one's own runs and sweeps, drawn by scripts/refshape_plot.py.
//
//   plot RUN_DIR... --out F.png|F.svg [--y QUANTITY]... [--x t] [--from X] [--to X]
//       traces of several runs overlaid (a colour per run), each run labelled by the scenario keys
//       in which the runs differ (run_set.h). QUANTITY is a column of timeseries.csv (columns.json:
//       f_z, q_lwr_a1, ...; one panel), a vector (f: a panel for each of f_x, f_y, f_z) or a
//       vector's norm (f_norm; one panel); default ft_norm and s. --x: t (default),
//       t_since_contact (t - the run's t_contact) or any other column; --from/--to limit it.
//       --marks: a circle at each run's first touch (t_contact), a triangle at its detection
//       (t_detect) on its trace, and on a panel of s, sn or sd along an axis the obstacle's surface
//       there (obstacle_<axis> + the face's offset: SurfaceOffset in plot.cc).
//   plot SWEEP_DIR --x KEY [--x KEY2] --y METRIC [--hue KEY] [--where KEY=VALUE]... --out F
//       a metric of summary.csv against a sweep axis (one line per value of --hue), or a heatmap
//       against two (--x twice). Rows of the same point are averaged (the count is printed). Axes
//       are labelled with the unit the scenario schema declares for the key; with replicates the
//       error bars are summary_stats.csv's 95 % interval, named in the legend.
//
// Everything is checked here before Python is started: every run folder verifies
// (run_folder::CheckRunFolder), every name exists (else an io::InputError listing the allowed
// names, exit 2). The figure is written atomically by the script (a temporary name, then rename).
// A missing matplotlib is a std::runtime_error naming python3-matplotlib (exit 1).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace refshape::experiments {

struct PlotOptions {
  std::vector<std::string> inputs;  // RUN_DIR... or one SWEEP_DIR
  std::string out;                  // F.png or F.svg
  std::vector<std::string> x;       // runs: at most one (default t); sweep: one or two axis keys
  std::vector<std::string> y;       // runs: quantities (default ft_norm, s_y); sweep: metrics
  std::string hue;                  // sweep only: an axis key, one line per value
  std::vector<std::string> where;   // sweep only: KEY=VALUE filters
  std::optional<double> from, to;   // runs only: the x range shown (in x's unit)
  bool log_x = false;               // logarithmic x axis (lines only)
  bool marks = false;               // runs only: first touch, detection and the obstacle's surface
};

// True if `dir` holds a sweep's summary.csv (and so is plotted as a sweep).
bool IsSweepFolder(const std::filesystem::path& dir);

// Draws the figure; returns a one-line summary for stderr ("3 runs, 2 panels, labelled by
// shaper.k, shaper.ko -> F.png").
std::string Plot(const PlotOptions& options);

// The pieces, for tests: the JSON spec Plot() hands to scripts/refshape_plot.py (without drawing).
std::string PlotSpecJson(const PlotOptions& options, std::string* summary = nullptr);

}  // namespace refshape::experiments
