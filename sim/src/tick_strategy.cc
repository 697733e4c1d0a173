#include "refshape/sim/tick_strategy.h"

#include <stdexcept>

#include "refshape/io/demand.h"

namespace refshape::sim {
namespace {

// A torque-level strategy with the detector it detects with (owned; declared first, so that it is
// built before the strategy that refers to it).
template <class S>
class WithOwnDetector final : public TickStrategy {
 public:
  template <class... Args>
  explicit WithOwnDetector(double fth, Args&&... args) : detector_(fth), strategy_(detector_, std::forward<Args>(args)...) {}
  void Step(const StrategyInput& in, StrategyCommand* out) noexcept override { strategy_.Step(in, out); }

 private:
  shaper::ContactDetector detector_;
  S strategy_;
};

}  // namespace

void ReferenceLevelStrategy::Step(const StrategyInput& in, StrategyCommand* out) noexcept {
  *out = StrategyCommand{};
  out->sd = strategy_.Step(in.t, in.sn, in.f_meas);
  out->detected = strategy_.detected();
  out->shaper_state = strategy_.shaper_state();
}

void TorqueStrategy::Step(const StrategyInput& in, StrategyCommand* out) noexcept {
  detector_.Update(in.t, in.f_meas);
  *out = StrategyCommand{};
  out->detected = detector_.detected();
  if (!out->detected) {
    out->sd = in.sn;
    return;
  }
  React(in, in.t - detector_.t_detect(), out);
}

void FloatStrategy::React(const StrategyInput& in, double /*since*/, StrategyCommand* out) noexcept {
  out->mode = ControlMode::kGravityCompensation;
  out->sd = in.s;
}

ReflexStrategy::ReflexStrategy(shaper::ContactDetector& detector, const RobotModel& model,
                               int link_index, const Eigen::Vector3d& p_LP, double gain,
                               double push_time)
    : TorqueStrategy(detector),
      model_(model),
      link_index_(link_index),
      p_LP_(p_LP),
      gain_(gain),
      push_time_(push_time),
      J_(3, model.num_dofs()),
      tau_extra_(Eigen::VectorXd::Zero(model.num_dofs())),
      q_hold_(Eigen::VectorXd::Zero(model.num_dofs())),
      zeros_(Eigen::VectorXd::Zero(model.num_dofs())) {
  REFSHAPE_DEMAND(link_index >= 0 && link_index < model.num_links());
}

void ReflexStrategy::React(const StrategyInput& in, double since, StrategyCommand* out) noexcept {
  const Eigen::VectorXd& q = *in.q;
  REFSHAPE_DEMAND(q.size() == q_hold_.size());  // the model's joints are the plant's
  out->sd = in.s;
  if (since < push_time_) {  // pushed away by the amplified measured force
    out->mode = ControlMode::kGravityCompensation;
    model_.PointJacobian(q, link_index_, p_LP_, J_);
    tau_extra_.noalias() = gain_ * (J_.transpose() * in.f_meas);
    out->tau_extra = &tau_extra_;
    braked_ = false;
    return;
  }
  if (!braked_) {  // after the push: brake to rest where the arm is now
    q_hold_ = q;
    braked_ = true;
  }
  out->mode = ControlMode::kPosition;
  out->q_ref = &q_hold_;
  out->qd_ref = &zeros_;
}

std::unique_ptr<TickStrategy> FloatKind::Make(const StrategySetup& setup, const Params&) {
  return std::make_unique<WithOwnDetector<FloatStrategy>>(setup.fth);
}

std::unique_ptr<TickStrategy> ReflexKind::Make(const StrategySetup& setup, const Params& params) {
  if (setup.model == nullptr) throw std::invalid_argument("reflex: needs the controller's model (StrategySetup::model)");
  return std::make_unique<WithOwnDetector<ReflexStrategy>>(setup.fth, *setup.model, setup.link_index, setup.p_LP,
                                                           params.gain, params.push_time);
}

}  // namespace refshape::sim
