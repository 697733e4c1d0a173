#include "refshape/sim/plant_factory.h"

#include <array>
#include <stdexcept>
#include <string>

#include "refshape/io/input_error.h"
#include "refshape/sim/obstacle_kind.h"
#include "refshape/sim/plant.h"
#ifdef REFSHAPE_HAVE_MUJOCO
#include "refshape/sim/mujoco_plant.h"
#endif

namespace refshape::sim {
namespace {

// Bullet's plant: the world's robot settings go into its PhysicsConfig's plant-only fields.
std::unique_ptr<EnginePlant> MakeBulletPlant(const World& world, const PhysicsConfig& physics) {
  PhysicsConfig config = physics;
  config.lump_rigid_links = world.lump_rigid_links;
  config.contact_links = world.contact_links;
  config.joint_servos = world.joint_servos;
  config.link_material = world.link_material;
  return std::make_unique<Plant>(world.robot, world.X_WB, config);
}

#ifdef REFSHAPE_HAVE_MUJOCO
std::unique_ptr<EnginePlant> MakeMujocoEnginePlant(const World& world, const PhysicsConfig& physics) {
  return std::make_unique<MujocoPlant>(world, physics);
}
constexpr bool kHaveMujoco = true;
#else
std::unique_ptr<EnginePlant> MakeMujocoEnginePlant(const World&, const PhysicsConfig&) {
  throw std::invalid_argument("MakePlant: this build has no MuJoCo engine");
}
constexpr bool kHaveMujoco = false;
#endif

const std::array<EngineKind, 2> kEngineKindTable{{
    {Engine::kBullet, "bullet", true, MakeBulletPlant},
    {Engine::kMujoco, "mujoco", kHaveMujoco, MakeMujocoEnginePlant},
}};

}  // namespace

std::span<const EngineKind> EngineKinds() { return kEngineKindTable; }

std::unique_ptr<EnginePlant> MakePlant(const World& world, const PhysicsConfig& physics,
                                       const std::string& scenario_file) {
  const EngineKind* kind = nullptr;
  std::string built;
  for (const EngineKind& k : kEngineKindTable) {
    if (k.engine == physics.engine) kind = &k;
    if (k.available) built += (built.empty() ? "" : ", ") + std::string(k.name);
  }
  if (!kind || !kind->available)
    throw io::InputError({scenario_file, 0}, "key 'physics.engine'",
                         std::string(io::ChoiceName<Engine>(kEngineNames, physics.engine)),
                         "is not built into this refshape (configured without libmujoco-dev)",
                         "an engine of this build: " + built);
  std::unique_ptr<EnginePlant> plant = kind->make(world, physics);
  for (const LinkMaterial& m : world.link_materials) {
    const int link = world.robot.LinkIndex(m.link);
    if (link < 0) throw std::invalid_argument("MakePlant: link_materials names no link '" + m.link + "'");
    plant->SetLinkContactMaterial(link, m.material);
  }
  for (const ObstacleConfig& o : world.obstacles) ObstacleKindOf(o.type).build(o, plant.get());
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(plant->num_dofs());
  plant->SetState(world.q0.size() ? world.q0 : zero, world.qd0.size() ? world.qd0 : zero);
  return plant;
}

}  // namespace refshape::sim
