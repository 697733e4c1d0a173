#include "refshape/sim/plant.h"

#include <BulletCollision/CollisionShapes/btCapsuleShape.h>
#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletCollision/NarrowPhaseCollision/btPersistentManifold.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyGearConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <btBulletDynamicsCommon.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <cmath>
#include <limits>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>

#include "refshape/io/config_archive.h"
#include "refshape/io/demand.h"
#include "refshape/io/input_error.h"
#include "refshape/io/limits.h"
#include "refshape/io/mesh_file.h"
#include "refshape/sim/obstacle_motion.h"
#include "refshape/sim/robot_profile.h"
#include "refshape/sim/soft_tissue.h"

#ifndef BT_USE_DOUBLE_PRECISION
#error "refshape's plant must be built against Bullet's double-precision (float64) build"
#endif

namespace refshape::sim {
namespace {

constexpr double kShapeMargin = 0.001;  // [m] boxes, cylinders, hulls (Bullet's 0.04 default is huge)
// Bullet clamps every joint speed to this [rad/s or m/s] (its default, set explicitly).
constexpr double kMaxCoordinateVelocity = 100.0;

btVector3 ToBt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
Eigen::Vector3d ToEigen(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }

btTransform ToBt(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.linear());
  return btTransform(btQuaternion(q.x(), q.y(), q.z(), q.w()), ToBt(X.translation()));
}

// Bullet's basis as it is (it is a rotation to rounding: Bullet makes it from a unit quaternion).
// Read several times a tick (the sensed fingertip, the pose record): a copy, not the round trip
// through a quaternion it once was (matrix -> quaternion -> normalise -> matrix, ~170 instructions,
// and a second rounding of the same rotation).
Eigen::Isometry3d ToEigen(const btTransform& T) {
  Eigen::Isometry3d X;
  const btMatrix3x3& R = T.getBasis();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) X.matrix()(r, c) = R[r][c];
  X.translation() = ToEigen(T.getOrigin());
  X.matrix().row(3) << 0.0, 0.0, 0.0, 1.0;
  return X;
}

btQuaternion ToBtQuat(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  return btQuaternion(q.x(), q.y(), q.z(), q.w());
}

void CheckMaterial(const ContactMaterial& m, const std::string& who) {
  if (!(m.stiffness > 0) || std::isnan(m.stiffness))
    throw std::invalid_argument(who + ": contact stiffness " + std::to_string(m.stiffness) +
                                " is not allowed; allowed: > 0 N/m (inf = rigid)");
  if (!(m.damping >= 0) || !std::isfinite(m.damping))
    throw std::invalid_argument(who + ": contact damping " + std::to_string(m.damping) +
                                " is not allowed; allowed: finite >= 0 N s/m");
  if (!(m.friction >= 0) || !std::isfinite(m.friction))
    throw std::invalid_argument(who + ": friction " + std::to_string(m.friction) +
                                " is not allowed; allowed: finite >= 0");
  if (!(m.travel > 0))
    throw std::invalid_argument(who + ": travel " + std::to_string(m.travel) +
                                " is not allowed; allowed: > 0 m (inf = no end stop)");
}

// Bullet's default adds the two bodies' dampings. Two visco-elastic layers in series (a silicone dome
// on wood, skin on the rigid dome) do not: the pair's deflection splits in proportion to the
// compliances, x_A = k_B / (k_A + k_B) x, so the dissipated power c_A x_A'^2 + c_B x_B'^2 gives the
// equivalent damping c_pair = c_A (k_B / (k_A + k_B))^2 + c_B (k_A / (k_A + k_B))^2. A rigid body
// (k infinite) then contributes nothing and its partner's own damping applies; equal layers give c/2,
// as two equal dampers in series.
btScalar SeriesContactDamping(const btCollisionObject* a, const btCollisionObject* b) {
  const bool ca = a->getCollisionFlags() & btCollisionObject::CF_HAS_CONTACT_STIFFNESS_DAMPING;
  const bool cb = b->getCollisionFlags() & btCollisionObject::CF_HAS_CONTACT_STIFFNESS_DAMPING;
  if (ca && !cb) return a->getContactDamping();
  if (cb && !ca) return b->getContactDamping();
  const btScalar ka = a->getContactStiffness(), kb = b->getContactStiffness();
  const btScalar wa = kb / (ka + kb), wb = ka / (ka + kb);
  return a->getContactDamping() * wa * wa + b->getContactDamping() * wb * wb;
}

void InstallSeriesDamping() {
  static std::once_flag once;
  std::call_once(once, [] { gCalculateCombinedContactDampingCallback = &SeriesContactDamping; });
}

// The forearm's soft tissue over bone (soft_tissue.h), as Bullet's per-point contact row. Bullet's
// compliant contact is a linear spring through the origin (F = k depth per point); the tissue law is
// not linear, so every contact point of a forearm gets, when the narrow phase adds or refreshes it,
// the law LINEARISED at the overlap predicted for the step's end, delta_p = delta_0 + h delta'_0
// (delta'_0 from both bodies' velocities at the point): F = F_p + k_t (delta - delta_p) + c delta',
// with F_p the pair's force at delta_p (the tissue's share d of it in series with the other body,
// SplitInSeries, the dome's end stop included) and k_t the pair's tangent stiffness there. As
// Bullet's soft row (v_sep + cfm F = erp delta_0 / h after the solve, per point) that is
//   cfm = 1 / (h k_t + c),   erp = (F_p + k_t (delta_0 - delta_p)) h / (delta_0 (h k_t + c)):
// an implicit (linearised backward-Euler) step of the law, exact at rest. The viscoelastic tissue
// keeps a state per indenter (ViscoelasticTissue::State: its relaxing branch and the surface), advanced
// once per substep when the point is refreshed; its step law F = max(0, a F_e(d) + b) has no damper
// (c is the dome's share only), and Bullet's unilateral row gives F >= 0: when the law would pull, the
// indenter leaves the surface, which recovers on its own. Kelvin-Voigt: a = 1, b = 0 and c the
// tissue's damper. A secant spring (k = F_0 / delta_0) would lag the stiffening, and is unstable
// beyond half the thickness (the tangent exceeds twice the secant there).
struct TissueContact {
  bool is_tissue = true;  // false: a box's (the dome's end stop only, ApplyDomeStop)
  TissueModel model = TissueModel::kViscoelasticHertz;
  ForearmConfig config;  // its tissue keys
  double damping = 0.0;  // [N s/m] of the tissue (Kelvin-Voigt)
  double h = 1e-3;       // the substep [s]
  double now = 0.0;      // plant time at the start of the current substep [s]
  // The compliant layers' end stops (ContactMaterial::travel) by material object (the plant's table).
  const std::vector<std::pair<const btCollisionObject*, double>>* travels = nullptr;
  // One state per indenter: the robot collider and the child shape of its compound (reserved at setup).
  struct Pair {
    const btCollisionObject* other = nullptr;
    int child = -1;
    ViscoelasticTissue law;
    ViscoelasticTissue::State state;
    double depth = 0.0, compression = 0.0;  // the split of the point's overlap at the substep's start
    // The tangential contact (TangentialContact): the robot point's tangential displacement from the
    // tissue's since it stuck [m, world], the force it gives on the robot [N, world] and where, the
    // robot's contact slot; applied on the next substep.
    btVector3 u_t{0, 0, 0}, F_t{0, 0, 0}, p_robot{0, 0, 0}, p_tissue{0, 0, 0};
    double normal_force = 0.0;  // the tissue's force at the substep's start [N]
    double t_force = -1.0;      // when F_t was computed [s]
    bool has_force = false;
  };
  std::vector<Pair> pairs;
  // Scratch of the multibody contact Jacobian (sized once, then reused: no allocation per step).
  std::vector<btScalar> jac;
  btAlignedObjectArray<btScalar> scratch_r;
  btAlignedObjectArray<btVector3> scratch_v;
  btAlignedObjectArray<btMatrix3x3> scratch_m;

  Pair* Find(const btCollisionObject* other, int child) {
    for (Pair& p : pairs)
      if (p.other == other && p.child == child) return &p;
    return nullptr;
  }
  double Travel(const btCollisionObject* material) const {
    if (travels)
      for (const auto& [o, t] : *travels)
        if (o == material) return t;
    return std::numeric_limits<double>::infinity();
  }
};

// Velocity of the body's material point at p along n [m/s] (a robot link or the forearm): the
// multibody's from its contact Jacobian (the row the solver builds), a rigid body's directly.
double NormalVelocity(const btCollisionObject* o, const btVector3& p, const btVector3& n,
                      TissueContact* scratch) {
  if (const auto* c = btMultiBodyLinkCollider::upcast(o)) {
    const btMultiBody* mb = c->m_multiBody;
    const int n_vel = 6 + mb->getNumDofs();
    if (static_cast<int>(scratch->jac.size()) < n_vel) scratch->jac.resize(static_cast<std::size_t>(n_vel));
    mb->fillContactJacobianMultiDof(c->m_link, p, n, scratch->jac.data(), scratch->scratch_r,
                                    scratch->scratch_v, scratch->scratch_m);
    const btScalar* v = mb->getVelocityVector();
    double sum = 0.0;
    for (int i = 0; i < n_vel; ++i) sum += scratch->jac[static_cast<std::size_t>(i)] * v[i];
    return sum;
  }
  if (const auto* rb = btRigidBody::upcast(o))
    return rb->getVelocityInLocalPoint(p - rb->getCenterOfMassPosition()).dot(n);
  return 0.0;
}

// The material point's full velocity at p [m/s, world] (three rows of NormalVelocity).
btVector3 PointVelocity(const btCollisionObject* o, const btVector3& p, TissueContact* scratch) {
  return btVector3(NormalVelocity(o, p, btVector3(1, 0, 0), scratch), NormalVelocity(o, p, btVector3(0, 1, 0), scratch),
                   NormalVelocity(o, p, btVector3(0, 0, 1), scratch));
}

