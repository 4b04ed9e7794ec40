// The simulated camera (solver/camera/renderer): frames rendered headless through EGL/Mesa put the end
// effector's markers where the pinhole model projects them, hide them behind objects, and are repeatable.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "marker_visibility.hpp"
#include "renderer.hpp"
#include "vpsc/errors.hpp"
#include "vpsc/visibility.hpp"

using namespace vpsc;
using namespace vpsc::camera;

namespace {

const std::string kParams = VPSC_PARAMS_DIR;

struct MarkerRig {
  RobotPair pair = RobotPair::loadFile(kParams + "/pairs/ur5_sawyer.yaml");
  Scene empty;
  DualArmKinematics kin{pair};
  MarkerRig() { kin.update(pair.startConfiguration()); }
  /// Marker `index`'s frame in the world.
  Eigen::Isometry3d marker(int index) const {
    Eigen::Isometry3d X_W_tip = Eigen::Isometry3d::Identity();
    X_W_tip.linear() = kin.R_W_tip;
    X_W_tip.translation() = kin.p_W_tip;
    return X_W_tip * pair.markers.placements[index].X_tip_marker;
  }
};

Eigen::Vector2d project(const CameraIntrinsics& in, const Eigen::Vector3d& p_C) {
  const double f = in.focalLengthPx();
  return Eigen::Vector2d(f * p_C.x() / p_C.z() + 0.5 * in.width_px,
                         f * p_C.y() / p_C.z() + 0.5 * in.height_px);
}

}  // namespace

TEST(Renderer, MarkerCornersAreWhereThePinholeProjectionPutsThem) {
  MarkerRig s;
  for (int samples : {1, 4}) {
    for (const auto& [width, height] : std::vector<std::pair<int, int>>{{640, 360}, {1280, 720}}) {
      SceneRenderer renderer(s.pair, s.empty, {width, height, samples});
      MarkerVisibility detector(markerParamsOf(s.pair, 10.0), renderer.intrinsics());
      for (int index = 0; index < 4; ++index) {
        const Eigen::Isometry3d X_W_marker = s.marker(index);
        // In front of the marker, off its axis by 25 degrees, 0.3 m away; the marker off the image centre.
        const Eigen::Vector3d view =
            (X_W_marker.linear() * Eigen::Vector3d(std::sin(0.44), 0.0, std::cos(0.44))).normalized();
        const Eigen::Vector3d p_W_camera = X_W_marker.translation() + 0.3 * view;
        const Eigen::Vector3d aim = X_W_marker.translation() + 0.04 * X_W_marker.linear().col(1);
        const Eigen::Matrix3d R_W_camera = uprightLookRotation((aim - p_W_camera).normalized());
        cv::Mat image;
        renderer.render(s.kin, p_W_camera, R_W_camera, false, image);
        ASSERT_EQ(image.cols, width);
        ASSERT_EQ(image.rows, height);
        const MarkerObservation o = detector.observe(image);
        ASSERT_TRUE(o.visible) << "marker " << index << " at " << width << "x" << height << ", " << samples
                               << " samples: " << o.reason;
        EXPECT_EQ(o.id, s.pair.markers.placements[index].id);
        const double h = 0.5 * s.pair.markers.side_m;
        const Eigen::Vector3d corners[4] = {{-h, h, 0}, {h, h, 0}, {h, -h, 0}, {-h, -h, 0}};
        for (int c = 0; c < 4; ++c) {
          const Eigen::Vector3d p_C = R_W_camera.transpose() * (X_W_marker * corners[c] - p_W_camera);
          const double error_px = (o.corners_px[c] - project(renderer.intrinsics(), p_C)).norm();
          EXPECT_LT(error_px, 1.2) << "marker " << index << " corner " << c << " at " << width << "x"
                                   << height << ", " << samples << " samples";
        }
        ASSERT_TRUE(o.pose_valid);
        const Eigen::Vector3d p_C_marker = R_W_camera.transpose() * (X_W_marker.translation() - p_W_camera);
        EXPECT_LT((o.p_C_marker - p_C_marker).norm(), 0.01) << o.p_C_marker.transpose();
      }
    }
  }
}

TEST(Renderer, ABoxBetweenCameraAndMarkerHidesIt) {
  MarkerRig s;
  const Eigen::Isometry3d X_W_marker = s.marker(0);
  const Eigen::Vector3d normal = X_W_marker.linear().col(2);
  const Eigen::Vector3d p_W_camera = X_W_marker.translation() + 0.4 * normal;
  const Eigen::Matrix3d R = uprightLookRotation(-normal);
  Scene with_box;
  Shape box;
  box.name = "occluder";
  box.half_extents = Eigen::Vector3d(0.06, 0.06, 0.06);
  box.X_W_shape.translation() = X_W_marker.translation() + 0.2 * normal;
  with_box.objects.push_back(box);
  SceneRenderer open(s.pair, s.empty, {640, 360, 4});
  SceneRenderer blocked(s.pair, with_box, {640, 360, 4});
  MarkerVisibility detector(markerParamsOf(s.pair, 10.0), open.intrinsics());
  cv::Mat image;
  open.render(s.kin, p_W_camera, R, false, image);
  EXPECT_TRUE(detector.observe(image).visible);
  blocked.render(s.kin, p_W_camera, R, false, image);
  const MarkerObservation o = detector.observe(image);
  EXPECT_FALSE(o.visible);
  EXPECT_EQ(o.reason, "not detected");
  // The ray casting agrees that the box is in the way.
  const VisibilityChecker checker(s.kin, with_box);
  int object = -1, capsule = -1;
  EXPECT_TRUE(checker.segmentBlocked(s.kin, p_W_camera, X_W_marker.translation(), false, &object, &capsule));
}

