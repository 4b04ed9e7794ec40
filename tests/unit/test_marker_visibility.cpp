// Marker-based visibility (components/camera) on synthetic camera images: an ArUco marker drawn by OpenCV,
// placed at a known pose by the pinhole projection of the robot pair's intrinsics.
#include <gtest/gtest.h>

#include <opencv2/aruco.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "marker_visibility.hpp"
#include "vpsc/errors.hpp"

using namespace vpsc;
using namespace vpsc::camera;

namespace {

CameraIntrinsics intrinsics() {
  return CameraIntrinsics{640, 480, 1.5707963267948966};
}

Eigen::Vector2d project(const cv::Matx33d& K, const Eigen::Vector3d& p_C) {
  return Eigen::Vector2d(K(0, 0) * p_C.x() / p_C.z() + K(0, 2), K(1, 1) * p_C.y() / p_C.z() + K(1, 2));
}

/// The image of marker `id` (side `side_m`, with a white quiet zone of half a side around it) at pose
/// (R_C_marker, p_C_marker) on a gray background; *corners gets the black square's projected corners.
cv::Mat render(const MarkerVisibility& mv, int id, double side_m, const Eigen::Matrix3d& R,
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
  cv::warpPerspective(canvas, image, cv::getPerspectiveTransform(from, to), cv::Size(640, 480),
                      cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(128));
  return image;
}

/// A marker facing the camera (its z towards the camera), tilted by (ax, ay) rad.
Eigen::Matrix3d facing(double ax, double ay) {
  return Eigen::Vector3d(1, -1, -1).asDiagonal() *
         (Eigen::AngleAxisd(ay, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(ax, Eigen::Vector3d::UnitX()))
             .toRotationMatrix();
}

}  // namespace

TEST(MarkerVisibility, SeesTheMarkerWhereThePinholeProjectionPutsIt) {
  MarkerVisibility mv({"DICT_4X4_50", 7, 0.05, 10.0}, intrinsics());
  const Eigen::Matrix3d R = facing(0.2, 0.3);
  const Eigen::Vector3d p(0.05, -0.03, 0.35);
  std::array<Eigen::Vector2d, 4> expected;
  const MarkerObservation o = mv.observe(render(mv, 7, 0.05, R, p, &expected));
  ASSERT_TRUE(o.visible) << o.reason;
  for (int i = 0; i < 4; ++i) EXPECT_LT((o.corners_px[i] - expected[i]).norm(), 1.5) << "corner " << i;
  EXPECT_NEAR(o.side_px, 400.0 * 0.05 / 0.35, 8.0);  // f = 400 px for 640x480 at 90 deg diagonal; tilted
  ASSERT_TRUE(o.pose_valid);
  EXPECT_LT((o.p_C_marker - p).norm(), 0.01) << o.p_C_marker.transpose();
  EXPECT_LT(o.q_C_marker.angularDistance(Eigen::Quaterniond(R)), 0.05);
}

TEST(MarkerVisibility, OcclusionDistanceAndOtherIdsMakeItNotVisible) {
  MarkerVisibility mv({"DICT_4X4_50", 7, 0.05, 10.0}, intrinsics());
  std::array<Eigen::Vector2d, 4> c;
  cv::Mat image = render(mv, 7, 0.05, facing(0.0, 0.0), Eigen::Vector3d(0, 0, 0.5), &c);
  cv::Mat covered = image.clone();
  cv::rectangle(covered, cv::Point(int(c[0].x()) - 20, int(c[0].y()) - 20),
                cv::Point(int(0.5 * (c[0].x() + c[1].x())), int(c[3].y()) + 20), cv::Scalar(90),
                cv::FILLED);  // a box in front of the left half
  EXPECT_FALSE(mv.observe(covered).visible);
  EXPECT_TRUE(mv.observe(image).visible);
  const MarkerObservation far =
      mv.observe(render(mv, 7, 0.05, facing(0.0, 0.0), Eigen::Vector3d(0, 0, 6.0), &c));
  EXPECT_FALSE(far.visible) << far.reason;
  MarkerVisibility strict({"DICT_4X4_50", 7, 0.05, 60.0}, intrinsics());
  const MarkerObservation small = strict.observe(image);
  EXPECT_FALSE(small.visible);
  EXPECT_NE(small.reason.find("too small"), std::string::npos) << small.reason;
  const MarkerObservation other =
      mv.observe(render(mv, 3, 0.05, facing(0.0, 0.0), Eigen::Vector3d(0, 0, 0.5), &c));
  EXPECT_FALSE(other.visible);
  EXPECT_NE(other.reason.find("other markers: 1"), std::string::npos) << other.reason;
}

TEST(MarkerVisibility, RandomPosesAreDetectedWithAccurateCorners) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  MarkerVisibility mv({"DICT_4X4_50", 7, 0.05, 10.0}, intrinsics());
  int tried = 0, seen = 0;
  double worst = 0.0;
  while (tried < 60) {
    const Eigen::Vector3d p(0.15 * u(rng), 0.1 * u(rng), 0.45 + 0.35 * u(rng));
    const Eigen::Matrix3d R = facing(0.6 * u(rng), 0.6 * u(rng));
    std::array<Eigen::Vector2d, 4> c;
    const cv::Mat image = render(mv, 7, 0.05, R, p, &c);
    bool inside = true;
    for (const auto& q : c) inside = inside && q.x() > 30 && q.x() < 610 && q.y() > 30 && q.y() < 450;
    if (!inside || (c[1] - c[0]).norm() < 25.0) continue;
    ++tried;
    const MarkerObservation o = mv.observe(image);
    if (!o.visible) continue;
    ++seen;
    for (int i = 0; i < 4; ++i) worst = std::max(worst, (o.corners_px[i] - c[i]).norm());
  }
  EXPECT_GE(seen, 57) << "of " << tried;
  EXPECT_LT(worst, 2.0);
}

TEST(MarkerVisibility, BadImagesAndParamsAreClearErrors) {
  MarkerVisibility mv({"DICT_4X4_50", 7, 0.05, 10.0}, intrinsics());
  try {
    mv.observe(cv::Mat(100, 100, CV_8UC1, cv::Scalar(0)));
    ADD_FAILURE() << "a wrong size was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("image is 100x100, the camera's intrinsics 640x480"),
              std::string::npos);
  }
  EXPECT_THROW(mv.observe(cv::Mat(480, 640, CV_16UC1)), std::invalid_argument);
  EXPECT_THROW(mv.observe(cv::Mat()), std::invalid_argument);
  try {
    MarkerVisibility bad({"DICT_9X9_1", 7, 0.05, 10.0}, intrinsics());
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown ArUco dictionary 'DICT_9X9_1'; valid: DICT_4X4_50"),
              std::string::npos);
  }
  EXPECT_THROW(MarkerVisibility({"DICT_4X4_50", 7, 0.0, 10.0}, intrinsics()), ConfigError);
}
