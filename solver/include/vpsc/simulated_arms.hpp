// Simulated robots: ideal joint-position tracking of the solver's commands within each joint's velocity and
// position limits -- a stand-in for both arms' drivers (the robot-simulator component reuses it).
#pragma once

#include <Eigen/Core>

#include "vpsc/robot_pair.hpp"

namespace vpsc {

class SimulatedArms {
 public:
  /// Starts at the pair's start configuration.
  explicit SimulatedArms(const RobotPair& pair);

  /// Sets the joint state. Throws ConfigError if it has the wrong size, or a joint value is not finite or
  /// outside its limits (naming the arm, the joint and the value).
  void reset(const Eigen::VectorXd& theta);

  /// Integrates dt_s seconds: every joint moves towards its commanded position at up to its velocity limit
  /// and stays within its position limits. Non-finite command entries hold that joint. Returns the number of
  /// joints that could not reach their command this step (0 for commands within the limits).
  int step(const Eigen::VectorXd& command, double dt_s);

  const Eigen::VectorXd& state() const { return theta_; }  ///< [theta_m; theta_c], rad
  double time_s() const { return time_s_; }

 private:
  RobotModel manipulator_, camera_arm_;  ///< copies: the checks of reset() name their joints
  Eigen::VectorXd theta_, lower_, upper_, max_velocity_;
  double time_s_ = 0.0;
};

}  // namespace vpsc
