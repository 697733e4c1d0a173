// The per-tick calls of the controller model allocate nothing once set up: every heap allocation is
// counted (its own test program, like tests/shaper/no_allocation_test.cc). This also measures what
// KDL's tree solvers do internally (they look segments up by name in std::map and take the FK
// segment name by value): zero, with the model's short segment names, even for long URDF names.
#include <gtest/gtest.h>

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

#include "model_test_robots.h"
#include "refshape/sim/differential_ik.h"
#include "refshape/sim/embedded_controller.h"
#include "refshape/sim/robot_model.h"
#include "refshape/sim/trajectory.h"

// Replacing operator new alone is not enough here: Eigen allocates its dynamic matrices with
// malloc (Eigen::internal::aligned_malloc), not with new. So this program interposes glibc's malloc
// family, which also sees every operator new (libstdc++'s calls malloc). Under AddressSanitizer,
// which owns malloc, the counting is disabled and the tests are skipped.
#if defined(__SANITIZE_ADDRESS__)
#define REFSHAPE_COUNT_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define REFSHAPE_COUNT_MALLOC 0
#endif
#endif
#ifndef REFSHAPE_COUNT_MALLOC
#define REFSHAPE_COUNT_MALLOC 1
#endif

namespace {
std::atomic<long> g_allocations{0};
}

#if REFSHAPE_COUNT_MALLOC
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
void* calloc(std::size_t count, std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(count, n);
}
void* realloc(void* p, std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}
void* aligned_alloc(std::size_t alignment, std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(alignment, n);
}
void* memalign(std::size_t alignment, std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  *out = __libc_memalign(alignment, n);
  return *out != nullptr ? 0 : 12;  // ENOMEM
}
void free(void* p) { __libc_free(p); }
}  // extern "C"
#endif

