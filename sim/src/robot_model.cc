// RobotDescription -> KDL::Tree and the per-tick kinematics/gravity queries (see robot_model.h).
#include "refshape/sim/robot_model.h"

#include "refshape/io/number_text.h"

#include "refshape/io/demand.h"
#include <cmath>
#include <kdl/chain.hpp>
#include <kdl/jacobian.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/tree.hpp>
#include <kdl/treefksolverpos_recursive.hpp>
#include <kdl/treeidsolver_recursive_newton_euler.hpp>
#include <kdl/treejnttojacsolver.hpp>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace refshape::sim {
namespace {

constexpr double kNoLimit = std::numeric_limits<double>::infinity();

KDL::Frame ToKdl(const Eigen::Isometry3d& X) {
  const Eigen::Matrix3d R = X.linear();
  const Eigen::Vector3d p = X.translation();
  // KDL::Rotation takes its elements row by row.
  return KDL::Frame(KDL::Rotation(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0),
                                  R(2, 1), R(2, 2)),
                    KDL::Vector(p.x(), p.y(), p.z()));
}

Eigen::Isometry3d FromKdl(const KDL::Frame& F) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) X.linear()(i, j) = F.M(i, j);
    X.translation()(i) = F.p(i);
  }
  return X;
}

KDL::Vector ToKdl(const Eigen::Vector3d& v) { return KDL::Vector(v.x(), v.y(), v.z()); }
Eigen::Vector3d FromKdl(const KDL::Vector& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }

// One segment of a chain model as the constants of the fixed-size passes below (SI units). The
// segment's joint frame J is the child link frame L at q = 0: X_PL(q) = X_PJ * Rot(a, q) (revolute)
// or X_PJ * Trans(a q) (prismatic), a the unit axis in J (= in L: Rot(a, q) a = a). With Rodrigues'
// formula Rot(a, q) = cos q (I - a a^T) + sin q [a]x + a a^T, the rotation of X_PL is
// R_cos cos q + R_sin sin q + R_const: three constant matrices, no rotation product per tick.
struct ChainSegment {
  enum class Kind { kFixed, kRevolute, kPrismatic };
  Kind kind = Kind::kFixed;
  Eigen::Matrix3d R_PJ = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d R_cos = Eigen::Matrix3d::Zero(), R_sin = Eigen::Matrix3d::Zero(),
                  R_const = Eigen::Matrix3d::Zero();
  Eigen::Vector3d p_PJ = Eigen::Vector3d::Zero();   // J's origin in P [m]
  Eigen::Vector3d a = Eigen::Vector3d::UnitZ();      // unit joint axis in J and L
  Eigen::Vector3d a_P = Eigen::Vector3d::UnitZ();    // R_PJ a: the prismatic joint's direction in P
  double m = 0.0;                                    // mass [kg]
  Eigen::Vector3d h = Eigen::Vector3d::Zero();       // m c, c the centre of mass in L [kg m]
  Eigen::Matrix3d I_O = Eigen::Matrix3d::Zero();     // rotational inertia about L's origin, L axes [kg m^2]
};

// The rotation R_PL (L axes to P axes) and origin p_PL (in P) of X_PL(q).
inline void SegmentTransform(const ChainSegment& s, double q, Eigen::Matrix3d* R, Eigen::Vector3d* p) {
  switch (s.kind) {
    case ChainSegment::Kind::kRevolute:
      *R = s.R_cos * std::cos(q) + s.R_sin * std::sin(q) + s.R_const;
      *p = s.p_PJ;
      return;
    case ChainSegment::Kind::kPrismatic:
      *R = s.R_PJ;
      *p = s.p_PJ + s.a_P * q;
      return;
    case ChainSegment::Kind::kFixed:
      break;
  }
  *R = s.R_PJ;
  *p = s.p_PJ;
}

ChainSegment MakeChainSegment(const KDL::Segment& seg) {
  ChainSegment s;
  const KDL::Frame F_PJ = seg.getFrameToTip();  // KDL: the tip at q = 0, i.e. X_PJ
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) s.R_PJ(i, j) = F_PJ.M(i, j);
  s.p_PJ = FromKdl(F_PJ.p);
  const KDL::Joint& joint = seg.getJoint();
  if (joint.getType() != KDL::Joint::None) {
    // KDL stores the axis in P; the model's constructor made its segments RotAxis or TransAxis only.
    s.kind = joint.getType() == KDL::Joint::TransAxis ? ChainSegment::Kind::kPrismatic
                                                      : ChainSegment::Kind::kRevolute;
    s.a = (s.R_PJ.transpose() * FromKdl(joint.JointAxis())).normalized();
    s.a_P = s.R_PJ * s.a;
    const Eigen::Matrix3d aaT = s.a * s.a.transpose();
    Eigen::Matrix3d a_x;
    a_x << 0.0, -s.a.z(), s.a.y(), s.a.z(), 0.0, -s.a.x(), -s.a.y(), s.a.x(), 0.0;
    s.R_cos = s.R_PJ * (Eigen::Matrix3d::Identity() - aaT);
    s.R_sin = s.R_PJ * a_x;
    s.R_const = s.R_PJ * aaT;
  }
  const KDL::RigidBodyInertia& I = seg.getInertia();
  s.m = I.getMass();
  s.h = s.m * FromKdl(I.getCOG());
  const KDL::RotationalInertia I_O = I.getRotationalInertia();  // KDL: about the segment's origin
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) s.I_O(i, j) = I_O.data[3 * i + j];
  return s;
}

