// bench_peer_mujoco: refshape's Bullet plant against its MuJoCo plant under the same tick loop, the same
// controller (the scenario's: computed torque, as the recorded runs) and the same world (one scenario,
// `physics.engine: bullet | mujoco`: the same URDF and profile, the same SI contacts, each engine's
// contact mapped from them by its plant), so that the ratio of the two physics steps compares like
// with like (bench/README.md "Peer: MuJoCo").
//
//   bench_peer_mujoco [--reps N] [--case wood|pressing] [--only bullet|mujoco] [--set KEY=VALUE]...
//                     [--no-replay] [--save-mjcf FILE]
//
// Cases: `wood` is scenarios/wood_contact.yaml as shipped (6 s: free approach, the impact at 0.1 m/s,
// the shaper's retreat); `pressing` is bench_tick's (the fingertip 1 mm from the wood presses 2 mm into
// it within 0.3 s and stays pressed for the rest of 3 s: fth = 1000, the shaper never reacts).
// `--set` overrides a scenario key on both engines (as `refshape run --set`).
//
// Timing: SimulationResult::physics_time (steady_clock around PlantPort::Step in the tick loop) per
// step; each repetition a fresh Simulation of each engine, the order alternating (Bullet first in even
// repetitions); a ratio Bullet / MuJoCo per repetition (paired), its minimum and median printed.
// The MuJoCo run is then replayed once, untimed, on a plant from MakePlant(world, physics) with the
// recorded torques: its q must equal the recorded q bit for bit (the plant is deterministic), and it
// gives MuJoCo's solver iterations per contact step (MujocoPlant::solver_stats). `--no-replay` skips
// it (for callgrind: then each engine's process calls its Step once per tick of one run).
// Instructions: callgrind, one process per case and engine with --no-replay, the inclusive counts of
// each plant's Step, of the tick loop and of the process (bench/README.md gives the commands).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "refshape/io/input_error.h"
#include "refshape/sim/mujoco_plant.h"
#include "refshape/sim/plant_factory.h"
#include "refshape/sim/simulation.h"

using namespace refshape::sim;

