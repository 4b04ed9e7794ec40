// Marker-based visibility (solver/camera) on synthetic camera images: an ArUco marker drawn by OpenCV,
// placed at a known pose by the pinhole projection of the robot pair's intrinsics.
#include <gtest/gtest.h>

#include <random>

#include "image.hpp"
#include "marker_visibility.hpp"
#include "synthetic_marker.hpp"
#include "vpsc/errors.hpp"

using namespace vpsc;
using namespace vpsc::camera;
using namespace vpsc::camera::test;

TEST(MarkerVisibility, SeesTheMarkerWhereThePinholeProjectionPutsIt) {
  MarkerVisibility mv({"DICT_4X4_50", {7}, 0.05, 10.0}, intrinsics());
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
  MarkerVisibility mv({"DICT_4X4_50", {7}, 0.05, 10.0}, intrinsics());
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
  MarkerVisibility strict({"DICT_4X4_50", {7}, 0.05, 60.0}, intrinsics());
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
  MarkerVisibility mv({"DICT_4X4_50", {7}, 0.05, 10.0}, intrinsics());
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
  MarkerVisibility mv({"DICT_4X4_50", {7}, 0.05, 10.0}, intrinsics());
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
    MarkerVisibility bad({"DICT_9X9_1", {7}, 0.05, 10.0}, intrinsics());
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown ArUco dictionary 'DICT_9X9_1'; valid: DICT_4X4_50"),
              std::string::npos);
  }
  EXPECT_THROW(MarkerVisibility({"DICT_4X4_50", {7}, 0.0, 10.0}, intrinsics()), ConfigError);
}

TEST(ImageMessage, BadMessagesAreRefusedWithTheReasonAndGoodOnesViewTheirBytes) {
  std::vector<uint8_t> data(4 * 3 * 2, 0);  // 4x2 px, 3 bytes per px
  data[0] = 10, data[2] = 30;               // first pixel: R=10, B=30 if read as rgb8
  std::string error;
  auto refused = [&](uint32_t w, uint32_t h, const std::string& enc, uint32_t step, size_t size,
                     const std::string& fragment) {
    error.clear();
    const cv::Mat m = imageFromMessage(w, h, enc, step, data.data(), size, &error);
    EXPECT_TRUE(m.empty()) << enc;
    EXPECT_NE(error.find(fragment), std::string::npos) << error;
  };
  refused(4, 2, "yuv422", 12, 24, "image 4x2 'yuv422': unknown encoding (valid: mono8, bgr8, rgb8)");
  refused(0, 2, "bgr8", 12, 24, "width and height must be 1-8192 px");
  refused(9000, 2, "bgr8", 27000, 24, "width and height must be 1-8192 px");
  refused(4, 2, "bgr8", 8, 16, "step 8 is shorter than a row (12 bytes)");
  refused(4, 2, "bgr8", 12, 20, "20 bytes of data, step * height is 24");
  const cv::Mat bgr = imageFromMessage(4, 2, "bgr8", 12, data.data(), data.size(), &error);
  ASSERT_EQ(bgr.size(), cv::Size(4, 2));
  EXPECT_EQ(bgr.data, data.data()) << "bgr8 is viewed, not copied";
  const cv::Mat rgb = imageFromMessage(4, 2, "rgb8", 12, data.data(), data.size(), &error);
  ASSERT_EQ(rgb.type(), CV_8UC3);
  EXPECT_EQ(rgb.at<cv::Vec3b>(0, 0), cv::Vec3b(30, 0, 10)) << "rgb8 converted to BGR";
  const cv::Mat mono = imageFromMessage(8, 3, "mono8", 8, data.data(), 24, &error);
  EXPECT_EQ(mono.type(), CV_8UC1);
  EXPECT_EQ(encodingOf(mono), "mono8");
  EXPECT_EQ(encodingOf(bgr), "bgr8");
}