// Rigid-body inertia of a mass with COM c and rotational inertia I_C (about the COM, link axes).
KDL::RigidBodyInertia MakeInertia(double mass, const Eigen::Vector3d& c, const Eigen::Matrix3d& I_C) {
  return KDL::RigidBodyInertia(
      mass, ToKdl(c),
      KDL::RotationalInertia(I_C(0, 0), I_C(1, 1), I_C(2, 2), I_C(0, 1), I_C(0, 2), I_C(1, 2)));
}

// Short on purpose: KDL's FK takes the name by value, and <= 15 chars stay in the SSO buffer.
std::string SegmentName(int link_index) {
  std::string name(1, 'L');
  name += std::to_string(link_index);
  return name;
}

bool IsFinite(const Eigen::Isometry3d& X) { return X.matrix().allFinite(); }

[[noreturn]] void Fail(const std::string& what) {
  throw std::invalid_argument("RobotModel: " + what);
}

// Checks the ordering contract of robot_description.h and every number the model uses.
void ValidateDescription(const RobotDescription& d) {
  if (d.links.empty()) Fail("robot '" + d.name + "' has no links");
  if (d.joints.size() + 1 != d.links.size()) {
    Fail("robot '" + d.name + "' has " + std::to_string(d.links.size()) + " links but " +
         std::to_string(d.joints.size()) + " joints; a tree needs links = joints + 1");
  }
  if (d.links[0].parent_joint != -1) Fail("root link '" + d.links[0].name + "' has a parent joint");
  for (std::size_t i = 0; i < d.joints.size(); ++i) {
    const Joint& j = d.joints[i];
    const int child = static_cast<int>(i) + 1;
    if (j.child_link != child || d.links[child].parent_joint != static_cast<int>(i)) {
      Fail("joint '" + j.name + "' (index " + std::to_string(i) +
           ") is not stored in the order of its child link (expected child_link " +
           std::to_string(child) + ", got " + std::to_string(j.child_link) + ")");
    }
    if (j.parent_link < 0 || j.parent_link >= child) {
      Fail("joint '" + j.name + "' has parent_link " + std::to_string(j.parent_link) +
           "; allowed: 0 <= parent_link < child_link (depth-first pre-order)");
    }
    if (!IsFinite(j.X_PJ)) Fail("joint '" + j.name + "' has a non-finite origin X_PJ");
    if (j.type != JointType::kFixed) {
      if (!j.axis.allFinite() || j.axis.norm() < 1e-9) {
        Fail("joint '" + j.name + "' has a zero or non-finite axis");
      }
      if (!j.mimic_joint.empty()) {
        Fail("joint '" + j.name + "' mimics '" + j.mimic_joint +
             "'; the controller model has no coupled joints: freeze it first (FreezeJoints)");
      }
    }
  }
  for (const Link& l : d.links) {
    const Inertial& in = l.inertial;
    if (!std::isfinite(in.mass) || in.mass < 0.0) {
      Fail("link '" + l.name + "' has mass " + io::NumberText(in.mass) + "; allowed: a finite number >= 0 kg");
    }
    if (!IsFinite(in.origin) || !in.inertia.allFinite()) {
      Fail("link '" + l.name + "' has a non-finite inertial origin or inertia");
    }
  }
}

}  // namespace

struct RobotModel::Impl {
  RobotDescription description;
  RobotModelOptions options;
  KDL::Tree tree{"L0"};
  std::vector<std::string> segment_names;  // per link index
  std::vector<int> dof_joints;             // description joint index per q
  Eigen::VectorXd lower, upper, velocity, effort;

  // The solvers hold copies of (FK, Jacobian) or a reference to (RNE) `tree`: Impl never moves.
  std::unique_ptr<KDL::TreeFkSolverPos_recursive> fk;
  std::unique_ptr<KDL::TreeJntToJacSolver> jac;
  std::unique_ptr<KDL::TreeIdSolver_RNE> rne_gravity;    // gravity g_B
  // When the tree is a single chain (e.g. an arm whose frozen hand was lumped, LumpFixedLinks), the
  // per-tick queries are fixed-size passes over `segments` (FixedChainPose, FixedChainRne) and G(q)
  // is ChainStaticGravity: KDL's tree solvers walk std::maps keyed by segment name, and even KDL's
  // chain operations (Segment::pose with its Rot2, spatial products through the library) cost
  // several times more. KDL's tree solvers stay the reference they are tested against (tests/sim:
  // RobotModel.FixedSizeChainPassesEqualKdlsTreeSolvers*).
  KDL::Chain chain;
  bool is_chain = false;
  std::vector<ChainSegment> segments;  // chain.getSegment(i) as constants
  std::vector<bool> dof_prismatic;     // per dof of the chain
  std::vector<int> chain_position;  // per link index: 1-based segment count in `chain`, 0 = not on it
  std::unique_ptr<KDL::TreeIdSolver_RNE> rne_no_gravity;  // for H(q)

