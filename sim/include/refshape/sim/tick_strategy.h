// The strategy stage of the tick loop (tick_loop.h): what the robot senses this tick -> a command for
// the controller stage. One interface, TickStrategy, for the two kinds of reaction (docs/law.md
// "Reaction strategies"):
//
//   reference-level (shaper, none, stop, admittance, impedance, retract; ReferenceLevelStrategy):
//     sd = strategy(t, sn, F_meas) from the shaper library; the controller tracks IK(sd), position mode.
//   torque-level (float, reflex; TorqueStrategy): they act through the embedded controller's MODE and
//     an added torque, never by changing its gains. Before detection they track the nominal (sd = sn);
//     after it (t_c the detection time, G the model's gravity, J the controlled point's Jacobian):
//       float:   gravity compensation only,                    tau = G(q)
//       reflex:  gravity compensation + K_R J(q)^T F_meas      for t - t_c < push_time,
//                then the position controller brakes to rest at the posture reached then
//                (q_ref = q(t_brake), q_ref' = 0, held).
//     While floating or braking there is no Cartesian reference: sd = s, the measured point, so that
//     the record shows where the point is; while floating the IK still follows it (q_ref is recorded).
//
// Every strategy detects with the same gate |F_i| >= fth (shaper::ContactDetector), so all of them
// detect at the same tick for the same force log.
//
// Real-time contract: Step() allocates nothing, throws nothing and does no I/O; the vectors a command
// points to belong to the strategy and stay valid until its next Step().
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string_view>

#include "refshape/io/range.h"
#include "refshape/shaper/contact_detector.h"
#include "refshape/shaper/reference_strategy.h"
#include "refshape/shaper/strategy_params.h"
#include "refshape/sim/embedded_controller.h"
#include "refshape/sim/robot_model.h"

namespace refshape::sim {

// What a strategy sees at one tick: what a real robot sees (time, nominal reference, measured force,
// and for the torque-level strategies the joint state).
struct StrategyInput {
  double t = 0.0;                                     // [s]
  Eigen::Vector3d sn = Eigen::Vector3d::Zero();       // nominal reference [m], world frame
  Eigen::Vector3d f_meas = Eigen::Vector3d::Zero();   // measured force on the robot [N], world frame
  Eigen::Vector3d s = Eigen::Vector3d::Zero();        // the controlled point now [m]
  const Eigen::VectorXd* q = nullptr;                 // joint positions now [rad], never null
};

// What the controller stage does with this tick.
struct StrategyCommand {
  Eigen::Vector3d sd = Eigen::Vector3d::Zero();  // Cartesian reference [m]: the IK's target (recorded)
  bool detected = false;                         // contact detected (latched)
  ControlMode mode = ControlMode::kPosition;
  // A joint reference that replaces IK(sd) (reflex's brake) [rad, rad/s]; null: IK(sd).
  const Eigen::VectorXd* q_ref = nullptr;
  const Eigen::VectorXd* qd_ref = nullptr;
  const Eigen::VectorXd* tau_extra = nullptr;  // torque added by the controller [N m]; null: none
  // The shaper's law state (z, If, x) for the record; null for every other strategy.
  const shaper::ShaperState* shaper_state = nullptr;
};

class TickStrategy {
 public:
  virtual ~TickStrategy() = default;
  // One tick; overwrites every field of *out.
  virtual void Step(const StrategyInput& in, StrategyCommand* out) noexcept = 0;

 protected:
  TickStrategy() = default;
  TickStrategy(const TickStrategy&) = default;
  TickStrategy& operator=(const TickStrategy&) = default;
};

// What a strategy's factory may use (strategy_registry.h), set up by the simulation before the run.
struct StrategySetup {
  double fth = 0.5;   // the one detection threshold of every strategy [N] (strategy.shaper.fth)
  double dt = 1e-3;   // the control period [s]
  // The controller's own model (not owned; it outlives the strategy), the controlled point's link
  // in it and the point in that link's frame [m].
  const RobotModel* model = nullptr;
  int link_index = -1;
  Eigen::Vector3d p_LP = Eigen::Vector3d::Zero();
};

// Any shaper::ReferenceStrategy (not owned; it must outlive this).
class ReferenceLevelStrategy final : public TickStrategy {
 public:
  explicit ReferenceLevelStrategy(shaper::ReferenceStrategy& strategy) : strategy_(strategy) {}
  void Step(const StrategyInput& in, StrategyCommand* out) noexcept override;

 private:
  shaper::ReferenceStrategy& strategy_;
};

// The torque-level strategies' common part: the detection, and the nominal until it.
class TorqueStrategy : public TickStrategy {
 public:
  void Step(const StrategyInput& in, StrategyCommand* out) noexcept final;

 protected:
  // `detector` is not owned; it must outlive this.
  explicit TorqueStrategy(shaper::ContactDetector& detector) : detector_(detector) {}
  // A tick after detection; since = t - t_c >= 0 [s]. *out holds detected = true and the defaults.
  virtual void React(const StrategyInput& in, double since, StrategyCommand* out) noexcept = 0;

 private:
  shaper::ContactDetector& detector_;
};

class FloatStrategy final : public TorqueStrategy {
 public:
  explicit FloatStrategy(shaper::ContactDetector& detector) : TorqueStrategy(detector) {}

 private:
  void React(const StrategyInput& in, double since, StrategyCommand* out) noexcept override;
};

class ReflexStrategy final : public TorqueStrategy {
 public:
  // The Jacobian is the controller model's (not owned, must outlive this) at the controlled point
  // p_LP [m] of link `link_index` of that model. gain = K_R [-], push_time [s] (finite, >= 0: the
  // scenario checks both).
  ReflexStrategy(shaper::ContactDetector& detector, const RobotModel& model, int link_index,
                 const Eigen::Vector3d& p_LP, double gain, double push_time);

 private:
  void React(const StrategyInput& in, double since, StrategyCommand* out) noexcept override;

  const RobotModel& model_;
  int link_index_;
  Eigen::Vector3d p_LP_;
  double gain_, push_time_;
  bool braked_ = false;
  Eigen::Matrix<double, 3, Eigen::Dynamic> J_;
  Eigen::VectorXd tau_extra_, q_hold_, zeros_;
};

// The descriptors of the torque-level strategies (strategy_registry.h "TickLevelKind"): name,
// parameters (a struct with Serialize, the block strategy.<name>), factory.
struct FloatKind {
  static constexpr std::string_view kName = "float";
  using Params = shaper::NoParams;
  static std::unique_ptr<TickStrategy> Make(const StrategySetup& setup, const Params& params);
};

// reflex [6]: on detection, gravity compensation plus tau = K_R J^T F (the robot is pushed away by the
// amplified measured force) for push_time, then the position controller brakes it to rest at the
// posture it has reached (q_ref = q at that instant).
struct ReflexConfig {
  double gain = 2.0;        // K_R [-]: the measured force amplified twice (a pronounced reflex)
  double push_time = 0.10;  // [s]: about one arm time constant, then brake

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("gain", &gain, io::Range::Closed(0.0, 100.0));
    a->Visit("push_time", &push_time, io::Range::Closed(0.0, 10.0, "s"));
  }
};

struct ReflexKind {
  static constexpr std::string_view kName = "reflex";
  using Params = ReflexConfig;
  static std::unique_ptr<TickStrategy> Make(const StrategySetup& setup, const Params& params);
};

}  // namespace refshape::sim