// The user pointer of a robot collider whose compound shape holds the shapes of lumped contact links
// (PhysicsConfig::contact_links): per child shape of the compound, the contact slot its points report
// to and the object that carries its material (a contact link's material proxy; null: the collider's).
struct ChildContacts {
  std::vector<int> slot;
  std::vector<const btCollisionObject*> material;
};

const ChildContacts* ChildContactsOf(const btCollisionObject* o) {
  if (!btMultiBodyLinkCollider::upcast(o)) return nullptr;  // obstacles' user pointers are tissues
  return static_cast<const ChildContacts*>(o->getUserPointer());
}

// An obstacle's contact data (the rigid bodies' user pointer: a forearm's tissue or a box's), or null.
TissueContact* ObstacleContactOf(const btCollisionObject* o) {
  if (btMultiBodyLinkCollider::upcast(o)) return nullptr;
  return static_cast<TissueContact*>(o->getUserPointer());
}
// The forearm's tissue, or null.
TissueContact* TissueOf(const btCollisionObject* o) {
  TissueContact* t = ObstacleContactOf(o);
  return t && t->is_tissue ? t : nullptr;
}

// The object whose material governs a contact point on child shape `child` of o.
const btCollisionObject* MaterialOf(const btCollisionObject* o, int child) {
  const ChildContacts* cc = ChildContactsOf(o);
  if (!cc || child < 0 || child >= static_cast<int>(cc->material.size())) return o;
  const btCollisionObject* m = cc->material[static_cast<std::size_t>(child)];
  return m ? m : o;
}

// The pair's material of a point as Bullet's narrow phase computes it for two colliders
// (btManifoldResult::addContactPoint, through the same combiner callbacks), from the objects that
// carry the two shapes' materials: a lumped contact link's point is what its own collider's would be.
void CombineMaterials(btManifoldPoint& cp, const btCollisionObject* a, const btCollisionObject* b) {
  cp.m_combinedFriction = gCalculateCombinedFrictionCallback(a, b);
  cp.m_combinedRestitution = gCalculateCombinedRestitutionCallback(a, b);
  cp.m_combinedRollingFriction = gCalculateCombinedRollingFrictionCallback(a, b);
  cp.m_combinedSpinningFriction = gCalculateCombinedSpinningFrictionCallback(a, b);
  if ((a->getCollisionFlags() | b->getCollisionFlags()) &
      btCollisionObject::CF_HAS_CONTACT_STIFFNESS_DAMPING) {
    cp.m_combinedContactDamping1 = gCalculateCombinedContactDampingCallback(a, b);
    cp.m_combinedContactStiffness1 = gCalculateCombinedContactStiffnessCallback(a, b);
    cp.m_contactPointFlags |= BT_CONTACT_FLAG_CONTACT_STIFFNESS_DAMPING;
  } else {
    cp.m_contactPointFlags &= ~BT_CONTACT_FLAG_CONTACT_STIFFNESS_DAMPING;
  }
}

// The radius of curvature of the robot's shape at a tissue contact [m]: a sphere's or capsule's
// radius, a cylinder's; another shape (a box, a hull) counts as the 10 mm dome.
double IndenterRadius(const btCollisionShape* shape) {
  if (shape) {
    switch (shape->getShapeType()) {
      case SPHERE_SHAPE_PROXYTYPE: return static_cast<const btSphereShape*>(shape)->getRadius();
      case CAPSULE_SHAPE_PROXYTYPE: return static_cast<const btCapsuleShape*>(shape)->getRadius();
      case CYLINDER_SHAPE_PROXYTYPE:
        return static_cast<const btCylinderShape*>(shape)->getRadius();
      default: break;
    }
  }
  return 0.010;
}

// a, b: the point's two colliders (body 0 and 1); ma, mb: the objects carrying their materials;
// sa, sb: the two (child) shapes the point lies on.
void ApplyTissueLaw(btManifoldPoint& cp, const btCollisionObject* a, const btCollisionObject* b,
                    const btCollisionObject* ma, const btCollisionObject* mb,
                    const btCollisionShape* sa, const btCollisionShape* sb) {
  TissueContact* tissue = TissueOf(a);
  const btCollisionObject* other = b;
  const btCollisionObject* other_material = mb;
  const btCollisionShape* other_shape = sb;
  int other_child = cp.m_index1;
  if (!tissue) {
    tissue = TissueOf(b);
    other = a;
    other_material = ma;
    other_shape = sa;
    other_child = cp.m_index0;
  }
  if (!tissue) return;
  const bool other_compliant =
      other_material->getCollisionFlags() & btCollisionObject::CF_HAS_CONTACT_STIFFNESS_DAMPING;
  Indenter ind;
  if (other_compliant) {
    ind.k = other_material->getContactStiffness();
    ind.travel = tissue->Travel(other_material);
  }
  const double c_o = other_compliant ? other_material->getContactDamping() : 0.0;
  const double h = tissue->h;
  TissueContact::Pair* pair = tissue->Find(other, other_child);
  if (!pair) {
    TissueContact::Pair p;
    p.other = other;
    p.child = other_child;
    p.law = tissue->config.viscoelastic(IndenterRadius(other_shape));
    p.state.t = tissue->now;
    tissue->pairs.push_back(p);
    pair = &tissue->pairs.back();
  }
  const double delta0 = std::max(0.0, -static_cast<double>(cp.getDistance()));
  // The overlap's rate -(v_A - v_B) . n_B (A = body 0 of the point) and the step's end estimate.
  const double rate =
      delta0 > 0 ? -(NormalVelocity(a, cp.getPositionWorldOnA(), cp.m_normalWorldOnB, tissue) -
                     NormalVelocity(b, cp.getPositionWorldOnB(), cp.m_normalWorldOnB, tissue))
                 : 0.0;
  const double delta = std::max(0.0, delta0 + h * rate);
  const TissueLaw& e = pair->law.elastic;
  StepLaw step;  // Kelvin-Voigt: F_e itself
  double c_tissue = tissue->damping;
  if (tissue->model == TissueModel::kViscoelasticHertz) {
    // A point refreshed twice in one narrow phase sees dt = 0 the second time: the same state.
    const SeriesSplit now = pair->law.Advance(&pair->state, tissue->now, delta0, ind);
    pair->depth = now.depth;
    pair->compression = now.compression;
    pair->normal_force = now.force;
    step = pair->law.Step(pair->state, h);
    c_tissue = 0.0;
  } else {
    const SeriesSplit now = SplitInSeries(e, step, delta0, ind);
    pair->depth = now.depth;
    pair->compression = now.compression;
    pair->normal_force = now.force;
  }
  const SeriesSplit p = SplitInSeries(e, step, delta, ind);
  const double k_t = p.stiffness;
  // Damping of two layers in series (SeriesContactDamping), with the two tangent stiffnesses.
  double c = c_tissue;
  if (!ind.rigid()) {
    const double kt = p.tissue_stiffness, ki = p.indenter_stiffness;
    const double wt = kt > 0 ? ki / (kt + ki) : 1.0, wo = kt > 0 ? kt / (kt + ki) : 0.0;
    c = c_tissue * wt * wt + (p.compression < ind.travel ? c_o : 0.0) * wo * wo;
  }
  const double denom = std::max(h * k_t + c, 1e-12);
  cp.m_contactCFM = 1.0 / denom;
  cp.m_contactERP = delta0 > 0 ? (p.force + k_t * (delta0 - delta)) * h / (delta0 * denom) : 0.0;
  cp.m_contactPointFlags |= BT_CONTACT_FLAG_HAS_CONTACT_CFM | BT_CONTACT_FLAG_HAS_CONTACT_ERP;

  // The tangential contact. Bullet's friction rows are rigid in the tangent plane (no compliance):
  // a contact that does not slip holds the two material points together, so the tissue's 2 kg body on
  // its mount is dragged along by every micrometre of the robot's sideways motion, and the tangential
  // force goes to its Coulomb limit (measured: 0.6 x the normal force in a head-on press). Soft tissue
  // shears: Mindlin's tangential stiffness of a sphere on an elastic half-space, k_t = 8 G a / (2 - nu),
  // is 2 (1 - nu) / (2 - nu) = 2/3 of the normal tangent stiffness for nu = 1/2 (Johnson, Contact
  // Mechanics, 1985, ch. 7). So: no Bullet friction on a tissue point; a tangential spring k_t on the
  // robot point's tangential displacement from the tissue's since it stuck, capped at Coulomb's mu N
  // (then it slips), applied as a pair of forces on the next substep (explicit; k_t capped at
  // kMaxTangentialStiffness, reached only near the bone).
  const double mu = cp.m_combinedFriction;
  cp.m_combinedFriction = 0.0;
  const double N = pair->normal_force;
  const bool robot_is_a = other == a;
  const btVector3 p_robot = robot_is_a ? cp.getPositionWorldOnA() : cp.getPositionWorldOnB();
  const btVector3 p_tissue = robot_is_a ? cp.getPositionWorldOnB() : cp.getPositionWorldOnA();
  if (!(N > 0) || !(delta0 > 0)) {
    pair->u_t.setZero();
    pair->has_force = false;
    return;
  }
  const btVector3 n = cp.m_normalWorldOnB;
  btVector3 v = PointVelocity(other, p_robot, tissue) - PointVelocity(robot_is_a ? b : a, p_tissue, tissue);
  v -= n * n.dot(v);
  btVector3 u = pair->u_t - n * n.dot(pair->u_t) + v * h;  // in the current tangent plane
  constexpr double kMaxTangentialStiffness = 1e4;           // [N/m]
  const double kt = std::min(2.0 / 3.0 * e.ContactStiffness(pair->depth), kMaxTangentialStiffness);
  const double limit = mu * N;
  if (kt * u.length() > limit) u *= limit / (kt * u.length());  // slipping
  pair->u_t = u;
  pair->F_t = -kt * u;  // on the robot
  pair->p_robot = p_robot;
  pair->p_tissue = p_tissue;
  pair->t_force = tissue->now;
  pair->has_force = true;
}