  // Scratch (mutable: the queries are logically const).
  mutable KDL::JntArray q_kdl, zeros, qd_kdl, qdd_kdl, tau_kdl;
  mutable KDL::Jacobian jac_kdl;
  mutable KDL::Frame frame;
  const KDL::WrenchMap no_wrenches{};

  void BuildGravitySolver() {
    const Eigen::Vector3d g_B = options.X_WB.linear().transpose() * options.gravity_W;
    rne_gravity = std::make_unique<KDL::TreeIdSolver_RNE>(tree, ToKdl(g_B));
    is_chain = false;
    segments.clear();
    // A chain: every segment has at most one child, and the chain's joints are the dofs in order.
    bool single_path = true;
    std::string tip = tree.getRootSegment()->first;
    for (auto it = tree.getRootSegment(); single_path;) {
      const auto& children = GetTreeElementChildren(it->second);
      if (children.empty()) break;
      if (children.size() > 1) single_path = false;
      it = children.front();
      tip = it->first;
    }
    if (single_path && tree.getChain(tree.getRootSegment()->first, tip, chain) &&
        chain.getNrOfJoints() == tree.getNrOfJoints()) {
      is_chain = true;
      g_B_kdl = ToKdl(g_B);
      scratch_axis.assign(chain.getNrOfJoints(), KDL::Vector::Zero());
      scratch_origin.assign(chain.getNrOfJoints(), KDL::Vector::Zero());
      scratch_revolute.assign(chain.getNrOfJoints(), false);
      scratch_segment.assign(chain.getNrOfJoints(), 0);
      scratch_moment.assign(chain.getNrOfSegments(), KDL::Vector::Zero());
      scratch_mass.assign(chain.getNrOfSegments(), 0.0);
      g_B_eigen = g_B;
      const unsigned ns = chain.getNrOfSegments();
      dof_prismatic.clear();
      for (unsigned i = 0; i < ns; ++i) {
        segments.push_back(MakeChainSegment(chain.getSegment(i)));
        if (segments.back().kind != ChainSegment::Kind::kFixed)
          dof_prismatic.push_back(segments.back().kind == ChainSegment::Kind::kPrismatic);
      }
      rne_R.assign(ns, Eigen::Matrix3d::Identity());
      rne_p.assign(ns, Eigen::Vector3d::Zero());
      rne_f0.assign(ns, Eigen::Vector3d::Zero());
      rne_f1.assign(ns, Eigen::Vector3d::Zero());
      rne_n0.assign(ns, Eigen::Vector3d::Zero());
      rne_n1.assign(ns, Eigen::Vector3d::Zero());
      axis_W.assign(chain.getNrOfJoints(), Eigen::Vector3d::Zero());
      origin_W.assign(chain.getNrOfJoints(), Eigen::Vector3d::Zero());
      chain_position.assign(segment_names.size(), 0);
      for (unsigned i = 0; i < chain.getNrOfSegments(); ++i)
        for (std::size_t l = 0; l < segment_names.size(); ++l)
          if (segment_names[l] == chain.getSegment(i).getName()) chain_position[l] = static_cast<int>(i) + 1;
    }
  }

