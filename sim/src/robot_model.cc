// RobotDescription -> KDL::Tree and the per-tick kinematics/gravity queries (see robot_model.h).
#include "refshape/sim/robot_model.h"

#include "refshape/io/number_text.h"

#include "refshape/io/demand.h"
#include <cmath>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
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
  // When the tree is a single chain (e.g. an arm whose frozen hand was lumped, LumpFixedLinks), KDL's
  // chain FK/Jacobian solvers and ChainStaticGravity give the same results several times faster: the
  // tree solvers walk std::maps keyed by segment name.
  KDL::Chain chain;
  bool is_chain = false;  // then G(q) comes from ChainStaticGravity
  std::unique_ptr<KDL::ChainFkSolverPos_recursive> chain_fk;
  std::unique_ptr<KDL::ChainJntToJacSolver> chain_jac;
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
    chain_fk.reset();
    chain_jac.reset();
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
      chain_fk = std::make_unique<KDL::ChainFkSolverPos_recursive>(chain);
      chain_jac = std::make_unique<KDL::ChainJntToJacSolver>(chain);
      ag_kdl = -KDL::Twist(g_B_kdl, KDL::Vector::Zero());
      rne_X.assign(chain.getNrOfSegments(), KDL::Frame::Identity());
      rne_S.assign(chain.getNrOfSegments(), KDL::Twist::Zero());
      rne_f0.assign(chain.getNrOfSegments(), KDL::Wrench::Zero());
      rne_f1.assign(chain.getNrOfSegments(), KDL::Wrench::Zero());
      jac_columns.assign(chain.getNrOfJoints(), KDL::Twist::Zero());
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
  // ID(q, qd, 0) (the bias c + G) in the same pass: the segment poses, joint twists, velocities and
  // v x (I v) do not depend on qdd, so they are computed once for both. Every quantity is the same
  // sequence of KDL operations as in KDL's RNE solvers (ChainIdSolver_RNE, and TreeIdSolver_RNE on
  // a tree that is a chain), so each result equals theirs bit for bit (tests/sim: RobotModel tests),
  // without the tree solver's std::map lookups by segment name and at the cost of ~1.3 passes
  // instead of two.
  void ChainRne(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
                const Eigen::Ref<const Eigen::VectorXd>& qdd, Eigen::Ref<Eigen::VectorXd> tau1,
                Eigen::Ref<Eigen::VectorXd>* tau0) const {
    const unsigned ns = chain.getNrOfSegments();
    const bool both = tau0 != nullptr;
    KDL::Twist v, a0, a1;
    unsigned j = 0;
    for (unsigned i = 0; i < ns; ++i) {
      const KDL::Segment& seg = chain.getSegment(i);
      double q_ = 0.0, qd_ = 0.0, qdd_ = 0.0;
      if (seg.getJoint().getType() != KDL::Joint::None) {
        q_ = q[j];
        qd_ = qd[j];
        qdd_ = qdd[j];
        ++j;
      }
      KDL::Frame& X = rne_X[i];
      KDL::Twist& S = rne_S[i];
      X = seg.pose(q_);
      const KDL::Twist vj = X.M.Inverse(seg.twist(q_, qd_));
      S = X.M.Inverse(seg.twist(q_, 1.0));
      if (i == 0) {
        v = vj;
        const KDL::Twist a_parent = X.Inverse(ag_kdl);
        a1 = a_parent + S * qdd_ + v * vj;
        if (both) a0 = a_parent + S * 0.0 + v * vj;
      } else {
        v = X.Inverse(v) + vj;
        a1 = X.Inverse(a1) + S * qdd_ + v * vj;
        if (both) a0 = X.Inverse(a0) + S * 0.0 + v * vj;
      }
      const KDL::RigidBodyInertia& I = seg.getInertia();
      const KDL::Wrench vIv = v * (I * v);
      rne_f1[i] = I * a1 + vIv;
      if (both) rne_f0[i] = I * a0 + vIv;
    }
    int k = static_cast<int>(j) - 1;
    for (int i = static_cast<int>(ns) - 1; i >= 0; --i) {
      const unsigned u = static_cast<unsigned>(i);
      if (chain.getSegment(u).getJoint().getType() != KDL::Joint::None) {
        tau1[k] = KDL::dot(rne_S[u], rne_f1[u]);
        if (both) (*tau0)[k] = KDL::dot(rne_S[u], rne_f0[u]);
        --k;
      }
      if (i != 0) {
        rne_f1[u - 1] = rne_f1[u - 1] + rne_X[u] * rne_f1[u];
        if (both) rne_f0[u - 1] = rne_f0[u - 1] + rne_X[u] * rne_f0[u];
      }
    }
  }
  KDL::Twist ag_kdl = KDL::Twist::Zero();
  mutable std::vector<KDL::Frame> rne_X;
  mutable std::vector<KDL::Twist> rne_S, jac_columns;
  mutable std::vector<KDL::Wrench> rne_f0, rne_f1;

  // X_BL of the chain's first `segments` segments in `frame`, and the Jacobian of that frame's origin
  // (KDL's convention: columns are twists in B, reference point at the link origin) in jac_kdl, in
  // one pass: the same KDL operations as ChainFkSolverPos_recursive followed by ChainJntToJacSolver
  // (equal bit for bit), without the second walk down the chain and without moving the reference
  // point of the columns not reached yet (zero).
  void ChainFrameAndJacobian(int segments) const {
    KDL::Frame T = KDL::Frame::Identity();
    KDL::Twist t = KDL::Twist::Zero();
    unsigned j = 0;
    for (unsigned i = 0; i < static_cast<unsigned>(segments); ++i) {
      const KDL::Segment& seg = chain.getSegment(i);
      const bool moves = seg.getJoint().getType() != KDL::Joint::None;
      const KDL::Frame total = T * seg.pose(moves ? q_kdl(j) : 0.0);
      if (moves) t = T.M * seg.twist(q_kdl(j), 1.0);
      const KDL::Vector d = total.p - T.p;
      for (unsigned c = 0; c < j; ++c) jac_columns[c] = jac_columns[c].RefPoint(d);
      if (moves) jac_columns[j++] = t;
      T = total;
    }
    frame = T;
    jac_kdl.data.setZero();
    for (unsigned c = 0; c < j; ++c) jac_kdl.setColumn(c, jac_columns[c]);
  }

  mutable std::vector<KDL::Vector> scratch_axis, scratch_origin, scratch_moment;
  mutable std::vector<double> scratch_mass;
  mutable std::vector<unsigned> scratch_segment;
  mutable std::vector<bool> scratch_revolute;
  KDL::Vector g_B_kdl = KDL::Vector::Zero();

  void Load(const Eigen::Ref<const Eigen::VectorXd>& q) const {
    REFSHAPE_DEMAND(q.size() == q_kdl.data.size());
    q_kdl.data = q;
  }

  // X_BL in `frame`.
  void LinkFrame(const Eigen::Ref<const Eigen::VectorXd>& q, int link_index) const {
    REFSHAPE_DEMAND(link_index >= 0 && link_index < static_cast<int>(segment_names.size()));
    Load(q);
    const int pos = chain_fk ? chain_position[static_cast<std::size_t>(link_index)] : 0;
    [[maybe_unused]] const int rc = pos > 0 ? chain_fk->JntToCart(q_kdl, frame, pos)
                                            : fk->JntToCart(q_kdl, frame, segment_names[link_index]);
    REFSHAPE_DEMAND(rc >= 0);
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
  impl_->LinkFrame(q, link_index);
  return impl_->options.X_WB * FromKdl(impl_->frame);
}