// The robot's compliant layer (the dome) against a box: Bullet's linear series contact (k_pair =
// k_l k_b / (k_l + k_b)) as long as the dome's share of the overlap, x = delta k_b / (k_l + k_b), is
// within its end stop (ContactMaterial::travel); beyond it the dome is the rigid sensor body
// (Indenter::kStopStiffness) in series with the box, as one implicit row linearised at the overlap
// predicted for the step's end (as ApplyTissueLaw). Below the stop nothing is changed.
void ApplyDomeStop(btManifoldPoint& cp, const btCollisionObject* a, const btCollisionObject* b,
                   const btCollisionObject* ma, const btCollisionObject* mb) {
  TissueContact* box = ObstacleContactOf(a);
  const btCollisionObject* link_material = mb;
  if (!box) {
    box = ObstacleContactOf(b);
    link_material = ma;
  }
  if (!box || box->is_tissue) return;
  const double travel = box->Travel(link_material);
  if (!std::isfinite(travel) ||
      !(link_material->getCollisionFlags() & btCollisionObject::CF_HAS_CONTACT_STIFFNESS_DAMPING))
    return;
  const btCollisionObject* box_material = link_material == mb ? ma : mb;
  const double k_l = link_material->getContactStiffness();
  const double k_b = box_material->getCollisionFlags() & btCollisionObject::CF_HAS_CONTACT_STIFFNESS_DAMPING
                         ? static_cast<double>(box_material->getContactStiffness())
                         : std::numeric_limits<double>::infinity();
  const double delta0 = std::max(0.0, -static_cast<double>(cp.getDistance()));
  if (!(delta0 > 0)) return;
  const double rate = -(NormalVelocity(a, cp.getPositionWorldOnA(), cp.m_normalWorldOnB, box) -
                        NormalVelocity(b, cp.getPositionWorldOnB(), cp.m_normalWorldOnB, box));
  const double delta = std::max(0.0, delta0 + box->h * rate);
  const double share = std::isfinite(k_b) ? k_b / (k_l + k_b) : 1.0;
  if (delta * share <= travel) return;  // the dome within its travel: Bullet's linear row
  const double K = Indenter::kStopStiffness;
  const double x = std::isfinite(k_b) ? (k_b * delta - k_l * travel + K * travel) / (k_b + K) : delta;
  const double F = k_l * travel + K * (x - travel);
  const double k_t = std::isfinite(k_b) ? k_b * K / (k_b + K) : K;
  const double c = cp.m_combinedContactDamping1;
  const double denom = std::max(box->h * k_t + c, 1e-12);
  cp.m_contactCFM = 1.0 / denom;
  cp.m_contactERP = (F + k_t * (delta0 - delta)) * box->h / (delta0 * denom);
  cp.m_contactPointFlags |= BT_CONTACT_FLAG_HAS_CONTACT_CFM | BT_CONTACT_FLAG_HAS_CONTACT_ERP;
}

// Bullet calls this for every point it adds or refreshes on a pair in which one collider has
// CF_CUSTOM_MATERIAL_CALLBACK (the forearm; a robot collider holding lumped contact links), after
// it has combined the two colliders' materials. The point's child indices (m_index0/1, of the
// manifold's body 0 and 1, as the callback's wrappers) name the compound's child shape it lies on.
bool OnContactAdded(btManifoldPoint& cp, const btCollisionObjectWrapper* w0, int, int,
                    const btCollisionObjectWrapper* w1, int, int) {
  const btCollisionObject* a = w0->getCollisionObject();
  const btCollisionObject* b = w1->getCollisionObject();
  const btCollisionObject* ma = MaterialOf(a, cp.m_index0);
  const btCollisionObject* mb = MaterialOf(b, cp.m_index1);
  if (ma != a || mb != b) CombineMaterials(cp, ma, mb);
  ApplyTissueLaw(cp, a, b, ma, mb, w0->getCollisionShape(), w1->getCollisionShape());
  ApplyDomeStop(cp, a, b, ma, mb);
  return true;
}

void InstallContactCallback() {
  static std::once_flag once;
  std::call_once(once, [] { gContactAddedCallback = &OnContactAdded; });
}

void ApplyMaterial(btCollisionObject* o, const ContactMaterial& m) {
  o->setFriction(m.friction);
  o->setRollingFriction(0.0);
  o->setSpinningFriction(0.0);
  if (std::isfinite(m.stiffness)) {
    o->setContactStiffnessAndDamping(m.stiffness, m.damping);
  } else {
    // Rigid: infinite stiffness in series; its damping still adds to a compliant partner's.
    o->setContactStiffnessAndDamping(BT_LARGE_FLOAT, m.damping);
    o->setCollisionFlags(o->getCollisionFlags() &
                         ~btCollisionObject::CF_HAS_CONTACT_STIFFNESS_DAMPING);
  }
}

void CheckConfig(const PhysicsConfig& c) {
  io::ValidateConfigOrThrow(c, "PhysicsConfig");  // the ranges PhysicsConfig::Serialize declares
  // The plant-only settings (not in the scenario's schema).
  if (!(c.contact_breaking_threshold > 0 && c.contact_breaking_threshold < 0.1))
    throw std::invalid_argument("PhysicsConfig.contact_breaking_threshold = " +
                                std::to_string(c.contact_breaking_threshold) +
                                " is not allowed; allowed: 0 < value < 0.1 m");
  CheckMaterial(c.link_material, "PhysicsConfig.link_material");
}

// Bullet's gContactBreakingThreshold is one global for the whole process: set it once, and refuse
// a later Plant that asks for a different value (changing it under a running plant in another
// thread would be a data race and would silently change that plant's physics).
void SetBreakingThreshold(double value) {
  static std::mutex m;
  static std::optional<double> set_value;
  std::lock_guard<std::mutex> lock(m);
  if (!set_value) {
    gContactBreakingThreshold = value;
    set_value = value;
  } else if (*set_value != value) {
    throw std::invalid_argument(
        "PhysicsConfig.contact_breaking_threshold = " + std::to_string(value) +
        " differs from the value already used in this process (" + std::to_string(*set_value) +
        "); Bullet keeps it in a process-wide global; allowed: the same value for every Plant");
  }
}

// A joint-limit constraint whose two rows are only created when the joint can reach a limit
// within this step. Far from both limits the rows would carry zero impulse (they are unilateral and
// speculative), yet each costs an O(n) articulated-body pass when it is set up: measured, the 46 idle
// limit rows of the 23-DoF robot were ~40 % of its step. A joint moves at most
// kMaxCoordinateVelocity * h per step, so skipping beyond that distance (plus 0.05 of slack)
// changes nothing.
class NearLimitConstraint final : public btMultiBodyJointLimitConstraint {
 public:
  NearLimitConstraint(btMultiBody* body, int link, double lower, double upper)
      : btMultiBodyJointLimitConstraint(body, link, lower, upper), link_(link) {}
  void createConstraintRows(btMultiBodyConstraintArray& rows, btMultiBodyJacobianData& data,
                            const btContactSolverInfo& info) override {
    const double q = m_bodyA->getJointPos(link_);
    const double reach = kMaxCoordinateVelocity * info.m_timeStep + 0.05;
    if (q - m_lowerBound > reach && m_upperBound - q > reach) return;
    btMultiBodyJointLimitConstraint::createConstraintRows(rows, data, info);
  }

 private:
  int link_;
};

// Principal COM frame of a link: X_LC = inertial origin * R, with I = R diag(I_diag) R^T.
void PrincipalFrame(const Inertial& in, Eigen::Isometry3d* X_LC, Eigen::Vector3d* I_diag) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(in.inertia);
  Eigen::Matrix3d R = es.eigenvectors();
  Eigen::Vector3d e = es.eigenvalues().cwiseMax(0.0);
  if (in.inertia.isDiagonal(0.0)) {  // keep the URDF axes when there is nothing to diagonalise
    R.setIdentity();
    e = in.inertia.diagonal().cwiseMax(0.0);
  }
  if (R.determinant() < 0) R.col(2) = -R.col(2);
  *X_LC = in.origin;
  X_LC->linear() = in.origin.linear() * R;
  *I_diag = e;
}

}  // namespace

struct Plant::Impl {
  enum class ObstacleKind { kBox, kForearm };
  struct Obstacle {
    ObstacleKind kind = ObstacleKind::kBox;
    std::unique_ptr<btCollisionShape> shape;
    std::unique_ptr<btRigidBody> body;
    ForearmConfig forearm;  // kForearm only
    AnchorProfile anchor_profile;  // kForearm only; empty: the config's motion
    ObstacleMotion motion;         // kForearm only: the config's motion
    std::unique_ptr<TissueContact> tissue;  // kForearm only (the collider's user pointer)
    Eigen::Vector3d p_WA0 = Eigen::Vector3d::Zero();
    Eigen::Matrix3d R_WA0 = Eigen::Matrix3d::Identity();  // rest orientation
  };
  // The compliant layers' end stops (ContactMaterial::travel) by material object, for the tissue.
  std::vector<std::pair<const btCollisionObject*, double>> travels;
  void SetTravel(const btCollisionObject* o, double travel) {
    for (auto& [obj, t] : travels)
      if (obj == o) {
        t = travel;
        return;
      }
    travels.emplace_back(o, travel);
  }
  // Per contact slot (links first, then obstacles): accumulators of one Step.
  struct SlotScratch {
    Eigen::Vector3d impulse = Eigen::Vector3d::Zero();
    Eigen::Vector3d weighted_point = Eigen::Vector3d::Zero();
    Eigen::Vector3d weighted_normal = Eigen::Vector3d::Zero();
    double weight = 0.0, penetration = 0.0;
    double tissue_depth = 0.0, dome_compression = 0.0;  // at the deepest point
    int points = 0;
  };

