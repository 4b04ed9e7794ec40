// vpsc-visibility's marker backend: camera images on vpsc/camera/image -> vpsc/visibility from ArUco
// detection (the real executable on a private domain; the images synthetic, placed by the pinhole model).

#include "graph_fixture.hpp"
#include "synthetic_marker.hpp"
#include "vpsc/robot_pair.hpp"

namespace vpsc::test {
namespace {

void publish(dds::Writer<vpsc_msgs_Image>& w, const cv::Mat& image, uint32_t step_override = 0) {
  vpsc_msgs_Image m{};
  node::fillHeader(m.header, "camera_optical", node::nowStamp());
  m.width = static_cast<uint32_t>(image.cols);
  m.height = static_cast<uint32_t>(image.rows);
  node::copyString(m.encoding, image.channels() == 1 ? "mono8" : "bgr8");
  m.step = step_override ? step_override : static_cast<uint32_t>(image.step);
  m.data._buffer = const_cast<uint8_t*>(image.data);
  m.data._length = m.data._maximum = static_cast<uint32_t>(image.step * image.rows);
  m.data._release = false;
  w.write(m);
}

TEST(MarkerBackend, ReportsTheMarkerFromCameraImagesAndRefusesBadOnes) {
  const RobotPair pair = RobotPair::loadFile(kParamsDir + "/pairs/ur5_sawyer.yaml");
  Graph g("marker");
  // Synthetic images of a marker alone, no robot: the detection only.
  const std::string params = writeMarkerVisibilityParams(g.logDir(), false);
  dds::Participant participant;
  dds::Writer<vpsc_msgs_Image> images(participant, dds::topics::kCameraImage);
  dds::Reader<vpsc_msgs_Visibility> visibility(participant, dds::topics::kVisibility);
  dds::Reader<vpsc_msgs_MarkerDetection> detections(participant, dds::topics::kMarkerDetection);
  dds::Reader<vpsc_msgs_ComponentStatus> status(participant, dds::topics::kComponentStatus);
  g.start("visibility", {}, params);
  ASSERT_TRUE(
      waitFor([] {}, [&] { return images.matchedReaders() > 0 && visibility.matchedWriters() > 0; }, 30.0))
      << "logs in " << g.logDir();

  camera::MarkerVisibility mv(camera::markerParamsOf(pair, 10.0), pair.camera_intrinsics);
  std::array<Eigen::Vector2d, 4> corners;
  const cv::Mat seen = camera::test::render(mv, 2, pair.markers.side_m, camera::test::facing(0.2, -0.1),
                                            Eigen::Vector3d(0.1, 0.05, 0.5), &corners);
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const auto& c : corners) centre += 0.25 * c;
  vpsc_msgs_Visibility last{};
  vpsc_msgs_MarkerDetection detection{};
  int polls = 0;
  long reports = 0, detection_reports = 0;
  auto take = [&] {
    visibility.take([&](const vpsc_msgs_Visibility& v, const dds_sample_info_t&) {
      last = v;
      ++reports;
    });
    detections.take([&](const vpsc_msgs_MarkerDetection& d, const dds_sample_info_t&) {
      detection = d;
      ++detection_reports;
    });
  };
  ASSERT_TRUE(waitFor(
      [&] {
        if (polls++ % 20 == 0) publish(images, seen);  // an image every 100 ms until the answer comes
        take();
      },
      [&] { return reports > 0 && last.visible && detection_reports > 0 && detection.visible; }, 10.0))
      << g.log("visibility");
  EXPECT_STREQ(last.source, "aruco");
  EXPECT_LT(std::hypot(last.target_u_px - centre.x(), last.target_v_px - centre.y()), 2.0);
  // The detection itself: which marker, its corners, size and pose (placed 0.5 m ahead, tilted).
  EXPECT_TRUE(detection.detected);
  EXPECT_EQ(detection.marker_id, 2);
  EXPECT_STREQ(detection.reason, "seen");
  EXPECT_EQ(detection.image_width, 1280u);
  for (int c = 0; c < 4; ++c) {
    EXPECT_LT(std::hypot(detection.corners[c].u - corners[c].x(), detection.corners[c].v - corners[c].y()),
              2.0)
        << "corner " << c;
  }
  EXPECT_NEAR(detection.side_px, (corners[1] - corners[0]).norm(), 5.0);
  ASSERT_TRUE(detection.pose_valid);
  const vpsc_msgs_Vector3& p = detection.marker_pose.position;
  EXPECT_LT((Eigen::Vector3d(p.x, p.y, p.z) - Eigen::Vector3d(0.1, 0.05, 0.5)).norm(), 0.01);

  // The marker hidden (a box in front of it): not visible, and why.
  cv::Mat hidden = seen.clone();
  cv::rectangle(hidden, cv::Point(int(centre.x()) - 60, int(centre.y()) - 60),
                cv::Point(int(centre.x()) + 10, int(centre.y()) + 60), cv::Scalar(60), cv::FILLED);
  polls = 0;
  ASSERT_TRUE(waitFor(
      [&] {
        if (polls++ % 20 == 0) publish(images, hidden);
        take();
      },
      [&] { return !last.visible && detection_reports > 0 && !detection.detected; }, 10.0));
  EXPECT_STREQ(last.blocker, "not detected");
  EXPECT_EQ(detection.marker_id, -1);
  EXPECT_STREQ(detection.reason, "not detected");

  // Bad images: reported in the status, no report, no crash. (Sent again every 100 ms: a large best-effort
  // sample can be lost on a loaded machine.)
  std::string message;
  auto status_says = [&](const std::string& what, const std::function<void()>& send) {
    int tries = 0;
    return waitFor(
        [&] {
          if (tries++ % 20 == 0) send();
          status.take([&](const vpsc_msgs_ComponentStatus& st, const dds_sample_info_t&) {
            if (std::string(st.component_name) == "vpsc-visibility") message = st.message;
          });
        },
        [&] { return message.find(what) != std::string::npos; }, 10.0);
  };
  EXPECT_TRUE(status_says("step 100 is shorter than a row", [&] { publish(images, seen, 100); })) << message;
  const cv::Mat small(100, 100, CV_8UC1, cv::Scalar(0));  // not the camera's size
  EXPECT_TRUE(status_says("100x100 is not the camera's 1280x720 scaled", [&] { publish(images, small); }))
      << message;
  EXPECT_TRUE(g.child("visibility").running()) << g.log("visibility");
}

}  // namespace
}  // namespace vpsc::test
