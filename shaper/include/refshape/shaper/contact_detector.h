// ContactDetector: the one contact detection shared by every reaction strategy (and by the
// torque-level modes in sim/), so that all of them detect at the same sample for the same force
// log.
//
//   Df_i = F_i   if |F_i| >= fth,   else 0       paper eq. (2): a gate, not a dead zone [N]
//   tc   = the first sample t at which some Df_i != 0          [s], one time for all axes
//
// F is the measured force of the environment on the robot, world frame W [N]. Once detected, the
// detector stays latched until Reset() (a new trajectory); Df keeps being computed every sample.
// This is exactly the latch rule of ReferenceShaper (steps 1-2 of its discrete-time contract), and
// the gate is the same function, shaper::ContactGate; tests check that both latch at the same
// sample.
//
// Real-time contract: Update() allocates nothing, throws nothing and does no I/O.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>

#include "refshape/shaper/reference_shaper.h"

namespace refshape::shaper {

// Empty when valid; otherwise "fth = <value> is out of range: must be a finite number >= 0 (N)".
std::string ValidateContactThreshold(double fth);

class ContactDetector {
 public:
  // Throws std::invalid_argument if ValidateContactThreshold(fth) is not empty.
  explicit ContactDetector(double fth);

  // One control sample at time t [s] with measured force F [N]. Computes Df; returns true only on
  // the sample at which detection happens (the latch edge), false before and after it.
  bool Update(double t, const Vec3& force) noexcept;

  // Re-arm: not detected, tc = NaN, Df = 0.
  void Reset() noexcept;

  double fth() const noexcept { return fth_; }
  bool detected() const noexcept { return detected_; }
  // tc [s]; NaN while not detected.
  double t_detect() const noexcept { return t_detect_; }
  // Df of the last sample [N].
  const Vec3& gated_force() const noexcept { return gated_force_; }

 private:
  double fth_;
  bool detected_ = false;
  double t_detect_ = std::numeric_limits<double>::quiet_NaN();
  Vec3 gated_force_ = Vec3::Zero();
};

}  // namespace refshape::shaper