  struct Mimic {
    int follower, leader;  // joint indices
    double multiplier, offset;
  };
  struct Servo {
    int link;  // Bullet link of the joint
    double target, stiffness, damping, effort;
  };

  PhysicsConfig config;
  RobotDescription description;  // as given: what LinkPose, LinkContact and description() index
  // What Bullet simulates: `description` itself, or with its rigid parts lumped
  // (PhysicsConfig::lump_rigid_links). Bullet link b - 1 is built link b (0 = base).
  RobotDescription built;
  std::vector<int> host;                 // per description link: the built link it is part of
  std::vector<Eigen::Isometry3d> X_HL;   // per description link: its frame in its host's link frame
  std::vector<int> built_slot;           // per built link: its description link (its contact slot)
  // Per description link: the slot of its contact reading (its own for a built link and a lumped
  // contact link, else that of the contact link or built link it is merged into).
  std::vector<int> contact_owner;
  // Per built link: the description link of each of its collision shapes, in compound child order.
  std::vector<std::vector<int>> child_link;
  // Per description link: the object carrying a lumped contact link's material (null for others).
  std::vector<btCollisionObject*> material_proxy;
  std::vector<Mimic> mimic;
  std::vector<int> dof_joint;   // built joint index per dof
  std::vector<Servo> servos;    // joints held by the plant's own position loop (not dofs)
  std::vector<Eigen::Isometry3d> X_LC, X_CL;  // per built link: principal COM frame in L, inverse
  // Per description link: its frame in its host's COM frame, X_CL[host] X_HL, a constant (LinkPose
  // is then one product a call: it is read several times a tick, by the sensing and the pose record).
  std::vector<Eigen::Isometry3d> X_CH;

  // Declaration order = reverse destruction order: the world goes first (see ~Impl).
  std::unique_ptr<btDefaultCollisionConfiguration> collision_config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<btMultiBodyConstraintSolver> solver;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::unique_ptr<btMultiBody> body;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
  std::vector<btMultiBodyLinkCollider*> link_collider;  // per built link with geometry, else null
  std::vector<btMultiBodyLinkCollider*> body_collider;  // per built link: its collider or sentinel
  std::vector<std::unique_ptr<btCollisionObject>> proxies;  // material proxies (never in the world)
  std::vector<std::unique_ptr<ChildContacts>> child_contacts;  // colliders' user pointers
  std::vector<std::unique_ptr<btMultiBodyConstraint>> limits;  // joint limits and mimic gears
  std::vector<Obstacle> obstacles;
  std::unique_ptr<btMultiBodyDynamicsWorld> world;

  Eigen::VectorXd q, qd, tau;
  std::vector<ContactReading> readings;
  std::vector<SlotScratch> scratch;
  btAlignedObjectArray<btQuaternion> fk_rot;
  btAlignedObjectArray<btVector3> fk_pos;
  double time = 0.0;

  ~Impl() {
    if (!world) return;
    for (auto& o : obstacles) world->removeRigidBody(o.body.get());
    for (auto& c : limits) world->removeMultiBodyConstraint(c.get());
    for (auto& c : colliders) world->removeCollisionObject(c.get());
    if (body) world->removeMultiBody(body.get());
    world.reset();
  }

  int BulletLink(int built_index) const { return built_index - 1; }  // -1 = base

  // Pose of built link b's principal COM frame. Bullet refreshes every collider's world transform
  // at the end of each step (and every built link has one, a sentinel at least), so no kinematics
  // pass of our own is needed after a step.
  Eigen::Isometry3d COMPose(int b) const {
    if (b == 0) return ToEigen(body->getBaseWorldTransform());
    return ToEigen(body_collider[b]->getWorldTransform());
  }
  // The same from forwardKinematics' cache, for placing colliders while they are being created.
  Eigen::Isometry3d CachedCOMPose(int b) const {
    if (b == 0) return ToEigen(body->getBaseWorldTransform());
    return ToEigen(body->getLink(BulletLink(b)).m_cachedWorldTransform);
  }

  btCollisionShape* Own(btCollisionShape* s) {
    shapes.emplace_back(s);
    return s;
  }

  btCollisionShape* MakeShape(const Geometry& g, const std::string& link) {
    switch (g.type) {
      case Geometry::Type::kSphere:
        return Own(new btSphereShape(g.radius));
      case Geometry::Type::kBox: {
        auto* s = new btBoxShape(ToBt(g.size * 0.5));
        s->setMargin(kShapeMargin);
        return Own(s);
      }
      case Geometry::Type::kCylinder: {
        auto* s = new btCylinderShapeZ(btVector3(g.radius, g.radius, 0.5 * g.length));
        s->setMargin(kShapeMargin);
        return Own(s);
      }
      case Geometry::Type::kMesh:
        return Own(LoadHull(g, link));
    }
    return nullptr;
  }

