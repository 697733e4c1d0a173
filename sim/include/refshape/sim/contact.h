// Contact materials and contact readings of the plants (plain data, no engine types).
#pragma once

#include <Eigen/Core>
#include <limits>

namespace refshape::sim {

// A body's compliant-contact material, SI units; both engines take a pair's values as below (the
// MuJoCo plant's mapping to its soft constraint: mujoco_plant.h).
//
// Bullet turns the pair's values into an implicit spring-damper on each contact's normal row
// (erp = dt k / (dt k + c), cfm = 1 / (dt k + c)): at rest F_n = k depth. For a PAIR of bodies
//   k_pair  = 1 / (1/k_A + 1/k_B)      stiffness in series (an infinite k is rigid)
//   c_pair  = c_A (k_B/(k_A+k_B))^2 + c_B (k_A/(k_A+k_B))^2   damping of two layers in series
//             (plant.cc installs this in place of Bullet's default c_A + c_B; a rigid body adds
//             nothing, its partner's damping applies)
//   mu_pair = mu_A * mu_B              friction multiplies (Bullet's rule)
// so give the robot's links friction 1 (the default) and the obstacle the pair's coefficient.
// If neither body is compliant (both k infinite) the contact is Bullet's rigid ERP contact.
// The spring acts PER CONTACT POINT: a face contact with n manifold points (2-4) is n springs in
// parallel (depth F / (n k)); sphere contacts have one point, so F = k depth holds exactly there.
struct ContactMaterial {
  double stiffness = std::numeric_limits<double>::infinity();  // k [N/m], > 0; inf = rigid
  double damping = 0.0;                                        // c [N s/m], >= 0
  double friction = 1.0;                                       // mu [-], >= 0
  // The compliant layer's end stop [m], > 0: it cannot be compressed further (a sensor dome's height;
  // beyond it the rigid body under it, soft_tissue.h Indenter). Applied in the forearm's tissue
  // contact (plant.cc), where the soft tissue lets the pair's overlap grow that far; inf = none.
  double travel = std::numeric_limits<double>::infinity();
};

// The OptoForce dome default (docs/models.md: 2e4 N/m, 20 N s/m, estimates).
inline ContactMaterial OptoForceDomeMaterial() { return {2.0e4, 20.0, 1.0}; }

// What one body felt during the last Step of a plant (PlantPort), on either engine. The contract, in
// no engine's terms: a plant advances a Step of dt in one or more internal steps of h (its own
// substeps); over each it has a set of contact points between this body and the others, each with a
// point, a normal, an overlap and the force exchanged there.
struct ContactReading {
  // Force exerted BY everything else ON this body, world frame [N]: the normal and friction forces of
  // every contact point, integrated over the whole Step and divided by dt (the mean force over the
  // Step; with one internal step, the force of that step).
  Eigen::Vector3d F_W = Eigen::Vector3d::Zero();
  // Normal-force-weighted mean contact point (midway between the two bodies' surface points)
  // and mean contact normal (unit, pointing INTO this body, i.e. the direction it is pushed) [m, -],
  // at the plant's last internal step of the Step; zero when not in contact.
  Eigen::Vector3d p_WC = Eigen::Vector3d::Zero();
  Eigen::Vector3d n_W = Eigen::Vector3d::Zero();
  double penetration = 0.0;  // deepest overlap over the contact points of that last internal step [m], >= 0
  // The same overlap split between the two bodies' deformations at the deepest point: the forearm's
  // tissue indentation (0 for any other obstacle) and the robot's compliant layer (the sensor dome's
  // compression; 0 for a rigid link); penetration = tissue_depth + dome_compression at that point
  // (with a compliant box the box's own deformation is the rest).
  double tissue_depth = 0.0;
  double dome_compression = 0.0;
  int num_points = 0;        // contact points with a positive normal force at that last internal step
  bool in_contact = false;   // num_points > 0
};

}  // namespace refshape::sim
