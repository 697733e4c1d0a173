// `refshape reproduce`: the reproduction protocol (SUITE/protocol.yaml, protocol.h) run as resumable
// sweeps, the figure data (CSV), the figures (matplotlib, if available), a short video of the 0.3 m/s
// human contact, and report.md with every claim of the paper against our numbers (report.h).
//
// The run, in order (the folder's layout: protocol.h):
//   1. the calibration grid: OUT/stages/calibration.yaml -> OUT/calibration/, then OUT/calibration.json
//      (the grid point of least objective; a failed point is skipped; a tie keeps the lower index)
//   2. each stage: OUT/stages/NAME.yaml (its sweep, `replicates` R or `full_replicates` with --full,
//      a calibrated stage's `set` + the chosen values) -> OUT/NAME/, and OUT/stages/NAME.band.yaml
//      (cases UNKNOWN.low / UNKNOWN.high, one replicate, the band's axis values; all with --full)
//      -> OUT/NAME.band/. Every generated file has an absolute `base:` and is what ran: `refshape
//      sweep OUT/stages/NAME.yaml` reruns it.
//   3. the report, the figures and the video.
// A second reproduce in the same folder resumes it (finished runs are kept). A folder runs one
// protocol and one scope: an earlier folder whose generated files or recorded scope differ is
// refused (io::InputError, nothing run) before anything is written.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "refshape/experiments/reproduce/protocol.h"
#include "refshape/experiments/sweep/sweep_launch.h"
#include "refshape/io/output_path.h"

namespace refshape::experiments {

struct ReproduceOptions {
  std::string out;           // default: reproduce
  int jobs = 0;              // parallel runs; 0 = the machine's cores
  bool video = true;         // the human-contact video
  std::string suite;         // folder of protocol.yaml and its sweep files; default: the shipped scenarios/paper
  ProtocolScope scope = ProtocolScope::kDefault;  // --full: every band point and unknown, full_replicates
  std::string tool_version;  // "0.1.0 (git revision)", written into report.md
  std::string executable;    // what runs a point (`EXE run ...`); default: this program
  // The sweeps' fork runner (SweepOptions::run_point); empty: each run is a new process.
  PointRunner run_point;
};

// Returns 0 when every stage completed, 1 when a run, the figures or the video failed (the rest is
// still written). Throws io::InputError for bad input, including an --out that is not new, empty or
// an earlier reproduce folder (ReproduceFolderOutput), and io::Interrupted on SIGINT/SIGTERM (a
// later call resumes).
//
// The folder's reproduce.json ({"tool": "refshape", "kind": "reproduce", "entries": [...]}) is
// written first and lists every name the command writes into the folder, each noted before it is
// written: stages/ (the generated sweep files), the stage folders (sweep folders), calibration.json,
// the figure CSVs, the figures (made in a temporary folder by the plotting script and moved in), the
// video and report.md; its "scope" is "default" or "full".
int Reproduce(const ReproduceOptions& options);

// The proof that `dir` is a reproduce folder: a reproduce.json of refshape's and nothing but the
// names it lists (temporaries of dead refshape processes apart). "" or why not.
std::string ReproduceFolderOwnership(const std::filesystem::path& dir);
io::OutputRequest ReproduceFolderOutput(std::vector<std::filesystem::path> inputs = {});

}  // namespace refshape::experiments
