// The configs of the plant (plant.h): the physics of the world and its obstacles. One struct per
// concept, each with its Serialize (every field with its default and range, refshape/io/config_archive.h):
// the scenario's `physics` and `obstacle` blocks are these structs, and the Plant checks a config
// built in code against the same ranges. Defaults and their sources: docs/models.md.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "refshape/io/number_text.h"
#include "refshape/io/range.h"
#include "refshape/sim/config_ranges.h"
#include "refshape/sim/contact.h"
#include "refshape/sim/soft_tissue.h"

namespace refshape::sim {

// A joint the plant holds under its own position loop (a compliant finger joint of the hand:
// docs/models.md "Compliant fingers"): tau = clamp(K (target - q) - D q', +-effort) on every substep,
// effort = the URDF's effort limit (none if 0). Such a joint is not a dof of q (the arm controller
// does not drive it); a <mimic> follower of it follows through the gear constraint.
struct JointServo {
  std::string joint;
  double target = 0.0;     // [rad | m]
  double stiffness = 0.0;  // K [N m/rad | N/m], > 0
  double damping = 0.0;    // D [N m s/rad | N s/m], >= 0
};

// The physics engine behind the plant (plant_factory.h): Bullet's Featherstone multibody (plant.h,
// the default) or MuJoCo (mujoco_plant.h). Both are built from the same World (world.h).
enum class Engine { kBullet, kMujoco };

inline constexpr std::array<std::pair<Engine, std::string_view>, 2> kEngineNames{{
    {Engine::kBullet, "bullet"},
    {Engine::kMujoco, "mujoco"},
}};

// Bullet's own settings (scenario keys physics.bullet.*).
struct BulletSettings {
  int substeps = 1;            // Bullet steps per Step (h = dt / substeps)
  int solver_iterations = 50;  // its sequential-impulse iterations per step

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("substeps", &substeps, io::Range::Whole(1, 100));
    a->Visit("solver_iterations", &solver_iterations, io::Range::Whole(1, 1000));
  }
};

// MuJoCo's own settings (scenario keys physics.mujoco.*; mujoco_plant.h gives the contact mapping).
// Every contact row is a soft constraint of constant impedance d (solimp d0 = d_width = impedance),
// its reference set from the pair's SI stiffness and damping so that the normal force is
// k depth + c depth' (to A / R, R = (1 - d) / d A0: d -> 0 makes the constraint the SI spring);
// an elliptic cone whose friction rows are impratio times stiffer (impratio -> inf: sticking holds;
// 1e4 costs the wood impact 0.57 % at 1 ms, 1000 cost 3.2 %: docs/simulator.md "Conformance").
struct MujocoSettings {
  int substeps = 1;                 // MuJoCo steps per Step (h = dt / substeps)
  int solver_iterations = 100;      // Newton iterations (at most)
  double impedance = 0.001;         // d [-]
  double impratio = 1.0e4;          // friction-to-normal impedance ratio [-]

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("substeps", &substeps, io::Range::Whole(1, 100));
    a->Visit("solver_iterations", &solver_iterations, io::Range::Whole(1, 1000));
    a->Visit("impedance", &impedance, io::Range::Closed(0.0001, 0.9999));
    a->Visit("impratio", &impratio, io::Range::Closed(1.0, 1e6));
  }
};

struct PhysicsConfig {
  double dt = 1e-3;            // one Step = one control tick [s]
  double gravity = 9.81;       // [m/s^2], along -z of the world
  Engine engine = Engine::kBullet;
  BulletSettings bullet;
  MujocoSettings mujoco;

  // The chosen engine's substeps (its step h = dt / substeps) and their scenario key.
  int substeps() const { return engine == Engine::kMujoco ? mujoco.substeps : bullet.substeps; }
  const char* substeps_key() const {
    return engine == Engine::kMujoco ? "physics.mujoco.substeps" : "physics.bullet.substeps";
  }

