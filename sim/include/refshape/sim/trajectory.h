// QuinticTrajectory: the paper's rest-to-rest nominal trajectory of the controlled point.
//
//   s(t)   = start + (end - start) S(tau),     S(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5
//   s'(t)  = (end - start) S'(tau) / d,        S'(tau) = 30 tau^2 (1 - tau)^2
//   s''(t) = (end - start) S''(tau) / d^2,     S''(tau) = 60 tau (1 - tau) (1 - 2 tau)
//   tau = (t - t0) / d clamped to [0, 1]: the point holds at `start` before t0 and at `end` after
//   t0 + d, with zero velocity and acceleration there (positions in m, world frame; t, t0, d in s).
//
// The peak speed is at the midpoint tau = 1/2: |s'|max = (15/8) |end - start| / d, so a peak speed v
// needs d = 1.875 |end - start| / v (FromPeakSpeed; MODELS.md: d = 0.364 / v for the paper's 0.194 m).
// Evaluation is allocation-free and noexcept; the constructors validate (std::invalid_argument).
#pragma once

#include <Eigen/Core>

namespace refshape::sim {

struct TrajectorySample {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      // s   [m]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      // s'  [m/s]
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  // s'' [m/s^2]
};

class QuinticTrajectory {
 public:
  // duration d > 0 [s], t0 >= 0 finite [s], start/end finite [m].
  QuinticTrajectory(const Eigen::Vector3d& start, const Eigen::Vector3d& end, double duration,
                    double t0 = 0.0);
  // d = 1.875 |end - start| / peak_speed; peak_speed > 0 [m/s]; start != end.
  static QuinticTrajectory FromPeakSpeed(const Eigen::Vector3d& start, const Eigen::Vector3d& end,
                                         double peak_speed, double t0 = 0.0);

  TrajectorySample Evaluate(double t) const noexcept;
  Eigen::Vector3d Position(double t) const noexcept { return Evaluate(t).position; }

  const Eigen::Vector3d& start() const { return start_; }
  const Eigen::Vector3d& end() const { return end_; }
  double duration() const { return duration_; }
  double t0() const { return t0_; }
  double peak_speed() const { return 1.875 * (end_ - start_).norm() / duration_; }  // [m/s]

 private:
  Eigen::Vector3d start_, end_;
  double duration_;
  double t0_;
};

}  // namespace refshape::sim