namespace {

double PeerMedian(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n == 0 ? 0.0 : n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double PeerMin(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::min_element(v.begin(), v.end()); }
double PeerMax(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); }

Scenario PeerCaseScenario(const std::string& name, const std::string& engine, const std::vector<std::string>& sets) {
  const std::filesystem::path wood = std::filesystem::path(REFSHAPE_SOURCE_DIR) / "scenarios" / "wood_contact.yaml";
  std::vector<Override> o{ParseOverride("physics.engine=" + engine), ParseOverride("record.pose_rate=0")};
  if (name == "pressing")
    for (const char* s : {"trajectory.start=[-0.852,-0.002,0.501]", "trajectory.end=[-0.852,-0.005,0.501]",
                          "trajectory.duration=0.3", "trajectory.hold=0", "strategy.shaper.fth=1000", "duration=3"})
      o.push_back(ParseOverride(s));
  for (const std::string& s : sets) o.push_back(ParseOverride(s));
  return LoadScenario(wood, o);
}

struct PeerRun {
  double us_per_step = 0.0;  // time inside PlantPort::Step per step [us]
  double peak = 0.0;         // max |F_true| on the sensor links [N]
  double depth = 0.0;        // deepest penetration [m]
  double contact = 0.0;      // time in contact [s]
  std::size_t steps = 0;
};

struct PeerKept {  // what the replay needs of one MuJoCo run
  World world;
  PhysicsConfig physics;
  refshape::run_folder::RunRecord record;
};

PeerRun PeerRunOnce(const Scenario& s, PeerKept* keep) {
  Simulation sim(s);
  SimulationResult r = sim.Run();
  if (!r.ok()) {
    std::fprintf(stderr, "bench_peer_mujoco: the %s run diverged: %s\n",
                 s.physics.engine == Engine::kMujoco ? "MuJoCo" : "Bullet", r.status.c_str());
    std::exit(1);
  }
  PeerRun e;
  e.steps = r.record.ticks.size();
  e.us_per_step = 1e6 * r.physics_time / static_cast<double>(e.steps);
  e.peak = r.metrics.true_sensors.norm;
  e.depth = r.metrics.penetration_max;
  e.contact = r.metrics.contact_duration;
  if (keep) *keep = PeerKept{sim.world(), s.physics, std::move(r.record)};
  return e;
}

// The MuJoCo run again, open loop with its recorded torques, on a plant from the factory; prints its
// solver's iterations. Returns false if the trajectory is not the recorded one bit for bit.
bool PeerReplay(const std::string& prefix, const PeerKept& k, const std::string& save_mjcf) {
  std::unique_ptr<EnginePlant> made = MakePlant(k.world, k.physics);
  auto* plant = dynamic_cast<MujocoPlant*>(made.get());
  if (!plant) {
    std::fprintf(stderr, "bench_peer_mujoco: the factory did not build a MuJoCo plant\n");
    return false;
  }
  const std::size_t n = k.record.joint_names.size(), ticks = k.record.ticks.size();
  Eigen::VectorXd tau(static_cast<Eigen::Index>(n));
  std::size_t first_off = ticks;
  for (std::size_t i = 0; i < ticks; ++i) {
    for (std::size_t j = 0; j < n; ++j) {
      if (first_off == ticks && plant->q()[static_cast<Eigen::Index>(j)] != k.record.q[i * n + j]) first_off = i;
      tau[static_cast<Eigen::Index>(j)] = k.record.tau[i * n + j];
    }
    plant->SetJointTorques(tau);
    plant->Step();
  }
  const MujocoPlant::SolverStats& st = plant->solver_stats();
  std::printf("%sMuJoCo's solver (replay of the run, %ld MuJoCo steps): %ld with a contact, %.3f Newton "
              "iterations per contact step (%ld), %.3f per step overall\n",
              prefix.c_str(), st.steps, st.contact_steps,
              st.contact_steps ? static_cast<double>(st.contact_iterations) / static_cast<double>(st.contact_steps) : 0.0,
              st.contact_iterations, st.steps ? static_cast<double>(st.iterations) / static_cast<double>(st.steps) : 0.0);
  if (!save_mjcf.empty()) {
    std::ofstream f(save_mjcf);
    f << plant->model_xml();
    if (!f) {
      std::fprintf(stderr, "bench_peer_mujoco: --save-mjcf %s: cannot write it\n", save_mjcf.c_str());
      std::exit(2);
    }
  }
  if (first_off != ticks) {
    std::fprintf(stderr, "bench_peer_mujoco: the replay left the recorded q at tick %zu (not deterministic?)\n",
                 first_off);
    return false;
  }
  return true;
}

int PeerBench(const std::string& name, int reps, const std::string& only, const std::vector<std::string>& sets,
              bool replay, const std::string& save_mjcf) {
  const std::string prefix = name == "wood" ? "" : name + ": ";
  std::vector<std::string> engines;
  if (only.empty() || only == "bullet") engines.push_back("bullet");
  if (only.empty() || only == "mujoco") engines.push_back("mujoco");
  std::vector<Scenario> scenarios;
  for (const std::string& e : engines) scenarios.push_back(PeerCaseScenario(name, e, sets));
  std::vector<std::vector<PeerRun>> runs(engines.size());
  std::vector<double> ratio;
  PeerKept kept;
  for (int rep = 0; rep < reps; ++rep) {
    std::vector<PeerRun> now(engines.size());
    for (std::size_t k = 0; k < engines.size(); ++k) {
      const std::size_t i = rep % 2 ? engines.size() - 1 - k : k;  // alternate the order
      const bool keep = replay && rep == 0 && engines[i] == "mujoco";
      now[i] = PeerRunOnce(scenarios[i], keep ? &kept : nullptr);
    }
    for (std::size_t i = 0; i < engines.size(); ++i) runs[i].push_back(now[i]);
    if (engines.size() == 2) ratio.push_back(now[0].us_per_step / now[1].us_per_step);
  }
  for (std::size_t i = 0; i < engines.size(); ++i) {
    std::vector<double> t;
    for (const PeerRun& r : runs[i]) t.push_back(r.us_per_step);
    const PeerRun& r = runs[i].front();
    std::printf("%s%s: step %.2f us (median of %d; min %.2f), %zu steps; contact: peak |F| %.3f N, "
                "deepest %.4f mm, %.1f ms in contact\n",
                prefix.c_str(), engines[i] == "bullet" ? "refshape (Bullet)" : "refshape (MuJoCo)", PeerMedian(t),
                reps, PeerMin(t), r.steps, r.peak, r.depth * 1e3, r.contact * 1e3);
  }
  if (!ratio.empty())
    std::printf("%sratio Bullet/MuJoCo step: median %.3f, min %.3f, max %.3f (%zu paired repetitions)\n",
                prefix.c_str(), PeerMedian(ratio), PeerMin(ratio), PeerMax(ratio), ratio.size());
  if (replay && !kept.record.ticks.empty() && !PeerReplay(prefix, kept, save_mjcf)) return 1;
  std::fflush(stdout);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  int reps = 10;
  bool replay = true;
  std::string only, which, save_mjcf;
  std::vector<std::string> sets;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "bench_peer_mujoco: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--reps") {
      const std::string v = value();
      char* end = nullptr;
      const long r = std::strtol(v.c_str(), &end, 10);
      if (v.empty() || *end != '\0' || r < 1 || r > 100000) {
        std::fprintf(stderr, "bench_peer_mujoco: --reps %s: allowed: a whole number from 1 to 100000\n", v.c_str());
        return 2;
      }
      reps = static_cast<int>(r);
    } else if (a == "--only") {
      only = value();
      if (only != "bullet" && only != "mujoco") {
        std::fprintf(stderr, "bench_peer_mujoco: --only %s: allowed: bullet, mujoco\n", only.c_str());
        return 2;
      }
    } else if (a == "--case") {
      which = value();
      if (which != "wood" && which != "pressing") {
        std::fprintf(stderr, "bench_peer_mujoco: --case %s: allowed: wood, pressing\n", which.c_str());
        return 2;
      }
    } else if (a == "--set") {
      sets.push_back(value());
      if (sets.back().rfind("physics.engine", 0) == 0) {
        std::fprintf(stderr, "bench_peer_mujoco: --set %s: allowed: any scenario key but physics.engine (the "
                             "program runs each engine; --only picks one)\n", sets.back().c_str());
        return 2;
      }
    } else if (a == "--no-replay") {
      replay = false;
    } else if (a == "--save-mjcf") {
      save_mjcf = value();
    } else {
      std::fprintf(stderr, "bench_peer_mujoco: unknown argument '%s'; allowed: --reps N, --case wood|pressing, "
                           "--only bullet|mujoco, --set KEY=VALUE, --no-replay, --save-mjcf FILE\n", a.c_str());
      return 2;
    }
  }
  if (!save_mjcf.empty() && (!replay || only == "bullet")) {
    std::fprintf(stderr, "bench_peer_mujoco: --save-mjcf needs the MuJoCo replay (not with --no-replay or --only bullet)\n");
    return 2;
  }
  try {
    int rc = 0;
    if (which.empty() || which == "pressing") rc |= PeerBench("pressing", reps, only, sets, replay, save_mjcf);
    if (which.empty() || which == "wood") rc |= PeerBench("wood", reps, only, sets, replay, save_mjcf);
    return rc;
  } catch (const refshape::io::InputError& e) {
    std::fprintf(stderr, "bench_peer_mujoco: %s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "bench_peer_mujoco: %s\n", e.what());
    return 2;
  }
}
