// The Python that draws the figures (`refshape plot`, `refshape reproduce`): one plotting module,
// scripts/refshape_plot.py (matplotlib), which scripts/plot_reproduce.py uses too.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace refshape::experiments {

// The interpreter: $REFSHAPE_PYTHON if set (and only it), else /usr/bin/python3 (Debian's, which has
// matplotlib; the `python3` on PATH may be another without it), else `python3` on PATH; the first
// that imports matplotlib. Empty if none does; `tried` (optional) then names what was tried.
std::string FindPlotPython(std::string* tried = nullptr);

// "no python3 with matplotlib (tried ...): install python3-matplotlib (...)": what to do.
std::string MissingMatplotlibMessage(const std::string& tried);

// A script of the data folder's scripts/ (the source tree, or share/refshape when installed).
std::filesystem::path PlotScript(const std::string& name);

// Runs `python script args...` (stdout and stderr are the caller's) and returns its exit status
// (-1 if it could not be started or was killed by a signal).
int RunPython(const std::string& python, const std::filesystem::path& script,
              const std::vector<std::string>& args);

}  // namespace refshape::experiments
