// One subcommand of `refshape`. Every subcommand lives in its own file (cli/<name>_command.cc) and has
// the same two parts: Add() registers it and its options on the CLI::App, bound to the command's own
// members, and Run() does the work once the command line has been parsed. A command is thin: it
// parses, calls a library (shaper, sim, render, experiments) and returns the exit code.
//
// Exit codes (main maps exceptions): 0 success; 1 the run itself failed (Run() returns 1, or throws
// anything but io::InputError, e.g. a full disk); 2 bad input or usage (io::InputError, one line),
// including an output path refshape may not write (io::CheckOutput, io/output_path.h: checked before
// the work); 130 / 143 stopped by SIGINT / SIGTERM (io::Interrupted, io/stop_signal.h).
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace refshape::cli {

// What every command may need from the process.
struct CommandContext {
  std::string command_line;  // argv joined with spaces, for the run folder's manifest
};

class Command {
 public:
  virtual ~Command() = default;
  // Adds the subcommand to `app` and returns it (the App owns it; the Command must outlive `app`).
  virtual CLI::App* Add(CLI::App& app) = 0;
  virtual int Run(const CommandContext& context) = 0;
};

std::unique_ptr<Command> MakeShapeCommand();
std::unique_ptr<Command> MakeRunCommand();
std::unique_ptr<Command> MakeValidateCommand();
std::unique_ptr<Command> MakeSweepCommand();
std::unique_ptr<Command> MakeRenderCommand();
std::unique_ptr<Command> MakeReproduceCommand();
std::unique_ptr<Command> MakePlotCommand();
std::unique_ptr<Command> MakeCompareCommand();
std::unique_ptr<Command> MakeViewCommand();

// Every subcommand, in the order of `refshape --help`.
std::vector<std::unique_ptr<Command>> AllCommands();


}  // namespace refshape::cli
