// urdfdom's pose as an Eigen isometry: what the robot model and the Foxglove frames read URDF origins with.
// Include only where urdfdom's headers are on the include path (vpsc_solver, vpsc_foxglove).
#pragma once

#include <urdf_model/pose.h>

#include <Eigen/Geometry>

namespace vpsc {

/// The transform a URDF <origin> describes (its quaternion normalised: urdfdom keeps what rpy gave).
inline Eigen::Isometry3d toIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  X.linear() = Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  return X;
}

}  // namespace vpsc
