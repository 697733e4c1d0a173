// TickLoop: one run, tick by tick, as a short list of stages over a per-tick state.
//
//   tick i, t = i dt (dt = the control period = one plant step), in this order and nowhere else:
//     Sense       s = X_WL(controlled link) p_LP; F_true,j = contact force on sensor link j;
//                 F_meas = sum_j SensorModel_j(F_true,j); the obstacle's contact reading
//     Strategy    sn = nominal(t); the strategy's command (tick_strategy.h): sd, detected, and for
//                 the torque-level strategies the controller mode, a joint reference, an added torque
//     Controller  q_ref = IK(sd) with velocity feed-forward (sd - sd_prev) / dt (the nominal's velocity
//                 at tick 0), unless the command gives q_ref; q_ref'' = (q_ref'_i - q_ref'_{i-1}) / dt
//                 (q_ref'_{-1} = 0: the run starts at rest; 0 when the command gives q_ref, a hold); tau = EmbeddedController(q, q', q_ref,
//                 q_ref', q_ref'', tau_extra) in the command's mode.
//                 Lag of q_ref'': q_ref' = (q_ref_i - q_ref_{i-1}) / dt is the velocity at t - dt/2 and
//                 its difference the acceleration at t - dt (one tick late; the reference's future is
//                 not known, the shaper reacts to this tick's force). In the computed-torque error
//                 loop this leaves a forcing of dt * (change of q_ref'' over one tick), i.e. of order
//                 dt^2 times the reference's jerk (docs/simulator.md, "Stepping, torques and explicit PD").
//     Record      the tick sample, the q / q_ref / tau rows, the poses every 1/pose_rate (all at time t)
//     Plant       set tau, step by dt; then stop with status "diverged: <reason>" on a non-finite plant
//                 state or torque, a joint faster than 5x its velocity limit, a sensor force above
//                 1e5 N, or a non-finite force or controller input
//
// The components are the run's own (Simulation builds them from a scenario); the plant is seen only
// through PlantPort, so tests drive the same loop against a small fake plant. The controller, IK and
// strategies use the controller's own model, never the plant's internals.
//
// Real-time contract: the record is sized once before the first tick; the ticks allocate nothing and
// throw nothing (the components' contracts), with two exits that do, each once and only to end the
// loop: the stop check every 1024 ticks throws io::StopRequested after SIGINT/SIGTERM
// (io/stop_signal.h), and a diverged run's status message is composed (a string) when it stops.
// Inconsistent parts (sizes, indices) are a programming
// error: REFSHAPE_DEMAND aborts, in every build type.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "refshape/sim/differential_ik.h"
#include "refshape/sim/embedded_controller.h"
#include "refshape/sim/plant_port.h"
#include "refshape/sim/sensor_model.h"
#include "refshape/sim/simulation_result.h"
#include "refshape/sim/tick_strategy.h"
#include "refshape/sim/trajectory.h"

namespace refshape::sim {

// The run's components (not owned: they must outlive the loop) and what the loop reads and records.
struct TickLoopParts {
  PlantPort* plant = nullptr;
  std::vector<SensorModel>* sensors = nullptr;  // one per entry of sensor_links
  const QuinticTrajectory* trajectory = nullptr;
  TickStrategy* strategy = nullptr;
  DifferentialIk* ik = nullptr;
  EmbeddedController* controller = nullptr;

  // In the plant's indices.
  int controlled_link = -1;                                    // link carrying the controlled point
  Eigen::Vector3d controlled_offset = Eigen::Vector3d::Zero();  // p_LP [m]
  std::vector<int> sensor_links;
  int obstacle = -1;  // -1: none

  std::vector<std::string> joint_names;  // one per dof (the record's columns, the divergence message)
  Eigen::VectorXd velocity_limits;       // per dof [rad/s | m/s], > 0 (the divergence check)
  // Per dof: true for a prismatic joint (its speed in m/s in the divergence message), false for a
  // rotational one (rad/s); empty: every joint rotational.
  std::vector<bool> prismatic;
  std::vector<std::string> pose_bodies;  // the recorded bodies' names ...
  std::vector<int> pose_links;           // ... and their plant links (-1: the obstacle)
  double dt = 1e-3;                      // [s], > 0
  double duration = 0.0;                 // [s]: round(duration / dt) ticks
  double pose_rate = 0.0;                // [Hz]; 0 = no poses
  std::string iso_region = "none";       // run_folder::MetricsOptions::iso_region
  double contact_radius = 0.010;         // run_folder::MetricsOptions::contact_radius [m]
  double detect_threshold = std::numeric_limits<double>::quiet_NaN();  // ... ::detect_threshold [N]
  double latch_delta = 1.0;              // ... ::latch_delta [-]
};

class TickLoop {
 public:
  // REFSHAPE_DEMANDs that the parts fit together (non-null, one sensor model per sensor link, every
  // per-dof size equal to the plant's dof count, dt > 0).
  explicit TickLoop(const TickLoopParts& parts);
  ~TickLoop();
  TickLoop(const TickLoop&) = delete;
  TickLoop& operator=(const TickLoop&) = delete;

  // Runs every tick, or until the run diverges; then computes the metrics. Call once: the
  // components keep their state.
  SimulationResult Run();

 private:
  struct Tick;  // the per-tick state the stages fill in (tick_loop.cc)

  void Sense(Tick& k);
  void Strategy(Tick& k);
  void Control(Tick& k);
  void Record(const Tick& k, SimulationResult* result);
  void StepPlant(const Tick& k, SimulationResult* result);
  bool Diverged(const Tick& k, std::string* status) const;

  TickLoopParts parts_;
  int n_ = 0;           // dofs
  int n_ticks_ = 0;
  int pose_every_ = 0;  // ticks between pose frames; 0 = none
  std::size_t pose_values_ = 0;  // pose values written so far (the record is sized up front)
  Eigen::VectorXd zeros_;
  Eigen::VectorXd qd_ref_prev_, qdd_ref_;  // the reference acceleration's difference [rad/s, rad/s^2]
  Eigen::Vector3d sd_prev_ = Eigen::Vector3d::Zero();
};

}  // namespace refshape::sim
