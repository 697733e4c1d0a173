#include "refshape/sim/mujoco_plant.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "refshape/io/config_archive.h"
#include "refshape/sim/obstacle_motion.h"
#include "refshape/sim/plant_factory.h"
#include "refshape/sim/robot_profile.h"
#include "refshape/sim/soft_tissue.h"

namespace refshape::sim {
namespace {

std::string MjNum(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string MjVec(const Eigen::Vector3d& v) { return MjNum(v.x()) + " " + MjNum(v.y()) + " " + MjNum(v.z()); }

// MuJoCo's quaternion order: w x y z.
std::string MjQuat(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  return MjNum(q.w()) + " " + MjNum(q.x()) + " " + MjNum(q.y()) + " " + MjNum(q.z());
}

std::string MjPose(const Eigen::Isometry3d& X) {
  return "pos=\"" + MjVec(X.translation()) + "\" quat=\"" + MjQuat(X.rotation()) + "\"";
}

// Stiffness in series and damping of two layers in series (contact.h), inf = rigid.
double MjSeriesStiffness(double ka, double kb) {
  if (!std::isfinite(ka)) return kb;
  if (!std::isfinite(kb)) return ka;
  return 1.0 / (1.0 / ka + 1.0 / kb);
}
double MjSeriesDamping(double ka, double ca, double kb, double cb) {
  if (!std::isfinite(ka) && !std::isfinite(kb)) return ca + cb;
  if (!std::isfinite(ka)) return cb;
  if (!std::isfinite(kb)) return ca;
  const double wa = kb / (ka + kb), wb = ka / (ka + kb);
  return ca * wa * wa + cb * wb * wb;
}

// Whether a pair's SI spring-damper (k, c) is too stiff to be MuJoCo's explicit soft row at the
// substep h: a rigid side (k infinite), or (h^2 k + 2 h c) A0 > 1 with A0 the row's diagonal
// approximation (the inverse mass it moves; semi-implicit Euler itself diverges past 4, and A0 can
// be a few times below the true A = J M^-1 J^T). Such a contact's own dynamics are faster than the
// step resolves: it is rigid at that step, as Bullet's implicit row makes it.
bool MjStiffForTheStep(double k, double c, double A0, double h) {
  if (!std::isfinite(k) || !std::isfinite(c)) return true;
  return (h * h * k + 2.0 * h * c) * A0 > 1.0;
}
// The impedance of a <mimic> gear (a joint equality): MuJoCo's stiffest (mjMAXIMP). At rest a soft
// constraint of time constant tc yields r = (1 - d) A0 tc^2 f: with MuJoCo's default (d = 0.9,
// tc = 20 ms) a finger gear (A0 ~ 2e6 1/(kg m^2)) was a 0.03 N m/rad spring, 300 times softer than the
// finger servo driving it; at d = 0.9999 and tc = 2 h it is ~2e4 N m/rad (Bullet's gear: rigid).
constexpr double kMjGearImpedance = 0.9999;
// The impedance of such a near-rigid pair: R = (1 - d)/d A0 is 1 % of A0.
constexpr double kMjRigidImpedance = 0.99;

Eigen::Vector3d MjToVec(const mjtNum* p) { return {p[0], p[1], p[2]}; }

Eigen::Matrix3d MjToRot(const mjtNum* xmat) {
  Eigen::Matrix3d R;
  R << xmat[0], xmat[1], xmat[2], xmat[3], xmat[4], xmat[5], xmat[6], xmat[7], xmat[8];
  return R;
}

// MuJoCo's default handlers append to MUJOCO_LOG.TXT in the working folder (the user's) and, for an
// error, exit the process. Ours: a warning is one line on stderr; an error is one line on stderr and
// then a std::runtime_error (MuJoCo requires the handler not to return). Installed once, by the
// first MujocoPlant, for the process.
void MjWarningToStderr(const char* msg) { std::fprintf(stderr, "refshape: MuJoCo warning: %s\n", msg); }
[[noreturn]] void MjErrorToException(const char* msg) {
  std::fprintf(stderr, "refshape: MuJoCo error: %s\n", msg);
  throw std::runtime_error(std::string("MuJoCo error: ") + msg);
}
void InstallMjHandlers() {
  static const bool installed = [] {
    mju_user_warning = MjWarningToStderr;
    mju_user_error = MjErrorToException;
    return true;
  }();
  (void)installed;
}

// mjData's size. MuJoCo 2.2 allocates and clears it at mj_makeData and mj_resetData, a dense efc_AR of
// njmax^2 included: the fixed njmax 2000 and nstack 2e6 of before were 64 MB, cleared three times per
// plant, 80 % of a plant's set-up. Contacts: at most MuJoCo 2.2's primitive colliders' count per robot
// geom and obstacle (box on box 8; box or capsule on capsule 2; sphere 1; a cylinder, a general
// convex pair in 2.2, 1: counted 4), plus a margin; rows: 3 per contact (condim 3), 2 per limited
// joint, 1 per mimic gear. A step that needs more is a failure, never a dropped contact (StateFinite:
// MuJoCo's CONTACTFULL / CNSTRFULL warnings). The stack: 10 njmax (nv + 10) mjtNum, nv the dofs
// (measured use on the shipped runs: 651).
int MjContactsOfPair(Geometry::Type robot, ObstacleType obstacle) {
  const bool capsule = obstacle == ObstacleType::kForearm;
  switch (robot) {
    case Geometry::Type::kBox: return capsule ? 2 : 8;
    case Geometry::Type::kSphere: return 1;
    default: return 4;
  }
}
int MjContactBound(const RobotDescription& r, const std::vector<ObstacleType>& obstacles) {
  int n = 16;
  for (const Link& l : r.links)
    for (const Geometry& g : l.collisions)
      for (ObstacleType o : obstacles) n += MjContactsOfPair(g.type, o);
  return n;
}
int MjRowBound(const RobotDescription& r, const std::vector<ObstacleType>& obstacles, std::size_t mimics) {
  return 3 * MjContactBound(r, obstacles) + 2 * static_cast<int>(r.joints.size()) + static_cast<int>(mimics) + 16;
}
int MjStackBound(const RobotDescription& r, const std::vector<ObstacleType>& obstacles, std::size_t mimics) {
  const int nv = static_cast<int>(r.MovableJoints().size() + 3 * obstacles.size());
  return 10 * MjRowBound(r, obstacles, mimics) * (nv + 10);
}

// What one reading slot accumulates over a Step.
struct MjAccumulator {
  Eigen::Vector3d impulse = Eigen::Vector3d::Zero();
  Eigen::Vector3d weighted_point = Eigen::Vector3d::Zero();
  Eigen::Vector3d weighted_normal = Eigen::Vector3d::Zero();
  double weight = 0.0;
  double penetration = 0.0, tissue_depth = 0.0, dome_compression = 0.0;
  int points = 0;
};

}  // namespace

struct MujocoPlant::Impl {
  World world;
  PhysicsConfig physics;
  std::vector<ContactMaterial> materials;  // per description link

