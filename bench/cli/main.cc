// refshape: the one executable. main only parses the command line and dispatches to a subcommand.
// Exit codes: 0 success; 1 the run itself failed; 2 bad input or usage (one stderr line).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <iostream>
#include <string>

#include "refshape/sim/io/input_error.h"
#include "refshape/sim/replay.h"
#include "version.h"

namespace {

constexpr int kExitRunFailed = 1;
constexpr int kExitBadInput = 2;

int CmdShape(const std::string& params, const std::string& input, const std::string& output) {
  const refshape::shaper::ShaperParams p = refshape::sim::LoadShaperParamsFile(params);
  const refshape::sim::ReplaySummary s = refshape::sim::ReplayForceLog(p, input, output);
  std::fprintf(stderr, "refshape shape: %zu samples -> %s (%s)\n", s.rows, output.c_str(),
               s.latched ? ("latched at t = " + std::to_string(s.t_contact) + " s").c_str()
                         : "never latched");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"refshape: reference shaping for safe robot reaction to unexpected contacts"};
  app.require_subcommand(0, 1);
  bool show_version = false;
  app.add_flag("--version", show_version, "Print the version and exit");

  std::string params, input, output;
  CLI::App* shape = app.add_subcommand(
      "shape", "Offline replay of a force log through the reference shaper");
  shape->add_option("--params", params, "Shaper parameters (YAML: fth, k, ko, delta, switching)")
      ->required();
  shape->add_option("--input", input, "Input CSV with t,sn_x,sn_y,sn_z,f_x,f_y,f_z")->required();
  shape->add_option("--output", output, "Output CSV (sd, x, z, If, latched per sample)")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "refshape: usage error: " << e.what() << " (see refshape --help)\n";
    return kExitBadInput;
  }

  if (show_version) {
    std::cout << "refshape " << refshape::kVersion << " (" << refshape::kGitRevision << ")\n";
    return 0;
  }
  try {
    if (*shape) return CmdShape(params, input, output);
    std::cerr << "refshape: usage error: no subcommand given (see refshape --help)\n";
    return kExitBadInput;
  } catch (const refshape::sim::InputError& e) {
    std::cerr << "refshape: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "refshape: failed: " << e.what() << "\n";
    return kExitRunFailed;
  }
}
