// vpsc-visibility: the simulated visibility sensor. Joint states (vpsc/joint_states) + the scene -> can the
// arm camera see the end effector (vpsc/visibility), by ray casting from the camera's optical centre to
// points spread over the tool against the scene and both arms (VisibilityChecker). On hardware the ArUco
// detector publishes the same topic from camera images.
#include <sstream>

#include "arms.hpp"
#include "node.hpp"
#include "vpsc/scene.hpp"
#include "vpsc/visibility.hpp"

namespace {

constexpr const char* kUsage =
    "usage: vpsc-visibility --params FILE [--pair FILE] [--scene FILE]\n"
    "  Joint states + scene -> vpsc/visibility (ray casting). Params (params/nodes/visibility.yaml): pair,\n"
    "  scene, max_rate_hz, joint_state_timeout_s.\n";

int run(int argc, char** argv) {
  using namespace vpsc;
  const node::ParamsFile file(node::parseCommonOptions(argc, argv, kUsage));
  const YamlMap& m = file.map();
  m.allowOnly({"pair", "scene", "max_rate_hz", "joint_state_timeout_s"});
  const double max_rate_hz = m.number("max_rate_hz", 1.0, 1000.0, "Hz");
  const double timeout_s = m.number("joint_state_timeout_s", 0.001, 10.0, "s");
  const RobotPair pair = RobotPair::loadFile(file.pairFile());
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
  return vpsc::node::runMain("vpsc-visibility", kUsage, [&] { return run(argc, argv); });
}