  struct Obstacle {
    ObstacleType type = ObstacleType::kBox;
    BoxConfig box;
    ForearmConfig forearm;
    ObstacleMotion motion;
    int body = -1;                 // MuJoCo body (forearm) or -1 (the box is a world geom)
    int geom = -1;
    int dof = -1;                  // forearm: first of its three slide dofs
    int qpos = -1;
    Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();  // box pose / forearm rest pose
    std::vector<ViscoelasticTissue::State> tissue;  // per robot geom (forearm)
    ContactReading reading;
    MjAccumulator acc;
  };
  std::vector<Obstacle> obstacles;

  // q: the description's movable joints, without the servos and their mimic followers.
  std::vector<int> dof_joints;        // description joint per q entry
  struct Servo { int joint; double target, stiffness, damping, effort; int dof = -1, qpos = -1; };
  std::vector<Servo> servos;
  struct Mimic { int follower, leader; double multiplier, offset; };
  std::vector<Mimic> mimics;

  std::string xml;
  bool dirty = true;  // the world changed since the model was compiled
  mjModel* m = nullptr;
  mjData* d = nullptr;
  std::vector<std::pair<int, int>> pair_keys;  // (description link, obstacle) per MuJoCo pair
  std::vector<char> pair_rigid;       // per MuJoCo pair: MuJoCo's near-rigid constraint (SetPairParameters)
  std::vector<int> link_body;         // MuJoCo body per description link
  std::vector<int> dof_adr, qpos_adr; // per q entry
  std::vector<int> geom_link;         // description link per MuJoCo geom, -1 for none
  std::vector<int> geom_obstacle;     // obstacle per MuJoCo geom, -1 for none
  std::vector<int> link_slot;         // reading slot per description link
  std::vector<ContactReading> readings;  // per slot
  std::vector<MjAccumulator> acc;
  Eigen::VectorXd q, qd, tau;
  double time = 0.0;
  MujocoPlant::SolverStats solver;

  ~Impl() {
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }

  void Classify() {
    const RobotDescription& r = world.robot;
    std::vector<int> servo_joint(r.joints.size(), 0);
    for (const JointServo& s : world.joint_servos) {
      const int j = r.JointIndex(s.joint);
      if (j < 0 || r.joints[static_cast<std::size_t>(j)].type == JointType::kFixed)
        throw std::invalid_argument("MujocoPlant: joint_servos '" + s.joint + "' is not a movable joint of " +
                                    r.source);
      const Joint& jt = r.joints[static_cast<std::size_t>(j)];
      servos.push_back({j, s.target, s.stiffness, s.damping, jt.effort_limit > 0 ? jt.effort_limit
                                                                                  : std::numeric_limits<double>::infinity()});
      servo_joint[static_cast<std::size_t>(j)] = 1;
    }
    for (int j : r.MovableJoints()) {
      const Joint& jt = r.joints[static_cast<std::size_t>(j)];
      if (!jt.mimic_joint.empty()) {
        const int leader = r.JointIndex(jt.mimic_joint);
        if (leader < 0 || !r.joints[static_cast<std::size_t>(leader)].mimic_joint.empty())
          throw std::invalid_argument("MujocoPlant: joint '" + jt.name + "' mimics '" + jt.mimic_joint +
                                      "', which is not an independent movable joint (a chained mimic)");
        mimics.push_back({j, leader, jt.mimic_multiplier, jt.mimic_offset});
        if (servo_joint[static_cast<std::size_t>(leader)]) continue;
      }
      if (servo_joint[static_cast<std::size_t>(j)]) continue;
      dof_joints.push_back(j);
    }
    q = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(dof_joints.size()));
    qd = q;
    tau = q;
  }