namespace refshape::sim {
namespace {

// Counts the allocations of `f` run `repeats` times.
template <typename F>
long CountAllocations(F&& f, int repeats = 100) {
  const long before = g_allocations.load();
  for (int i = 0; i < repeats; ++i) f(i);
  return g_allocations.load() - before;
}

// The counter sees the library's allocations (so the zero counts below cannot pass vacuously): the
// value-returning convenience overloads allocate their result.
TEST(AllocationCounter, SeesLibraryAllocations) {
  if (!REFSHAPE_COUNT_MALLOC) GTEST_SKIP() << "malloc is not counted under AddressSanitizer";
  const RobotModel model(testing::MakeLwrLikeArm());
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(7);
  double sink = 0.0;
  EXPECT_EQ(CountAllocations([&](int) { sink += model.Gravity(q)(1); }, 3), 3);  // Eigen: malloc
  EXPECT_EQ(CountAllocations([&](int i) { sink += static_cast<double>(std::to_string(i).append(40, 'x').size()); }, 3), 3);  // new
  EXPECT_TRUE(std::isfinite(sink));
}

class ModelRealTime : public ::testing::Test {
 protected:
  // The LWR-like chain and the branched tree (long link names, so that a by-name lookup of the
  // URDF names would leave the small-string buffer).
  void SetUp() override {
    if (!REFSHAPE_COUNT_MALLOC) GTEST_SKIP() << "malloc is not counted under AddressSanitizer";
    RobotDescription d = testing::MakeLwrLikeArm();
    for (Link& l : d.links) l.name.append("_with_a_rather_long_suffix");
    lwr_ = std::make_unique<RobotModel>(d);
    tree_ = std::make_unique<RobotModel>(testing::MakeBranchedTree());
  }
  std::unique_ptr<RobotModel> lwr_, tree_;
};

TEST_F(ModelRealTime, RobotModelQueriesDoNotAllocate) {
  for (const RobotModel* m : {lwr_.get(), tree_.get()}) {
    const int n = m->num_dofs();
    Eigen::VectorXd q = Eigen::VectorXd::Constant(n, 0.1), tau(n), zero = Eigen::VectorXd::Zero(n);
    Eigen::Matrix<double, 3, Eigen::Dynamic> J(3, n);
    Eigen::MatrixXd H(n, n);
    Eigen::Vector3d p;
    const int link = m->num_links() - 2;
    double sink = 0.0;
    EXPECT_EQ(CountAllocations([&](int i) { q(0) = 1e-3 * i; m->Gravity(q, tau); sink += tau(0); }), 0);
    EXPECT_EQ(CountAllocations([&](int i) { q(0) = 1e-3 * i; m->PointJacobian(q, link, Eigen::Vector3d(0, 0, 0.1), J); sink += J(0, 0); }), 0);
    EXPECT_EQ(CountAllocations([&](int i) {
                q(0) = 1e-3 * i;
                m->PointPositionAndJacobian(q, link, Eigen::Vector3d(0, 0, 0.1), &p, J);
                sink += p.x();
              }), 0);
    EXPECT_EQ(CountAllocations([&](int i) { q(0) = 1e-3 * i; sink += m->LinkPose(q, link)(0, 3); }), 0);
    EXPECT_EQ(CountAllocations([&](int i) { q(0) = 1e-3 * i; sink += m->PointPosition(q, 0, p).x(); }), 0);
    EXPECT_EQ(CountAllocations([&](int i) { q(0) = 1e-3 * i; m->MassMatrix(q, H); sink += H(0, 0); }), 0);
    EXPECT_EQ(CountAllocations([&](int i) { q(0) = 1e-3 * i; m->InverseDynamics(q, q, zero, tau); sink += tau(0); }), 0);
    Eigen::VectorXd bias = tau;
    EXPECT_EQ(CountAllocations([&](int i) {
                q(0) = 1e-3 * i;
                m->InverseDynamicsAndBias(q, q, q, tau, bias);
                sink += tau(0) + bias(0);
              }), 0);
    EXPECT_TRUE(std::isfinite(sink));
  }
}

TEST_F(ModelRealTime, ControllerComputeDoesNotAllocate) {
  ControllerConfig c;
  c.type = ControllerType::kPdGravity;
  c.kp = Eigen::VectorXd::Constant(7, 100.0);
  c.kd = Eigen::VectorXd::Constant(7, 0.5);
  c.q_home = Eigen::VectorXd::Zero(7);
  c.q_home << 0, 0.6, 0, -1.2, 0, 0.8, 0;
  EmbeddedController ctrl(*lwr_, c);
  Eigen::VectorXd q = c.q_home, qd = Eigen::VectorXd::Zero(7), q_ref = c.q_home, extra = qd;
  EXPECT_EQ(CountAllocations([&](int i) {
              q_ref(1) = 0.6 + 1e-3 * i;
              ctrl.SetMode(i % 3 == 0 ? ControlMode::kGravityCompensation : ControlMode::kPosition);
              ctrl.Compute(q, qd, q_ref, qd);
              ctrl.Compute(q, qd, q_ref, qd, extra);
            }, 1000),
            0);
  EXPECT_TRUE(ctrl.tau().allFinite());
}

TEST_F(ModelRealTime, ComputedTorqueComputeDoesNotAllocate) {
  ControllerConfig c;
  c.type = ControllerType::kComputedTorque;
  c.kp = Eigen::VectorXd::Constant(7, 1.6e4);  // (2 pi 20 Hz)^2 [1/s^2]
  c.kd = Eigen::VectorXd::Constant(7, 176.0);  // 2 0.7 (2 pi 20 Hz) [1/s]
  c.q_home = Eigen::VectorXd::Zero(7);
  c.q_home << 0, 0.6, 0, -1.2, 0, 0.8, 0;
  EmbeddedController ctrl(*lwr_, c);
  Eigen::VectorXd q = c.q_home, qd = Eigen::VectorXd::Constant(7, 0.1), q_ref = c.q_home, extra = qd;
  Eigen::VectorXd qdd_ref = Eigen::VectorXd::Constant(7, 0.5);
  bool limited = false;
  EXPECT_EQ(CountAllocations([&](int i) {
              q_ref(1) = 0.6 + 1e-3 * (i % 50) * (i % 7 == 0 ? 100.0 : 1.0);  // some ticks torque-limited
              ctrl.SetMode(i % 3 == 0 ? ControlMode::kGravityCompensation : ControlMode::kPosition);
              ctrl.Compute(q, qd, q_ref, qd, qdd_ref, extra);
              limited = limited || ctrl.acceleration_scale() < 1.0;
              ctrl.Compute(q, qd, q_ref, qd);
            }, 1000),
            0);
  EXPECT_TRUE(limited);  // the scaling branch ran
  EXPECT_TRUE(ctrl.tau().allFinite());
}

TEST_F(ModelRealTime, IkStepAndTrajectoryDoNotAllocate) {
  DifferentialIkConfig c;
  c.link_index = 8;
  c.q_home = Eigen::VectorXd::Zero(7);
  c.q_home << 0.3, 0.6, -0.2, -1.3, 0.2, 0.9, 0.1;
  DifferentialIk ik(*lwr_, c);
  const Eigen::Vector3d start = lwr_->PointPosition(c.q_home, 8, Eigen::Vector3d::Zero());
  const QuinticTrajectory traj(start, start + Eigen::Vector3d(0, -0.2, 0), 2.0);
  EXPECT_EQ(CountAllocations([&](int i) {
              const TrajectorySample s = traj.Evaluate(1e-3 * i);
              if (i % 2 == 0) {
                ik.Step(s.position);
              } else {
                ik.Step(s.position, s.velocity);
              }
            }, 2000),
            0);
  // Including the damped branch near a singularity and the limit branches.
  ik.Reset(Eigen::VectorXd::Zero(7));
  EXPECT_EQ(CountAllocations([&](int i) { ik.Step(start + Eigen::Vector3d(0.5, 0.0, 1e-3 * i)); }, 200), 0);
  EXPECT_GT(ik.lambda() + (ik.velocity_limited() ? 1.0 : 0.0), 0.0);
  EXPECT_TRUE(ik.q_ref().allFinite());
}

}  // namespace
}  // namespace refshape::sim
