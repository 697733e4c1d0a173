// The offline replay reproduces ReferenceShaper::Step sample by sample, and validates its params.
#include "refshape/sim/replay.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "refshape/io/csv.h"
#include "refshape/io/input_error.h"
#include "refshape/io/yaml_reader.h"

namespace refshape::sim {
namespace {

namespace fs = std::filesystem;

fs::path TempDir() {
  fs::path d = fs::temp_directory_path() / ("refshape_replay_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

void Write(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }

TEST(Replay, MatchesTheLibraryExactly) {
  const fs::path dir = TempDir();
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> f(-2.0, 2.0);
  std::string csv = "f_z,t,sn_x,note,sn_y,sn_z,f_x,f_y\n";
  struct Row { double t; shaper::Vec3 sn, f; };
  std::vector<Row> rows;
  for (int i = 0; i < 800; ++i) {
    Row r{i * 1e-3 + (i % 3) * 1e-4, {0.1 * i, -0.852, 0.5 + 1e-4 * i}, {f(rng), f(rng), f(rng)}};
    if (i < 200) r.f *= 0.2;
    rows.push_back(r);
    csv += io::FormatNumber(r.f[2]) + "," + io::FormatNumber(r.t) + "," + io::FormatNumber(r.sn[0]) + ",n," +
           io::FormatNumber(r.sn[1]) + "," + io::FormatNumber(r.sn[2]) + "," + io::FormatNumber(r.f[0]) + "," +
           io::FormatNumber(r.f[1]) + "\r\n";
  }
  Write(dir / "in.csv", csv);
  Write(dir / "p.yaml", "fth: 0.5\nk: [50, 40, 30]\nko: 50\nswitching: cubic\ndelta: 0.8\n");
  const shaper::ShaperParams p = LoadShaperParamsFile(dir / "p.yaml");
  EXPECT_EQ(p.k, shaper::Vec3(50, 40, 30));
  EXPECT_EQ(p.switching, shaper::Switching::kCubic);
  const ReplaySummary s = ReplayForceLog(p, dir / "in.csv", dir / "out.csv");
  EXPECT_EQ(s.rows, 800u);
  EXPECT_TRUE(s.latched);

  const io::CsvTable out = io::ReadCsvColumns(dir / "out.csv", {"t", "sd_x", "sd_y", "sd_z", "z_y", "if_z", "latched"});
  shaper::ReferenceShaper ref(p);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const shaper::Vec3 sd = ref.Step(rows[i].t, rows[i].sn, rows[i].f);
    ASSERT_EQ(out.data[0][i], rows[i].t);
    ASSERT_EQ(out.data[1][i], sd[0]) << i;  // %.17g round-trips bitwise
    ASSERT_EQ(out.data[2][i], sd[1]) << i;
    ASSERT_EQ(out.data[3][i], sd[2]) << i;
    ASSERT_EQ(out.data[4][i], ref.state().z[1]) << i;
    ASSERT_EQ(out.data[5][i], ref.state().if_value[2]) << i;
    ASSERT_EQ(out.data[6][i], ref.state().latched ? 1.0 : 0.0) << i;
  }
  fs::remove_all(dir);
}

TEST(Replay, NonIncreasingTimeNamesTheLine) {
  const fs::path dir = TempDir();
  Write(dir / "in.csv", "t,sn_x,sn_y,sn_z,f_x,f_y,f_z\n0,0,0,0,0,0,0\n0.001,0,0,0,0,0,0\n0.001,0,0,0,0,0,0\n");
  try {
    ReplayForceLog(shaper::ShaperParams{}, dir / "in.csv", dir / "out.csv");
    FAIL() << "no error";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("in.csv:4: column 't': value '0.001' does not increase"),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "out.csv"));
  fs::remove_all(dir);
}

// The params file's required keys are declared by ShaperParamsFile::Serialize and checked by the
// archive: each missing one is named in the order of the declaration, with the same one-line form
// as any missing key; the other keys keep ShaperParams' defaults and ranges.
TEST(Replay, TheParamsFileNamesEachMissingRequiredKeyThroughTheArchive) {
  const fs::path dir = TempDir();
  const std::string allowed = "; allowed: fth, k and ko, the law's gains, are required (delta and switching are optional)";
  for (const auto& [text, message] :
       {std::pair<std::string, std::string>{"delta: 0.5\n", ":1: key 'fth' is missing" + allowed},
        {"fth: 0.5\nko: 50\n", ":1: key 'k' is missing" + allowed},
        {"k: [1, 2, 3]\nfth: 0\n", ":1: key 'ko' is missing" + allowed},
        {"", ": key 'fth' is missing" + allowed},  // an empty file: no line to name
        {"fth: 0.5\nk: 50\nko: 50\nswitching: linear\n",
         ":4: key 'switching': value 'linear' is not a known choice; allowed: one of quintic, cubic"}}) {
    Write(dir / "p.yaml", text);
    try {
      LoadShaperParamsFile(dir / "p.yaml");
      ADD_FAILURE() << "no error for " << text;
    } catch (const io::InputError& e) {
      EXPECT_EQ(std::string(e.what()), (dir / "p.yaml").string() + message) << text;
    }
  }
  Write(dir / "p.yaml", "ko: 7\nk: 5\nfth: 0\n");
  const shaper::ShaperParams p = LoadShaperParamsFile(dir / "p.yaml");
  EXPECT_EQ(p.ko, shaper::Vec3::Constant(7.0));
  EXPECT_EQ(p.delta, shaper::ShaperParams{}.delta);
  EXPECT_EQ(p.switching, shaper::ShaperParams{}.switching);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace refshape::sim
