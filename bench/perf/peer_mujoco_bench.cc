// The peer benchmark: refshape's Bullet plant against MuJoCo (Debian's libmujoco-dev) on the same
// robot, the same box contact and the same joint PD replaying the same recorded reference, timed
// back to back in one process (method, figures and caveats: bench/README.md "Peer: MuJoCo").
//
//   bench_peer_mujoco [--reps N] [--only bullet|mujoco|both] [--case wood|pressing|both]
//                     [--mujoco-contact matched|default] [--save-mjcf FILE]
//   (defaults: 7 repetitions of both simulators on both cases, MuJoCo's box contact matched to
//   refshape's material; `default` leaves MuJoCo's own contact parameters; --save-mjcf writes
//   MuJoCo's compiled model as MJCF and, beside it, the URDF it was given)
//
// 1. Record: refshape runs scenarios/wood_contact.yaml in-process (the shipped robot, the rigid hand,
//    the wooden box, the reference shaper) and keeps its q_ref, one row per 1 ms tick.
// 2. Build both worlds from the shipped files:
//    - refshape: the Plant exactly as sim::Simulation builds it (the frozen hand lumped into link 7's
//      Bullet body, the three sensor links lumped into it too as contact links whose shapes keep
//      their own dome material and reading: 8 bodies; the wooden box with its material).
//    - MuJoCo: mj_loadXML of the shipped URDF with only the frozen hand joints rewritten as fixed
//      joints (at refshape's frozen poses), plus a world link holding the robot base and the box;
//      MuJoCo's URDF import (fusestatic) merges every fixed link into its parent, so the arm is
//      7 moving bodies. The box-sensor contact gets the same static stiffness and damping (below).
// 3. Replay: the project's embedded controller (joint PD + gravity compensation from the
//    controller's own KDL model, torques clamped to the URDF efforts) tracks the recorded q_ref and
//    its rate on each simulator from the same initial state. Only the step is timed (setting the
//    torques and one 1 ms step); the controller, the reading and the bookkeeping are not.
// Repetitions alternate the order (Bullet first, then MuJoCo first, ...), each on a fresh world.
#include <mujoco/mujoco.h>
#include <tinyxml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "refshape/io/input_error.h"
#include "refshape/sim/embedded_controller.h"
#include "refshape/sim/plant.h"
#include "refshape/sim/robot_description.h"
#include "refshape/sim/robot_model.h"
#include "refshape/sim/robot_profile.h"
#include "refshape/sim/scenario.h"
#include "refshape/sim/simulation.h"
#include "refshape/sim/urdf_loader.h"

namespace {

using namespace refshape::sim;
using Clock = std::chrono::steady_clock;

constexpr const char* kProgram = "bench_peer_mujoco";
// The MuJoCo contact's constant impedance d (solimp dmin = dmax): the fraction of the reference
// acceleration the soft constraint enforces. MuJoCo's default dmin.
constexpr double kMujocoImpedance = 0.9;

// A set-up failure of the benchmark (thrown so that the temporary URDF is removed on the way out).
struct BenchError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

[[noreturn]] void Fail(const std::string& message) { throw BenchError(message); }

[[noreturn]] void BadArgument(const std::string& message) {
  std::fprintf(stderr,
               "%s: %s; allowed: --reps N (1..100), --only bullet|mujoco|both, --case wood|pressing|both, "
               "--mujoco-contact matched|default, --save-mjcf FILE\n",
               kProgram, message.c_str());
  std::exit(2);
}

struct Options {
  int reps = 7;
  bool bullet = true, mujoco = true;   // --only
  bool wood = true, pressing = true;   // --case
  std::string save_mjcf;               // --save-mjcf FILE
  bool matched_contact = true;         // --mujoco-contact matched|default
};

Options ParseOptions(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc || (a != "--reps" && a != "--only" && a != "--case" && a != "--save-mjcf" && a != "--mujoco-contact"))
      BadArgument("argument '" + a + "' not understood");
    const std::string v = argv[++i];
    if (a == "--reps") {
      char* end = nullptr;
      const long n = std::strtol(v.c_str(), &end, 10);
      if (v.empty() || *end != '\0' || n < 1 || n > 100) BadArgument("--reps '" + v + "' is not an integer in 1..100");
      o.reps = static_cast<int>(n);
    } else if (a == "--mujoco-contact" && (v == "matched" || v == "default")) {
      o.matched_contact = v == "matched";
    } else if (a == "--save-mjcf") {
      o.save_mjcf = v;
    } else if (a == "--only" && (v == "bullet" || v == "mujoco" || v == "both")) {
      o.bullet = v != "mujoco";
      o.mujoco = v != "bullet";
    } else if (a == "--case" && (v == "wood" || v == "pressing" || v == "both")) {
      o.wood = v != "pressing";
      o.pressing = v != "wood";
    } else {
      BadArgument(a + " '" + v + "' is not one of the allowed values");
    }
  }
  return o;
}