  // A collision mesh becomes the convex hull of its vertices (node transforms and scale applied).
  // The file is checked and bounded before assimp parses it (io/mesh_file.h).
  btCollisionShape* LoadHull(const Geometry& g, const std::string& link) {
    const io::InputLocation where{built.source, 0};
    const std::string key = "link '" + link + "' mesh";
    auto hull = std::make_unique<btConvexHullShape>();
    // Every instance of a mesh in the node tree adds its vertices; more than the limit is refused
    // (the pre-check bounds this already; kept so that the hull never depends on it).
    std::size_t vertices = 0;
    std::function<void(const aiScene&, const aiNode*, const aiMatrix4x4&, int)> visit =
        [&](const aiScene& scene, const aiNode* n, const aiMatrix4x4& T, int depth) {
          if (depth > 64)
            throw MeshInputError(g.mesh_path, where, key, "nests its nodes more than 64 deep");
          const aiMatrix4x4 Tn = T * n->mTransformation;
          for (unsigned m = 0; m < n->mNumMeshes; ++m) {
            const aiMesh* mesh = scene.mMeshes[n->mMeshes[m]];
            vertices += mesh->mNumVertices;
            if (vertices > io::limits::kMaxMeshVertices)
              throw MeshInputError(g.mesh_path, where, key,
                                   "has more than " + std::to_string(io::limits::kMaxMeshVertices) +
                                       " vertices (all its parts and instances)");
            for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
              const aiVector3D p = Tn * mesh->mVertices[v];
              hull->addPoint(btVector3(static_cast<double>(p.x) * g.mesh_scale.x(),
                                       static_cast<double>(p.y) * g.mesh_scale.y(),
                                       static_cast<double>(p.z) * g.mesh_scale.z()),
                             false);
            }
          }
          for (unsigned c = 0; c < n->mNumChildren; ++c)
            visit(scene, n->mChildren[c], Tn, depth + 1);
        };
    ImportMeshFile(g.mesh_path, aiProcess_JoinIdenticalVertices, where, key,
                   [&](const aiScene& scene) { visit(scene, scene.mRootNode, aiMatrix4x4(), 0); });
    if (hull->getNumPoints() < 4)
      throw io::InputError(where, key, g.mesh_path, "has fewer than 4 vertices", "a closed mesh");
    hull->recalcLocalAabb();
    hull->optimizeConvexHull();
    hull->setMargin(kShapeMargin);
    return hull.release();
  }

  // The world, in this order (the order objects enter Bullet is part of the determinism contract).
  void Build(const Eigen::Isometry3d& X_WB) {
    CheckTreeOrder(description);
    MakeBuiltDescription();
    CheckTreeOrder(built);
    CollectMimics();
    const std::vector<Eigen::Vector3d> I_diag = ComputePrincipalFrames();
    X_CH.resize(X_HL.size());
    for (std::size_t l = 0; l < X_HL.size(); ++l) X_CH[l] = X_CL[host[l]] * X_HL[l];
    MakeWorld();
    MakeMultiBody(X_WB, I_diag);
    CollectServos();
    for (int ji : built.MovableJoints())
      if (!IsServoOrItsFollower(ji)) dof_joint.push_back(ji);
    q = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(dof_joint.size()));
    qd = q;
    tau = q;
    body->forwardKinematics(fk_rot, fk_pos);
    AddLinkColliders();
    AddSentinelColliders();
    AddJointLimits();
    AddMimicGears();
    RefreshKinematics();
  }

  std::vector<int> servo_joints;  // built joint index per servo

  void CollectServos() {
    for (const JointServo& js : config.joint_servos) {
      const int ji = built.JointIndex(js.joint);
      const std::string who = "PhysicsConfig.joint_servos '" + js.joint + "'";
      if (ji < 0 || built.joints[ji].type == JointType::kFixed || !built.joints[ji].mimic_joint.empty())
        throw std::invalid_argument(who + " is not a movable joint of " + built.source +
                                    " that is not a <mimic> follower; allowed: such a joint");
      if (std::find(servo_joints.begin(), servo_joints.end(), ji) != servo_joints.end())
        throw std::invalid_argument(who + " is given twice; allowed: each joint once");
      if (!(js.stiffness > 0) || !std::isfinite(js.stiffness) || !(js.damping >= 0) ||
          !std::isfinite(js.damping) || !std::isfinite(js.target))
        throw std::invalid_argument(who + ": stiffness " + std::to_string(js.stiffness) + ", damping " +
                                    std::to_string(js.damping) + ", target " + std::to_string(js.target) +
                                    " are not allowed; allowed: finite, stiffness > 0, damping >= 0");
      const Joint& j = built.joints[ji];
      const double effort = j.effort_limit > 0 ? j.effort_limit : std::numeric_limits<double>::infinity();
      servos.push_back({BulletLink(j.child_link), js.target, js.stiffness, js.damping, effort});
      servo_joints.push_back(ji);
    }
  }

  bool IsServoOrItsFollower(int ji) const {
    auto servo = [&](int j) { return std::find(servo_joints.begin(), servo_joints.end(), j) != servo_joints.end(); };
    if (servo(ji)) return true;
    const Joint& j = built.joints[ji];
    return !j.mimic_joint.empty() && servo(built.JointIndex(j.mimic_joint));
  }

  void ApplyServoTorques() {
    for (const Servo& v : servos) {
      const double tau = v.stiffness * (v.target - body->getJointPos(v.link)) - v.damping * body->getJointVel(v.link);
      body->addJointTorque(v.link, std::clamp(tau, -v.effort, v.effort));
    }
  }

  // `built` and the map from description links to built ones. Lumped, every link on a fixed joint
  // joins the body it is fixed to, unless it is named in separate_links; the movable joints keep
  // their order, so q is the same either way.
  void MakeBuiltDescription() {
    const int n = static_cast<int>(description.links.size());
    for (const std::string& name : config.separate_links)
      if (description.LinkIndex(name) < 0)
        throw std::invalid_argument("PhysicsConfig.separate_links: '" + name +
                                    "' is not a link of " + description.source +
                                    "; allowed: link names of the robot");
    for (const std::string& name : config.contact_links) {
      if (description.LinkIndex(name) < 0)
        throw std::invalid_argument("PhysicsConfig.contact_links: '" + name +
                                    "' is not a link of " + description.source +
                                    "; allowed: link names of the robot");
      if (std::find(config.separate_links.begin(), config.separate_links.end(), name) !=
          config.separate_links.end())
        throw std::invalid_argument("PhysicsConfig.contact_links: '" + name +
                                    "' is in separate_links too; allowed: one of the two");
    }
    built = config.lump_rigid_links
                ? LumpFixedLinks(description, config.separate_links, {.keep_collisions = true, .keep_mimic = true})
                : description;
    host.assign(n, 0);
    X_HL.assign(n, Eigen::Isometry3d::Identity());
    built_slot.assign(built.links.size(), 0);
    contact_owner.assign(n, 0);
    material_proxy.assign(n, nullptr);
    child_link.assign(built.links.size(), {});
    for (int i = 0; i < n; ++i) {
      const int b = built.LinkIndex(description.links[i].name);
      if (b >= 0) {
        host[i] = b;
        built_slot[b] = i;
        contact_owner[i] = i;
      } else {
        // Merged: its parent joint is fixed; the parent's host is its host (pre-order: already set).
        const Joint& j = description.joints[description.links[i].parent_joint];
        host[i] = host[j.parent_link];
        X_HL[i] = X_HL[j.parent_link] * j.X_PJ;
        const bool contact_link = std::find(config.contact_links.begin(), config.contact_links.end(),
                                             description.links[i].name) != config.contact_links.end();
        contact_owner[i] = contact_link ? i : contact_owner[j.parent_link];
      }
      // LumpFixedLinks appends each merged link's shapes to its host's in description order.
      for (std::size_t g = 0; g < description.links[i].collisions.size(); ++g)
        child_link[host[i]].push_back(i);
    }
    for (std::size_t b = 0; b < built.links.size(); ++b)
      REFSHAPE_DEMAND(child_link[b].size() == built.links[b].collisions.size());
  }

  // The plant indexes Bullet links by description order: the tree ordering of robot_description.h
  // (an invariant of every RobotDescription, not user input) must hold.
  static void CheckTreeOrder(const RobotDescription& d) {
    const auto& links = d.links;
    const auto& joints = d.joints;
    REFSHAPE_DEMAND(joints.size() + 1 == links.size());
    for (std::size_t i = 1; i < links.size(); ++i) {
      const int pj = links[i].parent_joint;
      REFSHAPE_DEMAND(pj >= 0 && static_cast<std::size_t>(pj) < joints.size());
      const Joint& j = joints[static_cast<std::size_t>(pj)];
      REFSHAPE_DEMAND(j.child_link == static_cast<int>(i) && j.parent_link >= 0 &&
                      j.parent_link < static_cast<int>(i));
    }
  }

  // Mimic followers: q_f = multiplier * q_leader + offset, enforced by a gear constraint.
  void CollectMimics() {
    const auto& joints = built.joints;
    for (std::size_t f = 0; f < joints.size(); ++f) {
      const Joint& j = joints[f];
      if (j.type == JointType::kFixed || j.mimic_joint.empty()) continue;
      const int leader = built.JointIndex(j.mimic_joint);
      if (leader < 0 || joints[leader].type == JointType::kFixed ||
          !joints[leader].mimic_joint.empty() || !std::isfinite(j.mimic_multiplier) ||
          !std::isfinite(j.mimic_offset))
        throw io::InputError({built.source, 0}, "joint '" + j.name + "' mimic joint",
                         j.mimic_joint, "cannot be coupled",
                         "a movable joint that is not itself a mimic, finite multiplier/offset");
      mimic.push_back({static_cast<int>(f), leader, j.mimic_multiplier, j.mimic_offset});
    }
  }

  // X_LC, X_CL per link; returns the principal moments of inertia.
  std::vector<Eigen::Vector3d> ComputePrincipalFrames() {
    const int n_links = static_cast<int>(built.links.size());
    X_LC.resize(n_links);
    X_CL.resize(n_links);
    std::vector<Eigen::Vector3d> I_diag(n_links);
    for (int i = 0; i < n_links; ++i) {
      PrincipalFrame(built.links[i].inertial, &X_LC[i], &I_diag[i]);
      X_CL[i] = X_LC[i].inverse();
    }
    return I_diag;
  }

  void MakeWorld() {
    collision_config = std::make_unique<btDefaultCollisionConfiguration>();
    dispatcher = std::make_unique<btCollisionDispatcher>(collision_config.get());
    dispatcher->setDispatcherFlags(dispatcher->getDispatcherFlags() &
                                   ~btCollisionDispatcher::CD_USE_RELATIVE_CONTACT_BREAKING_THRESHOLD);
    broadphase = std::make_unique<btDbvtBroadphase>();
    solver = std::make_unique<btMultiBodyConstraintSolver>();
    world = std::make_unique<btMultiBodyDynamicsWorld>(dispatcher.get(), broadphase.get(),
                                                       solver.get(), collision_config.get());
    world->setGravity(btVector3(0, 0, -config.gravity));
    btContactSolverInfo& si = world->getSolverInfo();
    si.m_numIterations = config.bullet.solver_iterations;
    si.m_leastSquaresResidualThreshold = 1e-7;
    si.m_erp2 = 0.2;
    si.m_globalCfm = 0.0;
    si.m_splitImpulse = false;
    si.m_solverMode |= SOLVER_USE_2_FRICTION_DIRECTIONS;
  }

  // The fixed-base multibody, one Bullet link per built link after the root.
  void MakeMultiBody(const Eigen::Isometry3d& X_WB, const std::vector<Eigen::Vector3d>& I_diag) {
    const auto& links = built.links;
    const int n_links = static_cast<int>(links.size());
    body = std::make_unique<btMultiBody>(n_links - 1, links[0].inertial.mass, ToBt(I_diag[0]),
                                         /*fixedBase=*/true, /*canSleep=*/false);
    body->setBaseWorldTransform(ToBt(X_WB * X_LC[0]));
    for (int i = 1; i < n_links; ++i) SetupLink(i, I_diag[i]);
    body->finalizeMultiDof();
    body->setLinearDamping(0.0);
    body->setAngularDamping(0.0);
    body->setHasSelfCollision(false);
    body->setCanSleep(false);
    body->setMaxCoordinateVelocity(kMaxCoordinateVelocity);
    world->addMultiBody(body.get());
  }

  // Link i on its parent joint. docs/simulator.md recipe: Bullet link frames are principal COM frames.
  void SetupLink(int i, const Eigen::Vector3d& I_diag) {
    const Link& link = built.links[i];
    const Joint& j = built.joints[link.parent_joint];
    const int p = j.parent_link;
    const Eigen::Isometry3d offset_in_a = X_CL[p] * j.X_PJ;  // joint frame in parent COM frame
    const Eigen::Isometry3d& offset_in_b = X_CL[i];           // link (= joint) frame in own COM frame
    const btQuaternion rot_parent_to_this =
        ToBtQuat(offset_in_b.linear() * offset_in_a.linear().transpose());
    const btVector3 axis = ToBt(offset_in_b.linear() * j.axis);
    const btVector3 parent_com_to_pivot = ToBt(offset_in_a.translation());
    const btVector3 pivot_to_com = ToBt(-offset_in_b.translation());
    const double m = link.inertial.mass;
    const btVector3 I = ToBt(I_diag);
    switch (j.type) {
      case JointType::kRevolute:
      case JointType::kContinuous:
        body->setupRevolute(BulletLink(i), m, I, BulletLink(p), rot_parent_to_this, axis,
                            parent_com_to_pivot, pivot_to_com, true);
        break;
      case JointType::kPrismatic:
        body->setupPrismatic(BulletLink(i), m, I, BulletLink(p), rot_parent_to_this, axis,
                             parent_com_to_pivot, pivot_to_com, true);
        break;
      case JointType::kFixed:
        body->setupFixed(BulletLink(i), m, I, BulletLink(p), rot_parent_to_this,
                         parent_com_to_pivot, pivot_to_com);
        break;
    }
  }

  // Makes link i's collider the multibody's collider of that link (the base for i = 0).
  void AttachCollider(int i, btMultiBodyLinkCollider* collider) {
    if (i == 0)
      body->setBaseCollider(collider);
    else
      body->getLink(BulletLink(i)).m_collider = collider;
  }

  // Colliders: one compound shape per built link with collision geometry. Contact slots are per
  // description link (its user index); a lumped link reports its host's.
  void AddLinkColliders() {
    const auto& links = built.links;
    const int n_links = static_cast<int>(links.size());
    link_collider.assign(n_links, nullptr);
    body_collider.assign(n_links, nullptr);
    readings.assign(description.links.size(), ContactReading{});
    scratch.assign(description.links.size(), SlotScratch{});
    for (int i = 0; i < n_links; ++i) {
      if (links[i].collisions.empty()) continue;
      auto* compound = new btCompoundShape();
      Own(compound);
      for (const Geometry& g : links[i].collisions)
        compound->addChildShape(ToBt(X_CL[i] * g.origin), MakeShape(g, links[i].name));
      auto collider = std::make_unique<btMultiBodyLinkCollider>(body.get(), BulletLink(i));
      collider->setCollisionShape(compound);
      collider->setWorldTransform(ToBt(CachedCOMPose(i)));
      collider->setUserIndex(built_slot[i]);
      collider->setActivationState(DISABLE_DEACTIVATION);
      ApplyMaterial(collider.get(), config.link_material);
      const bool is_base = i == 0;
      const int group = is_base ? btBroadphaseProxy::StaticFilter : btBroadphaseProxy::DefaultFilter;
      const int mask = is_base ? (btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter)
                               : btBroadphaseProxy::AllFilter;
      AttachChildContacts(i, collider.get());
      world->addCollisionObject(collider.get(), group, mask);
      AttachCollider(i, collider.get());
      link_collider[i] = collider.get();
      body_collider[i] = collider.get();
      colliders.push_back(std::move(collider));
    }
  }

  // A built link whose compound holds shapes of lumped contact links: each such link gets a
  // material proxy (the link material until SetLinkContactMaterial), and the collider the table of
  // its children's slots and materials, read per contact point by OnContactAdded and ReadContacts.
  void AttachChildContacts(int b, btMultiBodyLinkCollider* collider) {
    bool any = false;
    for (int l : child_link[b]) any = any || contact_owner[l] != built_slot[b];
    if (!any) return;
    auto cc = std::make_unique<ChildContacts>();
    for (int l : child_link[b]) {
      const int owner = contact_owner[l];
      cc->slot.push_back(owner);
      if (owner != built_slot[b] && !material_proxy[owner]) {
        proxies.push_back(std::make_unique<btCollisionObject>());
        ApplyMaterial(proxies.back().get(), config.link_material);
        material_proxy[owner] = proxies.back().get();
      }
      cc->material.push_back(owner != built_slot[b] ? material_proxy[owner] : nullptr);
    }
    collider->setUserPointer(cc.get());
    collider->setCollisionFlags(collider->getCollisionFlags() |
                                btCollisionObject::CF_CUSTOM_MATERIAL_CALLBACK);
    child_contacts.push_back(std::move(cc));
  }

  // Bullet solves a multibody constraint (joint limit, mimic gear) only inside the simulation
  // island of the collider of one of its two links: on links without a collider the island is
  // -1 and the constraint is SILENTLY skipped (measured: a joint limit between two such links
  // never acts). Turning island splitting off does not help (Bullet 3.24 then passes the wrong
  // constraint count). So every link without collision geometry gets a sentinel collider, a
  // 1 mm sphere in filter group 0 with mask 0: it never pairs with anything, reports nothing and
  // only gives the link an island tag.
  void AddSentinelColliders() {
    const int n_links = static_cast<int>(built.links.size());
    for (int i = 0; i < n_links; ++i) {
      if (link_collider[i]) continue;
      auto* sentinel = Own(new btSphereShape(1e-3));
      auto collider = std::make_unique<btMultiBodyLinkCollider>(body.get(), BulletLink(i));
      collider->setCollisionShape(sentinel);
      collider->setWorldTransform(ToBt(CachedCOMPose(i)));
      collider->setUserIndex(-1);
      collider->setActivationState(DISABLE_DEACTIVATION);
      world->addCollisionObject(collider.get(), /*group=*/0, /*mask=*/0);
      AttachCollider(i, collider.get());
      body_collider[i] = collider.get();
      colliders.push_back(std::move(collider));
    }
  }

  void AddJointLimits() {
    for (int ji : built.MovableJoints()) {  // the plant-held joints too
      const Joint& j = built.joints[ji];
      if (j.type == JointType::kContinuous) continue;
      auto c = std::make_unique<NearLimitConstraint>(body.get(), BulletLink(j.child_link), j.lower,
                                                     j.upper);
      world->addMultiBodyConstraint(c.get());
      limits.push_back(std::move(c));
    }
  }

  void AddMimicGears() {
    const auto& joints = built.joints;
    for (const Mimic& m : mimic) {
      // Row: qd_f + ratio qd_l = 0 with ratio = -multiplier; position error
      // (q_f + ratio q_l - offset) corrected by erp2 (0.2) per step.
      auto c = std::make_unique<btMultiBodyGearConstraint>(
          body.get(), BulletLink(joints[m.follower].child_link), body.get(),
          BulletLink(joints[m.leader].child_link), btVector3(0, 0, 0), btVector3(0, 0, 0),
          btMatrix3x3::getIdentity(), btMatrix3x3::getIdentity());
      c->setGearRatio(-m.multiplier);
      c->setRelativePositionTarget(m.offset);
      c->setErp(1.0);
      c->setMaxAppliedImpulse(1e3);
      world->addMultiBodyConstraint(c.get());
      limits.push_back(std::move(c));
    }
  }

  // After a state is set: every pose from q (Bullet's step refreshes the colliders itself).
  void RefreshKinematics() {
    body->forwardKinematics(fk_rot, fk_pos);
    body->updateCollisionObjectWorldTransforms(fk_rot, fk_pos);
    ReadJointState();
  }

  void ReadJointState() {
    for (std::size_t k = 0; k < dof_joint.size(); ++k) {
      const int b = BulletLink(built.joints[dof_joint[k]].child_link);
      q[static_cast<Eigen::Index>(k)] = body->getJointPos(b);
      qd[static_cast<Eigen::Index>(k)] = body->getJointVel(b);
    }
  }

  int AddSlot() {
    readings.emplace_back();
    scratch.emplace_back();
    return static_cast<int>(readings.size()) - 1;
  }

  void AnchorAt(const Obstacle& o, double t, Eigen::Vector3d* p_WA, Eigen::Vector3d* v_WA) const {
    if (o.anchor_profile) {
      Eigen::Vector3d dp = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
      o.anchor_profile(t, &dp, &v);
      *p_WA = o.p_WA0 + dp;
      *v_WA = v;
      return;
    }
    AnchorOffset a;
    o.motion.Evaluate(t, &a);
    *p_WA = o.p_WA0 + a.dp;
    *v_WA = a.v;
  }

  // A rotating forearm's orientation is imposed: R(t) = exp([theta(t)]x) R_0 and its angular
  // velocity w(t) (so that contacts see the surface speed), set after every substep. Its angular
  // factor is 0, so contact impulses never change either.
  void ImposeRotations(double t) {
    for (Obstacle& o : obstacles) {
      if (o.kind != ObstacleKind::kForearm || !o.motion.rotates() || o.anchor_profile) continue;
      AnchorOffset a;
      o.motion.Evaluate(t, &a);
      btTransform X = o.body->getWorldTransform();
      X.setBasis(btMatrix3x3(ToBtQuat(RotationFromVector(a.theta) * o.R_WA0)));
      o.body->setWorldTransform(X);
      o.body->setInterpolationWorldTransform(X);
      o.body->setAngularVelocity(ToBt(a.w));
      o.body->setInterpolationAngularVelocity(ToBt(a.w));
    }
  }

  void ApplyForearmForces() {
    for (Obstacle& o : obstacles) {
      if (o.kind != ObstacleKind::kForearm) continue;
      Eigen::Vector3d p_WA, v_WA;
      AnchorAt(o, time, &p_WA, &v_WA);
      const Eigen::Vector3d p = ToEigen(o.body->getWorldTransform().getOrigin());
      const Eigen::Vector3d v = ToEigen(o.body->getLinearVelocity());
      const Eigen::Vector3d F = -o.forearm.mount_stiffness * (p - p_WA) -
                                o.forearm.mount_damping * (v - v_WA);
      o.body->applyCentralForce(ToBt(F));
    }
  }

  // The tissue's tangential contact forces computed at the last narrow phase (ApplyTissueLaw), on the
  // robot link at its contact point and the opposite on the forearm; counted in both readings.
  void ApplyTangentialTissueForces(double h) {
    for (Obstacle& o : obstacles) {
      if (o.kind != ObstacleKind::kForearm) continue;
      for (TissueContact::Pair& pr : o.tissue->pairs) {
        if (!pr.has_force || time - pr.t_force > 1.5 * h) {
          pr.has_force = false;
          continue;
        }
        const auto* c = btMultiBodyLinkCollider::upcast(pr.other);
        if (!c) continue;
        btMultiBody* mb = c->m_multiBody;
        const btVector3 r = pr.p_robot - c->getWorldTransform().getOrigin();  // from the link's COM
        if (c->m_link < 0) {
          mb->addBaseForce(pr.F_t);
          mb->addBaseTorque(r.cross(pr.F_t));
        } else {
          mb->addLinkForce(c->m_link, pr.F_t);
          mb->addLinkTorque(c->m_link, r.cross(pr.F_t));
        }
        o.body->applyCentralForce(-pr.F_t);  // its rotation is imposed (ImposeRotations)
        const int slot_robot = ChildSlot(ChildContactsOf(pr.other), pr.child, pr.other->getUserIndex());
        const int slot_tissue = o.body->getUserIndex();
        const int n = static_cast<int>(scratch.size());
        if (slot_robot >= 0 && slot_robot < n) scratch[static_cast<std::size_t>(slot_robot)].impulse += ToEigen(pr.F_t) * h;
        if (slot_tissue >= 0 && slot_tissue < n) scratch[static_cast<std::size_t>(slot_tissue)].impulse -= ToEigen(pr.F_t) * h;
      }
    }
  }

  void ClearPointData() {
    for (SlotScratch& s : scratch) {
      s.weighted_point.setZero();
      s.weighted_normal.setZero();
      s.weight = 0.0;
      s.penetration = 0.0;
      s.tissue_depth = s.dome_compression = 0.0;
      s.points = 0;
    }
  }

  // Reads every manifold right after a substep: impulses accumulate over the Step, point data is
  // of this substep. Sign: the impulse acts on body0 along +n (m_normalWorldOnB points from B to A).
  void ReadContacts() {
    ClearPointData();
    const int n = dispatcher->getNumManifolds();
    const int num_slots = static_cast<int>(scratch.size());
    for (int m = 0; m < n; ++m) {
      const btPersistentManifold* man = dispatcher->getManifoldByIndexInternal(m);
      const int body_slot_a = man->getBody0()->getUserIndex();
      const int body_slot_b = man->getBody1()->getUserIndex();
      // A collider holding lumped contact links: the slot of the child shape each point lies on.
      const ChildContacts* children_a = ChildContactsOf(man->getBody0());
      const ChildContacts* children_b = ChildContactsOf(man->getBody1());
      for (int p = 0; p < man->getNumContacts(); ++p) {
        const btManifoldPoint& pt = man->getContactPoint(p);
        const int slot_a = ChildSlot(children_a, pt.m_index0, body_slot_a);
        const int slot_b = ChildSlot(children_b, pt.m_index1, body_slot_b);
        const bool has_a = slot_a >= 0 && slot_a < num_slots;
        const bool has_b = slot_b >= 0 && slot_b < num_slots;
        if (!has_a && !has_b) continue;
        const Eigen::Vector3d normal = ToEigen(pt.m_normalWorldOnB);
        const double lambda = pt.getAppliedImpulse();
        const Eigen::Vector3d impulse =
            normal * lambda + ToEigen(pt.m_lateralFrictionDir1) * pt.m_appliedImpulseLateral1 +
            ToEigen(pt.m_lateralFrictionDir2) * pt.m_appliedImpulseLateral2;
        const double depth = std::max(0.0, -pt.getDistance());
        double tissue_depth = 0.0, dome_compression = 0.0;
        SplitOverlap(man, pt, depth, &tissue_depth, &dome_compression);
        const Eigen::Vector3d point =
            0.5 * (ToEigen(pt.getPositionWorldOnA()) + ToEigen(pt.getPositionWorldOnB()));
        auto add = [&](SlotScratch& s, double sign) {
          s.impulse += sign * impulse;
          if (depth >= s.penetration) {
            s.penetration = depth;
            s.tissue_depth = tissue_depth;
            s.dome_compression = dome_compression;
          }
          if (lambda > 0) {
            s.weighted_point += lambda * point;
            s.weighted_normal += sign * lambda * normal;
            s.weight += lambda;
            ++s.points;
          }
        };
        if (has_a) add(scratch[slot_a], +1.0);
        if (has_b) add(scratch[slot_b], -1.0);
      }
    }
  }

  // A point's overlap split between the bodies: a forearm's from its tissue state (the split its
  // contact row was built from); otherwise two linear layers in series, x_A = k_B / (k_A + k_B) depth.
  static void SplitOverlap(const btPersistentManifold* man, const btManifoldPoint& pt, double depth,
                           double* tissue_depth, double* dome_compression) {
    const btCollisionObject* a = man->getBody0();
    const btCollisionObject* b = man->getBody1();
    if (TissueContact* t = TissueOf(a)) {
      if (const TissueContact::Pair* p = t->Find(b, pt.m_index1)) {
        *tissue_depth = p->depth;
        *dome_compression = p->compression;
      }
      return;
    }
    if (TissueContact* t = TissueOf(b)) {
      if (const TissueContact::Pair* p = t->Find(a, pt.m_index0)) {
        *tissue_depth = p->depth;
        *dome_compression = p->compression;
      }
      return;
    }
    const bool a_robot = btMultiBodyLinkCollider::upcast(a) != nullptr;
    const bool b_robot = btMultiBodyLinkCollider::upcast(b) != nullptr;
    if (a_robot == b_robot) return;
    const btCollisionObject* link = MaterialOf(a_robot ? a : b, a_robot ? pt.m_index0 : pt.m_index1);
    const btCollisionObject* obstacle = MaterialOf(a_robot ? b : a, a_robot ? pt.m_index1 : pt.m_index0);
    auto stiffness = [](const btCollisionObject* o) {
      return o->getCollisionFlags() & btCollisionObject::CF_HAS_CONTACT_STIFFNESS_DAMPING
                 ? static_cast<double>(o->getContactStiffness())
                 : std::numeric_limits<double>::infinity();
    };
    const double kl = stiffness(link), ko = stiffness(obstacle);
    if (!std::isfinite(kl)) return;
    *dome_compression = std::isfinite(ko) ? depth * ko / (kl + ko) : depth;
    const TissueContact* box = ObstacleContactOf(a_robot ? b : a);
    const double travel = box ? box->Travel(link) : std::numeric_limits<double>::infinity();
    if (*dome_compression > travel) {  // past the end stop (ApplyDomeStop)
      const double K = Indenter::kStopStiffness;
      *dome_compression = std::isfinite(ko) ? (ko * depth - kl * travel + K * travel) / (ko + K) : depth;
    }
  }

  static int ChildSlot(const ChildContacts* cc, int child, int body_slot) {
    if (!cc || child < 0 || child >= static_cast<int>(cc->slot.size())) return body_slot;
    return cc->slot[static_cast<std::size_t>(child)];
  }

  void FinishReadings() {
    for (std::size_t i = 0; i < readings.size(); ++i) {
      const SlotScratch& s = scratch[i];
      ContactReading& r = readings[i];
      r.F_W = s.impulse / config.dt;
      r.penetration = s.penetration;
      r.tissue_depth = s.tissue_depth;
      r.dome_compression = s.dome_compression;
      r.num_points = s.points;
      r.in_contact = s.points > 0;
      if (s.weight > 0) {
        r.p_WC = s.weighted_point / s.weight;
        const double norm = s.weighted_normal.norm();
        r.n_W = norm > 0 ? Eigen::Vector3d(s.weighted_normal / norm) : Eigen::Vector3d::Zero();
      } else {
        r.p_WC.setZero();
        r.n_W.setZero();
      }
    }
  }

  void Step() {
    // SetJointTorques keeps tau at the dof count, AddSlot keeps one scratch per reading.
    REFSHAPE_DEMAND(tau.size() == static_cast<Eigen::Index>(dof_joint.size()) &&
                    scratch.size() == readings.size());
    const double h = config.dt / config.bullet.substeps;
    for (SlotScratch& s : scratch) s.impulse.setZero();
    for (int s = 0; s < config.bullet.substeps; ++s) {
      for (std::size_t k = 0; k < dof_joint.size(); ++k)
        body->addJointTorque(BulletLink(built.joints[dof_joint[k]].child_link),
                             tau[static_cast<Eigen::Index>(k)]);
      ApplyServoTorques();
      ApplyForearmForces();
      ApplyTangentialTissueForces(h);
      for (Obstacle& o : obstacles)
        if (o.tissue) o.tissue->now = time;  // the tissue states advance to the substep's start
      world->stepSimulation(h, 0, h);
      time += h;
      ImposeRotations(time);
      ReadContacts();
    }
    FinishReadings();
    ReadJointState();
  }
};