  // The MJCF text of the whole world (robot, obstacles, pairs).
  std::string ModelXml(std::vector<std::pair<int, int>>* pairs) const {
    const RobotDescription& r = world.robot;
    const double h = physics.dt / physics.mujoco.substeps;
    std::vector<ObstacleType> types;
    for (const Obstacle& o : obstacles) types.push_back(o.type);
    std::ostringstream x;
    x << "<mujoco model=\"refshape\">\n"
      << "  <compiler angle=\"radian\" inertiafromgeom=\"false\" boundmass=\"0\" boundinertia=\"0\"/>\n"
      << "  <size njmax=\"" << MjRowBound(r, types, mimics.size()) << "\" nconmax=\"" << MjContactBound(r, types)
      << "\" nstack=\"" << MjStackBound(r, types, mimics.size()) << "\"/>\n"
      << "  <option timestep=\"" << MjNum(h) << "\" gravity=\"0 0 " << MjNum(-physics.gravity)
      << "\" integrator=\"Euler\" cone=\"elliptic\" impratio=\"" << MjNum(physics.mujoco.impratio)
      << "\" solver=\"Newton\" iterations=\"" << physics.mujoco.solver_iterations
      << "\" tolerance=\"1e-10\"/>\n"
      << "  <worldbody>\n";
    std::vector<std::vector<int>> children(r.links.size());
    for (const Joint& j : r.joints) children[static_cast<std::size_t>(j.parent_link)].push_back(j.child_link);
    std::vector<std::string> geoms;  // robot geom names, in order
    std::vector<int> geom_links;
    const auto write_link = [&](auto&& self, int l, int depth) -> void {
      const Link& link = r.links[static_cast<std::size_t>(l)];
      const std::string pad(static_cast<std::size_t>(2 * depth + 4), ' ');
      Eigen::Isometry3d X = l == 0 ? world.X_WB : r.joints[static_cast<std::size_t>(link.parent_joint)].X_PJ;
      x << pad << "<body name=\"" << link.name << "\" " << MjPose(X) << ">\n";
      if (l > 0) {
        const Joint& j = r.joints[static_cast<std::size_t>(link.parent_joint)];
        if (j.type != JointType::kFixed) {
          x << pad << "  <joint name=\"" << j.name << "\" type=\""
            << (j.type == JointType::kPrismatic ? "slide" : "hinge") << "\" axis=\"" << MjVec(j.axis) << "\"";
          if (j.type != JointType::kContinuous && std::isfinite(j.lower) && std::isfinite(j.upper))
            x << " limited=\"true\" range=\"" << MjNum(j.lower) << " " << MjNum(j.upper)
              << "\" solreflimit=\"" << MjNum(2 * h) << " 1\"";
          x << "/>\n";
        }
      }
      if (link.inertial.mass > 0) {
        // fullinertia is in the body (link) frame at the COM: R I R^T.
        const Eigen::Matrix3d R = link.inertial.origin.rotation();
        const Eigen::Matrix3d I = R * link.inertial.inertia * R.transpose();
        x << pad << "  <inertial pos=\"" << MjVec(link.inertial.origin.translation()) << "\" mass=\"" << MjNum(link.inertial.mass)
          << "\" fullinertia=\"" << MjNum(I(0, 0)) << " " << MjNum(I(1, 1)) << " " << MjNum(I(2, 2)) << " "
          << MjNum(I(0, 1)) << " " << MjNum(I(0, 2)) << " " << MjNum(I(1, 2)) << "\"/>\n";
      }
      for (std::size_t g = 0; g < link.collisions.size(); ++g) {
        const Geometry& geo = link.collisions[g];
        const std::string name = "collision:" + link.name + ":" + std::to_string(g);
        x << pad << "  <geom name=\"" << name << "\" " << MjPose(geo.origin) << " contype=\"0\" conaffinity=\"0\"";
        switch (geo.type) {
          case Geometry::Type::kBox: x << " type=\"box\" size=\"" << MjVec(geo.size / 2) << "\""; break;
          case Geometry::Type::kSphere: x << " type=\"sphere\" size=\"" << MjNum(geo.radius) << "\""; break;
          case Geometry::Type::kCylinder:
            x << " type=\"cylinder\" size=\"" << MjNum(geo.radius) << " " << MjNum(geo.length / 2) << "\"";
            break;
          case Geometry::Type::kMesh:
            throw UnsupportedByEngine("the MuJoCo plant does not build link '" + link.name + "' of " + r.source +
                                        ": a mesh collision (box, sphere and cylinder only)");
        }
        x << " mass=\"0\"/>\n";
        geoms.push_back(name);
        geom_links.push_back(l);
      }
      for (int c : children[static_cast<std::size_t>(l)]) self(self, c, depth + 1);
      x << pad << "</body>\n";
    };
    write_link(write_link, 0, 0);
    for (std::size_t o = 0; o < obstacles.size(); ++o) {
      const Obstacle& ob = obstacles[o];
      const std::string name = "obstacle:" + std::to_string(o);
      if (ob.type == ObstacleType::kBox) {
        x << "    <geom name=\"" << name << "\" " << MjPose(ob.X_WO) << " type=\"box\" size=\""
          << MjVec(ob.box.size / 2) << "\" contype=\"0\" conaffinity=\"0\"/>\n";
      } else {
        const ForearmConfig& f = ob.forearm;
        const Eigen::Matrix3d R = ob.X_WO.rotation();
        const double r2 = f.radius * f.radius, L = f.length - 2 * f.radius;
        // A solid cylinder's inertia (the body's rotation is not simulated: its orientation is held).
        const double Ia = 0.5 * f.mass * r2, It = f.mass * (3 * r2 + L * L) / 12.0;
        x << "    <body name=\"" << name << "\" " << MjPose(ob.X_WO) << ">\n";
        const char* axes[3] = {"x", "y", "z"};
        for (int a = 0; a < 3; ++a)  // world axes in the body frame
          x << "      <joint name=\"" << name << ":" << axes[a] << "\" type=\"slide\" axis=\""
            << MjVec(R.transpose().col(a)) << "\"/>\n";
        x << "      <inertial pos=\"0 0 0\" mass=\"" << MjNum(f.mass) << "\" diaginertia=\"" << MjNum(It) << " "
          << MjNum(It) << " " << MjNum(Ia) << "\"/>\n"
          << "      <geom name=\"" << name << "\" type=\"capsule\" size=\"" << MjNum(f.radius) << " "
          << MjNum(L / 2) << "\" contype=\"0\" conaffinity=\"0\" mass=\"0\"/>\n"
          << "    </body>\n";
      }
    }
    x << "  </worldbody>\n";
    if (!mimics.empty()) {
      x << "  <equality>\n";
      for (const Mimic& c : mimics)
        x << "    <joint joint1=\"" << r.joints[static_cast<std::size_t>(c.follower)].name << "\" joint2=\""
          << r.joints[static_cast<std::size_t>(c.leader)].name << "\" polycoef=\"" << MjNum(c.offset) << " "
          << MjNum(c.multiplier) << " 0 0 0\" solref=\"" << MjNum(2 * h) << " 1\" solimp=\"" << MjNum(kMjGearImpedance)
          << " " << MjNum(kMjGearImpedance) << " 0.001 0.5 2\"/>\n";
      x << "  </equality>\n";
    }
    if (!obstacles.empty() && !geoms.empty()) {
      x << "  <contact>\n";
      for (std::size_t g = 0; g < geoms.size(); ++g)
        for (std::size_t o = 0; o < obstacles.size(); ++o) {
          x << "    <pair geom1=\"" << geoms[g] << "\" geom2=\"obstacle:" << o << "\" condim=\"3\"/>\n";
          pairs->push_back({geom_links[g], static_cast<int>(o)});
        }
      x << "  </contact>\n";
    }
    x << "</mujoco>\n";
    return x.str();
  }

