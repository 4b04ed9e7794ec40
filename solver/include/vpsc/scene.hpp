// The static environment: convex primitives (boxes, cylinders, spheres) in the world frame, from a scene
// file.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "vpsc/geometry.hpp"

namespace vpsc {

struct RobotPair;

struct Scene {
  std::string name;
  std::string file;  ///< where it was loaded from ("" for scenes built in code)
  std::string notes;
  std::vector<Shape> objects;
  /// The manipulator's task configuration in this scene, per robot-pair name (rad); empty for scenes without
  /// a task (the solver benchmark's table top).
  std::map<std::string, Eigen::VectorXd> manipulator_configurations;
  /// A collision-free camera-arm configuration to start the live graph from (vpsc-robot-sim), per robot-pair
  /// name (rad); optional -- for scenes where the pair's own start configuration collides.
  std::map<std::string, Eigen::VectorXd> camera_arm_configurations;
  /// Unit direction from the end effector towards the viewpoints that can see it, as the scene's author
  /// states it (vpsc-scene-check compares it with the sampled one); zero if not stated.
  Eigen::Vector3d expected_view_direction = Eigen::Vector3d::Zero();

  /// The task configuration for `pair`, checked against its joint limits. Throws ConfigError naming the
  /// scene file if the scene has none for the pair (listing the pairs it has) or it is invalid.
  Eigen::VectorXd manipulatorConfiguration(const RobotPair& pair) const;
  /// The scene's camera-arm start for `pair`, checked against its joint limits (ConfigError naming the
  /// file), or none.
  std::optional<Eigen::VectorXd> cameraArmConfiguration(const RobotPair& pair) const;
  /// Both arms at the scene's task start: the pair's start configuration with the scene's manipulator
  /// configuration (required: ConfigError as manipulatorConfiguration) and its camera-arm start if it has one.
  Eigen::VectorXd taskStart(const RobotPair& pair) const;

  /// Loads `params/scenes/*.yaml` (format in docs/params.md#scene-files-paramsscenesyaml): keys `name`,
  /// `description`, `notes`,
  /// `manipulator_configurations` and `camera_arm_configurations` {pair name: [rad...]},
  /// `expected_view_direction`, `objects`; each object
  /// has `name`, `type` (box | cylinder | sphere), `pose` {xyz, rpy} of its centre in the world frame, and
  /// `size` [x, y, z] full extents (box), `radius` (sphere), `radius` + `length` (cylinder along local z).
  /// Throws ConfigError naming the file and key for anything malformed.
  static Scene loadFile(const std::string& path);
};

}  // namespace vpsc
