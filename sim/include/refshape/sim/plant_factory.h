// The plant factory: a World (world.h) and the physics settings (plant_config.h PhysicsConfig: the
// step, gravity, the engine and that engine's own settings) in, a plant out. An engine is one
// registered kind (EngineKind): the factory builds the engine's plant from the world's robot, gives
// the sensor links their materials, builds every obstacle through its kind's descriptor
// (obstacle_kind.h) and sets the start state. Simulation holds only the PlantPort it returns.
#pragma once

#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

#include "refshape/sim/plant_config.h"
#include "refshape/sim/world.h"

namespace refshape::sim {

// What an engine cannot build of a valid world (a mesh collision on MuJoCo, a rotating forearm):
// the simulation reports it as bad input naming physics.engine.
class UnsupportedByEngine : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct EngineKind {
  Engine engine;
  std::string_view name;  // the scenario's physics.engine
  // False when this build has no such engine (MuJoCo without libmujoco-dev at configure time).
  bool available;
  // Its plant with the world's robot only (no obstacle, no material, at q = 0); throws
  // std::invalid_argument / io::InputError for what it cannot build.
  std::unique_ptr<EnginePlant> (*make)(const World& world, const PhysicsConfig& physics);
};

std::span<const EngineKind> EngineKinds();

// The whole world on the chosen engine. Throws io::InputError for an engine this build lacks (naming
// `scenario_file`, physics.engine and the engines it has), std::invalid_argument / io::InputError
// from the engine.
std::unique_ptr<EnginePlant> MakePlant(const World& world, const PhysicsConfig& physics,
                                       const std::string& scenario_file = "");

}  // namespace refshape::sim