  // The pair's contact parameters (the header's mapping), written into the compiled model. A pair the
  // step cannot integrate as an explicit spring-damper (StiffForTheStep: a rigid side, or a stiffness
  // whose period h does not resolve) is MuJoCo's own near-rigid constraint instead.
  void SetPairParameters(const std::vector<std::pair<int, int>>& pairs) {
    const double dimp = physics.mujoco.impedance;
    const double h = physics.dt / physics.mujoco.substeps;
    pair_keys = pairs;
    pair_rigid.assign(pairs.size(), 0);
    for (int p = 0; p < m->npair; ++p) {
      const int link = pairs[static_cast<std::size_t>(p)].first;
      const Obstacle& ob = obstacles[static_cast<std::size_t>(pairs[static_cast<std::size_t>(p)].second)];
      const ContactMaterial& a = materials[static_cast<std::size_t>(link)];
      const ContactMaterial b = ob.type == ObstacleType::kBox
                                    ? ContactMaterial{ob.box.stiffness, ob.box.damping, ob.box.friction}
                                    : ob.forearm.skin();
      const double k = MjSeriesStiffness(a.stiffness, b.stiffness);
      const double c = MjSeriesDamping(a.stiffness, a.damping, b.stiffness, b.damping);
      const double mu = a.friction * b.friction;
      const int b1 = m->geom_bodyid[m->pair_geom1[p]], b2 = m->geom_bodyid[m->pair_geom2[p]];
      const double A0 = m->body_invweight0[2 * b1] + m->body_invweight0[2 * b2];
      mjtNum* imp = m->pair_solimp + mjNIMP * p;
      // The forearm's normal row is the tissue law's (ApplyTissue: a_ref = F R needs the small-d R).
      if (ob.type == ObstacleType::kBox && MjStiffForTheStep(k, c, A0, h)) {
        pair_rigid[static_cast<std::size_t>(p)] = 1;
        m->pair_solref[mjNREF * p + 0] = 2 * h;  // MuJoCo's shortest safe time constant, critically damped
        m->pair_solref[mjNREF * p + 1] = 1.0;
        imp[0] = imp[1] = kMjRigidImpedance;
      } else {
        m->pair_solref[mjNREF * p + 0] = -k * (1 - dimp) * A0;
        m->pair_solref[mjNREF * p + 1] = -c * (1 - dimp) * A0;
        imp[0] = dimp;
        imp[1] = dimp;
      }
      imp[2] = 0.001;
      imp[3] = 0.5;
      imp[4] = 2.0;
      mjtNum* fr = m->pair_friction + 5 * p;
      fr[0] = fr[1] = mu;
      fr[2] = fr[3] = fr[4] = 0.0;
      m->pair_margin[p] = 0.0;
      m->pair_gap[p] = 0.0;
    }
  }