  // Plant-only settings (not in the scenario; the Plant checks them itself).
  double contact_breaking_threshold = 0.001;  // [m] absolute, in (0, 0.1): contact points kept up to this gap
  // Material of every robot link until SetLinkContactMaterial: rigid, friction 1 (so that a pair's
  // friction is the obstacle's), zero own damping.
  ContactMaterial link_material{};
  // How the robot's rigid parts are simulated. true: every link on a fixed joint is merged into the
  // body it is fixed to (masses, centres of mass and inertias combined exactly, its collision shapes
  // added to that body's compound shape: LumpFixedLinks with collisions), except the links named in
  // `separate_links`, which stay Bullet fixed links with their own collider (the sensor links, whose
  // contact must stay their own and whose dome material differs). false: one Bullet link per
  // description link (the reference the lumping is tested against). Poses and contacts are reported
  // per description link either way (plant.h).
  bool lump_rigid_links = false;
  std::vector<std::string> separate_links;
  // Lumped links that keep their own contact (lump_rigid_links only; not also in separate_links): such
  // a link is merged into its body like any other, but the collision shapes it brings (its own and
  // those of links merged into it) keep its contact reading and its material (SetLinkContactMaterial):
  // both are taken per contact point from the compound's child shape the point lies on (the
  // contact-added callback sets the pair's stiffness, damping and friction as Bullet would for a
  // separate collider; the reading sums that child's points). The sensor links: three fewer Bullet
  // links than with separate_links, the same readings (tests/sim/plant_test.cc PlantLumping).
  std::vector<std::string> contact_links;
  std::vector<JointServo> joint_servos;  // plant-held joints (see JointServo)

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("dt", &dt, io::Range::Closed(1e-5, 1e-2, "s"));
    a->Visit("gravity", &gravity, io::Range::Closed(0.0, 100.0, "m/s^2"));
    a->Visit("engine", &engine, kEngineNames);
    a->Visit("bullet", &bullet);
    a->Visit("mujoco", &mujoco);
  }
};

// A static box (the wooden surface).
struct BoxConfig {
  Eigen::Vector3d center{-0.852, -0.023, 0.501};  // [m]: face at y = -0.013, touched by the 10 mm dome at mid-path
  Eigen::Vector3d rpy{0.0, 0.0, 0.0};             // [rad]
  Eigen::Vector3d size{0.30, 0.02, 0.30};         // full extents [m]
  double stiffness = 5e5;                         // wood contact stiffness [N/m] (docs/models.md)
  double damping = 200.0;                         // [N s/m]
  double friction = 0.7;                          // [-]

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("center", &center, kWorldPositionRange);
    a->Visit("rpy", &rpy, kAngleRange);
    a->Visit("size", &size, io::Range::OpenClosed(0.0, 10.0, "m"));
    a->Visit("stiffness", &stiffness, io::Range::OpenClosed(0.0, 1e9, "N/m"));
    a->Visit("damping", &damping, io::Range::Closed(0.0, 1e6, "N*s/m"));
    a->Visit("friction", &friction, io::Range::Closed(0.0, 10.0));
  }
};

// How the forearm's mounting anchor moves (sim/include/refshape/sim/obstacle_motion.h evaluates it).
// Every profile is an offset from the rest pose (`center`, `rpy`): a displacement dp(t) and a rotation
// R(t) = exp([theta(t)]x) about the capsule centre (theta a rotation vector, world frame), zero for
// t <= start. Shapes, with tau = (t - start) / duration clamped to [0, 1]:
//   ramp      dp = velocity * duration * tau, theta = angular_velocity * duration * tau   (C0: the
//             velocity jumps at start and end)
//   quintic   the same end offsets through 10 tau^3 - 15 tau^4 + 6 tau^5 (C2: at rest with zero
//             acceleration at both ends; peak speed 1.875 * velocity at mid-motion)
//   sinusoid  dp = amplitude * (1 - cos(2 pi frequency (t - start))) / 2, theta likewise with
//             angular_amplitude, for `duration` (a whole number of half periods, so that it ends at
//             rest) (C1: the acceleration jumps at start and end)
//   csv       a trajectory file: columns t, dx, dy, dz [s, m] and optionally rx, ry, rz [rad] (theta),
//             a clamped cubic spline through every sample (C2 between samples, C1 at the first and
//             last sample, where it is at rest); before the first and after the last sample the
//             offset holds. `start` and `duration` are not used (the file's t is plant time).
// The translation drives the mount's spring-damper anchor; the rotation is imposed on the proxy
// itself (the human turns the arm: the proxy's orientation follows R(t) exactly).
enum class MotionProfile { kRamp, kQuintic, kSinusoid, kCsv };

inline constexpr std::array<std::pair<MotionProfile, std::string_view>, 4> kMotionProfileNames{{
    {MotionProfile::kRamp, "ramp"},
    {MotionProfile::kQuintic, "quintic"},
    {MotionProfile::kSinusoid, "sinusoid"},
    {MotionProfile::kCsv, "csv"},
}};

