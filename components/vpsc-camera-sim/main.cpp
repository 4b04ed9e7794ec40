// vpsc-camera-sim: the simulated arm camera. Renders the operator's view at the camera arm's pose from the
// joint states (scene objects, both arms, the ArUco markers on the end effector; camera::SceneRenderer,
// headless OpenGL) and publishes it on vpsc/camera/image, where vpsc-visibility's marker backend and any
// viewer take it -- the same topic vpsc-camera-capture fills from a real webcam. Optionally writes the view
// to a video file with a status overlay (mode, visible, r_o, d) and PNG snapshots.
#include <sys/resource.h>
#include <cmath>
#include <filesystem>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>

#include "arms.hpp"
#include "camera_sim_params.hpp"
#include "image.hpp"
#include "marker_visibility.hpp"
#include "node.hpp"
#include "renderer.hpp"
#include "video_pacer.hpp"
#include "vpsc/cli.hpp"
#include "vpsc/errors.hpp"
#include "vpsc/scene.hpp"

namespace {

using namespace vpsc;

struct Options {
  node::CommonOptions common;
  std::string video_file, snapshot_dir;
};

cli::Command commandLine(Options& o) {
  return node::commandLine(
      {"vpsc-camera-sim",
       "",
       "Joint states -> the arm camera's rendered view on vpsc/camera/image (bgr8). Params\n"
       "(params/nodes/camera-sim.yaml): pair, scene, image_size [w, h] (the pair's camera size or scaled, "
       "same\n"
       "aspect ratio), samples (anti-aliasing, 1-8), rate_hz, joint_state_timeout_s, snapshot_every_s.",
       {cli::path("--video", "FILE", &o.video_file,
                  "also write the view with a status overlay (mode, visible, r_o, d) to FILE (.mp4 or .avi)"),
        cli::path("--snapshots", "DIR", &o.snapshot_dir,
                  "a PNG of the overlaid view every snapshot_every_s into DIR (which must exist)")}},
      node::kUsesPairAndScene, &o.common);
}

// A gap in rendering up to this long is filled in the video by repeating the last frame (the video keeps real
// time); a longer one -- stale joint states, a stopped graph -- is cut rather than shown as a frozen view.
constexpr double kVideoMaxFillS = 2.0;

const char* modeName(vpsc_msgs_ViewpointMode mode) {
  switch (mode) {
    case vpsc_msgs_MODE_AUTO:
      return "auto";
    case vpsc_msgs_MODE_NUDGE:
      return "nudge";
    case vpsc_msgs_MODE_EXPLORATION:
      return "exploration";
  }
  return "?";
}

/// The overlay: a dark band along the top with what the system believes.
void drawOverlay(cv::Mat& image, double t_s, const vpsc_msgs_ViewpointGoal* goal,
                 const vpsc_msgs_Visibility* vis) {
  const int band = std::max(18, image.rows / 18);
  cv::Mat top = image(cv::Rect(0, 0, image.cols, band));
  cv::Mat dark(top.size(), top.type(), cv::Scalar(0, 0, 0));
  cv::addWeighted(top, 0.45, dark, 0.55, 0.0, top);
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(1);
  os << "t " << t_s << " s  |  mode " << (goal ? modeName(goal->mode) : "-");
  os.precision(2);
  os << "  |  visible " << (vis ? (vis->visible ? "yes" : "NO") : "-");
  if (goal) os << "  |  r_o " << goal->outer_cone_rad << " rad  |  d " << goal->goal_distance_m << " m";
  const double scale = band / 30.0;
  cv::putText(image, os.str(), cv::Point(band / 3, band * 3 / 4), cv::FONT_HERSHEY_SIMPLEX, scale,
              vis && !vis->visible ? cv::Scalar(80, 80, 255) : cv::Scalar(255, 255, 255),
              std::max(1, band / 18), cv::LINE_AA);
}

int run(const Options& o) {
  const std::string &video_file = o.video_file, &snapshot_dir = o.snapshot_dir;
  const node::ParamsFile file(o.common);
  const YamlMap& m = file.map();
  const CameraSimNodeParams p = CameraSimNodeParams::load(m);
  camera::RenderOptions options;
  options.width_px = p.width_px;
  options.height_px = p.height_px;
  options.samples = p.samples;
  const double rate_hz = p.rate_hz;
  const double timeout_s = p.joint_state_timeout_s;
  const double snapshot_every_s = p.snapshot_every_s;
  if (!snapshot_dir.empty() && !std::filesystem::is_directory(snapshot_dir)) {
    throw cli::UsageError("--snapshots: '" + snapshot_dir + "' is not a directory");
  }
  if (!snapshot_dir.empty() && snapshot_every_s <= 0.0) {
    throw ConfigError(m.where("snapshot_every_s") + ": must be > 0 with --snapshots");
  }
  const int nice = p.nice;
  const RobotPair pair = RobotPair::loadFile(file.pairFile());
  const Scene scene = Scene::loadFile(file.sceneFile());
  // Below the solver: rendering is the software rasterizer's work on the same cores, and a late frame costs
  // less than a late joint command. Before the renderer and DDS start their threads, which inherit it.
  if (nice > 0 && setpriority(PRIO_PROCESS, 0, nice) != 0) node::warn("cannot lower the priority (nice)");
  try {
    camera::intrinsicsForImage(pair.camera_intrinsics, options.width_px, options.height_px,
                               "renderer image size");
  } catch (const ConfigError& e) {
    throw ConfigError(m.where("image_size") + ": " + e.what());
  }
  const auto renderer = std::make_unique<camera::SceneRenderer>(pair, scene, options);
  cv::VideoWriter video;
  if (!video_file.empty()) {
    const std::filesystem::path path(video_file);
    const std::string ext = path.extension().string();
    const std::filesystem::path folder = path.has_parent_path() ? path.parent_path() : ".";
    if (!std::filesystem::is_directory(folder)) {
      throw cli::UsageError("--video: the folder '" + folder.string() + "' of '" + video_file +
                            "' does not exist");
    }
    const cv::Size frame(options.width_px, options.height_px);
    if (ext == ".mp4") {
      // H.264 where the FFmpeg build has an encoder for it, else MPEG-4 part 2.
      if (!video.open(video_file, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('a', 'v', 'c', '1'), rate_hz,
                      frame)) {
        video.open(video_file, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), rate_hz, frame);
      }
    } else if (ext == ".avi") {
      video.open(video_file, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), rate_hz, frame);
    } else {
      throw cli::UsageError("--video: '" + video_file + "' must end in .mp4 or .avi");
    }
    if (!video.isOpened()) {
      throw std::runtime_error("--video: cannot write '" + video_file +
                               "' (OpenCV's FFmpeg backend is needed; is the folder writable?)");
    }
  }
  DualArmKinematics kin(pair);
  node::JointStateCache measured(pair);
  dds::Participant participant;
  node::StatusReporter status(participant);
  dds::Reader<vpsc_msgs_JointState> joint_states(participant, dds::topics::kJointStates);
  dds::Reader<vpsc_msgs_ViewpointGoal> goals(participant, dds::topics::kViewpointGoal);
  dds::Reader<vpsc_msgs_Visibility> visibility(participant, dds::topics::kVisibility);
  dds::Writer<vpsc_msgs_Image> images(participant, dds::topics::kCameraImage);
  dds::WaitSet waitset(participant);
  node::info("rendering " + std::to_string(options.width_px) + "x" + std::to_string(options.height_px) +
             " at " + std::to_string(static_cast<int>(rate_hz)) + " Hz with " + renderer->glRenderer() +
             " for " + pair.name + " in scene '" + scene.name + "' on DDS domain " +
             std::to_string(participant.domain()) + (video_file.empty() ? "" : ", video " + video_file));
  vpsc_msgs_ViewpointGoal goal{};
  vpsc_msgs_Visibility vis{};
  bool have_goal = false, have_vis = false;
  std::string error;
  cv::Mat frame, overlaid;
  const auto start = node::SteadyClock::now();
  auto next_snapshot = start;
  long frames = 0, snapshots = 0;
  // Real time in the video when rendering falls behind rate_hz (camera/video_pacer.hpp).
  camera::VideoPacer pacer(rate_hz, kVideoMaxFillS);
  cv::Mat previous_overlaid;  // the video's last frame: it fills a gap
  const auto period =
      std::chrono::duration_cast<node::SteadyClock::duration>(std::chrono::duration<double>(1.0 / rate_hz));
  auto next = node::SteadyClock::now();
  while (waitset.waitUntil(next)) {
    next = std::max(next + period, node::SteadyClock::now());
    joint_states.take([&](const vpsc_msgs_JointState& js, const dds_sample_info_t&) {
      if (!measured.add(js, &error)) status.set(vpsc_msgs_STATUS_WARN, "joint state ignored: " + error);
    });
    goals.take([&](const vpsc_msgs_ViewpointGoal& g, const dds_sample_info_t&) {
      goal = g;
      have_goal = true;
    });
    visibility.take([&](const vpsc_msgs_Visibility& v, const dds_sample_info_t&) {
      vis = v;
      have_vis = true;
    });
    status.tick();
    if (!measured.complete()) {
      status.set(vpsc_msgs_STATUS_WARN, "waiting for joint states of both arms");
      continue;
    }
    if (measured.ageSeconds() > timeout_s) {
      status.set(vpsc_msgs_STATUS_WARN, "joint states stale: no image rendered");
      pacer.pause(node::secondsSince(start));  // nor in the video
      continue;
    }
    const vpsc_msgs_Time stamp = node::nowStamp();  // captured now, of the newest joint states
    kin.update(measured.theta());
    renderer->renderArmCamera(kin, frame);
    vpsc_msgs_Image msg{};
    node::fillHeader(msg.header, "camera_optical", stamp);
    msg.width = static_cast<uint32_t>(frame.cols);
    msg.height = static_cast<uint32_t>(frame.rows);
    node::copyString(msg.encoding, "bgr8");
    msg.step = static_cast<uint32_t>(frame.step);
    msg.data = {static_cast<uint32_t>(frame.step * frame.rows),
                static_cast<uint32_t>(frame.step * frame.rows), frame.data, false};
    images.write(msg);
    ++frames;
    status.countCycle();
    status.set(vpsc_msgs_STATUS_OK, "rendering");
    if (video.isOpened() || !snapshot_dir.empty()) {
      frame.copyTo(overlaid);
      drawOverlay(overlaid, node::secondsSince(start), have_goal ? &goal : nullptr,
                  have_vis ? &vis : nullptr);
      if (video.isOpened()) {
        const long fill = pacer.fillBefore(node::secondsSince(start));
        for (long k = 0; k < fill && !previous_overlaid.empty(); ++k) video.write(previous_overlaid);
        video.write(overlaid);
      }
      if (!snapshot_dir.empty() && node::SteadyClock::now() >= next_snapshot) {
        char name[32];
        std::snprintf(name, sizeof name, "/view-%04ld.png", snapshots++);
        if (!cv::imwrite(snapshot_dir + name, overlaid)) {
          status.set(vpsc_msgs_STATUS_WARN, "cannot write snapshot " + snapshot_dir + name);
        }
        next_snapshot += std::chrono::duration_cast<node::SteadyClock::duration>(
            std::chrono::duration<double>(snapshot_every_s));
      }
      if (video.isOpened()) cv::swap(previous_overlaid, overlaid);  // no copy: overlaid is redrawn next
    }
  }
  if (video.isOpened()) {  // the last frame stands until the camera stops
    const long fill = pacer.finish(node::secondsSince(start));
    for (long k = 0; k < fill && !previous_overlaid.empty(); ++k) video.write(previous_overlaid);
  }
  video.release();
  node::info("stopped after " + std::to_string(frames) + " frames" +
             (video_file.empty()
                  ? ""
                  : " (" + std::to_string(pacer.written()) + " in " + video_file +
                        (pacer.cut() > 0 ? ", " + std::to_string(pacer.cut()) +
                                               " frames' time cut (long gaps, stale joint states)"
                                         : std::string()) +
                        ")") +
             (snapshot_dir.empty() ? "" : ", " + std::to_string(snapshots) + " snapshots"));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  const vpsc::cli::Command command = commandLine(options);
  return vpsc::node::runMain("vpsc-camera-sim", vpsc::cli::help(command),
                             [&] { return vpsc::cli::parse(command, argc, argv) ? run(options) : 0; });
}