Eigen::Vector3d RobotModel::PointPosition(const Eigen::Ref<const Eigen::VectorXd>& q,
                                          int link_index, const Eigen::Vector3d& p_LP) const {
  return LinkPose(q, link_index) * p_LP;
}

void RobotModel::PointPositionAndJacobian(
    const Eigen::Ref<const Eigen::VectorXd>& q, int link_index, const Eigen::Vector3d& p_LP,
    Eigen::Vector3d* p_WP, Eigen::Ref<Eigen::Matrix<double, 3, Eigen::Dynamic>> J_WP) const {
  const Impl& m = *impl_;
  REFSHAPE_DEMAND(J_WP.cols() == num_dofs());
  REFSHAPE_DEMAND(link_index >= 0 && link_index < num_links());
  const int pos = m.chain_jac ? m.chain_position[static_cast<std::size_t>(link_index)] : 0;
  if (pos > 0) {
    m.Load(q);
    m.ChainFrameAndJacobian(pos);
  } else {
    m.LinkFrame(q, link_index);
    [[maybe_unused]] const int rc = m.jac->JntToJac(m.q_kdl, m.jac_kdl, m.segment_names[link_index]);
    REFSHAPE_DEMAND(rc >= 0);
  }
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
    m.ChainRne(q, qd, qdd, tau, nullptr);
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
    m.ChainRne(q, qd, qdd, tau, &bias);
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