  // G(q) of a chain in one forward and one backward pass (no velocities, no spatial algebra): with
  // o_j, a_j the origin and axis of joint j, m_i, c_i the mass and centre of mass of segment i, all
  // in the base frame B, and g_B the gravity,
  //   revolute  G_j = -a_j . ((S_j - M_j o_j) x g_B),   prismatic  G_j = -a_j . (M_j g_B),
  //   M_j = sum_{i >= j} m_i,  S_j = sum_{i >= j} m_i c_i.
  // Equal to KDL's RNE with q' = q'' = 0 (tests/sim: gravity vs the potential's gradient, lumped vs
  // full model), several times cheaper.
  void ChainStaticGravity(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::VectorXd> tau) const {
    const unsigned ns = chain.getNrOfSegments();
    KDL::Frame F = KDL::Frame::Identity();
    unsigned jn = 0;
    for (unsigned i = 0; i < ns; ++i) {
      const KDL::Segment& seg = chain.getSegment(i);
      const KDL::Joint& joint = seg.getJoint();
      const bool moves = joint.getType() != KDL::Joint::None;
      if (moves) {
        scratch_axis[jn] = F.M * joint.JointAxis();
        scratch_origin[jn] = F * joint.JointOrigin();
        scratch_revolute[jn] = joint.getType() == KDL::Joint::RotAxis || joint.getType() == KDL::Joint::RotX ||
                               joint.getType() == KDL::Joint::RotY || joint.getType() == KDL::Joint::RotZ;
        scratch_segment[jn] = i;
      }
      F = F * seg.pose(moves ? q[jn] : 0.0);
      const double m = seg.getInertia().getMass();
      scratch_mass[i] = m;
      scratch_moment[i] = m * (F * seg.getInertia().getCOG());
      if (moves) ++jn;
    }
    // Backward: M and S from the tip down to each joint's segment.
    double M = 0.0;
    KDL::Vector S = KDL::Vector::Zero();
    int j = static_cast<int>(jn) - 1;
    for (int i = static_cast<int>(ns) - 1; i >= 0; --i) {
      M += scratch_mass[static_cast<unsigned>(i)];
      S += scratch_moment[static_cast<unsigned>(i)];
      while (j >= 0 && scratch_segment[static_cast<unsigned>(j)] == static_cast<unsigned>(i)) {
        const unsigned u = static_cast<unsigned>(j);
        tau[j] = scratch_revolute[u] ? -KDL::dot(scratch_axis[u], (S - M * scratch_origin[u]) * g_B_kdl)
                                     : -KDL::dot(scratch_axis[u], M * g_B_kdl);
        --j;
      }
    }
  }
  // Recursive Newton-Euler on the chain for tau1 = ID(q, qd, qdd) and, when tau0 is given, tau0 =
  // ID(q, qd, 0) (the bias c + G) in the same pass: the segment transforms, angular velocities and
  // the velocity-product terms do not depend on qdd, so they are computed once for both. Link i's
  // quantities are in its own frame L_i: angular velocity w, angular acceleration wd, the classical
  // acceleration a of its origin (gravity enters as the base accelerating at -g_B), and the wrench
  // (f, n about the origin) its parent exerts on it:
  //   w_i  = R^T w_p + a qd                      (prismatic: R^T w_p)
  //   wd_i = R^T wd_p + (R^T w_p) x a qd + a qdd (prismatic: R^T wd_p)
  //   a_i  = R^T (a_p + wd_p x p + w_p x (w_p x p))  (prismatic: + 2 w_i x a qd + a qdd)
  //   f_i  = m a_i + wd_i x h + w_i x (w_i x h) + sum_children R_c f_c
  //   n_i  = I_O wd_i + w_i x I_O w_i + h x a_i + sum_children (R_c n_c + p_c x R_c f_c)
  //   tau_i = a . n_i (revolute), a . f_i (prismatic)
  // with (R, p) = X_{parent,i}(q_i), h = m c and I_O the inertia about L_i's origin. Fixed-size
  // Eigen algebra on precomputed constants: equal to KDL's RNE to round-off (~1e-15 relative; tested
  // against KDL's tree solver at 1e-12 relative over random states), not bit for bit.
  // kBoth: tau0 is evaluated (a compile-time choice: the single pass carries no tests for it).
  template <bool kBoth>
  void FixedChainRne(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
                     const Eigen::Ref<const Eigen::VectorXd>& qdd, Eigen::Ref<Eigen::VectorXd> tau1,
                     [[maybe_unused]] Eigen::Ref<Eigen::VectorXd>* tau0) const {
    using Eigen::Matrix3d;
    using Eigen::Vector3d;
    using Kind = ChainSegment::Kind;
    const int ns = static_cast<int>(segments.size());
    Vector3d w = Vector3d::Zero(), wd1 = Vector3d::Zero(), wd0 = Vector3d::Zero();
    Vector3d a1 = -g_B_eigen, a0 = -g_B_eigen;
    int j = 0;
    for (int i = 0; i < ns; ++i) {
      const ChainSegment& s = segments[static_cast<std::size_t>(i)];
      double q_ = 0.0, qd_ = 0.0, qdd_ = 0.0;
      if (s.kind != Kind::kFixed) {
        q_ = q[j];
        qd_ = qd[j];
        qdd_ = qdd[j];
        ++j;
      }
      Matrix3d& R = rne_R[static_cast<std::size_t>(i)];
      Vector3d& p = rne_p[static_cast<std::size_t>(i)];
      SegmentTransform(s, q_, &R, &p);
      const Vector3d centripetal = w.cross(w.cross(p));  // the parent's, at this origin, in P
      const Vector3d w_in = R.transpose() * w;
      a1 = R.transpose() * (a1 + wd1.cross(p) + centripetal);
      wd1 = R.transpose() * wd1;
      if constexpr (kBoth) {
        a0 = R.transpose() * (a0 + wd0.cross(p) + centripetal);
        wd0 = R.transpose() * wd0;
      }
      w = w_in;
      if (s.kind == Kind::kRevolute) {
        const Vector3d w_joint = s.a * qd_;
        w += w_joint;
        const Vector3d coriolis = w_in.cross(w_joint);
        wd1 += coriolis + s.a * qdd_;
        if constexpr (kBoth) wd0 += coriolis;
      } else if (s.kind == Kind::kPrismatic) {
        const Vector3d coriolis = 2.0 * w.cross(s.a * qd_);
        a1 += coriolis + s.a * qdd_;
        if constexpr (kBoth) a0 += coriolis;
      }
      const Vector3d velocity_force = w.cross(w.cross(s.h));
      const Vector3d velocity_moment = w.cross(s.I_O * w);
      rne_f1[static_cast<std::size_t>(i)] = s.m * a1 + wd1.cross(s.h) + velocity_force;
      rne_n1[static_cast<std::size_t>(i)] = s.I_O * wd1 + s.h.cross(a1) + velocity_moment;
      if constexpr (kBoth) {
        rne_f0[static_cast<std::size_t>(i)] = s.m * a0 + wd0.cross(s.h) + velocity_force;
        rne_n0[static_cast<std::size_t>(i)] = s.I_O * wd0 + s.h.cross(a0) + velocity_moment;
      }
    }
    for (int i = ns - 1; i >= 0; --i) {
      const std::size_t u = static_cast<std::size_t>(i);
      if (i + 1 < ns) {  // the child's wrench, moved into this frame
        const Matrix3d& R = rne_R[u + 1];
        const Vector3d& p = rne_p[u + 1];
        const Vector3d f1 = R * rne_f1[u + 1];
        rne_f1[u] += f1;
        rne_n1[u] += R * rne_n1[u + 1] + p.cross(f1);
        if constexpr (kBoth) {
          const Vector3d f0 = R * rne_f0[u + 1];
          rne_f0[u] += f0;
          rne_n0[u] += R * rne_n0[u + 1] + p.cross(f0);
        }
      }
      const ChainSegment& s = segments[u];
      if (s.kind == Kind::kFixed) continue;
      --j;
      const bool revolute = s.kind == Kind::kRevolute;
      tau1[j] = s.a.dot(revolute ? rne_n1[u] : rne_f1[u]);
      if constexpr (kBoth) (*tau0)[j] = s.a.dot(revolute ? rne_n0[u] : rne_f0[u]);
    }
  }
  Eigen::Vector3d g_B_eigen = Eigen::Vector3d::Zero();
  mutable std::vector<Eigen::Matrix3d> rne_R;  // per segment: R_PL(q) and p_PL(q)
  mutable std::vector<Eigen::Vector3d> rne_p, rne_f0, rne_f1, rne_n0, rne_n1;

