// Marker-based visibility (the paper's hardware path): is the ArUco marker on the manipulator's end effector
// seen in the camera image, where, how large, and at what pose? OpenCV's aruco module (Debian's OpenCV 4.6
// contrib). DDS-free: vpsc-visibility's `marker` backend and the tests use it directly.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "vpsc/robot_pair.hpp"
#include "vpsc/visibility.hpp"

namespace vpsc::camera {

struct MarkerParams {
  std::string dictionary = "DICT_4X4_50";  ///< an OpenCV predefined ArUco dictionary name
  std::vector<int> ids = {0};              ///< the end effector's markers: any one seen is the tool seen
  double side_m = 0.05;                    ///< the marker's black square, m
  double min_side_px = 10.0;  ///< smaller in the image: too small to trust (reported as not visible)
};

/// The pair's end-effector markers (`manipulator.markers`) with the node's min_side_px. Throws ConfigError
/// naming the pair file if it places no markers or names an unknown dictionary.
MarkerParams markerParamsOf(const RobotPair& pair, double min_side_px);

/// The pair's intrinsics for an image of width x height px: the same field of view, so the same aspect
/// ratio (within one pixel); throws ConfigError naming `what` otherwise.
CameraIntrinsics intrinsicsForImage(const CameraIntrinsics& intrinsics, int width_px, int height_px,
                                    const std::string& what);

/// The OpenCV dictionary of a name like "DICT_4X4_50"; throws ConfigError listing the valid names.
int dictionaryId(const std::string& name);

struct MarkerObservation {
  bool visible = false;
  int id = -1;         ///< the marker reported (the largest of the params' ids detected), -1 if none
  std::string reason;  ///< why not ("not detected", "too small: 6.1 px", ...), or "seen"
  std::array<Eigen::Vector2d, 4> corners_px{};  ///< image corners (u right, v down), OpenCV's order
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();
  double side_px = 0.0;  ///< mean side length in the image
  bool pose_valid = false;
  Eigen::Vector3d p_C_marker = Eigen::Vector3d::Zero();  ///< marker centre in the camera optical frame, m
  Eigen::Quaterniond q_C_marker = Eigen::Quaterniond::Identity();
};

/// The marker backend's verdict with the robot model: a seen marker counts only if the tool is also inside
/// the image and not hidden by either arm's own links -- `arms` is a VisibilityChecker report over an empty
/// scene at the measured joint angles (the robots are known on hardware too; the scene is not). Otherwise
/// visible is cleared and the reason names what hides the tool (`arms_blocker`).
MarkerObservation withArmOcclusion(MarkerObservation marker, const VisibilityReport& arms,
                                   const std::string& arms_blocker);

class MarkerVisibility {
 public:
  /// Intrinsics: the robot pair's (pinhole, principal point at the image centre, no distortion).
  MarkerVisibility(const MarkerParams& params, const CameraIntrinsics& intrinsics);
  /// One image: 8-bit, 1 channel (gray) or 3 (BGR), the intrinsics' size. Throws std::invalid_argument for
  /// another size or type.
  MarkerObservation observe(const cv::Mat& image) const;
  const cv::Matx33d& cameraMatrix() const { return K_; }
  const CameraIntrinsics& intrinsics() const { return intrinsics_; }
  const MarkerParams& params() const { return params_; }

 private:
  MarkerParams params_;
  CameraIntrinsics intrinsics_;
  cv::Matx33d K_;
  int dictionary_;
};

}  // namespace vpsc::camera