TEST(Renderer, FramesAreRepeatableAndShowTheSceneAndBothArms) {
  MarkerRig s;
  const Scene box = Scene::loadFile(kParams + "/scenes/box.yaml");
  Eigen::VectorXd q = s.pair.startConfiguration();
  q.head(s.pair.manipulatorDof()) = box.manipulatorConfiguration(s.pair);
  s.kin.update(q);
  SceneRenderer renderer(s.pair, box, {640, 360, 4});
  cv::Mat a, b;
  renderer.renderArmCamera(s.kin, a);
  renderer.renderArmCamera(s.kin, b);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << "the same state rendered twice differs";
  // Not a blank frame: the background colour is not everywhere.
  cv::Mat background;
  cv::inRange(a, cv::Scalar(215, 207, 197), cv::Scalar(221, 213, 201), background);
  EXPECT_LT(cv::countNonZero(background), a.total() / 2);
  // From above the box, looking down at the tool: the manipulator's light grey links and the table show.
  const Eigen::Vector3d p = s.kin.p_W_visual_target + Eigen::Vector3d(-0.2, 0.0, 0.6);
  renderer.render(s.kin, p, uprightLookRotation((s.kin.p_W_visual_target - p).normalized()), false, a);
  int grey = 0;
  for (int v = 0; v < a.rows; ++v) {
    for (int u = 0; u < a.cols; ++u) {
      const cv::Vec3b c = a.at<cv::Vec3b>(v, u);
      if (std::abs(c[0] - c[1]) < 6 && std::abs(c[1] - c[2]) < 6 && c[0] > 120) ++grey;
    }
  }
  EXPECT_GT(grey, 1000);
}

TEST(Renderer, BadOptionsAreClearErrors) {
  MarkerRig s;
  try {
    SceneRenderer r(s.pair, s.empty, {640, 480, 4});
    ADD_FAILURE() << "640x480 accepted for a 1280x720 camera";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("640x480 is not the camera's 1280x720 scaled"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(SceneRenderer(s.pair, s.empty, {640, 360, 0}), ConfigError);
  RobotPair unknown = s.pair;
  unknown.markers.dictionary = "DICT_9X9_1";
  EXPECT_THROW(SceneRenderer(unknown, s.empty, {640, 360, 1}), ConfigError);
  RobotPair out_of_range = s.pair;
  out_of_range.markers.placements[0].id = 50;  // DICT_4X4_50 has ids 0..49
  try {
    SceneRenderer r(out_of_range, s.empty, {640, 360, 1});
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("id 50 is not in DICT_4X4_50 (ids 0..49)"), std::string::npos);
  }
}

// The arm camera's view in the demo (box scene, 6 s into params/scenarios/box_demo.yaml: the tool lifted
// out of the box, the camera found a clear view) against the committed reference frame, which is also the
// README's picture. VPSC_WRITE_REFERENCE=1 rewrites the reference (after a deliberate change of the look).
TEST(Renderer, TheDemoViewMatchesTheCommittedReferenceFrame) {
  MarkerRig s;
  const Scene box = Scene::loadFile(kParams + "/scenes/box.yaml");
  Eigen::VectorXd q(s.pair.dof());
  q << -0.956, -1.2677, 1.608, -1.9109, -1.57, -2.5268,         // manipulator
      1.3851, -1.068, -1.807, 1.7321, 1.1874, 1.5738, -1.3813;  // camera arm
  s.kin.update(q);
  SceneRenderer renderer(s.pair, box, {640, 360, 4});
  cv::Mat image;
  renderer.renderArmCamera(s.kin, image);
  const std::string reference = std::string(VPSC_TEST_DATA_DIR) + "/camera/box_operator_view.png";
  if (std::getenv("VPSC_WRITE_REFERENCE")) {
    ASSERT_TRUE(cv::imwrite(reference, image, {cv::IMWRITE_PNG_COMPRESSION, 9}));
  }
  const cv::Mat expected = cv::imread(reference);
  ASSERT_FALSE(expected.empty()) << reference;
  ASSERT_EQ(expected.size(), image.size());
  cv::Mat diff;
  cv::absdiff(image, expected, diff);
  EXPECT_LT(cv::mean(diff)[0] + cv::mean(diff)[1] + cv::mean(diff)[2], 3.0) << "mean difference per pixel";
  cv::Mat gray, large;
  cv::cvtColor(diff, gray, cv::COLOR_BGR2GRAY);
  cv::threshold(gray, large, 24, 255, cv::THRESH_BINARY);
  EXPECT_LT(cv::countNonZero(large), int(image.total() / 100)) << "pixels more than 24 levels off";
  // The marker backend sees the tool in it.
  const MarkerVisibility detector(markerParamsOf(s.pair, 10.0), renderer.intrinsics());
  const MarkerObservation o = detector.observe(image);
  EXPECT_TRUE(o.visible) << o.reason;
}