Plant::Plant(const RobotDescription& description, const Eigen::Isometry3d& X_WB,
             const PhysicsConfig& config)
    : impl_(std::make_unique<Impl>()) {
  CheckConfig(config);
  if (description.links.empty())
    throw std::invalid_argument("Plant: the robot description has no links");
  if (!X_WB.matrix().allFinite()) throw std::invalid_argument("Plant: X_WB is not finite");
  SetBreakingThreshold(config.contact_breaking_threshold);
  InstallSeriesDamping();
  InstallContactCallback();
  impl_->config = config;
  impl_->description = description;
  impl_->Build(X_WB);
}

Plant::~Plant() = default;
Plant::Plant(Plant&&) noexcept = default;
Plant& Plant::operator=(Plant&&) noexcept = default;

int Plant::num_dofs() const { return static_cast<int>(impl_->dof_joint.size()); }
int Plant::num_links() const { return static_cast<int>(impl_->description.links.size()); }
int Plant::num_bodies() const { return static_cast<int>(impl_->built.links.size()); }
double Plant::time() const { return impl_->time; }
const PhysicsConfig& Plant::config() const { return impl_->config; }
const RobotDescription& Plant::description() const { return impl_->description; }

void Plant::SetState(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  if (q.size() != num_dofs() || qd.size() != num_dofs())
    throw std::invalid_argument("Plant::SetState: q and qd must have " +
                                std::to_string(num_dofs()) + " entries (got " +
                                std::to_string(q.size()) + " and " + std::to_string(qd.size()) +
                                ")");
  if (!q.allFinite() || !qd.allFinite())
    throw std::invalid_argument("Plant::SetState: q or qd is not finite");
  Impl& m = *impl_;
  for (int k = 0; k < num_dofs(); ++k) {
    const int b = m.BulletLink(m.built.joints[m.dof_joint[k]].child_link);
    m.body->setJointPos(b, q[k]);
    m.body->setJointVel(b, qd[k]);
  }
  for (const Impl::Servo& v : m.servos) {  // plant-held joints start at rest at their targets
    m.body->setJointPos(v.link, v.target);
    m.body->setJointVel(v.link, 0.0);
  }
  for (const Impl::Mimic& c : m.mimic) {  // followers are set from their leaders
    const int bl = m.BulletLink(m.built.joints[c.leader].child_link);
    const int bf = m.BulletLink(m.built.joints[c.follower].child_link);
    m.body->setJointPos(bf, c.multiplier * m.body->getJointPos(bl) + c.offset);
    m.body->setJointVel(bf, c.multiplier * m.body->getJointVel(bl));
  }
  m.RefreshKinematics();
  for (auto& r : m.readings) r = ContactReading{};
}