  // X_WL of the chain's first `count` segments (R_WL, p_WL) and, when `jacobian`, each of its dofs'
  // axis z_j and origin o_j in W (axis_W, origin_W): the translational Jacobian of a point P on
  // that link is then z_j x (p_WP - o_j) (revolute) or z_j (prismatic). Fixed-size, from X_WB.
  // Returns the number of dofs before the link (those that move it).
  int FixedChainPose(const Eigen::Ref<const Eigen::VectorXd>& q, int count, bool jacobian,
                     Eigen::Matrix3d* R_WL, Eigen::Vector3d* p_WL) const {
    Eigen::Matrix3d R = options.X_WB.linear();
    Eigen::Vector3d p = options.X_WB.translation();
    Eigen::Matrix3d R_PL;
    Eigen::Vector3d p_PL;
    int j = 0;
    for (int i = 0; i < count; ++i) {
      const ChainSegment& s = segments[static_cast<std::size_t>(i)];
      const bool moves = s.kind != ChainSegment::Kind::kFixed;
      SegmentTransform(s, moves ? q[j] : 0.0, &R_PL, &p_PL);
      p += R * p_PL;
      R = R * R_PL;  // not aliased: Eigen evaluates a product into a temporary
      if (moves) {
        if (jacobian) {
          axis_W[static_cast<std::size_t>(j)] = R * s.a;
          origin_W[static_cast<std::size_t>(j)] = p;
        }
        ++j;
      }
    }
    *R_WL = R;
    *p_WL = p;
    return j;
  }
  mutable std::vector<Eigen::Vector3d> axis_W, origin_W;  // per dof

  mutable std::vector<KDL::Vector> scratch_axis, scratch_origin, scratch_moment;
  mutable std::vector<double> scratch_mass;
  mutable std::vector<unsigned> scratch_segment;
  mutable std::vector<bool> scratch_revolute;
  KDL::Vector g_B_kdl = KDL::Vector::Zero();

  void Load(const Eigen::Ref<const Eigen::VectorXd>& q) const {
    REFSHAPE_DEMAND(q.size() == q_kdl.data.size());
    q_kdl.data = q;
  }

  // X_BL in `frame` (KDL's tree solver).
  void LinkFrame(const Eigen::Ref<const Eigen::VectorXd>& q, int link_index) const {
    REFSHAPE_DEMAND(link_index >= 0 && link_index < static_cast<int>(segment_names.size()));
    Load(q);
    [[maybe_unused]] const int rc = fk->JntToCart(q_kdl, frame, segment_names[link_index]);
    REFSHAPE_DEMAND(rc >= 0);
  }
  // 1-based count of chain segments up to the link, 0 if the model is no chain or the link is the root.
  int ChainCount(int link_index) const {
    REFSHAPE_DEMAND(link_index >= 0 && link_index < static_cast<int>(segment_names.size()));
    return is_chain ? chain_position[static_cast<std::size_t>(link_index)] : 0;
  }
};

