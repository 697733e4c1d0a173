// `refshape compare RUN_DIR... [--format text|markdown|csv]`: the metrics of runs side by side on
// stdout, one column per run labelled by the scenario keys in which the runs differ
// (experiments/analysis/compare.h).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <string>
#include <vector>

#include "refshape/experiments/analysis/compare.h"
#include "refshape/experiments/analysis/run_set.h"
#include "command.h"

namespace refshape::cli {
namespace {

class CompareCommand final : public Command {
 public:
  CLI::App* Add(CLI::App& app) override {
    CLI::App* sub = app.add_subcommand("compare", "Tabulate the metrics of runs side by side");
    sub->add_option("runs", runs_, "RUN_DIR... (run folders)")->required();
    sub->add_option("--format", format_, "text (default), markdown or csv");
    return sub;
  }

  int Run(const CommandContext&) override {
    const experiments::TableFormat format = experiments::ParseTableFormat(format_);
    const std::string table = experiments::CompareTable(experiments::LoadRuns(runs_), format);
    std::fwrite(table.data(), 1, table.size(), stdout);
    return std::fflush(stdout) == 0 ? 0 : 1;
  }

 private:
  std::vector<std::string> runs_;
  std::string format_ = "text";
};

}  // namespace

std::unique_ptr<Command> MakeCompareCommand() { return std::make_unique<CompareCommand>(); }

}  // namespace refshape::cli
