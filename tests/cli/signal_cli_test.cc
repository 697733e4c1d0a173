// SIGINT and SIGTERM mid-work: `refshape run`, `render`, `shape`, `sweep` and
// `reproduce` started as a user would, signalled once they are working, exit 130 (SIGINT) or 143
// (SIGTERM) with one line saying so, and leave no temporary and no half-written result; an
// interrupted reproduction resumes in its own folder. The machinery: io/stop_signal.h,
// io/temporary.h.
//
// Robust on a loaded machine: a test waits until the process has installed its handlers and is
// demonstrably at work (CPU time used, or the temporary it writes has appeared) before it signals,
// and every workload is many times longer than that point; nothing depends on wall-clock timing.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>

#include "cli_test_util.h"
#include "refshape/run_folder/manifest.h"

namespace refshape::testing {
namespace {
namespace fs = std::filesystem;

constexpr double kStartTimeout = 120.0;  // [s] for a loaded machine: never reached when all is well
constexpr double kExitTimeout = 120.0;   // [s]

void ExpectInterrupted(const CliResult& r, int signal) {
  EXPECT_EQ(r.exit_code, 128 + signal) << r.err;
  const std::string line =
      std::string("refshape: interrupted by ") + (signal == SIGINT ? "SIGINT" : "SIGTERM");
  EXPECT_NE(r.err.find(line + "; nothing half-written is left\n"), std::string::npos) << r.err;
}

// Any entry under `dir` other than those named.
std::vector<std::string> EntriesBut(const fs::path& dir, const std::vector<std::string>& keep) {
  std::vector<std::string> other;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (std::find(keep.begin(), keep.end(), n) == keep.end()) other.push_back(n);
  }
  return other;
}

bool AnyTemporaryIn(const fs::path& dir) { return !Temporaries(dir).empty(); }

TEST(Interrupts, RunStopsInTheTickLoopOnSigintAndSigtermAndLeavesNothing) {
  ScratchDir d("sig_run");
  for (const int signal : {SIGINT, SIGTERM}) {
    // 60 s simulated: about 2.5 s of CPU; the signal comes after 0.3 s of it.
    RunningRefshape run({"run", kWood, "--set", "duration=60", "--out", (d / "run").string()});
    ASSERT_TRUE(run.WaitForStopHandlers(kStartTimeout));
    ASSERT_TRUE(WaitUntil([&] { return run.CpuSeconds() >= 0.3 || run.CpuSeconds() < 0; }, kStartTimeout));
    // Stopped in the tick loop, not after it: the CPU it uses after the signal (read until it
    // ends) is a small part of the ~2 s the rest of the run needs.
    const double at_signal = run.CpuSeconds();
    run.Signal(signal);
    double last = at_signal;
    WaitUntil(
        [&] {
          if (run.Exited()) return true;
          last = std::max(last, run.CpuSeconds());
          return false;
        },
        kExitTimeout);
    const CliResult r = run.Wait(kExitTimeout);
    ExpectInterrupted(r, signal);
    EXPECT_LT(last - at_signal, 0.5) << "CPU seconds after the signal";
    EXPECT_EQ(d.Files(), std::vector<std::string>{}) << signal;  // no folder, no partial folder
  }
  // Two signals: the second exits at once, and still removes what is registered.
  RunningRefshape run({"run", kWood, "--set", "duration=60", "--out", (d / "run").string()});
  ASSERT_TRUE(run.WaitForStopHandlers(kStartTimeout));
  ASSERT_TRUE(WaitUntil([&] { return run.CpuSeconds() >= 0.3 || run.CpuSeconds() < 0; }, kStartTimeout));
  run.Signal(SIGINT);
  run.Signal(SIGINT);
  EXPECT_EQ(run.Wait(kExitTimeout).exit_code, 130);
  EXPECT_EQ(d.Files(), std::vector<std::string>{});
}

TEST(Interrupts, RenderStopsBetweenFramesAndRemovesFramesAndVideo) {
  ScratchDir d("sig_render");
  const CliResult made = RunRefshape({"run", kWood, "--set", "duration=2", "--set", "record.pose_rate=100",
                                      "--out", (d / "run").string()});
  ASSERT_EQ(made.exit_code, 0) << made.err;
  // 20001 frames (2 s at 1000 frames/s, 10x slow motion): far more than are drawn before the signal.
  RunningRefshape render({"render", (d / "run").string(), "--out", (d / "v.mp4").string(), "--frames",
                          (d / "frames").string(), "--size", "64x48", "--fps", "1000", "--slow-motion", "10",
                          "--msaa", "0"});
  ASSERT_TRUE(render.WaitForStopHandlers(kStartTimeout));
  // Wait until frames are being written into the temporary frame folder.
  const bool drawing = WaitUntil(
      [&] {
        for (const std::string& t : Temporaries(d.path()))
          if (t.find(".frames.partial-") == 0) {
            std::size_t n = 0;
            std::error_code ec;
            for (fs::directory_iterator it(d / t, ec), end; !ec && it != end; it.increment(ec)) ++n;
            if (n >= 3) return true;
          }
        return false;
      },
      kStartTimeout);
  ASSERT_TRUE(drawing);
  render.Signal(SIGINT);
  ExpectInterrupted(render.Wait(kExitTimeout), SIGINT);
  EXPECT_EQ(EntriesBut(d.path(), {"run"}), std::vector<std::string>{});  // no frames, no v.mp4, no temporaries
  // ffmpeg is gone too: nothing appears later.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_EQ(EntriesBut(d.path(), {"run"}), std::vector<std::string>{});
  EXPECT_EQ(run_folder::VerifyRunFolder(d / "run"), "");
}

TEST(Interrupts, ShapeStopsWhileWritingAndRemovesItsTemporary) {
  ScratchDir d("sig_shape");
  // A long log (22 MB): reading it takes a while, writing the replay (~100 MB) seconds more.
  {
    std::ofstream log(d / "long.csv");
    log << "t,sn_x,sn_y,sn_z,f_x,f_y,f_z\n";
    char row[128];
    for (int i = 0; i < 600'000; ++i) {
      std::snprintf(row, sizeof row, "%.4f,0.1,0.2,0.3,%.3f,0.01,0.02\n", 0.001 * i, 0.5 + 0.1 * (i % 20));
      log << row;
    }
  }
  RunningRefshape shape({"shape", "--params", kParamsFile, "--input", (d / "long.csv").string(),
                         "--output", (d / "out.csv").string()});
  ASSERT_TRUE(shape.WaitForStopHandlers(kStartTimeout));
  ASSERT_TRUE(WaitUntil([&] { return AnyTemporaryIn(d.path()); }, kStartTimeout));  // writing
  shape.Signal(SIGTERM);
  const CliResult r = shape.Wait(kExitTimeout);
  ExpectInterrupted(r, SIGTERM);
  EXPECT_EQ(d.Files(), std::vector<std::string>{"long.csv"});
}

TEST(Interrupts, SweepStopsItsRunsAndExitsWithTheSignal) {
  ScratchDir d("sig_sweep");
  d.Write("s.yaml", "base: " + kWood + "\nset: {duration: 60}\naxes:\n  - {key: seed, values: [1, 2, 3]}\n");
  RunningRefshape sweep({"sweep", (d / "s.yaml").string(), "--out", (d / "sw").string(), "--jobs", "1"});
  ASSERT_TRUE(sweep.WaitForStopHandlers(kStartTimeout));
  ASSERT_TRUE(WaitUntil([&] { return fs::exists(d / "sw" / "runs" / "0000.log"); }, kStartTimeout));
  sweep.Signal(SIGINT);
  const CliResult r = sweep.Wait(kExitTimeout);
  EXPECT_EQ(r.exit_code, 130) << r.err;
  EXPECT_EQ(Temporaries(d / "sw"), std::vector<std::string>{});
  EXPECT_FALSE(fs::exists(d / "sw" / "runs" / "0000"));  // stopped, not completed
}

TEST(Interrupts, ReproduceStopsCleanlyAndResumesInItsOwnFolder) {
  ScratchDir d("sig_reproduce");
  fs::create_directories(d / "suite");
  auto sweep = [&](const std::string& name, const std::string& base, const std::string& body) {
    d.Write("suite/" + name + ".yaml",
            "base: " + (fs::path(REFSHAPE_SOURCE_DIR) / "scenarios" / base).string() + "\n" + body);
  };
  const std::string quick = "set: {duration: 0.6, record.pose_rate: 0, record.decimation: 5}\n";
  // The first stage runs long enough to be caught at work.
  sweep("fig4_k", "wood_contact.yaml",
        "set: {duration: 6, record.pose_rate: 0, record.decimation: 5}\naxes:\n"
        "  - {key: trajectory.contact_velocity, values: [0.1]}\n  - {key: strategy.shaper.k, values: [10, 50]}\n");
  sweep("fig5_ko", "wood_contact.yaml",
        quick + "axes:\n  - {key: trajectory.contact_velocity, values: [0.1]}\n  - {key: strategy.shaper.ko, values: [50]}\n");
  sweep("fig6_human", "human_contact.yaml",
        "set: {duration: 0.6, record.pose_rate: 0}\naxes:\n  - {key: trajectory.contact_velocity, values: [0.1]}\n");
  sweep("strategies", "paper/comparison_base.yaml",
        quick + "axes:\n  - {key: obstacle.type, values: [box]}\n  - {key: trajectory.contact_velocity, values: [0.1]}\n"
                "  - {key: strategy.type, values: [shaper]}\n");
  sweep("pareto", "wood_contact.yaml", quick + "axes:\n  - {key: strategy.shaper.k, values: [50]}\n");
  d.Write("suite/protocol.yaml",
          "stages:\n  - {name: fig4_k, sweep: fig4_k.yaml}\n  - {name: fig5_ko, sweep: fig5_ko.yaml}\n"
          "  - {name: fig6_human, sweep: fig6_human.yaml}\n  - {name: strategies, sweep: strategies.yaml}\n"
          "  - {name: pareto, sweep: pareto.yaml}\n"
          "claims:\n  - {id: fig4.force, figure: \"Fig. 4\", claim: \"reducing k\", quantity: \"force\", role: trend,\n"
          "     stage: fig4_k, where: {trajectory.contact_velocity: 0.1},\n"
          "     trend: {axis: strategy.shaper.k, low_end: [10], plateau: [50], direction: 1},\n"
          "     readings: [{metric: peak_force_measured, primary: true, argument: \"the norm\"}]}\n");
  const std::vector<std::string> args = {"reproduce", "--suite", (d / "suite").string(), "--out",
                                         (d / "out").string(), "--no-video", "--jobs", "1"};
  RunningRefshape first(args);
  ASSERT_TRUE(first.WaitForStopHandlers(kStartTimeout));
  ASSERT_TRUE(WaitUntil([&] { return fs::exists(d / "out" / "fig4_k" / "runs" / "0000.log"); }, kStartTimeout));
  first.Signal(SIGTERM);
  ExpectInterrupted(first.Wait(kExitTimeout), SIGTERM);
  EXPECT_EQ(Temporaries(d / "out"), std::vector<std::string>{});
  EXPECT_FALSE(fs::exists(d / "out" / "report.md"));
  // Started again: its own folder is accepted and completed.
  const CliResult again = RunRefshape(args);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_TRUE(fs::exists(d / "out" / "report.md"));
  EXPECT_TRUE(fs::exists(d / "out" / "fig4.csv"));
  EXPECT_EQ(Temporaries(d / "out"), std::vector<std::string>{});
}

}  // namespace
}  // namespace refshape::testing
