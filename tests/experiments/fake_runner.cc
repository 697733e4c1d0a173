// A stand-in for `refshape run POINT.yaml --out DIR` in the sweep tests: it reads the point's
// resolved scenario, writes a run folder the way the simulator does (assembled as
// .NAME.partial-PID, manifest.json last with every file's size and CRC-32, renamed into place;
// sim/run_writer.h) with metrics that are simple functions of the point:
//   peak_force_measured = k * v, peak_force_measured_axis = [k, v, null], disp_3d_from_detect = v / k
// (k = strategy.shaper.k, v = trajectory.contact_velocity), and misbehaves on purpose for some k:
//   k = 13   diverges: writes its folder with status "diverged: fake divergence", exits 1
//   k = 7    fails: prints "fake_runner: boom at k = 7" on stderr, exits 3, no folder
//   k = 666  crashes: raises SIGSEGV
//   k = 999  hangs (sleeps until killed)
//   k = 555  first sleeps FAKE_RUN_SILENT_SLEEP_MS before any output (killed then: an empty log)
// Environment: FAKE_RUN_SLEEP_MS (sleep, default 0), FAKE_RUN_WORK (millions of iterations of a
// CPU-bound loop, default 0; about 1 ns each here),
// FAKE_RUN_LOG (a file to which "start NAME PID", "writing NAME" and "done NAME" lines are
// appended), FAKE_RUN_IGNORE_TERM=1 (ignore SIGTERM, so only SIGKILL ends it),
// FAKE_RUN_WRITE_PAUSE_MS (sleep after writing the data files into the temporary folder, before
// the manifest and the rename: the window in which a kill leaves a half-written folder).
// FAKE_RUN_HOLD_<NAME>=FILE (run NAME, e.g. FAKE_RUN_HOLD_0001, waits after "writing NAME", before
// the manifest and the rename, until FILE exists, then notes "released NAME": an ordering between
// processes that a test enforces by creating FILE, not a time that a loaded host may exceed; a run
// never released waits until it is killed, or fails after 300 s, exit 4, as a guard against a
// test that forgot it).
// FAKE_RUN_CORRUPT=1 (flip one byte of metrics.json after the manifest recorded its checksum: a
// folder that does not verify), FAKE_RUN_LINGER_MS (sleep after the folder is in place, before
// exiting: a signal then reaches a run that has finished writing).
// For replicates (the point's `seed`): FAKE_RUN_SEED_METRIC=1 adds the metrics seeded = seed * k
// and seed (as `refshape run` writes it);
// FAKE_RUN_FAIL_SEED=S makes the run with seed S fail (exit 3, no folder), FAKE_RUN_DIVERGE_SEED=S
// makes it diverge.
// Also linked into the sweep tests as FakeRunnerMain (fake_runner_in_process.cc), what their fork
// runner calls in the forked child.
// The manifest is written here independently of sim/run_writer.cc, from the format it documents.
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>
#include <zlib.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace fs = std::filesystem;

namespace {

long EnvMs(const char* name) {
  const char* v = std::getenv(name);
  return v ? std::atol(v) : 0;
}

void Note(const std::string& line) {
  const char* log = std::getenv("FAKE_RUN_LOG");
  if (!log) return;
  const int fd = ::open(log, O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (fd < 0) return;
  const std::string text = line + "\n";
  const ssize_t n = ::write(fd, text.data(), text.size());  // one write: atomic with O_APPEND
  (void)n;
  ::close(fd);
}

void Write(const fs::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary);
  out << text;
}

// manifest.json's "files" entry of one file: {"bytes": N, "crc32": "8 hex digits"}.
std::string Entry(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string bytes = ss.str();
  const uLong crc = ::crc32(::crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(bytes.data()),
                            static_cast<uInt>(bytes.size()));
  char buf[96];
  std::snprintf(buf, sizeof buf, "{\"bytes\": %zu, \"crc32\": \"%08lx\"}", bytes.size(), crc);
  return buf;
}

}  // namespace

