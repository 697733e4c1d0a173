// Per-call cost of the controller's own model on the 7-DoF LWR-like chain (+ a fixed tool link):
// gravity, point Jacobian, the embedded controller's Compute, one differential-IK step, H(q).
#include <benchmark/benchmark.h>

#include "refshape/sim/differential_ik.h"
#include "refshape/sim/embedded_controller.h"
#include "refshape/sim/robot_model.h"
#include "sim/model_test_robots.h"

namespace {

using namespace refshape::sim;

Eigen::VectorXd Home() {
  Eigen::VectorXd q(7);
  q << 0.3, 0.6, -0.2, -1.3, 0.2, 0.9, 0.1;
  return q;
}

const RobotModel& Model() {
  static const RobotModel model(testing::MakeLwrLikeArm());
  return model;
}

void BM_Gravity(benchmark::State& state) {
  Eigen::VectorXd q = Home(), tau(7);
  for (auto _ : state) {
    q(0) += 1e-9;
    Model().Gravity(q, tau);
    benchmark::DoNotOptimize(tau.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Gravity);

void BM_PointJacobian(benchmark::State& state) {
  Eigen::VectorXd q = Home();
  Eigen::Matrix<double, 3, Eigen::Dynamic> J(3, 7);
  for (auto _ : state) {
    q(0) += 1e-9;
    Model().PointJacobian(q, 8, Eigen::Vector3d(0, 0, 0.05), J);
    benchmark::DoNotOptimize(J.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PointJacobian);

void BM_PointPosition(benchmark::State& state) {
  Eigen::VectorXd q = Home();
  for (auto _ : state) {
    q(0) += 1e-9;
    benchmark::DoNotOptimize(Model().PointPosition(q, 8, Eigen::Vector3d(0, 0, 0.05)));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PointPosition);

void BM_MassMatrix(benchmark::State& state) {
  Eigen::VectorXd q = Home();
  Eigen::MatrixXd H(7, 7);
  for (auto _ : state) {
    q(0) += 1e-9;
    Model().MassMatrix(q, H);
    benchmark::DoNotOptimize(H.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_MassMatrix);

void BM_ControllerCompute(benchmark::State& state) {
  ControllerConfig c;
  c.type = ControllerType::kPdGravity;
  c.kp = Eigen::VectorXd::Constant(7, 100.0);
  c.kd = Eigen::VectorXd::Constant(7, 0.5);
  c.q_home = Home();
  EmbeddedController ctrl(Model(), c);
  Eigen::VectorXd q = Home(), qd = Eigen::VectorXd::Zero(7), q_ref = Home();
  for (auto _ : state) {
    q_ref(1) += 1e-9;
    benchmark::DoNotOptimize(ctrl.Compute(q, qd, q_ref, qd));
    benchmark::DoNotOptimize(ctrl.tau().data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ControllerCompute);

void BM_IkStep(benchmark::State& state) {
  DifferentialIkConfig c;
  c.link_index = 8;
  c.p_LP = Eigen::Vector3d(0, 0, 0.05);
  c.q_home = Home();
  DifferentialIk ik(Model(), c);
  Eigen::Vector3d p = Model().PointPosition(Home(), 8, c.p_LP);
  for (auto _ : state) {
    p.y() -= 1e-7;  // 0.1 m/s at 1 kHz
    benchmark::DoNotOptimize(ik.Step(p));
    benchmark::DoNotOptimize(ik.q_ref().data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_IkStep);

}  // namespace

BENCHMARK_MAIN();