std::string Num(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

std::string Xyz(const Eigen::Vector3d& v) { return Num(v.x()) + " " + Num(v.y()) + " " + Num(v.z()); }

// URDF rpy (R = Rz(yaw) Ry(pitch) Rx(roll)) of a rotation.
std::string Rpy(const Eigen::Matrix3d& R) {
  const Eigen::Vector3d ypr = R.eulerAngles(2, 1, 0);
  return Num(ypr[2]) + " " + Num(ypr[1]) + " " + Num(ypr[0]);
}

TiXmlElement* Origin(const Eigen::Isometry3d& X) {
  auto* e = new TiXmlElement("origin");
  e->SetAttribute("xyz", Xyz(X.translation()));
  e->SetAttribute("rpy", Rpy(X.linear()));
  return e;
}

// Everything both worlds are built from: the scenario, the frozen description, the controller.
struct World {
  Scenario scenario;
  RobotProfile profile;
  RobotDescription description;  // the hand frozen (FreezeJoints), as the plant gets it
  std::optional<RobotModel> model;  // the controller's own model (lumped, as sim::Simulation does)
  ControllerConfig controller;
  std::vector<int> sensor_links;
  int model_controlled_link = -1;
};

World LoadWorld(const std::filesystem::path& scenario_file) {
  World w;
  w.scenario = LoadScenario(scenario_file);
  if (w.scenario.obstacle.type != ObstacleType::kBox) Fail(scenario_file.string() + ": the peer benchmark needs a box obstacle");
  if (w.scenario.physics.bullet.substeps != 1) Fail(scenario_file.string() + ": the peer benchmark compares single 1-step ticks");
  w.profile = LoadRobotProfile(w.scenario.robot);
  w.description = LoadRobotDescription(w.profile.urdf);
  FreezeJoints(w.description, w.profile.frozen_joints);
  for (const SensorSpec& s : w.profile.sensors) w.sensor_links.push_back(w.description.LinkIndex(s.link));
  const RobotDescription lumped = LumpFixedLinks(w.description, {w.profile.controlled_link});
  w.model_controlled_link = lumped.LinkIndex(w.profile.controlled_link);
  RobotModelOptions mo;
  mo.X_WB = w.profile.X_WB;
  mo.gravity_W = Eigen::Vector3d(0, 0, -w.scenario.physics.gravity);
  mo.mismatch.mass_scale = w.scenario.controller.model_mass_scale;
  w.model.emplace(lumped, mo);
  const int n = w.model->num_dofs();
  w.controller.type = ControllerType::kPdGravity;  // the profile's PD gains below
  w.controller.kp = Eigen::Map<const Eigen::VectorXd>(w.profile.kp.data(), n) * w.scenario.controller.kp_scale;
  w.controller.kd = Eigen::Map<const Eigen::VectorXd>(w.profile.kd.data(), n) * w.scenario.controller.kd_scale;
  w.controller.q_home = Eigen::VectorXd(n);
  for (int i = 0; i < n; ++i)
    w.controller.q_home[i] = w.profile.home.at(w.profile.arm_joints[static_cast<std::size_t>(i)]);
  w.controller.dt = w.scenario.physics.dt;
  return w;
}

// The recorded reference: q_ref per tick, its rate (the IK's q_ref' is exactly its backward
// difference: q_ref(k) = q_ref(k-1) + dt q_ref'(k)), the start state and the recorded q.
struct Reference {
  int n = 0, ticks = 0;
  double dt = 1e-3;
  std::vector<double> q_ref, qd_ref, q;
  Eigen::VectorXd q0;
  double max_force = 0.0;  // of the recorded run, on the box [N]
};

// Runs the world's scenario with `overrides` (robot, box and physics must stay those of the world).
Reference Record(const World& w, std::vector<std::string> overrides) {
  overrides.push_back("record.pose_rate=0");
  std::vector<Override> parsed;
  for (const std::string& o : overrides) parsed.push_back(ParseOverride(o));
  Simulation sim(LoadScenario(w.scenario.file, parsed));
  const SimulationResult r = sim.Run();
  if (!r.ok()) Fail("the recording run failed: " + r.status);
  Reference ref;
  ref.n = static_cast<int>(r.record.joint_names.size());
  ref.ticks = static_cast<int>(r.record.ticks.size());
  ref.dt = r.record.dt;
  ref.q_ref = r.record.q_ref;
  ref.q = r.record.q;
  ref.q0 = Eigen::Map<const Eigen::VectorXd>(r.record.q.data(), ref.n);
  ref.qd_ref.resize(ref.q_ref.size());
  for (int k = 0; k < ref.ticks; ++k)
    for (int j = 0; j < ref.n; ++j) {
      const std::size_t at = static_cast<std::size_t>(k * ref.n + j);
      const double prev = k == 0 ? ref.q0[j] : ref.q_ref[at - static_cast<std::size_t>(ref.n)];
      ref.qd_ref[at] = (ref.q_ref[at] - prev) / ref.dt;
    }
  for (const auto& t : r.record.ticks) ref.max_force = std::max(ref.max_force, t.f_obstacle.norm());
  return ref;
}

// ---- refshape: the Bullet plant, built as sim::Simulation builds it --------------------------------

class BulletWorld {
 public:
  explicit BulletWorld(const World& w) : plant_(w.description, w.profile.X_WB, Physics(w)) {
    const SensorConfig& s = w.scenario.sensor;
    for (int link : w.sensor_links) plant_.SetLinkContactMaterial(link, {s.dome_stiffness, s.dome_damping, s.dome_friction});
    const BoxConfig& b = w.scenario.obstacle.box;
    box_ = plant_.AddStaticBox(PoseFromXyzRpy(b.center, b.rpy), b.size, {b.stiffness, b.damping, b.friction});
  }
  void Reset(const Eigen::VectorXd& q0) { plant_.SetState(q0, Eigen::VectorXd::Zero(q0.size())); }
  void Read(Eigen::VectorXd& q, Eigen::VectorXd& qd) const {
    q = plant_.q();
    qd = plant_.qd();
  }
  void Step(const Eigen::VectorXd& tau) {
    plant_.SetJointTorques(tau);
    plant_.Step();
  }
  // The box's contact of the last step: |force| [N], deepest penetration [m].
  void BoxContact(double* force, double* penetration) const {
    const ContactReading& c = plant_.ObstacleContact(box_);
    *force = c.F_W.norm();
    *penetration = c.in_contact ? c.penetration : 0.0;
  }
  int SolverIterations() const { return -1; }  // not exposed by the Plant
  int Bodies() const { return plant_.num_bodies(); }  // Bullet bodies, the fixed base included

 private:
  static PhysicsConfig Physics(const World& w) {
    const Scenario& s = w.scenario;
    PhysicsConfig p;
    p.dt = s.physics.dt;
    p.bullet.substeps = s.physics.bullet.substeps;
    p.bullet.solver_iterations = s.physics.bullet.solver_iterations;
    p.gravity = s.physics.gravity;
    // As sim::Simulation: the rigid hand and the sensor links lumped into the flange, the sensors'
    // shapes with their own material and reading (PhysicsConfig::contact_links).
    p.lump_rigid_links = s.hand.rigid == RigidParts::kLumped;
    for (const SensorSpec& spec : w.profile.sensors) p.contact_links.push_back(spec.link);
    return p;
  }
  Plant plant_;
  int box_ = -1;
};

// ---- MuJoCo: its own URDF import of the shipped robot ---------------------------------------------

// A temporary directory removed on destruction.
class TempDir {
 public:
  TempDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "refshape_peer_XXXXXX").string();
    if (!mkdtemp(pattern.data())) Fail("cannot create a temporary directory in " + pattern);
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// The shipped URDF as MuJoCo is to read it: every joint the description froze becomes a fixed joint
// at the frozen pose (X_PJ of the frozen description), mesh paths become absolute, a root link
// `peer_world` carries the robot base (at the profile's base pose) and the box (at the scenario's
// pose), and a <mujoco> section sets the compiler: fixed links fused (the rigid hand merged into the
// flange body), visuals discarded (the collision model is what is simulated), no path stripping.
std::string MujocoUrdf(const World& w) {
  TiXmlDocument doc(w.profile.urdf.string());
  if (!doc.LoadFile()) Fail("cannot read " + w.profile.urdf.string() + ": " + doc.ErrorDesc());
  TiXmlElement* robot = doc.RootElement();
  const std::filesystem::path dir = w.profile.urdf.parent_path();
  const std::string root_link = w.description.links.front().name;
  int rewritten = 0;
  for (TiXmlElement* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    const char* name = j->Attribute("name");
    const char* type = j->Attribute("type");
    const int index = name ? w.description.JointIndex(name) : -1;
    if (index < 0 || !type || std::string(type) == "fixed") continue;
    const Joint& frozen = w.description.joints[static_cast<std::size_t>(index)];
    if (frozen.type != JointType::kFixed) continue;  // an arm joint: unchanged
    j->SetAttribute("type", "fixed");
    for (const char* child : {"origin", "axis", "limit", "mimic", "dynamics", "safety_controller", "calibration"})
      while (TiXmlElement* e = j->FirstChildElement(child)) j->RemoveChild(e);
    j->LinkEndChild(Origin(frozen.X_PJ));
    ++rewritten;
  }
  if (rewritten != static_cast<int>(w.profile.frozen_joints.size()))
    Fail("rewrote " + std::to_string(rewritten) + " hand joints, the profile freezes " +
         std::to_string(w.profile.frozen_joints.size()));
  for (TiXmlElement* l = robot->FirstChildElement("link"); l; l = l->NextSiblingElement("link"))
    for (const char* part : {"visual", "collision"})
      for (TiXmlElement* p = l->FirstChildElement(part); p; p = p->NextSiblingElement(part))
        if (TiXmlElement* g = p->FirstChildElement("geometry"))
          if (TiXmlElement* m = g->FirstChildElement("mesh"))
            if (const char* f = m->Attribute("filename"))
              m->SetAttribute("filename", std::filesystem::weakly_canonical(dir / f).string());

  auto* mujoco = new TiXmlElement("mujoco");
  auto* compiler = new TiXmlElement("compiler");
  compiler->SetAttribute("fusestatic", "true");
  compiler->SetAttribute("discardvisual", "true");
  compiler->SetAttribute("strippath", "false");
  compiler->SetAttribute("angle", "radian");
  mujoco->LinkEndChild(compiler);
  robot->LinkEndChild(mujoco);

  auto* world = new TiXmlElement("link");
  world->SetAttribute("name", "peer_world");
  robot->LinkEndChild(world);
  auto* base = new TiXmlElement("joint");
  base->SetAttribute("name", "peer_base");
  base->SetAttribute("type", "fixed");
  auto* parent = new TiXmlElement("parent");
  parent->SetAttribute("link", "peer_world");
  auto* child = new TiXmlElement("child");
  child->SetAttribute("link", root_link);
  base->LinkEndChild(parent);
  base->LinkEndChild(child);
  base->LinkEndChild(Origin(w.profile.X_WB));
  robot->LinkEndChild(base);

  const BoxConfig& b = w.scenario.obstacle.box;
  auto* box = new TiXmlElement("link");
  box->SetAttribute("name", "peer_box");
  auto* collision = new TiXmlElement("collision");
  collision->LinkEndChild(Origin(Eigen::Isometry3d::Identity()));
  auto* geometry = new TiXmlElement("geometry");
  auto* shape = new TiXmlElement("box");
  shape->SetAttribute("size", Xyz(b.size));
  geometry->LinkEndChild(shape);
  collision->LinkEndChild(geometry);
  box->LinkEndChild(collision);
  robot->LinkEndChild(box);
  auto* box_joint = new TiXmlElement("joint");
  box_joint->SetAttribute("name", "peer_box_joint");
  box_joint->SetAttribute("type", "fixed");
  auto* box_parent = new TiXmlElement("parent");
  box_parent->SetAttribute("link", "peer_world");
  auto* box_child = new TiXmlElement("child");
  box_child->SetAttribute("link", "peer_box");
  box_joint->LinkEndChild(box_parent);
  box_joint->LinkEndChild(box_child);
  box_joint->LinkEndChild(Origin(PoseFromXyzRpy(b.center, b.rpy)));
  robot->LinkEndChild(box_joint);

  TiXmlPrinter printer;
  doc.Accept(&printer);
  return printer.CStr();
}

// MuJoCo 2.2's URDF import names no geoms, and fusing moves them into the parent body: the box is
// the world's box geom of the scenario's extents; the sensor domes are the spheres of the profile's
// radius, in URDF link order (the order the import appends them). Fails unless exactly so many.
int FindBoxGeom(const mjModel* m, const World& w) {
  const Eigen::Vector3d half = 0.5 * w.scenario.obstacle.box.size;
  int found = -1;
  for (int g = 0; g < m->ngeom; ++g)
    if (m->geom_type[g] == mjGEOM_BOX && m->geom_bodyid[g] == 0 &&
        (Eigen::Vector3d(m->geom_size[3 * g], m->geom_size[3 * g + 1], m->geom_size[3 * g + 2]) - half).norm() < 1e-12) {
      if (found >= 0) Fail("MuJoCo's model has two geoms that could be the box");
      found = g;
    }
  if (found < 0) Fail("MuJoCo's model has no box geom of the scenario's extents");
  return found;
}

std::vector<int> FindSensorGeoms(const mjModel* m, const World& w) {
  std::vector<int> spheres;
  const double radius = w.profile.sensors.front().radius;
  for (int g = 0; g < m->ngeom; ++g)
    if (m->geom_type[g] == mjGEOM_SPHERE && std::abs(m->geom_size[3 * g] - radius) < 1e-12) spheres.push_back(g);
  if (spheres.size() != w.profile.sensors.size())
    Fail("MuJoCo's model has " + std::to_string(spheres.size()) + " spheres of the sensor radius, not " +
         std::to_string(w.profile.sensors.size()));
  return spheres;
}

class MujocoWorld {
 public:
  MujocoWorld(mjModel* model, const World& w) : m_(model), d_(mj_makeData(model)) {
    for (const std::string& name : w.profile.arm_joints) {
      const int j = mj_name2id(m_, mjOBJ_JOINT, name.c_str());
      if (j < 0) Fail("MuJoCo's model has no joint " + name);
      qadr_.push_back(m_->jnt_qposadr[j]);
      vadr_.push_back(m_->jnt_dofadr[j]);
    }
    box_ = FindBoxGeom(m_, w);
  }
  ~MujocoWorld() { mj_deleteData(d_); }
  MujocoWorld(const MujocoWorld&) = delete;
  MujocoWorld& operator=(const MujocoWorld&) = delete;

  void Reset(const Eigen::VectorXd& q0) {
    mj_resetData(m_, d_);
    for (std::size_t j = 0; j < qadr_.size(); ++j) d_->qpos[qadr_[j]] = q0[static_cast<Eigen::Index>(j)];
    mj_forward(m_, d_);
  }
  void Read(Eigen::VectorXd& q, Eigen::VectorXd& qd) const {
    for (std::size_t j = 0; j < qadr_.size(); ++j) {
      q[static_cast<Eigen::Index>(j)] = d_->qpos[qadr_[j]];
      qd[static_cast<Eigen::Index>(j)] = d_->qvel[vadr_[j]];
    }
  }
  void Step(const Eigen::VectorXd& tau) {
    for (std::size_t j = 0; j < vadr_.size(); ++j) d_->qfrc_applied[vadr_[j]] = tau[static_cast<Eigen::Index>(j)];
    mj_step(m_, d_);
  }
  // The box's contacts of the last step (found at its start, the forces of its solve).
  void BoxContact(double* force, double* penetration) const {
    Eigen::Vector3d F = Eigen::Vector3d::Zero();
    double pen = 0.0;
    for (int i = 0; i < d_->ncon; ++i) {
      const mjContact& c = d_->contact[i];
      if (c.geom1 != box_ && c.geom2 != box_) continue;
      mjtNum f[6];
      mj_contactForce(m_, d_, i, f);
      // f is in the contact frame, whose rows (normal, tangent, tangent) are in c.frame.
      for (int k = 0; k < 3; ++k) F += f[k] * Eigen::Vector3d(c.frame[3 * k], c.frame[3 * k + 1], c.frame[3 * k + 2]);
      pen = std::max(pen, -c.dist);
    }
    *force = F.norm();
    *penetration = pen;
  }
  int SolverIterations() const { return d_->solver_iter; }  // of the last step
  const mjData* data() const { return d_; }

 private:
  const mjModel* m_;
  mjData* d_;
  std::vector<int> qadr_, vadr_;
  int box_ = -1;
};

// Loads the model and makes the box contact match refshape's in statics (see bench/README.md):
// refshape's box-dome pair is a spring-damper k_pair, c_pair per contact point (the materials in
// series, sim/include/refshape/sim/contact.h), friction mu_dome * mu_box. MuJoCo's soft contact at
// rest pushes with f = a_ref / R per constraint row, a_ref = K d depth + B v (direct solref: K =
// -solref[0] / d^2, B = -solref[1] / d), R = (1 - d) / d * A0, A0 the row's approximate inverse
// mass from body_invweight0. For the default pyramidal cone (2 (condim - 1) = 4 edge rows, each
// A0 = t (1 + mu^2) then R = 2 mu^2 R0) the normal force is 4 a_ref / R; for the elliptic cone it is
// a_ref / R0 with A0 = t. Solving for F = k_pair depth + c_pair v gives the solref below.
struct MujocoModel {
  mjModel* m = nullptr;
  std::string contact_note;
};

MujocoModel LoadMujoco(const World& w, const std::string& save_mjcf, bool matched_contact) {
  TempDir tmp;
  const std::filesystem::path urdf = tmp.path() / "peer.urdf";
  {
    std::ofstream out(urdf);
    out << MujocoUrdf(w);
    if (!out) Fail("cannot write " + urdf.string());
  }
  char error[1000] = "";
  mjModel* m = mj_loadXML(urdf.c_str(), nullptr, error, sizeof error);
  if (!m) Fail("MuJoCo cannot load the robot: " + std::string(error));
  if (error[0]) std::fprintf(stderr, "%s: MuJoCo: %s\n", kProgram, error);
  if (!save_mjcf.empty()) {
    // MuJoCo's compiled model as MJCF (the merged hand is visible there), and the URDF it read.
    if (!mj_saveLastXML(save_mjcf.c_str(), m, error, sizeof error)) Fail("cannot write " + save_mjcf + ": " + error);
    std::filesystem::copy_file(urdf, save_mjcf + ".urdf", std::filesystem::copy_options::overwrite_existing);
  }

  const Scenario& s = w.scenario;
  m->opt.timestep = s.physics.dt;
  m->opt.gravity[0] = m->opt.gravity[1] = 0.0;
  m->opt.gravity[2] = -s.physics.gravity;
  // The Bullet plant applies no URDF <dynamics> and no armature: neither does this model.
  for (int i = 0; i < m->nv; ++i) m->dof_damping[i] = m->dof_frictionloss[i] = m->dof_armature[i] = 0.0;
  const int box = FindBoxGeom(m, w);
  const int sensor = FindSensorGeoms(m, w).front();
  // No self-collision (as the Bullet plant): robot geoms collide only with the box.
  for (int g = 0; g < m->ngeom; ++g) {
    m->geom_contype[g] = g == box ? 0 : 1;
    m->geom_conaffinity[g] = g == box ? 1 : 0;
  }
  const BoxConfig& b = s.obstacle.box;
  const double k_dome = s.sensor.dome_stiffness, c_dome = s.sensor.dome_damping;
  const double k_pair = 1.0 / (1.0 / k_dome + 1.0 / b.stiffness);
  const double c_pair = c_dome * std::pow(b.stiffness / (k_dome + b.stiffness), 2) +
                        b.damping * std::pow(k_dome / (k_dome + b.stiffness), 2);
  const double mu = s.sensor.dome_friction * b.friction;
  m->geom_priority[box] = 1;  // the box's contact parameters govern its pairs
  m->geom_friction[3 * box + 0] = mu;
  std::ostringstream note;
  note << "contact: refshape k " << k_pair << " N/m, c " << c_pair << " N s/m, mu " << mu << "; MuJoCo "
       << (m->opt.cone == mjCONE_PYRAMIDAL ? "pyramidal" : "elliptic") << " cone, ";
  if (matched_contact) {
    const double t = m->body_invweight0[2 * m->geom_bodyid[sensor]] + m->body_invweight0[2 * m->geom_bodyid[box]];
    const double d = kMujocoImpedance;
    const double mu_reg = mu / std::sqrt(m->opt.impratio);  // the regularised cone's mu (impratio 1: mu)
    const double scale = m->opt.cone == mjCONE_PYRAMIDAL ? mu_reg * mu_reg * (1 + mu * mu) / 2.0 : 1.0;
    m->geom_solref[2 * box + 0] = -k_pair * (1 - d) * t * scale;
    m->geom_solref[2 * box + 1] = -c_pair * (1 - d) * t * scale;
    const mjtNum solimp[mjNIMP] = {d, d, 0.001, 0.5, 2.0};
    for (int i = 0; i < mjNIMP; ++i) m->geom_solimp[mjNIMP * box + i] = solimp[i];
    note << "matched: solref " << m->geom_solref[2 * box] << " " << m->geom_solref[2 * box + 1] << ", d " << d;
  } else {
    note << "its default solref " << m->geom_solref[2 * box] << " " << m->geom_solref[2 * box + 1] << ", solimp "
         << m->geom_solimp[mjNIMP * box] << " " << m->geom_solimp[mjNIMP * box + 1] << " "
         << m->geom_solimp[mjNIMP * box + 2];
  }
  note << "; solver " << (m->opt.solver == mjSOL_NEWTON ? "Newton" : m->opt.solver == mjSOL_CG ? "CG" : "PGS")
       << " <= " << m->opt.iterations << " iterations, tolerance " << m->opt.tolerance;
  return {m, note.str()};
}

// ---- the replay ------------------------------------------------------------------------------------

struct ReplayResult {
  double step_seconds = 0.0;  // inside Step only
  double max_force = 0.0, max_penetration = 0.0;
  int contact_ticks = 0;
  int first_contact = -1;  // tick of the first contact, -1 if none
  double end_force = 0.0, end_penetration = 0.0;  // at the last tick [N, m]
  double iterations_contact = 0.0, iterations_free = 0.0;  // mean solver iterations per step (MuJoCo)
  std::vector<double> q;  // per tick, before its step (the recorded q's layout)
};

template <class Sim>
ReplayResult Replay(Sim& sim, const Reference& ref, EmbeddedController& controller) {
  const int n = ref.n;
  ReplayResult r;
  r.q.assign(ref.q.size(), 0.0);
  Eigen::VectorXd q(n), qd(n);
  sim.Reset(ref.q0);
  for (int k = 0; k < ref.ticks; ++k) {
    sim.Read(q, qd);
    std::copy(q.data(), q.data() + n, r.q.begin() + k * n);
    const Eigen::Map<const Eigen::VectorXd> q_ref(ref.q_ref.data() + k * n, n), qd_ref(ref.qd_ref.data() + k * n, n);
    if (controller.Compute(q, qd, q_ref, qd_ref) != ControllerStatus::kOk) Fail("non-finite state in the replay");
    const Eigen::VectorXd& tau = controller.tau();
    const auto start = Clock::now();
    sim.Step(tau);
    r.step_seconds += std::chrono::duration<double>(Clock::now() - start).count();
    double force = 0.0, penetration = 0.0;
    sim.BoxContact(&force, &penetration);
    r.max_force = std::max(r.max_force, force);
    r.max_penetration = std::max(r.max_penetration, penetration);
    (force > 0.0 ? r.iterations_contact : r.iterations_free) += sim.SolverIterations();
    r.end_force = force;
    r.end_penetration = penetration;
    if (force > 0.0) {
      ++r.contact_ticks;
      if (r.first_contact < 0) r.first_contact = k;
    }
  }
  r.iterations_contact /= std::max(r.contact_ticks, 1);
  r.iterations_free /= std::max(ref.ticks - r.contact_ticks, 1);
  return r;
}

// ", at the end F N at d mm" when the replay ends in contact (the static force and depth).
std::string AtTheEnd(const ReplayResult& r) {
  if (r.end_force <= 0.0) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, ", at the end %.2f N at %.3f mm", r.end_force, 1e3 * r.end_penetration);
  return buf;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t h = v.size() / 2;
  return v.size() % 2 ? v[h] : 0.5 * (v[h - 1] + v[h]);
}

