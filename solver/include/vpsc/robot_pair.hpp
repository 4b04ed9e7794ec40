// A robot-pair setup: which URDF is the manipulator and which the camera arm, where they stand, their tool
// and camera conventions and their starting configurations (params/pairs/*.yaml; format in
// docs/params.md#robot-pair-files-paramspairsyaml).
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "vpsc/robot_model.hpp"

namespace vpsc {

struct ArmSetup {
  RobotModel model;
  Eigen::Isometry3d X_W_base = Eigen::Isometry3d::Identity();  ///< world pose of the model's base link
  Eigen::VectorXd start_configuration;                         ///< rad, within the joint limits
};

/// Pinhole intrinsics of the arm camera (no distortion): focal length from the diagonal field of view.
struct CameraIntrinsics {
  int width_px = 1280;
  int height_px = 720;
  double diagonal_fov_rad = 1.5707963267948966;  ///< 90 degrees, like the paper's webcams
  /// Focal length in pixels (square pixels, principal point at the image centre).
  double focalLengthPx() const;
  /// tan of half the horizontal / vertical field of view.
  double tanHalfFovX() const;
  double tanHalfFovY() const;
};

/// One ArUco marker fixed to the manipulator's tip link. Its frame is OpenCV's marker frame: origin at the
/// centre of the black square, x to its right edge, y to its top edge, z out of the printed face.
struct MarkerPlacement {
  int id = 0;
  Eigen::Isometry3d X_tip_marker = Eigen::Isometry3d::Identity();
};

/// The markers on the end effector (the pair file's `manipulator.markers`): what the simulated camera
/// renders and what the marker visibility backend looks for. Any one of them seen is the tool seen.
struct EndEffectorMarkers {
  std::string dictionary;  ///< an OpenCV predefined dictionary name ("DICT_4X4_50"); checked by vpsc_camera
  double side_m = 0.0;     ///< the black square's side, m (the printed quiet zone around it is extra)
  std::vector<MarkerPlacement> placements;
};

struct RobotPair {
  std::string name;
  std::string file;
  ArmSetup manipulator;
  ArmSetup camera_arm;

  // Manipulator end effector (all in the frame of the manipulator's tip link).
  Eigen::Vector3d manipulation_axis_tip = Eigen::Vector3d::UnitZ();  ///< unit tool approach axis ("forward")
  Eigen::Vector3d visual_target_tip = Eigen::Vector3d::Zero();       ///< m, the point the camera looks at
  /// Manipulator links whose capsules count for the occlusion objective (the line of sight must avoid them).
  std::vector<std::string> occlusion_links;
  /// Points spread over the end effector (tip-link frame, m) that the visibility check casts rays to (the
  /// pair file's `visibility_points`; just the visual target if absent). A view that reaches only some of
  /// them is a sliver, not a view.
  std::vector<Eigen::Vector3d> visibility_points_tip;
  /// Empty placements if the pair file has no `markers`.
  EndEffectorMarkers markers;

  // Camera (all in the frame of `camera_link` on the camera arm).
  std::string camera_link;
  Eigen::Vector3d camera_position_link = Eigen::Vector3d::Zero();       ///< m, optical centre
  Eigen::Vector3d camera_optical_axis_link = Eigen::Vector3d::UnitZ();  ///< unit, viewing direction
  Eigen::Vector3d camera_up_axis_link = Eigen::Vector3d::UnitX();  ///< unit, image up, orthogonal to optical
  CameraIntrinsics camera_intrinsics;

  int manipulatorDof() const { return manipulator.model.numJoints(); }
  int cameraDof() const { return camera_arm.model.numJoints(); }
  int dof() const { return manipulatorDof() + cameraDof(); }
  /// [start_manipulator; start_camera]
  Eigen::VectorXd startConfiguration() const;

  /// Loads and validates a pair file; URDF paths are relative to the pair file. Throws ConfigError.
  static RobotPair loadFile(const std::string& path);
};

}  // namespace vpsc
