// refshape: the one executable. main only parses the command line, runs the chosen subcommand
// (cli/<name>_command.cc, see command.h) and maps what it throws to an exit code:
// 0 success; 1 the run itself failed; 2 bad input or usage (one stderr line); 130 / 143 stopped by
// SIGINT / SIGTERM (every temporary removed; io/stop_signal.h).
#include <CLI/CLI.hpp>

#include <cstdlib>
#include <exception>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "command.h"
#include "refshape/io/command_exit.h"
#include "refshape/io/stop_signal.h"
#include "version.h"

namespace {
constexpr int kExitBadInput = refshape::io::kExitBadInput;

// REFSHAPE_DUMP_MAPS=FILE (undocumented, for tests): at exit, a copy of /proc/self/maps, i.e.
// every library the process mapped (tests/cli: the commands that do not render map no GL).
void DumpMapsAtExit() {
  const char* file = std::getenv("REFSHAPE_DUMP_MAPS");
  if (!file || !*file) return;
  std::ifstream in("/proc/self/maps");
  std::ofstream out(file, std::ios::trunc);
  out << in.rdbuf();
}
int Main(int argc, char** argv) {
  CLI::App app{"refshape: reference shaping for safe robot reaction to unexpected contacts"};
  app.require_subcommand(0, 1);
  bool show_version = false;
  app.add_flag("--version", show_version, "Print the version and exit");

  refshape::cli::CommandContext context;
  for (int i = 0; i < argc; ++i) context.command_line += (i ? " " : "") + std::string(argv[i]);

  const std::vector<std::unique_ptr<refshape::cli::Command>> commands = refshape::cli::AllCommands();
  std::vector<CLI::App*> subcommands;
  for (const auto& c : commands) subcommands.push_back(c->Add(app));

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // The help that documents the option: the subcommand's own (`refshape run --help`) when one was
    // named, the top-level one otherwise.
    std::string help = "refshape --help";
    for (int i = 1; i < argc && help == "refshape --help"; ++i)
      for (const CLI::App* sub : subcommands)
        if (sub->get_name() == argv[i]) help = "refshape " + sub->get_name() + " --help";
    std::cerr << "refshape: usage error: " << e.what() << " (see " << help << ")\n";
    return kExitBadInput;
  }

  if (show_version) {
    std::cout << "refshape " << refshape::kVersion << " (" << refshape::kGitRevision << ")\n";
    return 0;
  }
  // SIGINT/SIGTERM stop a command cleanly: its work loops poll io::StopRequested() and unwind
  // with io::Interrupted, removing their temporaries; a second signal exits at once (after
  // removing them too).
  refshape::io::StopSignalGuard stop_signals;
  // What the command throws, as an exit code and one stderr line (io/command_exit.h: the same rule
  // as for each run a sweep forks).
  return refshape::io::ExitCodeOfCommand([&] {
    for (std::size_t i = 0; i < commands.size(); ++i)
      if (*subcommands[i]) return commands[i]->Run(context);
    std::cerr << "refshape: usage error: no subcommand given (see refshape --help)\n";
    return kExitBadInput;
  });
}
}  // namespace

int main(int argc, char** argv) {
  if (std::getenv("REFSHAPE_DUMP_MAPS")) std::atexit(DumpMapsAtExit);
  return Main(argc, argv);
}