bool Plant::SetJointTorques(const Eigen::VectorXd& tau) {
  if (tau.size() != num_dofs() || !tau.allFinite()) return false;
  impl_->tau = tau;  // same size: no allocation
  return true;
}

void Plant::Step() { impl_->Step(); }

const Eigen::VectorXd& Plant::q() const { return impl_->q; }
const Eigen::VectorXd& Plant::qd() const { return impl_->qd; }

Eigen::Isometry3d Plant::LinkPose(int link_index) const {
  if (link_index < 0 || link_index >= num_links()) return Eigen::Isometry3d::Identity();
  const Impl& m = *impl_;
  return m.COMPose(m.host[link_index]) * m.X_CH[link_index];
}

const ContactReading& Plant::LinkContact(int link_index) const {
  static const ContactReading kNone{};
  if (link_index < 0 || link_index >= num_links()) return kNone;
  return impl_->readings[impl_->contact_owner[link_index]];
}

void Plant::SetLinkContactMaterial(int link_index, const ContactMaterial& material) {
  if (link_index < 0 || link_index >= num_links())
    throw std::invalid_argument("Plant::SetLinkContactMaterial: link index " +
                                std::to_string(link_index) + " is out of range [0, " +
                                std::to_string(num_links()) + ")");
  const std::string& name = impl_->description.links[link_index].name;
  CheckMaterial(material, "link '" + name + "'");
  const int b = impl_->host[link_index];
  if (impl_->built_slot[b] != link_index && impl_->contact_owner[link_index] == link_index) {
    // A lumped contact link: its shapes' material is its proxy's (OnContactAdded).
    btCollisionObject* proxy = impl_->material_proxy[static_cast<std::size_t>(link_index)];
    if (!proxy)
      throw std::invalid_argument("Plant::SetLinkContactMaterial: link '" + name +
                                  "' has no collision geometry");
    ApplyMaterial(proxy, material);
    impl_->SetTravel(proxy, material.travel);
    return;
  }
  if (impl_->built_slot[b] != link_index)
    throw std::invalid_argument("Plant::SetLinkContactMaterial: link '" + name + "' is lumped into '" +
                                impl_->built.links[b].name +
                                "' (PhysicsConfig.lump_rigid_links); name it in "
                                "PhysicsConfig.contact_links or separate_links to give it its own material");
  btMultiBodyLinkCollider* c = impl_->link_collider[b];
  if (!c)
    throw std::invalid_argument("Plant::SetLinkContactMaterial: link '" + name +
                                "' has no collision geometry");
  ApplyMaterial(c, material);
  impl_->SetTravel(c, material.travel);
}