double Min(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }

std::string List(const std::vector<double>& v, const char* format) {
  std::string s;
  char buf[32];
  for (double x : v) {
    std::snprintf(buf, sizeof buf, format, x);
    if (!s.empty()) s += ' ';
    s += buf;
  }
  return s;
}

// Largest distance between the controlled point's paths of two q trajectories (the controller's
// forward kinematics for both) [m].
double PathDistance(const World& w, const std::vector<double>& qa, const std::vector<double>& qb, int n) {
  double worst = 0.0;
  for (std::size_t k = 0; k + static_cast<std::size_t>(n) <= qa.size(); k += static_cast<std::size_t>(n)) {
    const Eigen::Map<const Eigen::VectorXd> a(qa.data() + k, n), b(qb.data() + k, n);
    worst = std::max(worst, (w.model->PointPosition(a, w.model_controlled_link, w.profile.controlled_offset) -
                             w.model->PointPosition(b, w.model_controlled_link, w.profile.controlled_offset))
                                .norm());
  }
  return worst;
}


// One case: `reps` paired repetitions; prints the figures with `prefix` and returns the paired
// ratios (empty unless both simulators ran).
std::vector<double> RunCase(const std::string& prefix, const World& world, const Reference& ref,
                            const MujocoModel* mj, const Options& options) {
  EmbeddedController controller(*world.model, world.controller);
  std::vector<double> us_bullet, us_mujoco, ratios;
  std::optional<ReplayResult> last_bullet, last_mujoco;
  const double simulated_ms = 1e3 * ref.dt * ref.ticks;
  for (int rep = 0; rep < options.reps; ++rep) {
    for (int turn = 0; turn < 2; ++turn) {
      const bool bullet_turn = (turn == 0) == (rep % 2 == 0);
      if (bullet_turn && options.bullet) {
        BulletWorld b(world);
        last_bullet = Replay(b, ref, controller);
        us_bullet.push_back(1e6 * last_bullet->step_seconds / simulated_ms);
      } else if (!bullet_turn && mj) {
        MujocoWorld m(mj->m, world);
        last_mujoco = Replay(m, ref, controller);
        us_mujoco.push_back(1e6 * last_mujoco->step_seconds / simulated_ms);
      }
    }
    if (options.bullet && mj) ratios.push_back(us_bullet.back() / us_mujoco.back());
  }
  const char* p = prefix.c_str();
  if (last_bullet) {
    double dq = 0.0;
    for (std::size_t i = 0; i < ref.q.size(); ++i) dq = std::max(dq, std::abs(last_bullet->q[i] - ref.q[i]));
    std::printf("%scontact, refshape: max box force %.2f N (the recorded run: %.2f N), deepest %.3f mm, %d ms in "
                "contact%s; the replay reproduces the recorded q to %.2g rad\n",
                p, last_bullet->max_force, ref.max_force, 1e3 * last_bullet->max_penetration,
                last_bullet->contact_ticks, AtTheEnd(*last_bullet).c_str(), dq);
  }
  if (last_mujoco) {
    std::printf("%scontact, mujoco:   max box force %.2f N, deepest %.3f mm, %d ms in contact%s; solver iterations "
                "per step %.1f in contact, %.1f free", p, last_mujoco->max_force, 1e3 * last_mujoco->max_penetration,
                last_mujoco->contact_ticks, AtTheEnd(*last_mujoco).c_str(), last_mujoco->iterations_contact,
                last_mujoco->iterations_free);
    if (last_bullet) {
      const int first = std::min(last_bullet->first_contact, last_mujoco->first_contact);
      const std::size_t free_rows = static_cast<std::size_t>(std::max(first, 0) * ref.n);
      const std::vector<double> qa(last_mujoco->q.begin(), last_mujoco->q.begin() + static_cast<long>(free_rows));
      const std::vector<double> qb(last_bullet->q.begin(), last_bullet->q.begin() + static_cast<long>(free_rows));
      std::printf("; the controlled point within %.3f mm of refshape's path before the contact, %.3f mm over the run",
                  1e3 * PathDistance(world, qa, qb, ref.n), 1e3 * PathDistance(world, last_mujoco->q, last_bullet->q, ref.n));
    }
    std::printf("\n");
  }
  if (!us_bullet.empty())
    std::printf("%srefshape (Bullet): %.2f us per simulated ms (median; min %.2f; each: %s)\n", p, Median(us_bullet),
                Min(us_bullet), List(us_bullet, "%.2f").c_str());
  if (!us_mujoco.empty())
    std::printf("%smujoco: %.2f us per simulated ms (median; min %.2f; each: %s)\n", p, Median(us_mujoco),
                Min(us_mujoco), List(us_mujoco, "%.2f").c_str());
  if (!ratios.empty())
    std::printf("%spaired ratios refshape/mujoco (one per repetition): %s; median %.2f, ratio of the minima %.2f\n", p,
                List(ratios, "%.2f").c_str(), Median(ratios), Min(us_bullet) / Min(us_mujoco));
  return ratios;
}

