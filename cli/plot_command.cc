// `refshape plot RUN_DIR... --out F.png|F.svg [--y QUANTITY]... [--x t|t_since_contact|COLUMN]
//  [--from X] [--to X] [--marks]`:
// traces of runs overlaid, labelled by the scenario keys in which they differ.
// `refshape plot SWEEP_DIR --x KEY [--x KEY2] --y METRIC [--hue KEY] [--where KEY=VALUE]... --out F`:
// a metric against a sweep's axes (lines, or a heatmap for two). experiments/analysis/plot.h.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <string>
#include <vector>

#include "refshape/experiments/analysis/plot.h"
#include "command.h"

namespace refshape::cli {
namespace {

class PlotCommand final : public Command {
 public:
  CLI::App* Add(CLI::App& app) override {
    CLI::App* sub = app.add_subcommand(
        "plot", "Plot runs (traces overlaid) or a sweep (a metric against its axes) to PNG or SVG");
    sub->add_option("folders", o_.inputs, "RUN_DIR... (run folders), or one SWEEP_DIR")->required();
    sub->add_option("--out", o_.out, "The figure: F.png or F.svg")->required();
    sub->add_option("--y", o_.y,
                    "Runs: a column of columns.json, a vector (f: a panel per component) or its norm "
                    "(f_norm); default ft_norm and s. Sweep: a metric of summary.csv (required)")
        ->allow_extra_args(false);  // one value per --y, so that folders may follow it
    sub->add_option("--x", o_.x,
                    "Runs: t (default), t_since_contact or a column. Sweep: an axis (twice: a heatmap)")
        ->allow_extra_args(false);
    sub->add_option("--from", o_.from, "Runs: the first x shown");
    sub->add_option("--to", o_.to, "Runs: the last x shown");
    sub->add_option("--hue", o_.hue, "Sweep: an axis; one line per value");
    sub->add_option("--where", o_.where, "Sweep: only the rows with KEY=VALUE (an axis)")->allow_extra_args(false);
    sub->add_flag("--log-x", o_.log_x, "Sweep lines: a logarithmic x axis");
    sub->add_flag("--marks", o_.marks,
                  "Runs: mark first touch and detection on each trace, and the obstacle's surface on s/sn/sd panels");
    return sub;
  }

  int Run(const CommandContext&) override {
    const std::string summary = experiments::Plot(o_);
    std::fprintf(stderr, "refshape plot: %s\n", summary.c_str());
    return 0;
  }

 private:
  experiments::PlotOptions o_;
};

}  // namespace

std::unique_ptr<Command> MakePlotCommand() { return std::make_unique<PlotCommand>(); }

}  // namespace refshape::cli
