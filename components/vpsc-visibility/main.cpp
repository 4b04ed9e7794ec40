// vpsc-visibility: can the arm camera see the end effector? Publishes vpsc/visibility with one of two
// backends (params `backend`):
// - ray_cast (simulation): joint states + the scene -> rays from the camera's optical centre to points spread
//   over the tool, against the scene and both arms (VisibilityChecker);
// - marker (hardware, or a rendered camera): ArUco detection of the end effector's markers on each image of
//   vpsc/camera/image (camera::MarkerVisibility) with the arms' self-occlusion from the robot model; the
//   detection itself (corners, size, pose from the corners, reason) on vpsc/marker_detection.
#include <memory>
#include <sstream>

#include "arms.hpp"
#include "image.hpp"
#include "marker_visibility.hpp"
#include "node.hpp"
#include "visibility_params.hpp"
#include "vpsc/cli.hpp"
#include "vpsc/errors.hpp"
#include "vpsc/scene.hpp"
#include "vpsc/visibility.hpp"

namespace {

using namespace vpsc;

cli::Command commandLine(node::CommonOptions& o) {
  return node::commandLine(
      {"vpsc-visibility",
       "",
       "-> vpsc/visibility (the marker backend also vpsc/marker_detection). Params\n"
       "(params/nodes/visibility.yaml): pair, scene, backend (ray_cast: joint states + scene, ray casting |\n"
       "marker: ArUco on vpsc/camera/image), max_rate_hz, joint_state_timeout_s, marker {min_side_px,\n"
       "arm_occlusion}; the markers themselves (dictionary, side, ids) are the pair file's\n"
       "manipulator.markers.",
       {}},
      node::kUsesPairAndScene, &o);
}

// The marker backend wakes at least this often without images, so that its status heartbeat keeps ticking.
constexpr auto kImageWait = std::chrono::milliseconds(500);
// No image for this long turns the status WARN: both camera nodes deliver 1 frame per second at the slowest
// (their rate_hz), so a longer gap means the camera is gone, not slow.
constexpr double kNoImagesWarningS = 1.0;

/// The marker backend: a report per camera image (ArUco detection on it), stamped with the image's stamp.
/// Images may be the camera's size or scaled down (same aspect ratio): the intrinsics are scaled to match.
/// With arm_occlusion, a seen marker counts only if the arms' own links (robot model, the newest joint
/// states) leave the tool in view; no report while those joint states are missing or stale.
int runMarker(const camera::MarkerParams& marker_params, const RobotPair& pair, bool arm_occlusion,
              double joint_state_timeout_s) {
  std::unique_ptr<camera::MarkerVisibility> detector;
  const Scene no_scene;  // the robots are known on hardware, the scene is not
  DualArmKinematics kin(pair);
  const VisibilityChecker arms_only(kin, no_scene);
  node::JointStateCache measured(pair);
  dds::Participant participant;
  node::StatusReporter status(participant);
  dds::Reader<vpsc_msgs_Image> images(participant, dds::topics::kCameraImage);
  dds::Reader<vpsc_msgs_JointState> joint_states(participant, dds::topics::kJointStates);
  dds::Writer<vpsc_msgs_Visibility> visibility(participant, dds::topics::kVisibility);
  dds::Writer<vpsc_msgs_MarkerDetection> detections(participant, dds::topics::kMarkerDetection);
  dds::WaitSet waitset(participant);
  waitset.attach(images.condition());
  node::info(std::string("marker visibility (ArUco") + (arm_occlusion ? " + the arms' self-occlusion" : "") +
             ") for " + pair.name + " on vpsc/camera/image, DDS domain " +
             std::to_string(participant.domain()));
  std::string joint_error;
  bool was_visible = false;
  auto last_image = node::longAgo();
  while (waitset.waitUntil(node::SteadyClock::now() + kImageWait)) {
    joint_states.take([&](const vpsc_msgs_JointState& js, const dds_sample_info_t&) {
      if (!measured.add(js, &joint_error))
        status.set(vpsc_msgs_STATUS_WARN, "joint state ignored: " + joint_error);
    });
    images.take([&](const vpsc_msgs_Image& img, const dds_sample_info_t&) {
      if (arm_occlusion && (!measured.complete() || measured.ageSeconds() > joint_state_timeout_s)) {
        status.set(vpsc_msgs_STATUS_WARN, "no fresh joint states of both arms for the arm check: no report");
        return;
      }
      std::string error;
      const cv::Mat mat = camera::imageFromMessage(img.width, img.height, img.encoding, img.step,
                                                   img.data._buffer, img.data._length, &error);
      if (mat.empty()) {
        status.set(vpsc_msgs_STATUS_WARN, "image ignored: " + error);
        return;
      }
      camera::MarkerObservation o;
      try {
        if (!detector || detector->intrinsics().width_px != mat.cols ||
            detector->intrinsics().height_px != mat.rows) {
          detector = std::make_unique<camera::MarkerVisibility>(
              marker_params,
              camera::intrinsicsForImage(pair.camera_intrinsics, mat.cols, mat.rows, "image size"));
        }
        o = detector->observe(mat);
        if (arm_occlusion) {
          kin.update(measured.theta());
          const VisibilityReport arms = arms_only.check(kin);
          o = camera::withArmOcclusion(o, arms, arms_only.describeBlocker(kin, arms));
        }
      } catch (const ConfigError& e) {
        status.set(vpsc_msgs_STATUS_WARN, std::string("image ignored: ") + e.what());
        return;
      } catch (const std::invalid_argument& e) {
        status.set(vpsc_msgs_STATUS_WARN, std::string("image ignored: ") + e.what());
        return;
      }
      last_image = node::SteadyClock::now();
      vpsc_msgs_Visibility v{};
      node::fillHeader(v.header, "camera_optical", img.header.stamp);
      v.visible = o.visible;
      v.target_in_view = o.side_px > 0.0;
      v.num_points = 4;
      v.clear_rays = o.visible ? 4 : 0;
      v.clear_fraction = o.visible ? 1.0 : 0.0;
      v.target_u_px = o.centre_px.x();
      v.target_v_px = o.centre_px.y();
      node::copyString(v.blocker, o.visible ? std::string("nothing") : o.reason);
      node::copyString(v.source, "aruco");
      visibility.write(v);
      vpsc_msgs_MarkerDetection d{};
      node::fillHeader(d.header, "camera_optical", img.header.stamp);
      d.image_width = static_cast<uint32_t>(mat.cols);
      d.image_height = static_cast<uint32_t>(mat.rows);
      d.detected = o.id >= 0;
      d.visible = o.visible;
      node::copyString(d.reason, o.reason);
      d.marker_id = o.id;
      for (int c = 0; c < 4; ++c) d.corners[c] = {o.corners_px[c].x(), o.corners_px[c].y()};
      d.centre = {o.centre_px.x(), o.centre_px.y()};
      d.side_px = o.side_px;
      d.pose_valid = o.pose_valid;
      d.marker_pose.position = {o.p_C_marker.x(), o.p_C_marker.y(), o.p_C_marker.z()};
      d.marker_pose.orientation = {o.q_C_marker.x(), o.q_C_marker.y(), o.q_C_marker.z(), o.q_C_marker.w()};
      detections.write(d);
      status.countCycle();
      if (o.visible != was_visible) {
        node::info(o.visible ? "marker seen" : "marker not seen: " + o.reason);
        was_visible = o.visible;
      }
      status.set(vpsc_msgs_STATUS_OK, "publishing");
    });
    if (node::secondsSince(last_image) > kNoImagesWarningS) {
      status.set(vpsc_msgs_STATUS_WARN,
                 "no camera images for " + std::to_string(int(kNoImagesWarningS)) + " s");
    }
    status.tick();
  }
  return 0;
}

int run(const node::CommonOptions& options) {
  const node::ParamsFile file(options);
  const VisibilityNodeParams p = VisibilityNodeParams::load(file.map());
  const double max_rate_hz = p.max_rate_hz;
  const double timeout_s = p.joint_state_timeout_s;
  const RobotPair pair = RobotPair::loadFile(file.pairFile());
  if (p.backend == VisibilityNodeParams::Backend::kMarker) {
    const camera::MarkerParams mp = camera::markerParamsOf(pair, p.marker_min_side_px);
    camera::MarkerVisibility check(mp, pair.camera_intrinsics);  // every params error before any DDS entity
    return runMarker(mp, pair, p.marker_arm_occlusion, timeout_s);
  }
  const Scene scene = Scene::loadFile(file.sceneFile());
  DualArmKinematics kin(pair);
  const VisibilityChecker checker(kin, scene);

  dds::Participant participant;
  node::StatusReporter status(participant);
  dds::Reader<vpsc_msgs_JointState> joint_states(participant, dds::topics::kJointStates);
  dds::Writer<vpsc_msgs_Visibility> visibility(participant, dds::topics::kVisibility);
  dds::WaitSet waitset(participant);
  node::JointStateCache measured(pair);
  const auto period = std::chrono::duration<double>(1.0 / max_rate_hz);
  bool fresh = false, was_visible = false;
  std::string error;
  node::info("ray casting for " + pair.name + " in scene '" + scene.name + "' on DDS domain " +
             std::to_string(participant.domain()));
  // On a timer at max_rate_hz, reporting on the newest joint states.
  auto next = node::SteadyClock::now();
  while (waitset.waitUntil(next)) {
    next = std::max(next + std::chrono::duration_cast<node::SteadyClock::duration>(period),
                    node::SteadyClock::now());
    joint_states.take([&](const vpsc_msgs_JointState& js, const dds_sample_info_t&) {
      if (measured.add(js, &error)) {
        fresh = true;
      } else {
        status.set(vpsc_msgs_STATUS_WARN, "joint state ignored: " + error);
      }
    });
    status.tick();
    if (!measured.complete()) {
      status.set(vpsc_msgs_STATUS_WARN, "waiting for joint states of both arms");
      continue;
    }
    if (measured.ageSeconds() > timeout_s) {
      status.set(vpsc_msgs_STATUS_WARN, "joint states stale: no visibility published");
      continue;
    }
    if (!fresh) continue;
    fresh = false;
    kin.update(measured.theta());
    const VisibilityReport r = checker.check(kin);
    vpsc_msgs_Visibility v{};
    node::fillHeader(v.header, "camera_optical", measured.stamp());
    v.visible = r.visible;
    v.target_in_view = r.target_in_view;
    v.num_points = static_cast<uint16_t>(r.num_points);
    v.clear_rays = static_cast<uint16_t>(r.clear_rays);
    v.clear_fraction = r.clear_fraction;
    v.target_u_px = r.target_pixel.x();
    v.target_v_px = r.target_pixel.y();
    node::copyString(v.blocker, r.visible ? std::string("nothing") : checker.describeBlocker(kin, r));
    node::copyString(v.source, "ray_cast");
    visibility.write(v);
    status.countCycle();
    if (r.visible != was_visible) {
      node::info(r.visible ? "end effector visible" : "end effector hidden: " + std::string(v.blocker));
      was_visible = r.visible;
    }
    status.set(vpsc_msgs_STATUS_OK, "publishing");
  }
  node::info("stopped after " + std::to_string(status.cycles()) + " reports");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  vpsc::node::CommonOptions options;
  const vpsc::cli::Command command = commandLine(options);
  return vpsc::node::runMain("vpsc-visibility", vpsc::cli::help(command),
                             [&] { return vpsc::cli::parse(command, argc, argv) ? run(options) : 0; });
}