struct ObstacleMotionConfig {
  MotionProfile profile = MotionProfile::kRamp;
  Eigen::Vector3d velocity{0.0, 0.0, 0.0};          // ramp, quintic: mean velocity [m/s], world
  Eigen::Vector3d angular_velocity{0.0, 0.0, 0.0};  // ramp, quintic: mean rate [rad/s], world
  double start = 0.0;                               // [s], plant time
  double duration = 0.0;                            // [s]; 0 = no motion
  Eigen::Vector3d amplitude{0.0, 0.0, 0.0};          // sinusoid: peak displacement [m], world
  Eigen::Vector3d angular_amplitude{0.0, 0.0, 0.0};  // sinusoid: peak rotation vector [rad], world
  double frequency = 1.0;                            // sinusoid [Hz]
  std::filesystem::path file;                        // csv: the trajectory file

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("profile", &profile, kMotionProfileNames);
    a->Visit("velocity", &velocity, io::Range::Closed(-5.0, 5.0, "m/s"));
    a->Visit("angular_velocity", &angular_velocity, io::Range::Closed(-20.0, 20.0, "rad/s"));
    a->Visit("start", &start, io::Range::NonNegative("s"));
    a->Visit("duration", &duration, io::Range::NonNegative("s"));
    a->Visit("amplitude", &amplitude, io::Range::Closed(-1.0, 1.0, "m"));
    a->Visit("angular_amplitude", &angular_amplitude, io::Range::Closed(-3.2, 3.2, "rad"));
    a->Visit("frequency", &frequency, io::Range::OpenClosed(0.0, 100.0, "Hz"));
    a->VisitPath("file", &file,
                 "a CSV file with columns t, dx, dy, dz (and optionally rx, ry, rz), relative to the "
                 "scenario file");
    const double half_periods = 2.0 * frequency * duration;
    a->Require(profile != MotionProfile::kSinusoid ||
                   std::abs(half_periods - std::round(half_periods)) <= 1e-9 * std::max(1.0, half_periods),
               "duration", duration, "is not a whole number of half periods of the sinusoid",
               "a multiple of 1 / (2 frequency) = " + io::ShortNumberText(0.5 / frequency) +
                   " s (the sinusoid then ends at rest)");
    // profile csv without a file: refused where the file is read (obstacle_motion.h).
  }
};

// The human-forearm proxy (Plant::AddForearmProxy): a capsule of the ISO/TS 15066 lower-arm
// effective mass on a translational spring-damper to a world anchor (the rest of the human: the arm's
// support compliance); gravity does not act on it (the arm carries its weight). Its outer layer is
// soft tissue over a rigid bone (soft_tissue.h): the capsule's radius is the skin surface, the bone
// a coaxial core of radius (radius - tissue_thickness). An indentation d of the tissue by a sphere of
// radius R (the sensor dome) pushes with (tissue_model viscoelastic_hertz, the default)
//   F = (1 - alpha) F_e(d) + alpha W,  W' = F_e(d)' - W / tau,  F >= 0 (the surface separates),
//   F_e(d) = (16/9) skin_modulus sqrt(R) d^1.5 / (1 - d / tissue_thickness)^skin_stiffening
// (alpha = skin_relaxation, tau = skin_relaxation_time), or (kelvin_voigt, the earlier model)
//   F(d) = skin_stiffness d / (1 - d / tissue_thickness)^skin_stiffening + skin_damping d'
// and can never reach the bone. The body's translation obeys
//   m p'' = -K (p - p_A(t)) - C (p' - p_A'(t)) + F_contact        (per world axis)
// and its orientation follows the motion's rotation. These defaults ARE the shipped human
// (scenarios/human_contact.yaml leaves them to the schema); sources and ranges: docs/models.md.
enum class TissueModel { kViscoelasticHertz, kKelvinVoigt };

inline constexpr std::array<std::pair<TissueModel, std::string_view>, 2> kTissueModelNames{{
    {TissueModel::kViscoelasticHertz, "viscoelastic_hertz"},
    {TissueModel::kKelvinVoigt, "kelvin_voigt"},
}};