  void Compile() {
    if (d) mj_deleteData(d), d = nullptr;
    if (m) mj_deleteModel(m), m = nullptr;
    std::vector<std::pair<int, int>> pairs;
    xml = ModelXml(&pairs);
    auto vfs = std::make_unique<mjVFS>();
    mj_defaultVFS(vfs.get());
    const char* file = "refshape_world.xml";
    if (mj_makeEmptyFileVFS(vfs.get(), file, static_cast<int>(xml.size())) != 0)
      throw std::invalid_argument("MujocoPlant: cannot make the in-memory model file");
    std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), file)], xml.data(), xml.size());
    char error[1000] = "";
    m = mj_loadXML(file, vfs.get(), error, sizeof error);
    mj_deleteVFS(vfs.get());
    if (!m) throw std::invalid_argument(std::string("MujocoPlant: MuJoCo refused the generated model: ") + error);
    d = mj_makeData(m);
    SetPairParameters(pairs);
    const RobotDescription& r = world.robot;
    link_body.assign(r.links.size(), -1);
    for (std::size_t l = 0; l < r.links.size(); ++l) {
      link_body[l] = mj_name2id(m, mjOBJ_BODY, r.links[l].name.c_str());
      if (link_body[l] < 0) throw std::invalid_argument("MujocoPlant: no body for link '" + r.links[l].name + "'");
    }
    const auto joint_adr = [&](int j, int* dof, int* qp) {
      const int id = mj_name2id(m, mjOBJ_JOINT, r.joints[static_cast<std::size_t>(j)].name.c_str());
      *dof = m->jnt_dofadr[id];
      *qp = m->jnt_qposadr[id];
    };
    dof_adr.resize(dof_joints.size());
    qpos_adr.resize(dof_joints.size());
    for (std::size_t k = 0; k < dof_joints.size(); ++k) joint_adr(dof_joints[k], &dof_adr[k], &qpos_adr[k]);
    for (Servo& s : servos) joint_adr(s.joint, &s.dof, &s.qpos);
    geom_link.assign(static_cast<std::size_t>(m->ngeom), -1);
    geom_obstacle.assign(static_cast<std::size_t>(m->ngeom), -1);
    for (std::size_t l = 0; l < r.links.size(); ++l)
      for (std::size_t g = 0; g < r.links[l].collisions.size(); ++g) {
        const std::string name = "collision:" + r.links[l].name + ":" + std::to_string(g);
        geom_link[static_cast<std::size_t>(mj_name2id(m, mjOBJ_GEOM, name.c_str()))] = static_cast<int>(l);
      }
    for (std::size_t o = 0; o < obstacles.size(); ++o) {
      Obstacle& ob = obstacles[o];
      const std::string name = "obstacle:" + std::to_string(o);
      ob.geom = mj_name2id(m, mjOBJ_GEOM, name.c_str());
      geom_obstacle[static_cast<std::size_t>(ob.geom)] = static_cast<int>(o);
      if (ob.type == ObstacleType::kForearm) {
        ob.body = mj_name2id(m, mjOBJ_BODY, name.c_str());
        const int j = mj_name2id(m, mjOBJ_JOINT, (name + ":x").c_str());
        ob.dof = m->jnt_dofadr[j];
        ob.qpos = m->jnt_qposadr[j];
        ob.tissue.assign(static_cast<std::size_t>(m->ngeom), ViscoelasticTissue::State{});
      }
    }
    // Reading slots: per link; lumped, a link that is not a contact link reads its rigid group's.
    link_slot.resize(r.links.size());
    for (std::size_t l = 0; l < r.links.size(); ++l) {
      int s = static_cast<int>(l);
      const bool own = std::find(world.contact_links.begin(), world.contact_links.end(), r.links[l].name) !=
                       world.contact_links.end();
      if (world.lump_rigid_links && !own)
        while (s > 0 && r.joints[static_cast<std::size_t>(r.links[static_cast<std::size_t>(s)].parent_joint)].type ==
                            JointType::kFixed)
          s = r.joints[static_cast<std::size_t>(r.links[static_cast<std::size_t>(s)].parent_joint)].parent_link;
      link_slot[l] = s;
    }
    readings.assign(r.links.size(), ContactReading{});
    acc.assign(r.links.size(), MjAccumulator{});
  }

  ContactMaterial MaterialOfGeom(int g) const {
    return materials[static_cast<std::size_t>(geom_link[static_cast<std::size_t>(g)])];
  }

  // Per substep, after mj_step1: the friction rows of every robot/obstacle contact get the dead-beat
  // reference a_ref = -v_t / h (stop the slip within the step: what a sticking contact does). The
  // solref's damping B = c (1 - d) A0 / d would also act on them, and with the rows impratio times
  // stiffer than the normal one, B h > 2 makes the stuck fingertip chatter (measured: the tangential
  // force flipped sign every tick at the Coulomb limit in the wood press, B h = 2.2).
  void ApplyFrictionRows(double h) {
    for (int i = 0; i < d->ncon; ++i) {
      const mjContact& c = d->contact[i];
      if (c.efc_address < 0 || c.dim < 3) continue;
      const bool robot1 = geom_link[static_cast<std::size_t>(c.geom1)] >= 0, robot2 = geom_link[static_cast<std::size_t>(c.geom2)] >= 0;
      const bool obst1 = geom_obstacle[static_cast<std::size_t>(c.geom1)] >= 0, obst2 = geom_obstacle[static_cast<std::size_t>(c.geom2)] >= 0;
      if (!((robot1 && obst2) || (robot2 && obst1))) continue;
      for (int r = 1; r < c.dim; ++r) d->efc_aref[c.efc_address + r] = -d->efc_vel[c.efc_address + r] / h;
    }
  }

  // Per substep, after mj_step1: the forearm contacts' normal rows get the tissue law's force.
  void ApplyTissue(double t_end, double h) {
    for (Obstacle& ob : obstacles) {
      if (ob.type != ObstacleType::kForearm) continue;
      for (auto& st : ob.tissue) st.touching = false;  // re-marked below for the geoms in contact
      for (int i = 0; i < d->ncon; ++i) {
        const mjContact& c = d->contact[i];
        const int robot = c.geom1 == ob.geom ? c.geom2 : (c.geom2 == ob.geom ? c.geom1 : -1);
        if (robot < 0 || geom_link[static_cast<std::size_t>(robot)] < 0 || c.efc_address < 0) continue;
        const ContactMaterial mat = MaterialOfGeom(robot);
        Indenter ind;
        ind.k = mat.stiffness;
        ind.travel = mat.travel;
        const int type = m->geom_type[robot];
        const double R = (type == mjGEOM_SPHERE || type == mjGEOM_CAPSULE || type == mjGEOM_CYLINDER)
                             ? m->geom_size[3 * robot] : 0.010;
        const double delta = std::max(0.0, -c.dist);
        const int row = c.efc_address;
        const double rate = -d->efc_vel[row];  // the overlap's rate [m/s]
        ViscoelasticTissue::State& st = ob.tissue[static_cast<std::size_t>(robot)];
        double F = 0.0;
        SeriesSplit split;
        if (ob.forearm.tissue_model == TissueModel::kViscoelasticHertz) {
          split = ob.forearm.viscoelastic(R).Advance(&st, t_end, delta, ind);
          F = split.force;
        } else {
          split = SplitInSeries(ob.forearm.tissue(R), StepLaw{}, delta, ind);
          const double kt = split.tissue_stiffness, ki = split.indenter_stiffness;
          const double share = std::isfinite(ki) && kt + ki > 0 ? ki / (kt + ki) : 1.0;
          F = std::max(0.0, split.force + ob.forearm.skin_damping * rate * share);
          st.touching = true;
        }
        st.t = t_end;
        d->efc_aref[row] = F * d->efc_R[row];
        (void)h;
      }
      // Indenters that left the tissue: their relaxing branch decays exactly (soft_tissue.h).
      if (ob.forearm.tissue_model == TissueModel::kViscoelasticHertz)
        for (std::size_t g = 0; g < ob.tissue.size(); ++g) {
          ViscoelasticTissue::State& st = ob.tissue[g];
          if (st.t < t_end && (st.W != 0.0 || st.Fe_surface != 0.0))
            ob.forearm.viscoelastic().Advance(&st, t_end, 0.0, Indenter{});
        }
    }
  }

  // After mj_step2: the substep's contact forces into the accumulators; `last` also keeps the
  // points, normals and penetrations.
  void Accumulate(double h, bool last) {
    for (int i = 0; i < d->ncon; ++i) {
      const mjContact& c = d->contact[i];
      if (c.efc_address < 0) continue;
      int robot = -1, obst = -1;
      double sign_robot = 0.0;  // MuJoCo's force acts on geom2 along +normal
      if (geom_link[static_cast<std::size_t>(c.geom1)] >= 0 && geom_obstacle[static_cast<std::size_t>(c.geom2)] >= 0) {
        robot = c.geom1, obst = c.geom2, sign_robot = -1.0;
      } else if (geom_link[static_cast<std::size_t>(c.geom2)] >= 0 &&
                 geom_obstacle[static_cast<std::size_t>(c.geom1)] >= 0) {
        robot = c.geom2, obst = c.geom1, sign_robot = 1.0;
      } else {
        continue;
      }
      mjtNum f6[6];
      mj_contactForce(m, d, i, f6);
      const Eigen::Vector3d n = MjToVec(c.frame), t1 = MjToVec(c.frame + 3), t2 = MjToVec(c.frame + 6);
      const Eigen::Vector3d F_robot = sign_robot * (f6[0] * n + f6[1] * t1 + f6[2] * t2);
      const Eigen::Vector3d n_robot = sign_robot * n;  // into the robot body
      const double fn = std::max(0.0, static_cast<double>(f6[0]));
      const double depth = std::max(0.0, -static_cast<double>(c.dist));
      const int link = geom_link[static_cast<std::size_t>(robot)];
      Obstacle& ob = obstacles[static_cast<std::size_t>(geom_obstacle[static_cast<std::size_t>(obst)])];
      MjAccumulator& a = acc[static_cast<std::size_t>(link_slot[static_cast<std::size_t>(link)])];
      a.impulse += F_robot * h;
      ob.acc.impulse -= F_robot * h;
      if (!last || fn <= 0) continue;
      // The overlap's split at this point: the tissue's (forearm) or the box's, and the dome's.
      const ContactMaterial mat = MaterialOfGeom(robot);
      double tissue = 0.0, dome = 0.0;
      if (ob.type == ObstacleType::kForearm) {
        const ViscoelasticTissue::State& st = ob.tissue[static_cast<std::size_t>(robot)];
        (void)st;
        Indenter ind;
        ind.k = mat.stiffness;
        ind.travel = mat.travel;
        dome = ind.Compression(fn);
        tissue = std::max(0.0, depth - dome);
      } else if (std::isfinite(mat.stiffness)) {
        dome = std::min(depth, depth * MjSeriesStiffness(mat.stiffness, ob.box.stiffness) / mat.stiffness);
      }
      for (MjAccumulator* s : {&a, &ob.acc}) {
        s->weighted_point += fn * MjToVec(c.pos);
        s->weight += fn;
        ++s->points;
        if (depth >= s->penetration) {
          s->penetration = depth;
          s->tissue_depth = tissue;
          s->dome_compression = dome;
        }
      }
      a.weighted_normal += fn * n_robot;
      ob.acc.weighted_normal -= fn * n_robot;
    }
  }

  static void Finish(MjAccumulator* a, double dt, ContactReading* r) {
    r->F_W = a->impulse / dt;
    r->in_contact = a->points > 0;
    r->num_points = a->points;
    if (a->weight > 0) {
      r->p_WC = a->weighted_point / a->weight;
      const double nn = a->weighted_normal.norm();
      r->n_W = nn > 0 ? Eigen::Vector3d(a->weighted_normal / nn) : Eigen::Vector3d::Zero();
    } else {
      r->p_WC.setZero();
      r->n_W.setZero();
    }
    r->penetration = a->penetration;
    r->tissue_depth = a->tissue_depth;
    r->dome_compression = a->dome_compression;
    *a = MjAccumulator{};
  }

  void ReadState() {
    for (std::size_t k = 0; k < dof_joints.size(); ++k) {
      q[static_cast<Eigen::Index>(k)] = d->qpos[qpos_adr[k]];
      qd[static_cast<Eigen::Index>(k)] = d->qvel[dof_adr[k]];
    }
  }
};

