// Plant: the simulated world. Bullet 3.24 Featherstone multibody in double precision, built from a
// RobotDescription on a fixed base, plus obstacles built in code (a static box, a forearm proxy).
// No Bullet type appears here (pimpl); see sim/README.md for the validation numbers.
//
// Robot dynamics (Bullet's articulated-body algorithm, semi-implicit Euler, step h = dt/substeps):
//   M(q) q'' + c(q, q') + g(q) = tau + sum_k J_k(q)^T F_k          (no link or joint damping:
//   URDF <dynamics> damping/friction are NOT applied; a controller adds such terms itself)
// Generalised coordinates q: one per movable joint, in RobotDescription::MovableJoints() order;
// revolute/continuous in rad (positive = right-handed about the joint axis), prismatic in m along
// the axis. tau: N m or N. Limited joints get a joint-limit constraint (unilateral, rigid).
// <mimic> followers stay dofs of q (so q matches MovableJoints()), but a bilateral gear constraint
// holds q_f = multiplier * q_leader + offset (velocity row plus Bullet's Baumgarte position
// correction; measured drift < 5e-7 rad); torque on the leader drives both, torque on a follower adds to the coupled motion.
// A follower of a follower is refused.
//
// Construction (docs/simulator.md): each Bullet link frame is the link's COM frame with principal
// axes (X_LC below), the description's link frames are recovered exactly from it; fixed joints of
// the description are Bullet fixed links (so every description link has a pose), or, with
// PhysicsConfig::lump_rigid_links, merged into one Bullet body per rigid group (combined mass, COM
// and inertia, the collision shapes in one compound; the links named in separate_links stay fixed
// links of their own, those in contact_links are merged but keep their material and contact reading
// per contact point from the compound's child shape; poses and contacts still per description link); one compound
// shape per link, box/cylinder margin 1 mm, convex-hull meshes inflated by a 1 mm margin; no
// self-collision; no sleeping; split impulse off; relative contact-breaking threshold off (the
// absolute PhysicsConfig::contact_breaking_threshold is used); 2 friction directions;
// least-squares residual threshold 1e-7, erp2 0.2, global cfm 0. Links without collision geometry
// get a sentinel collider that pairs with nothing: Bullet silently skips joint-limit and gear
// constraints on links without a collider (their simulation island is -1).
//
// Contact: compliant, in SI units (contact.h: series stiffness, added damping, product friction).
// Forces are reported as the force of the ENVIRONMENT ON the body, world frame, mean over the step.
//
// Phases: the constructor and Add*/Set*Material are setup (they may allocate and throw
// std::invalid_argument / io::InputError). SetJointTorques, Step and the getters are per tick: they do
// not throw and never call operator new once the first steps have sized Bullet's arrays. Bullet's
// own allocator is used only when a NEW broadphase pair of compound shapes appears (its compound
// collision algorithm allocates a small child array per pair: 2 blocks per forearm approach in the
// test) and while its arrays grow to a new high-water mark; steady contact allocates nothing.
// (tests/sim/plant_alloc_test.cc counts operator new and Bullet's allocator hooks.)
//
// Determinism: a plant built the same way and driven with the same torques gives bit-identical
// trajectories. One Plant per thread; every Plant owns its whole Bullet world. Bullet's contact
// breaking threshold is a process-wide global: all Plants of a process must use the same value
// (the constructor throws otherwise).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <functional>
#include <memory>

#include "refshape/sim/contact.h"
#include "refshape/sim/plant_config.h"
#include "refshape/sim/plant_port.h"
#include "refshape/sim/robot_description.h"
#include "refshape/sim/world.h"

namespace refshape::sim {

// The physics and obstacle configs (PhysicsConfig, BoxConfig, ForearmConfig) are in plant_config.h.
// A forearm's anchor motion may instead follow a profile: called once per substep with the plant
// time t [s], it writes the anchor's displacement from its rest position and its velocity (world
// frame). It must not allocate or throw.
using AnchorProfile = std::function<void(double t, Eigen::Vector3d* dp_WA, Eigen::Vector3d* v_WA)>;

// The Bullet world behind the tick loop's PlantPort, built by the factory (plant_factory.h) through
// EnginePlant (final: calls through a Plant are direct).
class Plant final : public EnginePlant {
 public:
  // X_WB: pose of the root link's frame in the world. Throws io::InputError (file = description.source)
  // for a description the plant cannot build (chained mimics, unreadable meshes) and
  // std::invalid_argument for a PhysicsConfig field outside its declared range (named in the message).
  Plant(const RobotDescription& description, const Eigen::Isometry3d& X_WB,
        const PhysicsConfig& config = {});
  ~Plant() override;
  Plant(Plant&&) noexcept;
  Plant& operator=(Plant&&) noexcept;
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  int num_dofs() const override;   // movable joints, RobotDescription::MovableJoints() order
  int num_links() const;  // description links (the link_index of LinkPose/LinkContact)
  // Bodies Bullet simulates, the fixed base included: num_links() with one Bullet link per
  // description link; fewer with PhysicsConfig::lump_rigid_links (each rigid group is one body).
  int num_bodies() const;
  double time() const;    // simulated time [s], advanced by Step
  const PhysicsConfig& config() const;
  const RobotDescription& description() const;