#ifdef FAKE_RUNNER_IN_PROCESS  // fake_runner_in_process.cc: for the sweep's fork runner
int FakeRunnerMain(int argc, char** argv) {
#else
int main(int argc, char** argv) {
#endif
  if (argc != 5 || std::string(argv[1]) != "run" || std::string(argv[3]) != "--out") {
    std::fprintf(stderr, "fake_runner: usage: fake_runner run POINT.yaml --out DIR\n");
    return 2;
  }
  if (const char* v = std::getenv("FAKE_RUN_IGNORE_TERM"); v && std::string(v) == "1")
    ::signal(SIGTERM, SIG_IGN);
  const fs::path point = argv[2], out = argv[4];
  const std::string name = out.filename().string();
  const YAML::Node s = YAML::LoadFile(point.string());
  const YAML::Node kn = s["strategy"]["shaper"]["k"];
  const double k = kn.IsSequence() ? kn[0].as<double>() : kn.as<double>();
  const double v = s["trajectory"]["contact_velocity"].as<double>();
  const long seed = s["seed"].as<long>(0);
  auto env_is = [](const char* name, long value) {
    const char* e = std::getenv(name);
    return e && *e && std::atol(e) == value;
  };
  Note("start " + name + " " + std::to_string(::getpid()));
  if (k == 555.0)
    std::this_thread::sleep_for(std::chrono::milliseconds(EnvMs("FAKE_RUN_SILENT_SLEEP_MS")));

  const fs::path tmp = out.parent_path() / ("." + name + ".partial-" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  std::printf("fake_runner: k = %g, v = %g\n", k, v);
  std::fflush(stdout);

  // A fixed amount of CPU work (not a fixed time), so that contention for the cores shows.
  if (const long millions = EnvMs("FAKE_RUN_WORK"); millions > 0) {
    double x = k;  // known only at run time: the compiler cannot fold the chain
    for (long i = 0; i < millions * 1000000L; ++i) x = x * 0.999999999 + 1e-9;  // dependent
    std::printf("fake_runner: work done (%.6f)\n", x);
  }
  if (const long ms = EnvMs("FAKE_RUN_SLEEP_MS"); ms > 0)
    std::this_thread::sleep_for(std::chrono::milliseconds(ms));

  if (k == 7.0 || env_is("FAKE_RUN_FAIL_SEED", seed)) {
    std::fprintf(stderr, "fake_runner: boom at k = 7\n");
    fs::remove_all(tmp);
    return 3;
  }
  if (k == 666.0) {
    std::fprintf(stderr, "fake_runner: about to crash\n");
    std::fflush(stderr);
    ::signal(SIGSEGV, SIG_DFL);  // a real death by signal, even under a sanitizer's handler
    ::raise(SIGSEGV);
  }
  if (k == 999.0)
    for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));

  const bool diverged = k == 13.0 || env_is("FAKE_RUN_DIVERGE_SEED", seed);
  char metrics[1024];
  std::snprintf(metrics, sizeof metrics,
                "{\n  \"status\": \"%s\",\n  \"strategy\": \"shaper\",\n  \"t_detect\": null,\n"
                "  \"peak_force_measured\": %.17g,\n  \"peak_force_measured_axis\": [%.17g, %.17g, null],\n"
                "  \"disp_3d_from_detect\": %.17g,\n  \"recontacts\": 0,\n"
                "  \"iso15066\": {\"region\": \"lower_arm\", \"transient_force_limit\": 320, "
                "\"transient_force_margin\": %.17g, \"pass\": %s}\n}\n",
                diverged ? "diverged: fake divergence" : "ok", k * v, k, v, v / k, 1.0 - k * v / 320.0,
                k * v < 320.0 ? "true" : "false");
  std::string metrics_text = metrics;
  if (env_is("FAKE_RUN_SEED_METRIC", 1))  // one more metric, before the closing brace
    metrics_text.insert(metrics_text.rfind('}'),
                        ",\n  \"seeded\": " + std::to_string(seed * static_cast<long>(k)) +
                            ",\n  \"seed\": " + std::to_string(seed) + "\n");
  Write(tmp / "timeseries.csv", "t,peak\n0," + std::to_string(k * v) + "\n");
  Write(tmp / "metrics.json", metrics_text);
  fs::copy_file(point, tmp / "scenario.resolved.yaml");
  Write(tmp / "scene.yaml", "format: refshape-scene-1\nbodies: [{name: tip}]\n");
  // poses.bin: the header and one frame of one body (t = 0, identity pose).
  std::string poses("RSPOSE01\x01\0\0\0\x01\0\0\0", 16);
  const double frame[8] = {0, 0, 0, 0, 1, 0, 0, 0};
  poses.append(reinterpret_cast<const char*>(frame), sizeof frame);
  Write(tmp / "poses.bin", poses);
  Note("writing " + name);
  if (const long ms = EnvMs("FAKE_RUN_WRITE_PAUSE_MS"); ms > 0)
    std::this_thread::sleep_for(std::chrono::milliseconds(ms));
  if (const char* hold = std::getenv(("FAKE_RUN_HOLD_" + name).c_str()); hold && *hold) {
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(300);
    while (!fs::exists(hold)) {
      if (std::chrono::steady_clock::now() > give_up) {
        std::fprintf(stderr, "fake_runner: %s was never released (%s does not exist after 300 s)\n",
                     name.c_str(), hold);
        return 4;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    Note("released " + name);
  }
  std::string manifest = "{\n  \"tool\": \"fake_runner\",\n  \"files\": {";
  const char* files[] = {"timeseries.csv", "metrics.json", "scenario.resolved.yaml", "scene.yaml",
                         "poses.bin"};
  for (std::size_t i = 0; i < 5; ++i)
    manifest += std::string(i ? ",\n" : "\n") + "    \"" + files[i] + "\": " + Entry(tmp / files[i]);
  Write(tmp / "manifest.json", manifest + "\n  }\n}\n");
  if (const char* c = std::getenv("FAKE_RUN_CORRUPT"); c && std::string(c) == "1") {
    std::fstream f(tmp / "metrics.json", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(3);
    f.put('X');
  }
  if (fs::exists(out)) fs::remove_all(out);
  fs::rename(tmp, out);
  Note("done " + name);
  if (const long ms = EnvMs("FAKE_RUN_LINGER_MS"); ms > 0)
    std::this_thread::sleep_for(std::chrono::milliseconds(ms));
  return diverged ? 1 : 0;
}
