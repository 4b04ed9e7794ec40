// End-effector goal trajectories for the solver benchmark: the scripted 20 s sweep, and goals read from CSV.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace vpsc::bench {

struct TimedGoal {
  double t = 0.0;  ///< s
  Eigen::Vector3d position_W = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation_W = Eigen::Quaterniond::Identity();
};

/// The scripted sweep around a start pose: 1 s ramp-in, then a Lissajous figure (+-15 cm in x, +-15 cm in y,
/// +-8 cm in z, periods 10 s / 6.7 s / 5 s times `slowdown`) with +-0.2 rad wrist tilts, `duration_s` long at
/// `rate_hz`. slowdown = 1: peak speed about 0.17 m/s.
std::vector<TimedGoal> scriptedSweep(const Eigen::Vector3d& p0_W, const Eigen::Quaterniond& q0_W,
                                     double duration_s, double rate_hz, double slowdown = 1.0);

/// Reads `t,x,y,z,qx,qy,qz,qw` rows (world frame; s, m, unit quaternion); an optional first header line and
/// lines starting with '#' are skipped. Throws ConfigError naming the file and line for: wrong column count,
/// non-numbers, non-finite values, decreasing t, quaternions off unit norm by more than 1e-3, no rows.
std::vector<TimedGoal> readGoalsCsv(const std::string& path);

/// Goals resampled at `rate_hz` from t = first to t = last row (position linear, orientation slerp).
std::vector<TimedGoal> resample(const std::vector<TimedGoal>& goals, double rate_hz);

}  // namespace vpsc::bench