RobotModel::RobotModel(const RobotDescription& description, const RobotModelOptions& options)
    : impl_(std::make_unique<Impl>()) {
  ValidateDescription(description);
  if (!IsFinite(options.X_WB)) Fail("options.X_WB is not finite");
  if (!options.gravity_W.allFinite()) Fail("options.gravity_W is not finite");
  const ModelMismatch& mm = options.mismatch;
  if (!std::isfinite(mm.mass_scale) || mm.mass_scale <= 0.0) {
    Fail("mismatch.mass_scale = " + io::NumberText(mm.mass_scale) + " is out of range; allowed: a finite number > 0");
  }
  Impl& m = *impl_;
  m.description = description;
  m.options = options;

  std::vector<KDL::RigidBodyInertia> inertias(description.links.size());
  for (std::size_t i = 0; i < description.links.size(); ++i) {
    const Inertial& in = description.links[i].inertial;
    const Eigen::Matrix3d R = in.origin.linear();
    inertias[i] = MakeInertia(mm.mass_scale * in.mass, in.origin.translation(),
                              mm.mass_scale * (R * in.inertia * R.transpose()));
  }
  for (const PayloadMass& p : mm.payloads) {
    const int li = description.LinkIndex(p.link);
    if (li < 0) Fail("mismatch.payloads: no link named '" + p.link + "'");
    if (!std::isfinite(p.mass) || p.mass < 0.0 || !p.p_LC.allFinite() || !p.I_C.allFinite()) {
      Fail("mismatch.payloads on '" + p.link + "': mass " + io::NumberText(p.mass) +
           " or its COM/inertia is invalid; allowed: finite numbers, mass >= 0 kg");
    }
    inertias[li] = inertias[li] + MakeInertia(p.mass, p.p_LC, p.I_C);
  }

  m.segment_names.resize(description.links.size());
  m.segment_names[0] = SegmentName(0);  // the tree's root: rigidly attached to the world at X_WB
  for (std::size_t i = 0; i < description.joints.size(); ++i) {
    const Joint& j = description.joints[i];
    const int child = j.child_link;
    m.segment_names[child] = SegmentName(child);
    const KDL::Frame F_PJ = ToKdl(j.X_PJ);
    const KDL::Vector axis_P = F_PJ.M * ToKdl(j.axis.normalized());
    KDL::Joint kdl_joint(j.name, KDL::Joint::None);
    switch (j.type) {
      case JointType::kRevolute:
      case JointType::kContinuous:
        kdl_joint = KDL::Joint(j.name, F_PJ.p, axis_P, KDL::Joint::RotAxis);
        break;
      case JointType::kPrismatic:
        kdl_joint = KDL::Joint(j.name, F_PJ.p, axis_P, KDL::Joint::TransAxis);
        break;
      case JointType::kFixed:
        break;
    }
    // KDL's Segment stores f_tip relative to the joint at q = 0, so F_PJ is the tip at q = 0 and
    // the child frame is X_PJ * Rot(axis, q) for any q.
    if (!m.tree.addSegment(KDL::Segment(m.segment_names[child], kdl_joint, F_PJ, inertias[child]),
                           m.segment_names[j.parent_link])) {
      Fail("KDL refused the segment of joint '" + j.name + "'");
    }
    if (j.type != JointType::kFixed) m.dof_joints.push_back(static_cast<int>(i));
  }
  const int n = static_cast<int>(m.dof_joints.size());
  if (static_cast<int>(m.tree.getNrOfJoints()) != n) Fail("KDL joint count disagrees with the description");
  // KDL numbers the movable joints in insertion order; make sure that is our q order.
  for (int k = 0; k < n; ++k) {
    const int link = description.joints[m.dof_joints[k]].child_link;
    const auto it = m.tree.getSegments().find(m.segment_names[link]);
    if (it == m.tree.getSegments().end() || static_cast<int>(GetTreeElementQNr(it->second)) != k) {
      Fail("KDL numbered joint '" + description.joints[m.dof_joints[k]].name + "' out of order");
    }
  }

  m.lower.resize(n);
  m.upper.resize(n);
  m.velocity.resize(n);
  m.effort.resize(n);
  for (int k = 0; k < n; ++k) {
    const Joint& j = description.joints[m.dof_joints[k]];
    const bool limited = j.type != JointType::kContinuous;
    m.lower(k) = limited ? j.lower : -kNoLimit;
    m.upper(k) = limited ? j.upper : kNoLimit;
    m.velocity(k) = j.velocity_limit > 0.0 ? j.velocity_limit : kNoLimit;
    m.effort(k) = j.effort_limit > 0.0 ? j.effort_limit : kNoLimit;
  }

  m.fk = std::make_unique<KDL::TreeFkSolverPos_recursive>(m.tree);
  m.jac = std::make_unique<KDL::TreeJntToJacSolver>(m.tree);
  m.rne_no_gravity = std::make_unique<KDL::TreeIdSolver_RNE>(m.tree, KDL::Vector::Zero());
  m.BuildGravitySolver();
  m.q_kdl.resize(static_cast<unsigned>(n));
  m.zeros.resize(static_cast<unsigned>(n));
  m.qd_kdl.resize(static_cast<unsigned>(n));
  m.qdd_kdl.resize(static_cast<unsigned>(n));
  m.tau_kdl.resize(static_cast<unsigned>(n));
  m.jac_kdl.resize(static_cast<unsigned>(n));
  KDL::SetToZero(m.zeros);
}