MujocoPlant::MujocoPlant(const World& world, const PhysicsConfig& physics) : impl_(std::make_unique<Impl>()) {
  InstallMjHandlers();
  io::ValidateConfigOrThrow(physics, "PhysicsConfig");
  impl_->world = world;
  impl_->physics = physics;
  impl_->materials.assign(world.robot.links.size(), world.link_material);
  impl_->Classify();
}

MujocoPlant::~MujocoPlant() = default;

void MujocoPlant::SetLinkContactMaterial(int link_index, const ContactMaterial& material) {
  Impl& p = *impl_;
  if (link_index < 0 || link_index >= static_cast<int>(p.materials.size()) ||
      p.world.robot.links[static_cast<std::size_t>(link_index)].collisions.empty())
    throw std::invalid_argument("MujocoPlant::SetLinkContactMaterial: link " + std::to_string(link_index) +
                                " has no collision geometry");
  if (!(material.stiffness > 0) || !(material.damping >= 0) || !(material.friction >= 0) || !(material.travel > 0))
    throw std::invalid_argument("MujocoPlant::SetLinkContactMaterial: stiffness > 0, damping >= 0, friction >= 0 "
                                "and travel > 0 are required");
  p.materials[static_cast<std::size_t>(link_index)] = material;
  p.dirty = true;
}

int MujocoPlant::AddBox(const BoxConfig& config) {
  io::ValidateConfigOrThrow(config, "BoxConfig");
  Impl::Obstacle o;
  o.type = ObstacleType::kBox;
  o.box = config;
  o.X_WO = PoseFromXyzRpy(config.center, config.rpy);
  impl_->obstacles.push_back(std::move(o));
  impl_->dirty = true;
  return static_cast<int>(impl_->obstacles.size()) - 1;
}

int MujocoPlant::AddForearm(const ForearmConfig& config) {
  io::ValidateConfigOrThrow(config, "ForearmConfig");
  Impl::Obstacle o;
  o.type = ObstacleType::kForearm;
  o.forearm = config;
  o.motion = ObstacleMotion(config.motion);
  if (o.motion.rotates())
    throw UnsupportedByEngine(
        "the MuJoCo plant does not rotate the forearm (obstacle.forearm.motion with a rotation)");
  o.X_WO = PoseFromXyzRpy(config.center, config.rpy);
  impl_->obstacles.push_back(std::move(o));
  impl_->dirty = true;
  return static_cast<int>(impl_->obstacles.size()) - 1;
}

