// Simulation: one scenario, set up once and run tick by tick (docs/law.md "One control tick").
//
// Setup builds, from the scenario and its robot profile, the run's components: the World (world.h:
// robot, materials, finger servos, obstacle, start state) and from it the plant on the scenario's
// engine (plant_factory.h), the sensor models, the nominal quintic, the strategy (tick_strategy.h), the
// differential IK and the fixed embedded controller on the controller's own RobotModel (KDL, from the
// same URDF), which never reads the plant's state beyond what a real robot measures (q, q', the sensor
// forces). Run hands them to the TickLoop (tick_loop.h: sense -> strategy -> controller -> record ->
// plant, once per tick, and nothing else steps the world).
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "refshape/run_folder/scene.h"
#include "refshape/sim/scenario.h"
#include "refshape/sim/simulation_result.h"
#include "refshape/sim/world.h"

namespace refshape::sim {

class Simulation {
 public:
  // Builds the robot, world, controller and strategy; checks that the trajectory is reachable.
  // Throws io::InputError for bad input (unknown names, unreachable start/end, broken URDF).
  explicit Simulation(const Scenario& scenario);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  // Runs to the scenario's duration or until the simulation diverges.
  SimulationResult Run();

  // Replaces the strategy stage Setup built from the scenario's `strategy` block (a strategy given
  // in code, e.g. one written in Python: python/README.md). `name` is what the run folder records as
  // the strategy (metrics.json, scene.yaml). The scenario's strategy block still sets the detection
  // gate the metrics use (strategy.shaper.fth). Call before Run().
  void OverrideStrategy(std::unique_ptr<TickStrategy> strategy, std::string name);
  // The strategy's name as the run folder records it: the scenario's strategy.type, or the override's.
  const std::string& strategy_name() const;

  // The scene (bodies, visuals, the body carrying the force arrow) for the run folder.
  const run_folder::Scene& scene() const;

  // The engine-neutral world the plant was built from (world.h): a benchmark or a cross-engine test
  // builds the same scenario's plant on any engine with MakePlant(world(), physics).
  const World& world() const;

  // Setup facts, for tests and reports.
  struct Facts {
    int num_dofs = 0;
    double start_error = 0.0;    // |p(q_start) - trajectory.start| from the static IK [m]
    double motion_duration = 0.0;
    std::vector<std::string> joint_names;
    std::filesystem::path urdf;  // the robot profile's URDF (the run folder's manifest digests it)
    std::vector<std::filesystem::path> mesh_files;  // every mesh file it names, sorted (digested too)
  };
  const Facts& facts() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace refshape::sim
