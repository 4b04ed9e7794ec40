// Kinematics of the manipulator + camera-arm pair for one state vector theta = [theta_m; theta_c]: both arms'
// forward kinematics and the derived world-frame quantities the objectives read. Preallocated: update() does
// not allocate.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "vpsc/robot_pair.hpp"

namespace vpsc {

enum Arm : int { kManipulator = 0, kCameraArm = 1 };

/// A collision capsule of either arm, in world coordinates after update().
struct WorldCapsule {
  int arm = 0;
  int body = 0;         ///< body of that arm's model
  int model_index = 0;  ///< index into that arm's RobotModel::capsules()
  Eigen::Vector3d a_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d b_W = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

class DualArmKinematics {
 public:
  /// Keeps a reference to `pair`, which must outlive this object.
  explicit DualArmKinematics(const RobotPair& pair);

  /// Forward kinematics for theta (size pair.dof()).
  void update(const Eigen::VectorXd& theta);

  const RobotPair& pair() const { return pair_; }
  const RobotModel& model(int arm) const {
    return arm == kManipulator ? pair_.manipulator.model : pair_.camera_arm.model;
  }
  const Eigen::Isometry3d& basePose(int arm) const {
    return arm == kManipulator ? pair_.manipulator.X_W_base : pair_.camera_arm.X_W_base;
  }
  int offset(int arm) const { return arm == kManipulator ? 0 : pair_.manipulatorDof(); }
  const KinematicsData& data(int arm) const { return kin_[arm]; }
  const Eigen::VectorXd& q(int arm) const { return q_[arm]; }

  int tipBody() const { return tip_body_; }
  int cameraBody() const { return camera_body_; }

  // World-frame quantities after update().
  Eigen::Vector3d p_W_tip;              ///< manipulator tip link origin (the EE goal applies here), m
  Eigen::Matrix3d R_W_tip;              ///< manipulator tip orientation
  Eigen::Vector3d manipulation_axis_W;  ///< f_m, unit
  Eigen::Vector3d p_W_visual_target;    ///< the point on the tool the camera looks at, m
  Eigen::Vector3d p_W_camera;           ///< camera optical centre, m
  /// Camera optical frame (the ROS/OpenCV convention): x = image right, y = image down, z = forward.
  Eigen::Matrix3d R_W_camera;
  Eigen::Vector3d camera_forward_W;    ///< f_c, unit optical axis
  Eigen::Vector3d camera_up_W;         ///< unit image-up axis
  Eigen::Vector3d camera_side_W;       ///< unit image-right axis, forward x up
  std::vector<WorldCapsule> capsules;  ///< both arms: manipulator first

 private:
  const RobotPair& pair_;
  KinematicsData kin_[2];
  Eigen::VectorXd q_[2];
  int tip_body_ = 0;
  int camera_body_ = 0;
  Eigen::Isometry3d X_tipbody_tip_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_cambody_camlink_ = Eigen::Isometry3d::Identity();
};

}  // namespace vpsc