void MujocoPlant::SetState(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  Impl& p = *impl_;
  if (q.size() != num_dofs() || qd.size() != num_dofs())
    throw std::invalid_argument("MujocoPlant::SetState: q and qd must have " + std::to_string(num_dofs()) +
                                " entries");
  if (!q.allFinite() || !qd.allFinite()) throw std::invalid_argument("MujocoPlant::SetState: q or qd is not finite");
  if (p.dirty) p.Compile();
  p.dirty = false;
  mj_resetData(p.m, p.d);
  p.solver = {};
  p.d->time = p.time;
  for (std::size_t k = 0; k < p.dof_joints.size(); ++k) {
    p.d->qpos[p.qpos_adr[k]] = q[static_cast<Eigen::Index>(k)];
    p.d->qvel[p.dof_adr[k]] = qd[static_cast<Eigen::Index>(k)];
  }
  for (const Impl::Servo& s : p.servos) {
    p.d->qpos[s.qpos] = s.target;
    p.d->qvel[s.dof] = 0.0;
  }
  const RobotDescription& r = p.world.robot;
  for (const Impl::Mimic& c : p.mimics) {
    const int f = mj_name2id(p.m, mjOBJ_JOINT, r.joints[static_cast<std::size_t>(c.follower)].name.c_str());
    const int l = mj_name2id(p.m, mjOBJ_JOINT, r.joints[static_cast<std::size_t>(c.leader)].name.c_str());
    p.d->qpos[p.m->jnt_qposadr[f]] = c.multiplier * p.d->qpos[p.m->jnt_qposadr[l]] + c.offset;
    p.d->qvel[p.m->jnt_dofadr[f]] = c.multiplier * p.d->qvel[p.m->jnt_dofadr[l]];
  }
  mj_forward(p.m, p.d);
  p.ReadState();
  for (auto& rd : p.readings) rd = ContactReading{};
  for (auto& o : p.obstacles) {
    o.reading = ContactReading{};
    o.acc = MjAccumulator{};
    for (auto& st : o.tissue) st = ViscoelasticTissue::State{0.0, 0.0, p.time, false};
  }
  for (auto& a : p.acc) a = MjAccumulator{};
}

int MujocoPlant::num_dofs() const { return static_cast<int>(impl_->dof_joints.size()); }
const Eigen::VectorXd& MujocoPlant::q() const { return impl_->q; }
const Eigen::VectorXd& MujocoPlant::qd() const { return impl_->qd; }

Eigen::Isometry3d MujocoPlant::LinkPose(int link_index) const {
  const Impl& p = *impl_;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  if (!p.d || link_index < 0 || link_index >= static_cast<int>(p.link_body.size())) return X;
  const int b = p.link_body[static_cast<std::size_t>(link_index)];
  X.linear() = MjToRot(p.d->xmat + 9 * b);
  X.translation() = MjToVec(p.d->xpos + 3 * b);
  return X;
}

const ContactReading& MujocoPlant::LinkContact(int link_index) const {
  static const ContactReading kEmpty{};
  const Impl& p = *impl_;
  if (link_index < 0 || link_index >= static_cast<int>(p.link_slot.size())) return kEmpty;
  return p.readings[static_cast<std::size_t>(p.link_slot[static_cast<std::size_t>(link_index)])];
}

Eigen::Isometry3d MujocoPlant::ObstaclePose(int obstacle) const {
  const Impl& p = *impl_;
  if (obstacle < 0 || obstacle >= static_cast<int>(p.obstacles.size())) return Eigen::Isometry3d::Identity();
  const Impl::Obstacle& o = p.obstacles[static_cast<std::size_t>(obstacle)];
  if (o.body < 0 || !p.d) return o.X_WO;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = MjToRot(p.d->xmat + 9 * o.body);
  X.translation() = MjToVec(p.d->xpos + 3 * o.body);
  return X;
}

Eigen::Vector3d MujocoPlant::ObstacleVelocity(int obstacle) const {
  const Impl& p = *impl_;
  if (obstacle < 0 || obstacle >= static_cast<int>(p.obstacles.size()) || !p.d) return Eigen::Vector3d::Zero();
  const Impl::Obstacle& o = p.obstacles[static_cast<std::size_t>(obstacle)];
  if (o.dof < 0) return Eigen::Vector3d::Zero();
  return MjToVec(p.d->qvel + o.dof);  // the slides are along the world axes
}

const ContactReading& MujocoPlant::ObstacleContact(int obstacle) const {
  static const ContactReading kEmpty{};
  const Impl& p = *impl_;
  if (obstacle < 0 || obstacle >= static_cast<int>(p.obstacles.size())) return kEmpty;
  return p.obstacles[static_cast<std::size_t>(obstacle)].reading;
}

bool MujocoPlant::SetJointTorques(const Eigen::VectorXd& tau) {
  if (tau.size() != num_dofs() || !tau.allFinite()) return false;
  impl_->tau = tau;
  return true;
}