int Main(const Options& options) {
  const std::filesystem::path scenario_file =
      std::filesystem::path(REFSHAPE_SOURCE_DIR) / "scenarios" / "wood_contact.yaml";
  const World world = LoadWorld(scenario_file);
  const int n = world.model->num_dofs();

  std::optional<MujocoModel> mj;
  if (options.mujoco) mj = LoadMujoco(world, options.save_mjcf, options.matched_contact);

  std::printf("peer benchmark on %s: the embedded PD (+ the controller model's gravity) replays a recorded "
              "q_ref on both simulators, 1 ms steps, %d repetitions paired in one process (alternating order)\n",
              scenario_file.filename().c_str(), options.reps);
  std::printf("models: refshape (Bullet %s, double): %d links (%d on fixed joints) simulated as %d Bullet bodies "
              "(base included), %d dofs", REFSHAPE_BULLET_VERSION,
              static_cast<int>(world.description.links.size()),
              static_cast<int>(world.description.links.size()) - 1 - n, BulletWorld(world).Bodies(), n);
  if (mj)
    std::printf("; mujoco %s: %d bodies (world included), %d dofs, %d geoms", mj_versionString(), mj->m->nbody,
                mj->m->nv, mj->m->ngeom);
  std::printf("\n");

  if (mj) {
    if (mj->m->nv != n) Fail("MuJoCo's model has " + std::to_string(mj->m->nv) + " dofs, not " + std::to_string(n));
    // Same robot: gravity torques and the controlled point at the home posture, MuJoCo vs the
    // controller's model (KDL on refshape's description).
    MujocoWorld probe(mj->m, world);
    const Eigen::VectorXd& q0 = world.controller.q_home;
    probe.Reset(q0);
    const mjData* d = probe.data();
    Eigen::VectorXd g_mj(n);
    for (int j = 0; j < n; ++j)
      g_mj[j] = d->qfrc_bias[mj->m->jnt_dofadr[mj_name2id(mj->m, mjOBJ_JOINT,
                                                         world.profile.arm_joints[static_cast<std::size_t>(j)].c_str())]];
    const Eigen::VectorXd g_model = world.model->Gravity(q0);
    const int sensor = FindSensorGeoms(mj->m, world).front();  // the controlled point is the first sensor's centre
    const Eigen::Vector3d p_mj(d->geom_xpos[3 * sensor], d->geom_xpos[3 * sensor + 1], d->geom_xpos[3 * sensor + 2]);
    const Eigen::Vector3d p_model =
        world.model->PointPosition(q0, world.model_controlled_link, world.profile.controlled_offset);
    std::printf("same robot at the home posture: max |G_mujoco - G_refshape| = %.2g N m (|G| up to %.1f N m), "
                "controlled point %.2g m apart\n",
                (g_mj - g_model).cwiseAbs().maxCoeff(), g_model.cwiseAbs().maxCoeff(), (p_mj - p_model).norm());
    std::printf("%s\n", mj->contact_note.c_str());
  }

  if (options.pressing) {
    // bench_tick's case: the fingertip starts 1 mm from the wood, presses 2 mm into it within 0.3 s and
    // stays pressed for the rest of the 3 s (the shaper never triggers): contact throughout.
    const Reference ref = Record(world, {"trajectory.start=[-0.852,-0.002,0.501]", "trajectory.end=[-0.852,-0.005,0.501]",
                                         "trajectory.duration=0.3", "trajectory.hold=0", "strategy.shaper.fth=1000",
                                         "duration=3"});
    std::printf("pressing (the fingertip held pressed into the wood, %d steps):\n", ref.ticks);
    RunCase("pressing: ", world, ref, mj ? &*mj : nullptr, options);
  }
  if (options.wood) {
    const Reference ref = Record(world, {});
    std::printf("wood run (the scenario as shipped: approach, contact, the shaper's reaction; %d steps):\n", ref.ticks);
    const std::vector<double> ratios = RunCase("", world, ref, mj ? &*mj : nullptr, options);
    if (!ratios.empty()) std::printf("ratio refshape/mujoco: %.2f\n", Median(ratios));
  }
  if (mj) mj_deleteModel(mj->m);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const Options options = ParseOptions(argc, argv);
  try {
    return Main(options);
  } catch (const refshape::io::InputError& e) {  // a shipped file is broken
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", kProgram, e.what());
    return 1;
  }
}