RobotModel::~RobotModel() = default;
RobotModel::RobotModel(RobotModel&&) noexcept = default;
RobotModel& RobotModel::operator=(RobotModel&&) noexcept = default;

int RobotModel::num_dofs() const { return static_cast<int>(impl_->dof_joints.size()); }
int RobotModel::num_links() const { return static_cast<int>(impl_->segment_names.size()); }
const RobotDescription& RobotModel::description() const { return impl_->description; }
const RobotModelOptions& RobotModel::options() const { return impl_->options; }
int RobotModel::dof_joint(int i) const { return impl_->dof_joints.at(static_cast<std::size_t>(i)); }
const std::string& RobotModel::dof_name(int i) const {
  return impl_->description.joints[static_cast<std::size_t>(dof_joint(i))].name;
}
const Eigen::VectorXd& RobotModel::lower_limits() const { return impl_->lower; }
const Eigen::VectorXd& RobotModel::upper_limits() const { return impl_->upper; }
const Eigen::VectorXd& RobotModel::velocity_limits() const { return impl_->velocity; }
const Eigen::VectorXd& RobotModel::effort_limits() const { return impl_->effort; }

void RobotModel::SetBasePose(const Eigen::Isometry3d& X_WB) {
  if (!IsFinite(X_WB)) Fail("SetBasePose: X_WB is not finite");
  impl_->options.X_WB = X_WB;
  impl_->BuildGravitySolver();
}

void RobotModel::SetGravity(const Eigen::Vector3d& gravity_W) {
  if (!gravity_W.allFinite()) Fail("SetGravity: gravity_W is not finite");
  impl_->options.gravity_W = gravity_W;
  impl_->BuildGravitySolver();
}

Eigen::Isometry3d RobotModel::LinkPose(const Eigen::Ref<const Eigen::VectorXd>& q,
                                       int link_index) const {
  const Impl& m = *impl_;
  const int count = m.ChainCount(link_index);
  if (count > 0) {
    REFSHAPE_DEMAND(q.size() == num_dofs());
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    Eigen::Matrix3d R;
    Eigen::Vector3d p;
    m.FixedChainPose(q, count, false, &R, &p);
    X.linear() = R;
    X.translation() = p;
    return X;
  }
  m.LinkFrame(q, link_index);
  return m.options.X_WB * FromKdl(m.frame);
}

Eigen::Vector3d RobotModel::PointPosition(const Eigen::Ref<const Eigen::VectorXd>& q,
                                          int link_index, const Eigen::Vector3d& p_LP) const {
  const Impl& m = *impl_;
  const int count = m.ChainCount(link_index);
  if (count > 0) {  // the same operations as PointPositionAndJacobian's position (bit for bit)
    REFSHAPE_DEMAND(q.size() == num_dofs());
    Eigen::Matrix3d R_WL;
    Eigen::Vector3d p_WL;
    m.FixedChainPose(q, count, false, &R_WL, &p_WL);
    return R_WL * p_LP + p_WL;
  }
  return LinkPose(q, link_index) * p_LP;
}

void RobotModel::PointPositionAndJacobian(
    const Eigen::Ref<const Eigen::VectorXd>& q, int link_index, const Eigen::Vector3d& p_LP,
    Eigen::Vector3d* p_WP, Eigen::Ref<Eigen::Matrix<double, 3, Eigen::Dynamic>> J_WP) const {
  const Impl& m = *impl_;
  REFSHAPE_DEMAND(J_WP.cols() == num_dofs());
  const int count = m.ChainCount(link_index);
  if (count > 0) {
    REFSHAPE_DEMAND(q.size() == num_dofs());
    Eigen::Matrix3d R_WL;
    Eigen::Vector3d p_WL;
    // Only the dofs before the link move it: FixedChainPose filled the first `reached` of them.
    const int reached = m.FixedChainPose(q, count, true, &R_WL, &p_WL);
    const Eigen::Vector3d p = R_WL * p_LP + p_WL;
    if (p_WP != nullptr) *p_WP = p;
    for (int c = 0; c < J_WP.cols(); ++c) {
      const std::size_t u = static_cast<std::size_t>(c);
      if (c >= reached) {
        J_WP.col(c).setZero();
      } else if (m.dof_prismatic[u]) {
        J_WP.col(c) = m.axis_W[u];
      } else {
        J_WP.col(c) = m.axis_W[u].cross(p - m.origin_W[u]);
      }
    }
    return;
  }
  m.LinkFrame(q, link_index);
  [[maybe_unused]] const int rc = m.jac->JntToJac(m.q_kdl, m.jac_kdl, m.segment_names[link_index]);
  REFSHAPE_DEMAND(rc >= 0);
  const Eigen::Isometry3d X_BL = FromKdl(m.frame);
  const Eigen::Vector3d p_BP = X_BL * p_LP;
  if (p_WP != nullptr) *p_WP = m.options.X_WB * p_BP;
  // KDL: columns are twists of the link origin, in B, reference point at the link origin.
  const Eigen::Vector3d r_B = p_BP - X_BL.translation();  // from the link origin to P, in B
  const Eigen::Matrix3d R_WB = m.options.X_WB.linear();
  for (int c = 0; c < J_WP.cols(); ++c) {
    const Eigen::Vector3d v = m.jac_kdl.data.block<3, 1>(0, c);
    const Eigen::Vector3d w = m.jac_kdl.data.block<3, 1>(3, c);
    J_WP.col(c) = R_WB * (v + w.cross(r_B));
  }
}