void MujocoPlant::Step() {
  Impl& p = *impl_;
  if (!p.d) return;
  const int n = p.physics.mujoco.substeps;
  const double h = p.physics.dt / n;
  for (int s = 0; s < n; ++s) {
    mju_zero(p.d->qfrc_applied, p.m->nv);
    for (std::size_t k = 0; k < p.dof_joints.size(); ++k) p.d->qfrc_applied[p.dof_adr[k]] = p.tau[static_cast<Eigen::Index>(k)];
    for (const Impl::Servo& v : p.servos) {
      const double t = v.stiffness * (v.target - p.d->qpos[v.qpos]) - v.damping * p.d->qvel[v.dof];
      p.d->qfrc_applied[v.dof] += std::clamp(t, -v.effort, v.effort);
    }
    for (const Impl::Obstacle& o : p.obstacles) {
      if (o.type != ObstacleType::kForearm) continue;
      AnchorOffset a;
      o.motion.Evaluate(p.d->time, &a);
      for (int i = 0; i < 3; ++i)
        p.d->qfrc_applied[o.dof + i] = -o.forearm.mount_stiffness * (p.d->qpos[o.qpos + i] - a.dp[i]) -
                                       o.forearm.mount_damping * (p.d->qvel[o.dof + i] - a.v[i]);
      p.d->qfrc_applied[o.dof + 2] += o.forearm.mass * p.physics.gravity;  // the human carries its weight
    }
    mj_step1(p.m, p.d);
    p.ApplyFrictionRows(h);
    p.ApplyTissue(p.d->time + h, h);
    mj_step2(p.m, p.d);
    ++p.solver.steps;
    p.solver.iterations += p.d->solver_iter;
    if (p.d->ncon > 0) {
      ++p.solver.contact_steps;
      p.solver.contact_iterations += p.d->solver_iter;
    }
    p.Accumulate(h, s == n - 1);
  }
  p.time += p.physics.dt;
  p.d->time = p.time;  // no drift from summing h
  for (std::size_t l = 0; l < p.readings.size(); ++l) Impl::Finish(&p.acc[l], p.physics.dt, &p.readings[l]);
  for (Impl::Obstacle& o : p.obstacles) Impl::Finish(&o.acc, p.physics.dt, &o.reading);
  // mj_step2 integrates qpos but leaves the kinematics (xpos, xmat) at the substep's start: without
  // this the poses read after a Step (the controlled point, the obstacle) lag q() by one substep,
  // which the controller then sees as a tracking error of v h (0.3 mm at 0.3 m/s and 1 ms).
  mj_kinematics(p.m, p.d);
  p.ReadState();
}

bool MujocoPlant::StateFinite() const {
  const Impl& p = *impl_;
  if (!p.d) return true;
  if (p.d->warning[mjWARN_BADQACC].number > 0) return false;  // MuJoCo reset the state: diverged
  // More contacts or constraint rows than mjData holds (MjContactBound): MuJoCo dropped some.
  if (p.d->warning[mjWARN_CONTACTFULL].number > 0 || p.d->warning[mjWARN_CNSTRFULL].number > 0) return false;
  for (int i = 0; i < p.m->nq; ++i)
    if (!std::isfinite(p.d->qpos[i])) return false;
  for (int i = 0; i < p.m->nv; ++i)
    if (!std::isfinite(p.d->qvel[i])) return false;
  return true;
}

double MujocoPlant::time() const { return impl_->time; }
const MujocoPlant::SolverStats& MujocoPlant::solver_stats() const { return impl_->solver; }
const std::string& MujocoPlant::model_xml() const { return impl_->xml; }
int MujocoPlant::num_bodies() const { return impl_->m ? impl_->m->nbody : 0; }

double MujocoPlant::PairInvWeight(int link_index, int obstacle) const {
  const Impl& p = *impl_;
  for (std::size_t i = 0; p.m && i < p.pair_keys.size(); ++i)
    if (p.pair_keys[i] == std::pair<int, int>(link_index, obstacle)) {
      const int b1 = p.m->geom_bodyid[p.m->pair_geom1[i]], b2 = p.m->geom_bodyid[p.m->pair_geom2[i]];
      return p.m->body_invweight0[2 * b1] + p.m->body_invweight0[2 * b2];
    }
  return std::numeric_limits<double>::quiet_NaN();
}

bool MujocoPlant::PairIsRigid(int link_index, int obstacle) const {
  const Impl& p = *impl_;
  for (std::size_t i = 0; p.m && i < p.pair_keys.size(); ++i)
    if (p.pair_keys[i] == std::pair<int, int>(link_index, obstacle)) return p.pair_rigid[i] != 0;
  return false;
}

void MujocoPlant::JointSpaceDynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& qd, Eigen::MatrixXd* M,
                                     Eigen::VectorXd* bias) const {
  const Impl& p = *impl_;
  if (!p.m) throw std::logic_error("MujocoPlant::JointSpaceDynamics: call SetState first");
  if (q.size() != num_dofs() || qd.size() != num_dofs())
    throw std::invalid_argument("MujocoPlant::JointSpaceDynamics: q and qd must have " + std::to_string(num_dofs()) +
                                " entries");
  mjData* d = mj_makeData(p.m);
  mj_copyData(d, p.m, p.d);
  for (std::size_t k = 0; k < p.dof_joints.size(); ++k) {
    d->qpos[p.qpos_adr[k]] = q[static_cast<Eigen::Index>(k)];
    d->qvel[p.dof_adr[k]] = qd[static_cast<Eigen::Index>(k)];
  }
  mj_forward(p.m, d);
  std::vector<mjtNum> full(static_cast<std::size_t>(p.m->nv * p.m->nv));
  mj_fullM(p.m, full.data(), d->qM);
  const Eigen::Index n = num_dofs();
  M->resize(n, n);
  bias->resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    (*bias)[i] = d->qfrc_bias[p.dof_adr[static_cast<std::size_t>(i)]];
    for (Eigen::Index j = 0; j < n; ++j)
      (*M)(i, j) = full[static_cast<std::size_t>(p.dof_adr[static_cast<std::size_t>(i)] * p.m->nv +
                                                 p.dof_adr[static_cast<std::size_t>(j)])];
  }
  mj_deleteData(d);
}

double MujocoPlant::LinkMass(int link_index) const {
  const Impl& p = *impl_;
  return p.m ? p.m->body_mass[p.link_body.at(static_cast<std::size_t>(link_index))] : 0.0;
}

Eigen::Matrix3d MujocoPlant::LinkInertia(int link_index) const {
  const Impl& p = *impl_;
  if (!p.m) return Eigen::Matrix3d::Zero();
  const int b = p.link_body.at(static_cast<std::size_t>(link_index));
  const mjtNum* q = p.m->body_iquat + 4 * b;
  const Eigen::Matrix3d R = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();
  const Eigen::Vector3d I = MjToVec(p.m->body_inertia + 3 * b);
  return R * I.asDiagonal() * R.transpose();
}

Eigen::Vector3d MujocoPlant::LinkCom(int link_index) const {
  const Impl& p = *impl_;
  if (!p.m) return Eigen::Vector3d::Zero();
  return MjToVec(p.m->body_ipos + 3 * p.link_body.at(static_cast<std::size_t>(link_index)));
}

}  // namespace refshape::sim
