// Synthetic camera images for the marker tests: an ArUco marker drawn by OpenCV, placed at a known pose by
// the pinhole projection of the detector's intrinsics, on a gray background.
#pragma once

#include <array>
#include <opencv2/aruco.hpp>
#include <opencv2/imgproc.hpp>
#include <utility>
#include <vector>

#include "marker_visibility.hpp"

namespace vpsc::camera::test {

CameraIntrinsics intrinsics() {
  return CameraIntrinsics{640, 480, 1.5707963267948966};
}

inline Eigen::Vector2d project(const cv::Matx33d& K, const Eigen::Vector3d& p_C) {
  return Eigen::Vector2d(K(0, 0) * p_C.x() / p_C.z() + K(0, 2), K(1, 1) * p_C.y() / p_C.z() + K(1, 2));
}

/// The image of marker `id` (side `side_m`, with a white quiet zone of half a side around it) at pose
/// (R_C_marker, p_C_marker) on a gray background; *corners gets the black square's projected corners.
inline cv::Mat render(const MarkerVisibility& mv, int id, double side_m, const Eigen::Matrix3d& R,
                      const Eigen::Vector3d& p, std::array<Eigen::Vector2d, 4>* corners) {
  cv::Mat marker, canvas(300, 300, CV_8UC1, cv::Scalar(255));
  cv::aruco::drawMarker(cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50), id, 200, marker, 1);
  marker.copyTo(canvas(cv::Rect(50, 50, 200, 200)));
  // Canvas point (x, y) <-> marker frame (X right, Y up, Z out of the marker), in metres. OpenCV puts pixel
  // centres at integer coordinates: the black square's pixels 50..249 span [49.5, 249.5].
  auto metric = [&](double x, double y) {
    return Eigen::Vector3d((x - 149.5) / 200 * side_m, -(y - 149.5) / 200 * side_m, 0);
  };
  const cv::Matx33d& K = mv.cameraMatrix();
  std::vector<cv::Point2f> from, to;
  for (const auto& [x, y] : std::vector<std::pair<double, double>>{{0, 0}, {300, 0}, {300, 300}, {0, 300}}) {
    from.emplace_back(float(x), float(y));
    const Eigen::Vector2d q = project(K, R * metric(x, y) + p);
    to.emplace_back(float(q.x()), float(q.y()));
  }
  const double h = 0.5 * side_m;
  const Eigen::Vector3d c[4] = {{-h, h, 0}, {h, h, 0}, {h, -h, 0}, {-h, -h, 0}};
  for (int i = 0; i < 4; ++i) (*corners)[i] = project(K, R * c[i] + p);
  cv::Mat image;
  cv::warpPerspective(
      canvas, image, cv::getPerspectiveTransform(from, to),
      cv::Size(static_cast<int>(2 * mv.cameraMatrix()(0, 2)), static_cast<int>(2 * mv.cameraMatrix()(1, 2))),
      cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(128));
  return image;
}

/// A marker facing the camera (its z towards the camera), tilted by (ax, ay) rad.
inline Eigen::Matrix3d facing(double ax, double ay) {
  return Eigen::Vector3d(1, -1, -1).asDiagonal() *
         (Eigen::AngleAxisd(ay, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(ax, Eigen::Vector3d::UnitX()))
             .toRotationMatrix();
}

}  // namespace vpsc::camera::test
