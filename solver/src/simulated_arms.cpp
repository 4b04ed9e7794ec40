#include "vpsc/simulated_arms.hpp"

#include <algorithm>
#include <cmath>

#include "vpsc/errors.hpp"

namespace vpsc {

SimulatedArms::SimulatedArms(const RobotPair& pair)
    : manipulator_(pair.manipulator.model),
      camera_arm_(pair.camera_arm.model),
      lower_(pair.dof()),
      upper_(pair.dof()),
      max_velocity_(pair.dof()) {
  int k = 0;
  for (const RobotModel* m : {&pair.manipulator.model, &pair.camera_arm.model}) {
    for (const JointInfo& j : m->joints()) {
      lower_[k] = j.lower;
      upper_[k] = j.upper;
      max_velocity_[k] = j.max_velocity;
      ++k;
    }
  }
  theta_ = pair.startConfiguration();
}

void SimulatedArms::reset(const Eigen::VectorXd& theta) {
  if (theta.size() != theta_.size()) {
    throw ConfigError("simulated arms: state has " + std::to_string(theta.size()) + " joints, expected " +
                      std::to_string(theta_.size()));
  }
  const int nm = manipulator_.numJoints();
  manipulator_.checkConfiguration(theta.head(nm), "simulated arms: manipulator", 0.0);
  camera_arm_.checkConfiguration(theta.tail(camera_arm_.numJoints()), "simulated arms: camera arm", 0.0);
  theta_ = theta;
  time_s_ = 0.0;
}

int SimulatedArms::step(const Eigen::VectorXd& command, double dt_s) {
  int short_of_command = 0;
  const double dt = std::isfinite(dt_s) ? std::max(0.0, dt_s) : 0.0;
  for (Eigen::Index i = 0; i < theta_.size() && i < command.size(); ++i) {
    if (!std::isfinite(command[i])) {
      ++short_of_command;
      continue;
    }
    const double target = std::clamp(command[i], lower_[i], upper_[i]);
    const double max_move = max_velocity_[i] * dt;
    const double move = std::clamp(target - theta_[i], -max_move, max_move);
    theta_[i] += move;
    if (std::abs(command[i] - theta_[i]) > 1e-12) ++short_of_command;
  }
  time_s_ += dt;
  return short_of_command;
}

}  // namespace vpsc
