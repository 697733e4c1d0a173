// Offline replay of a recorded force log through the reference shaper (`refshape shape`).
//
// Params file (YAML, strict): the keys of ShaperParams::Serialize (reference_shaper.h, where their
// ranges are declared): fth, k and ko (each k/ko a number or a list of 3: x, y, z), delta and
// switching; fth, k and ko are required.
// Input CSV: header row; required columns t,sn_x,sn_y,sn_z,f_x,f_y,f_z in any order; extra columns
// ignored; t strictly increasing.
// Output CSV: t,sd_x,sd_y,sd_z,x_x,x_y,x_z,z_x,z_y,z_z,if_x,if_y,if_z,latched with %.17g numbers,
// written atomically (nothing is left behind on error or on SIGINT/SIGTERM). An existing output file
// is replaced only if it is one `refshape shape` wrote: its first line is exactly that header
// (ReplayOutput); any other file, a folder, a link or a device there is refused (exit 2).
#pragma once

#include <filesystem>
#include <string>

#include <vector>

#include "refshape/io/output_path.h"
#include "refshape/shaper/reference_shaper.h"

namespace refshape::sim {

// The params file of `refshape shape`: ShaperParams (its Serialize, the reader of the scenario's
// strategy.shaper too, declares every key's range), with the law's gains required: a replay is run
// to tune them, so no default is meant for them (the scenario's block keeps its defaults).
struct ShaperParamsFile {
  shaper::ShaperParams params;
  template <class Archive>
  void Serialize(Archive* a) {
    for (const char* key : {"fth", "k", "ko"})
      a->RequireGiven(key, "fth, k and ko, the law's gains, are required (delta and switching are optional)");
    params.Serialize(a);
  }
};

// Reads and validates a shaper parameter file through ShaperParamsFile::Serialize. Throws
// io::InputError.
shaper::ShaperParams LoadShaperParamsFile(const std::filesystem::path& path);

struct ReplaySummary {
  std::size_t rows = 0;
  bool latched = false;
  double t_contact = 0.0;
};

// What the output of a replay must be (io::CheckOutput): a new file, or an earlier replay's output;
// not one of `inputs`.
io::OutputRequest ReplayOutput(std::vector<std::filesystem::path> inputs);

// Runs the whole replay (it checks `output` with ReplayOutput({input}) first); throws io::InputError for bad input (and leaves no output file).
ReplaySummary ReplayForceLog(const shaper::ShaperParams& params, const std::filesystem::path& input,
                             const std::filesystem::path& output);

}  // namespace refshape::sim