  // Sets q [rad|m] and q' [rad/s|m/s] (sizes num_dofs(); throws std::invalid_argument otherwise) and
  // updates every pose; the contact readings are cleared. Entries of mimic followers are ignored:
  // they are set from their leaders (q() then shows the values used).
  void SetState(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) override;
  // Generalised forces [N m | N] for the next Step only (held over its substeps). Returns false and
  // applies nothing if the size is not num_dofs() or a value is not finite.
  bool SetJointTorques(const Eigen::VectorXd& tau) override;
  // Advances dt: for each substep, applies the joint torques and the forearm spring-dampers, steps
  // Bullet by h and accumulates the contact impulses; then reads q, q' and the readings (the poses
  // are those Bullet's step leaves in the colliders: no kinematics pass of its own).
  void Step() override;

  const Eigen::VectorXd& q() const override;
  const Eigen::VectorXd& qd() const override;
  // X_WL: pose of description link `link_index` in the world, in its URDF frame (not the COM frame).
  // A lumped link's pose is its body's pose times its fixed offset in that body.
  Eigen::Isometry3d LinkPose(int link_index) const override;
  // Contact felt by that link in the last Step (zero for a link without collision geometry). A lumped
  // link reports the contact of the whole body it is lumped into (every collision shape of it that
  // is not a contact link's); a lumped contact link (PhysicsConfig::contact_links) its own shapes'.
  const ContactReading& LinkContact(int link_index) const override;
  // Setup: the link's compliant-contact material (e.g. OptoForceDomeMaterial() for sensor links); a
  // lumped link only if it is a contact link. Throws std::invalid_argument for a bad index, a link
  // without collision geometry, a lumped link that is not a contact link or a bad value.
  void SetLinkContactMaterial(int link_index, const ContactMaterial& material) override;

  // Obstacles (setup). Each returns an obstacle id 0, 1, ... in order of creation.
  // A static box: centre pose X_WO, full extents `size` [m] (> 0).
  int AddStaticBox(const Eigen::Isometry3d& X_WO, const Eigen::Vector3d& size,
                   const ContactMaterial& material);
  // The same from its config (checked against BoxConfig's ranges; std::invalid_argument).
  int AddStaticBox(const BoxConfig& config);
  // The forearm proxy of plant_config.h (soft tissue over bone, soft_tissue.h) at its anchor pose
  // at the current time; its anchor follows the config's motion (obstacle_motion.h: translation of
  // the mount's anchor, imposed rotation), or `anchor_profile` (translation only) if given. Throws
  // std::invalid_argument for a config outside ForearmConfig's ranges and io::InputError for a bad
  // csv trajectory file.
  int AddForearmProxy(const ForearmConfig& config, AnchorProfile anchor_profile = {});
  // The factory's calls (world.h): AddStaticBox(config), AddForearmProxy(config).
  int AddBox(const BoxConfig& config) override { return AddStaticBox(config); }
  int AddForearm(const ForearmConfig& config) override { return AddForearmProxy(config); }
  Eigen::Isometry3d ObstaclePose(int id) const override;
  Eigen::Vector3d ObstacleVelocity(int id) const override;  // linear velocity of its centre [m/s], world
  Eigen::Vector3d ObstacleAngularVelocity(int id) const override;  // [rad/s], world
  // For a forearm: the current spring anchor position p_A(t) [m] (the rest position of its centre).
  Eigen::Vector3d ForearmAnchor(int id) const;
  const ContactReading& ObstacleContact(int id) const override;

  // False once any q, q' or obstacle position/velocity is NaN or infinite (the run has diverged).
  bool StateFinite() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace refshape::sim