void RobotModel::PointJacobian(const Eigen::Ref<const Eigen::VectorXd>& q, int link_index,
                               const Eigen::Vector3d& p_LP,
                               Eigen::Ref<Eigen::Matrix<double, 3, Eigen::Dynamic>> J_WP) const {
  PointPositionAndJacobian(q, link_index, p_LP, nullptr, J_WP);
}

void RobotModel::Gravity(const Eigen::Ref<const Eigen::VectorXd>& q,
                         Eigen::Ref<Eigen::VectorXd> tau_g) const {
  const Impl& m = *impl_;
  REFSHAPE_DEMAND(tau_g.size() == num_dofs());
  m.Load(q);
  if (m.is_chain) {
    m.ChainStaticGravity(q, tau_g);
    return;
  }
  [[maybe_unused]] const int rc =
      m.rne_gravity->CartToJnt(m.q_kdl, m.zeros, m.zeros, m.no_wrenches, m.tau_kdl);
  REFSHAPE_DEMAND(rc >= 0);
  tau_g = m.tau_kdl.data;
}

void RobotModel::MassMatrix(const Eigen::Ref<const Eigen::VectorXd>& q,
                            Eigen::Ref<Eigen::MatrixXd> H) const {
  const Impl& m = *impl_;
  const int n = num_dofs();
  REFSHAPE_DEMAND(H.rows() == n && H.cols() == n);
  m.Load(q);
  for (int c = 0; c < n; ++c) {
    KDL::SetToZero(m.qdd_kdl);
    m.qdd_kdl(static_cast<unsigned>(c)) = 1.0;
    [[maybe_unused]] const int rc =
        m.rne_no_gravity->CartToJnt(m.q_kdl, m.zeros, m.qdd_kdl, m.no_wrenches, m.tau_kdl);
    REFSHAPE_DEMAND(rc >= 0);
    H.col(c) = m.tau_kdl.data;
  }
}

void RobotModel::InverseDynamics(const Eigen::Ref<const Eigen::VectorXd>& q,
                                 const Eigen::Ref<const Eigen::VectorXd>& qd,
                                 const Eigen::Ref<const Eigen::VectorXd>& qdd,
                                 Eigen::Ref<Eigen::VectorXd> tau) const {
  const Impl& m = *impl_;
  REFSHAPE_DEMAND(q.size() == num_dofs() && qd.size() == num_dofs() && qdd.size() == num_dofs() &&
                  tau.size() == num_dofs());
  if (m.is_chain) {
    m.FixedChainRne<false>(q, qd, qdd, tau, nullptr);
    return;
  }
  m.Load(q);
  m.qd_kdl.data = qd;
  m.qdd_kdl.data = qdd;
  [[maybe_unused]] const int rc =
      m.rne_gravity->CartToJnt(m.q_kdl, m.qd_kdl, m.qdd_kdl, m.no_wrenches, m.tau_kdl);
  REFSHAPE_DEMAND(rc >= 0);
  tau = m.tau_kdl.data;
}

void RobotModel::InverseDynamicsAndBias(const Eigen::Ref<const Eigen::VectorXd>& q,
                                        const Eigen::Ref<const Eigen::VectorXd>& qd,
                                        const Eigen::Ref<const Eigen::VectorXd>& qdd,
                                        Eigen::Ref<Eigen::VectorXd> tau,
                                        Eigen::Ref<Eigen::VectorXd> bias) const {
  const Impl& m = *impl_;
  REFSHAPE_DEMAND(q.size() == num_dofs() && qd.size() == num_dofs() && qdd.size() == num_dofs() &&
                  tau.size() == num_dofs() && bias.size() == num_dofs());
  if (m.is_chain) {
    m.FixedChainRne<true>(q, qd, qdd, tau, &bias);
    return;
  }
  InverseDynamics(q, qd, m.zeros.data, bias);
  InverseDynamics(q, qd, qdd, tau);
}

Eigen::Matrix<double, 3, Eigen::Dynamic> RobotModel::PointJacobian(
    const Eigen::Ref<const Eigen::VectorXd>& q, int link_index, const Eigen::Vector3d& p_LP) const {
  Eigen::Matrix<double, 3, Eigen::Dynamic> J(3, num_dofs());
  PointJacobian(q, link_index, p_LP, J);
  return J;
}

Eigen::VectorXd RobotModel::Gravity(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  Eigen::VectorXd tau(num_dofs());
  Gravity(q, tau);
  return tau;
}

Eigen::MatrixXd RobotModel::MassMatrix(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  Eigen::MatrixXd H(num_dofs(), num_dofs());
  MassMatrix(q, H);
  return H;
}

}  // namespace refshape::sim
