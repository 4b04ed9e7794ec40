// The frame tree of the Foxglove channels (derived_channels.hpp): each arm's whole URDF as
// robot_state_publisher publishes it -- one transform per URDF joint, parent link -> child link, frames
// prefixed "<arm>/" -- hung below "world" at the pair's base pose, and the combined URDF of both arms that
// Foxglove's URDF layer draws on those frames. DDS-free; urdfdom stays inside derived_frames.cpp.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "foxglove_messages.hpp"
#include "vpsc/robot_pair.hpp"

namespace vpsc::foxglove {

/// The frame prefix of an arm: "manipulator/" or "camera_arm/".
std::string armPrefix(int arm);

/// One arm's URDF joints with the joint positions they take from a joint state.
class ArmFrameTree {
 public:
  /// Parses the arm's URDF (arm.model.sourcePath()); `arm_name` is "manipulator" or "camera_arm". Throws
  /// ConfigError naming the file if it no longer parses or lacks the model's links.
  ArmFrameTree(const ArmSetup& arm, const std::string& arm_name);

  /// Appends world -> "<arm>/<root>" and one transform per URDF joint, the chain's joints at q (the model's
  /// joint order, RobotModel::joints()), joints off the chain at 0 (within their limits), all stamped
  /// `stamp`.
  void appendTransforms(const Eigen::VectorXd& q, const Time& stamp, std::vector<FrameTransform>* out) const;

  const std::string& rootLink() const { return root_link_; }  ///< the URDF's root link (unprefixed)
  /// World pose of the URDF's root link: the pair's base pose of base_link, moved up the URDF to its root.
  const Eigen::Isometry3d& X_W_root() const { return X_W_root_; }

 private:
  struct Joint {
    std::string parent, child;  ///< prefixed frame names
    Eigen::Isometry3d X_parent_origin = Eigen::Isometry3d::Identity();
    int type = 0;  ///< 0 fixed (or floating/planar: held at the origin), 1 rotating, 2 prismatic
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
    int chain_index = -1;  ///< index into q, or -1: held at default_position
    double default_position = 0.0;
  };
  std::string prefix_;
  std::string root_link_;
  Eigen::Isometry3d X_W_root_ = Eigen::Isometry3d::Identity();
  std::vector<Joint> joints_;  ///< from the root down (breadth first)
};

/// Both arms' URDFs in one, every link, joint and material renamed "<arm>/<name>", below a root link
/// "world" with fixed joints "world_to_<arm>" at the arms' root poses (ArmFrameTree::X_W_root); numbers as
/// the files give them. Links without a <visual> get their collision geometry as one, in the arm's colour, so
/// that a URDF viewer draws the robots (vpsc's URDFs carry collision geometry only), and the pair's extra
/// capsules (the gripper, the camera housing) are added as a cylinder and two spheres. Transmissions and
/// other extensions are left out. Throws ConfigError naming the file if an arm's URDF no longer reads.
std::string combinedUrdf(const RobotPair& pair);

/// One arm's URDF as combinedUrdf() writes it, alone: every link, joint and material renamed "<arm>/<name>"
/// (`arm` 0: "manipulator/", 1: "camera_arm/"), rooted at the arm's prefixed root link (no "world" link, no
/// mount joint), so its links are the frames of that arm's transforms and a URDF layer shows the one arm.
/// Throws ConfigError naming the file if the arm's URDF no longer reads.
std::string armUrdf(const RobotPair& pair, int arm);

/// The frame transform of an isometry (translation, unit quaternion).
FrameTransform toFrameTransform(const Eigen::Isometry3d& X_parent_child, const std::string& parent,
                                const std::string& child, const Time& stamp);

}  // namespace vpsc::foxglove
