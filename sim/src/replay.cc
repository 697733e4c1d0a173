#include "refshape/sim/replay.h"

#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

#include "refshape/io/atomic_file.h"
#include "refshape/io/csv.h"
#include "refshape/io/file_read.h"
#include "refshape/io/input_error.h"
#include "refshape/io/yaml_archive.h"
#include "refshape/io/stop_signal.h"
#include "refshape/io/yaml_reader.h"

namespace refshape::sim {
namespace {

constexpr const char* kOutputHeader = "t,sd_x,sd_y,sd_z,x_x,x_y,x_z,z_x,z_y,z_z,if_x,if_y,if_z,latched";

// "" when the file's first line is the replay's header (a file `refshape shape` wrote).
std::string ReplayOutputOwnership(const std::filesystem::path& file) {
  if (io::ReadFileHead(file, std::strlen(kOutputHeader) + 1) == std::string(kOutputHeader) + "\n") return {};
  return "is not an output of refshape shape (its first line is not the header " +
         std::string(kOutputHeader) + ")";
}

}  // namespace

io::OutputRequest ReplayOutput(std::vector<std::filesystem::path> inputs) {
  return {.type = io::OutputType::kFile,
          .proof = ReplayOutputOwnership,
          .inputs = std::move(inputs),
          .create_parents = true,  // the one rule of every command: missing folders are created
          .allowed = "a new file name, or an earlier output of refshape shape"};
}

shaper::ShaperParams LoadShaperParamsFile(const std::filesystem::path& path) {
  ShaperParamsFile file;
  io::LoadYamlConfig(path, {}, &file);
  return file.params;
}

ReplaySummary ReplayForceLog(const shaper::ShaperParams& params, const std::filesystem::path& input,
                             const std::filesystem::path& output) {
  const io::OutputTarget target = io::CheckOutput(output, ReplayOutput({input}));
  io::CheckOutputExtension("--output", output, {".csv"}, "the format refshape shape writes, CSV");
  const io::CsvTable log =
      io::ReadCsvColumns(input, {"t", "sn_x", "sn_y", "sn_z", "f_x", "f_y", "f_z"});
  const auto& t = log.data[0];
  for (std::size_t r = 1; r < log.rows(); ++r) {
    if (!(t[r] > t[r - 1]))
      throw io::InputError({input.string(), log.lines[r]}, "column 't'", io::FormatNumber(t[r]),
                       "does not increase", "a time strictly greater than the previous row's " +
                                                io::FormatNumber(t[r - 1]));
  }

  io::PrepareToWrite(target);  // removes what killed earlier replays to this output left
  io::AtomicFile out(output);
  std::ostream& os = out.stream();
  os << kOutputHeader << '\n';
  shaper::ReferenceShaper shaper(params);
  char buf[64];
  auto put = [&](double v) {
    std::snprintf(buf, sizeof buf, "%.17g,", v);
    os << buf;
  };
  for (std::size_t r = 0; r < log.rows(); ++r) {
    if ((r & 4095u) == 0) io::ThrowIfStopRequested();  // SIGINT/SIGTERM: the temporary goes
    const shaper::Vec3 sn(log.data[1][r], log.data[2][r], log.data[3][r]);
    const shaper::Vec3 f(log.data[4][r], log.data[5][r], log.data[6][r]);
    const shaper::Vec3& sd = shaper.Step(t[r], sn, f);
    const shaper::ShaperState& s = shaper.state();
    put(t[r]);
    for (int i = 0; i < 3; ++i) put(sd[i]);
    for (int i = 0; i < 3; ++i) put(s.x[i]);
    for (int i = 0; i < 3; ++i) put(s.z[i]);
    for (int i = 0; i < 3; ++i) put(s.if_value[i]);
    os << (s.latched ? 1 : 0) << '\n';
  }
  out.Commit();
  ReplaySummary summary;
  summary.rows = log.rows();
  summary.latched = shaper.state().latched;
  summary.t_contact = shaper.state().t_contact;
  return summary;
}

}  // namespace refshape::sim