int Plant::AddStaticBox(const Eigen::Isometry3d& X_WO, const Eigen::Vector3d& size,
                        const ContactMaterial& material) {
  if (!(size.minCoeff() > 0) || !size.allFinite() || !X_WO.matrix().allFinite())
    throw std::invalid_argument("Plant::AddStaticBox: size must be finite and > 0 m and the pose "
                                "finite");
  CheckMaterial(material, "static box");
  Impl& m = *impl_;
  Impl::Obstacle o;
  o.kind = Impl::ObstacleKind::kBox;
  auto* box = new btBoxShape(ToBt(size * 0.5));
  box->setMargin(kShapeMargin);
  o.shape.reset(box);
  btRigidBody::btRigidBodyConstructionInfo info(0.0, nullptr, box, btVector3(0, 0, 0));
  info.m_startWorldTransform = ToBt(X_WO);
  info.m_linearDamping = info.m_angularDamping = 0.0;
  o.body = std::make_unique<btRigidBody>(info);
  ApplyMaterial(o.body.get(), material);
  // The dome's end stop against it (ApplyDomeStop).
  o.tissue = std::make_unique<TissueContact>();
  o.tissue->is_tissue = false;
  o.tissue->h = m.config.dt / m.config.bullet.substeps;
  o.tissue->travels = &m.travels;
  o.body->setUserPointer(o.tissue.get());
  o.body->setCollisionFlags(o.body->getCollisionFlags() | btCollisionObject::CF_CUSTOM_MATERIAL_CALLBACK);
  const int slot = m.AddSlot();
  o.body->setUserIndex(slot);
  m.world->addRigidBody(o.body.get());
  m.obstacles.push_back(std::move(o));
  return static_cast<int>(m.obstacles.size()) - 1;
}

int Plant::AddStaticBox(const BoxConfig& b) {
  io::ValidateConfigOrThrow(b, "Plant::AddStaticBox: BoxConfig");
  return AddStaticBox(PoseFromXyzRpy(b.center, b.rpy), b.size, {b.stiffness, b.damping, b.friction});
}

int Plant::AddForearmProxy(const ForearmConfig& f, AnchorProfile anchor_profile) {
  io::ValidateConfigOrThrow(f, "Plant::AddForearmProxy: ForearmConfig");  // its declared ranges
  const Eigen::Isometry3d X_WO = PoseFromXyzRpy(f.center, f.rpy);
  Impl& m = *impl_;
  Impl::Obstacle o;
  o.kind = Impl::ObstacleKind::kForearm;
  o.forearm = f;
  o.anchor_profile = std::move(anchor_profile);
  o.motion = ObstacleMotion(f.motion);  // reads a csv profile's file (io::InputError)
  o.p_WA0 = X_WO.translation();
  o.R_WA0 = X_WO.linear();
  // Built at its anchor pose at the current time (the rest pose unless a csv trajectory starts
  // elsewhere), so that the mount does not jump at the first step.
  Eigen::Isometry3d X_W0 = X_WO;
  if (!o.anchor_profile) {
    AnchorOffset a;
    o.motion.Evaluate(m.time, &a);
    X_W0.translation() += a.dp;
    X_W0.linear() = RotationFromVector(a.theta) * o.R_WA0;
  }
  auto* capsule = new btCapsuleShapeZ(f.radius, f.length - 2 * f.radius);
  o.shape.reset(capsule);
  btVector3 inertia(0, 0, 0);
  capsule->calculateLocalInertia(f.mass, inertia);
  btRigidBody::btRigidBodyConstructionInfo info(f.mass, nullptr, capsule, inertia);
  info.m_startWorldTransform = ToBt(X_W0);
  info.m_linearDamping = info.m_angularDamping = 0.0;
  info.m_linearSleepingThreshold = info.m_angularSleepingThreshold = 0.0;
  o.body = std::make_unique<btRigidBody>(info);
  o.body->setFlags(o.body->getFlags() | BT_DISABLE_WORLD_GRAVITY);
  o.body->setGravity(btVector3(0, 0, 0));
  o.body->setAngularFactor(0.0);  // contacts never turn it: its rotation is imposed (ImposeRotations)
  o.body->setActivationState(DISABLE_DEACTIVATION);
  ApplyMaterial(o.body.get(), f.skin());
  // The tissue law on every contact point of this body (ApplyTissueLaw).
  o.tissue = std::make_unique<TissueContact>();
  o.tissue->model = f.tissue_model;
  o.tissue->config = f;
  o.tissue->damping = f.skin_damping;
  o.tissue->h = m.config.dt / m.config.bullet.substeps;  // the solver's time step
  o.tissue->now = m.time;
  o.tissue->travels = &m.travels;
  o.tissue->pairs.reserve(32);  // an indenter each: no allocation in the tick
  o.body->setUserPointer(o.tissue.get());
  o.body->setCollisionFlags(o.body->getCollisionFlags() |
                            btCollisionObject::CF_CUSTOM_MATERIAL_CALLBACK);
  const int slot = m.AddSlot();
  o.body->setUserIndex(slot);
  m.world->addRigidBody(o.body.get());
  m.obstacles.push_back(std::move(o));
  m.ImposeRotations(m.time);  // its angular velocity at the start
  return static_cast<int>(m.obstacles.size()) - 1;
}

Eigen::Isometry3d Plant::ObstaclePose(int id) const {
  if (id < 0 || id >= static_cast<int>(impl_->obstacles.size()))
    return Eigen::Isometry3d::Identity();
  return ToEigen(impl_->obstacles[id].body->getWorldTransform());
}

Eigen::Vector3d Plant::ObstacleVelocity(int id) const {
  if (id < 0 || id >= static_cast<int>(impl_->obstacles.size())) return Eigen::Vector3d::Zero();
  return ToEigen(impl_->obstacles[id].body->getLinearVelocity());
}

Eigen::Vector3d Plant::ObstacleAngularVelocity(int id) const {
  if (id < 0 || id >= static_cast<int>(impl_->obstacles.size())) return Eigen::Vector3d::Zero();
  return ToEigen(impl_->obstacles[id].body->getAngularVelocity());
}

Eigen::Vector3d Plant::ForearmAnchor(int id) const {
  if (id < 0 || id >= static_cast<int>(impl_->obstacles.size())) return Eigen::Vector3d::Zero();
  const Impl::Obstacle& o = impl_->obstacles[id];
  if (o.kind != Impl::ObstacleKind::kForearm) return ToEigen(o.body->getWorldTransform().getOrigin());
  Eigen::Vector3d p, v;
  impl_->AnchorAt(o, impl_->time, &p, &v);
  return p;
}

const ContactReading& Plant::ObstacleContact(int id) const {
  static const ContactReading kNone{};
  if (id < 0 || id >= static_cast<int>(impl_->obstacles.size())) return kNone;
  return impl_->readings[impl_->obstacles[id].body->getUserIndex()];
}

bool Plant::StateFinite() const {
  if (!impl_->q.allFinite() || !impl_->qd.allFinite()) return false;
  for (const auto& o : impl_->obstacles) {
    if (!ToEigen(o.body->getWorldTransform().getOrigin()).allFinite()) return false;
    if (!ToEigen(o.body->getLinearVelocity()).allFinite()) return false;
  }
  return true;
}

}  // namespace refshape::sim