struct ForearmConfig {
  Eigen::Vector3d center{-0.852, -0.048, 0.501};        // capsule centre at rest [m]: skin at y = -0.013
  Eigen::Vector3d rpy{0.0, 1.5707963267948966, 0.0};    // capsule axis = local z; default: along world x
  double radius = 0.035;               // skin surface [m]
  double length = 0.26;                // end to end [m] (> 2 radius; cylinder = length - 2 radius)
  double mass = 2.0;                   // effective mass m_H [kg]
  double mount_stiffness = 4.0e4;      // K, spring to the world [N/m] (ISO/TS 15066 K, lower arm)
  double mount_damping = 170.0;        // C [N s/m] (zeta ~0.3)
  double tissue_thickness = 0.025;     // h: soft tissue over the bone [m] (docs/models.md: 3-30 mm)
  TissueModel tissue_model = TissueModel::kViscoelasticHertz;
  // viscoelastic_hertz (docs/models.md: Zheng & Mak's in-vivo limb tissue ranges):
  double skin_modulus = 3.6e3;         // E0: the tissue's instantaneous modulus [Pa] (220-58400)
  double skin_relaxation = 0.09;       // alpha: the part of the force that relaxes [-] (0.029-0.277)
  double skin_relaxation_time = 0.67;  // tau [s] (0.05-8.93)
  double skin_stiffening = 1.0;        // n: stiffening toward the bone [-] (0.5-2), both models
  // kelvin_voigt:
  double skin_stiffness = 100.0;       // k0: the tissue's stiffness at first touch [N/m] (25-250)
  double skin_damping = 5.0;           // [N s/m] (1-20)
  double friction = 0.6;
  ObstacleMotionConfig motion;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("center", &center, kWorldPositionRange);
    a->Visit("rpy", &rpy, kAngleRange);
    a->Visit("radius", &radius, io::Range::OpenClosed(0.0, 0.5, "m"));
    a->Visit("length", &length, io::Range::Closed(0.0, 2.0, "m"));
    a->Visit("mass", &mass, io::Range::OpenClosed(0.0, 100.0, "kg"));
    a->Visit("mount_stiffness", &mount_stiffness, io::Range::OpenClosed(0.0, 1e8, "N/m"));
    a->Visit("mount_damping", &mount_damping, io::Range::Closed(0.0, 1e6, "N*s/m"));
    a->Visit("tissue_thickness", &tissue_thickness, io::Range::OpenClosed(0.0, 0.5, "m"));
    a->Visit("tissue_model", &tissue_model, kTissueModelNames);
    a->Visit("skin_modulus", &skin_modulus, io::Range::OpenClosed(0.0, 1e9, "Pa"));
    a->Visit("skin_relaxation", &skin_relaxation, io::Range::Closed(0.0, 0.95));
    a->Visit("skin_relaxation_time", &skin_relaxation_time, io::Range::Closed(1e-3, 1e3, "s"));
    a->Visit("skin_stiffness", &skin_stiffness, io::Range::OpenClosed(0.0, 1e9, "N/m"));
    a->Visit("skin_stiffening", &skin_stiffening, io::Range::Closed(0.0, 10.0));
    a->Visit("skin_damping", &skin_damping, io::Range::Closed(0.0, 1e6, "N*s/m"));
    a->Visit("friction", &friction, io::Range::Closed(0.0, 10.0));
    a->Visit("motion", &motion);
    a->Require(length > 2 * radius, "length", length, "is not longer than the capsule's diameter",
               "a length > 2 * radius = " + io::ShortNumberText(2 * radius) + " m");
    a->Require(tissue_thickness < radius, "tissue_thickness", tissue_thickness,
               "leaves no bone inside the capsule",
               "a thickness < radius = " + io::ShortNumberText(radius) + " m");
  }

  // The tissue's elastic law (soft_tissue.h) for an indenter of radius R [m] (the viscoelastic
  // model's Hertz coefficient depends on it; Kelvin-Voigt's linear law does not).
  TissueLaw tissue(double indenter_radius = 0.010) const {
    if (tissue_model == TissueModel::kKelvinVoigt)
      return {skin_stiffness, tissue_thickness, skin_stiffening, 1.0};
    return {16.0 / 9.0 * skin_modulus * std::sqrt(indenter_radius), tissue_thickness, skin_stiffening, 1.5};
  }
  ViscoelasticTissue viscoelastic(double indenter_radius = 0.010) const {
    return {tissue(indenter_radius), skin_relaxation, skin_relaxation_time};
  }
  // The body's contact material (its friction; Bullet's row is replaced by the tissue law per point).
  ContactMaterial skin() const {
    return {tissue_model == TissueModel::kKelvinVoigt ? skin_stiffness : 16.0 / 9.0 * skin_modulus * 0.1 * 0.1,
            tissue_model == TissueModel::kKelvinVoigt ? skin_damping : 0.0, friction};
  }
};

enum class ObstacleType { kBox, kForearm, kNone };

inline constexpr std::array<std::pair<ObstacleType, std::string_view>, 3> kObstacleTypeNames{{
    {ObstacleType::kBox, "box"},
    {ObstacleType::kForearm, "forearm"},
    {ObstacleType::kNone, "none"},
}};

// "box", "forearm", "none" (the scenario's obstacle.type).
constexpr std::string_view ObstacleTypeName(ObstacleType type) noexcept {
  return io::ChoiceName<ObstacleType>(kObstacleTypeNames, type);
}

// The one obstacle of a scenario: `type` selects which of the configured bodies is built.
struct ObstacleConfig {
  ObstacleType type = ObstacleType::kBox;
  BoxConfig box;
  ForearmConfig forearm;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("type", &type, kObstacleTypeNames);
    a->Visit("box", &box);
    a->Visit("forearm", &forearm);
  }
};

}  // namespace refshape::sim
