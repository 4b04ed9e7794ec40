// Fuzz target: URDF loading (urdfdom's parser, then the project's chain model: joints, limits, capsules).
// A bad URDF must be a ConfigError; anything else is a finding.
#include "fuzz_support.hpp"
#include "vpsc/errors.hpp"
#include "vpsc/robot_model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = vpsc::fuzz::writeInput(data, size, ".urdf");
  try {
    const vpsc::RobotModel model = vpsc::RobotModel::fromUrdfFileLongestChain(path);
    // A model that loads must be usable: forward kinematics at zero.
    vpsc::KinematicsData kd(model);
    vpsc::forwardKinematics(model, Eigen::Isometry3d::Identity(), Eigen::VectorXd::Zero(model.numJoints()),
                            kd);
  } catch (const vpsc::ConfigError&) {
  }
  return 0;
}
