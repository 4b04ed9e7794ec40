// The simulated camera in the live graph: vpsc-camera-sim renders the arm camera's view from the joint
// states onto vpsc/camera/image, vpsc-visibility's marker backend reads it, and the arbiter and solver find
// a clear view of the occluded tool with it -- the hardware's visibility path, closed in simulation. The
// operator's view is written as a video and PNG snapshots.
#include <algorithm>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "graph_fixture.hpp"
#include "vpsc/robot_pair.hpp"

namespace vpsc::test {
namespace {

TEST(CameraSim, TheMarkerBackendOnRenderedImagesFindsAClearViewAndTheViewIsRecorded) {
  const RobotPair pair = ur5Pair();
  Graph g("camera-sim");
  const std::string params = writeMarkerVisibilityParams(g.logDir(), true);
  const std::string video = g.logDir() + "/view.avi", snapshots = g.logDir() + "/views";
  std::filesystem::create_directories(snapshots);
  Observer o(pair);
  dds::Reader<vpsc_msgs_Image> images(o.participant, dds::topics::kCameraImage);
  int reports = 0, aruco_reports = 0, first_visible_report = -1, visible_after = 0, reports_after = 0;
  bool first_visible = true;
  std::string first_blocker;
  o.on_visibility = [&](bool visible, const std::string& blocker) {
    if (reports == 0) {
      first_visible = visible;
      first_blocker = blocker;
    }
    if (visible && first_visible_report < 0) first_visible_report = reports;
    if (first_visible_report >= 0) {
      ++reports_after;
      visible_after += visible;
    }
    ++reports;
  };
  long frames = 0;
  node::SteadyClock::time_point last_frame_at = node::SteadyClock::now();
  uint32_t width = 0, height = 0, step = 0;
  std::string encoding;
  auto poll = [&] {
    o.poll();
    images.take([&](const vpsc_msgs_Image& img, const dds_sample_info_t&) {
      ++frames;
      last_frame_at = node::SteadyClock::now();
      width = img.width, height = img.height, step = img.step, encoding = img.encoding;
    });
  };
  // The camera at the solver's priority (its params say nice 10, which on a machine with other busy
  // processes starves it to a frame a second or less): this test is about the images' path, not the
  // priority.
  const std::string camera_params =
      writeNodeParams(g.logDir(), "camera-sim", "camera-sim.yaml", {{"nice", "nice: 0"}});
  g.start("camera-sim", {"--video", video, "--snapshots", snapshots}, camera_params);
  // The arms stand still until the camera has shown the occluded start (the solver and the arbiter come
  // after the first report): on a busy machine the first image could otherwise come after the camera moved.
  const std::vector<std::string> movers = {"solver", "arbiter", "input-mapper"};
  for (const std::string& c : kCore) {
    if (std::find(movers.begin(), movers.end(), c) != movers.end()) continue;
    if (c == "visibility") {
      g.start(c, {}, params);
    } else {
      g.start(c);
    }
  }
  ASSERT_TRUE(waitFor(
      poll, [&] { return frames > 0 && reports > 0; }, 60.0))
      << "no images or no visibility reports within 60 s; logs in " << g.logDir();
  for (const std::string& c : movers) g.start(c);
  EXPECT_EQ(width, 640u);
  EXPECT_EQ(height, 360u);
  EXPECT_EQ(step, 640u * 3u);
  EXPECT_EQ(encoding, "bgr8");
  EXPECT_FALSE(first_visible) << "the test needs an occluded start";
  // The marker backend reports on images, not geometry.
  dds::Reader<vpsc_msgs_Visibility> vis(o.participant, dds::topics::kVisibility);
  ASSERT_TRUE(waitFor(
      [&] {
        poll();
        vis.take([&](const vpsc_msgs_Visibility& v, const dds_sample_info_t&) {
          aruco_reports += std::string(v.source) == "aruco";
        });
      },
      [&] { return aruco_reports > 0; }, 10.0));
  ASSERT_TRUE(waitFor(
      poll, [&] { return first_visible_report >= 0; }, 40.0))
      << "no clear view within 40 s on rendered images; first blocker: " << first_blocker
      << ", last: " << o.blocker << "; logs in " << g.logDir();
  // It holds: 40 reports after the first clear one (1.3 s at 30 images/s on a quiet machine; a busy one
  // renders and detects far fewer per second, so the deadline is only for a graph that stopped), nearly all
  // clear.
  ASSERT_TRUE(waitFor(
      poll, [&] { return reports_after >= 40; }, 60.0))
      << "only " << reports_after << " visibility reports in 60 s after the first clear one (" << frames
      << " images in all); logs in " << g.logDir();
  EXPECT_GE(visible_after, 0.8 * reports_after) << visible_after << " of " << reports_after << " clear";

  // Without joint states the camera shows nothing (a frozen view would lie). On a busy machine, where every
  // process here is starved, the camera may take the last joint states late and render a little more, and
  // images may still be in flight: so first the camera must say it stopped and the stream fall silent, then
  // the stream must stay silent.
  g.child("robot-sim").stop(3.0);
  EXPECT_TRUE(waitFor(
      poll, [&] { return o.status_message["vpsc-camera-sim"] == "joint states stale: no image rendered"; },
      30.0))
      << "the camera did not report stale joint states within 30 s: " << o.status_message["vpsc-camera-sim"];
  EXPECT_TRUE(waitFor(
      poll, [&] { return node::secondsSince(last_frame_at) > 1.0; }, 20.0))
      << "images kept coming for 20 s without joint states";
  const long before = frames;
  waitFor(
      poll, [] { return false; }, 2.0);
  EXPECT_EQ(frames, before) << "images came again without joint states";
  EXPECT_EQ(g.child("camera-sim").stop(5.0), 0) << g.log("camera-sim");

  cv::VideoCapture capture(video);
  ASSERT_TRUE(capture.isOpened()) << video;
  cv::Mat frame;
  int video_frames = 0;
  while (capture.read(frame)) {
    ASSERT_EQ(frame.cols, 640);
    ASSERT_EQ(frame.rows, 360);
    ++video_frames;
  }
  EXPECT_GE(video_frames, 60) << "a video of a run of several seconds at 30 Hz";
  const cv::Mat snapshot = cv::imread(snapshots + "/view-0000.png");
  EXPECT_EQ(snapshot.cols, 640);
  EXPECT_EQ(snapshot.rows, 360);
}

}  // namespace
}  // namespace vpsc::test
