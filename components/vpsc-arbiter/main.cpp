// vpsc-arbiter: viewpoint-mode arbitration as a DDS component. Visibility (vpsc/visibility) + the operator's
// camera nudge (vpsc/camera_nudge) and exploration commands (vpsc/exploration) + joint states -> the
// viewpoint goal (vpsc/viewpoint_goal) at a fixed rate and the mode (vpsc/mode, on change). The
// ViewpointArbiter core decides; the ray-cast viewpoint search and the camera arm's recovery planning (up to
// ~2 s) run on a worker thread, and their answers go into the first update after they are ready, so the goal
// stream never waits.

#include <sstream>

#include "arms.hpp"
#include "node.hpp"
#include "vpsc/collision.hpp"
#include "vpsc/errors.hpp"
#include "vpsc/recovery.hpp"
#include "vpsc/scene.hpp"
#include "vpsc/view_search_worker.hpp"
#include "vpsc/viewpoint_arbiter.hpp"
#include "vpsc/visibility.hpp"

namespace {

using namespace vpsc;

constexpr const char* kUsage =
    "usage: vpsc-arbiter --params FILE [--pair FILE] [--scene FILE]\n"
    "  Visibility + nudge + exploration -> viewpoint goal and mode. Params (params/nodes/arbiter.yaml):\n"
    "  pair, scene, viewpoint (the arbiter's file), rate_hz, visibility_timeout_s, operator_timeout_s,\n"
    "  joint_state_timeout_s, seed.\n";

vpsc_msgs_ViewpointMode modeMsg(ViewpointMode m) {
  return m == ViewpointMode::kNudge         ? vpsc_msgs_MODE_NUDGE
         : m == ViewpointMode::kExploration ? vpsc_msgs_MODE_EXPLORATION
                                            : vpsc_msgs_MODE_AUTO;
}

int run(int argc, char** argv) {
  using node::SteadyClock;
  const node::ParamsFile file(node::parseCommonOptions(argc, argv, kUsage));
  const YamlMap& m = file.map();
  m.allowOnly({"pair", "scene", "viewpoint", "rate_hz", "visibility_timeout_s", "operator_timeout_s",
               "joint_state_timeout_s", "seed"});
  const ViewpointParams view_params = ViewpointParams::loadFile(file.path("viewpoint"));
  const double rate_hz = m.number("rate_hz", 1.0, 1000.0, "Hz");
  const double visibility_timeout_s = m.number("visibility_timeout_s", 0.001, 10.0, "s");
  const double operator_timeout_s = m.number("operator_timeout_s", 0.001, 10.0, "s");
  const double joint_state_timeout_s = m.number("joint_state_timeout_s", 0.001, 10.0, "s");
  const unsigned long seed = static_cast<unsigned long>(m.integer("seed", 0, 2147483647));
  const RobotPair pair = RobotPair::loadFile(file.pairFile());
  const Scene scene = Scene::loadFile(file.sceneFile());
  DualArmKinematics kin(pair);
  ViewpointArbiter arbiter(view_params);
  ViewSearchWorker worker(pair, scene, view_params, seed);
  JointHistory history;

  dds::Participant participant;
  node::StatusReporter status(participant);
  dds::Reader<vpsc_msgs_JointState> joint_states(participant, dds::topics::kJointStates);
  dds::Reader<vpsc_msgs_Visibility> visibility(participant, dds::topics::kVisibility);
  dds::Reader<vpsc_msgs_CameraNudge> nudges(participant, dds::topics::kCameraNudge);
  dds::Reader<vpsc_msgs_ExplorationCommand> exploration(participant, dds::topics::kExploration);
  dds::Writer<vpsc_msgs_ViewpointGoal> goals(participant, dds::topics::kViewpointGoal);
  dds::Writer<vpsc_msgs_ModeState> mode(participant, dds::topics::kMode);
  dds::WaitSet waitset(participant);  // nothing attached: the loop runs on its timer, reading what arrived
  node::JointStateCache measured(pair);

  bool visible = false;
  Eigen::Vector3d nudge = Eigen::Vector3d::Zero(), look = Eigen::Vector3d::Zero();
  bool explore = false;
  SteadyClock::time_point visibility_at = node::longAgo(), nudge_at = visibility_at,
                          exploration_at = visibility_at;
  bool want_candidate = false, want_recovery = false;
  vpsc_msgs_ModeState last_mode{};
  bool mode_published = false;
  std::vector<vpsc_msgs_ObjectiveWeight> weight_msgs;
  double posture_goal[12];
  const auto period =
      std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(1.0 / rate_hz));
  auto next = SteadyClock::now() + period, last = SteadyClock::now();
  std::string error;
  long plans = 0, searches = 0;
  if (!worker.lowPriority()) node::warn("could not lower the search thread's priority");
  node::info("arbitrating for " + pair.name + " in scene '" + scene.name + "' at " +
             std::to_string(int(rate_hz)) + " Hz on DDS domain " + std::to_string(participant.domain()));

  while (waitset.waitUntil(next)) {
    next = std::max(next + period, SteadyClock::now());
    joint_states.take([&](const vpsc_msgs_JointState& js, const dds_sample_info_t&) {
      if (!measured.add(js, &error)) status.set(vpsc_msgs_STATUS_WARN, "joint state ignored: " + error);
    });
    visibility.take([&](const vpsc_msgs_Visibility& v, const dds_sample_info_t&) {
      visible = v.visible;
      visibility_at = SteadyClock::now();
    });
    nudges.take([&](const vpsc_msgs_CameraNudge& n, const dds_sample_info_t&) {
      nudge = node::fromMsg(n.direction);  // the core rejects non-finite and scales down long ones
      nudge_at = SteadyClock::now();
    });
    exploration.take([&](const vpsc_msgs_ExplorationCommand& e, const dds_sample_info_t&) {
      explore = e.enabled;
      look = node::fromMsg(e.target_velocity);
      exploration_at = SteadyClock::now();
    });
    status.tick();
    const auto now = SteadyClock::now();
    const double dt = std::min(std::chrono::duration<double>(now - last).count(), 0.1);
    last = now;
    if (!measured.complete() || measured.ageSeconds() > joint_state_timeout_s) {
      status.set(vpsc_msgs_STATUS_WARN, measured.complete()
                                            ? "joint states stale: no viewpoint goal published"
                                            : "waiting for joint states of both arms");
      continue;
    }
    kin.update(measured.theta());
    ArbiterInput in;
    in.dt_s = dt;
    const bool visibility_fresh = node::secondsSince(visibility_at) <= visibility_timeout_s;
    // Without a visibility sensor, the paper's geometric terms still aim the camera along the approach
    // direction; only the search (which acts on "hidden") is off.
    in.ee_visible = visibility_fresh ? visible : true;
    if (node::secondsSince(nudge_at) <= operator_timeout_s) in.nudge_camera = nudge;
    in.exploration_requested = node::secondsSince(exploration_at) <= operator_timeout_s && explore;
    if (in.exploration_requested) in.exploration_input_camera = look;
    in.ee_visual_target_W = kin.p_W_visual_target;
    in.camera_position_W = kin.p_W_camera;
    in.camera_rotation_W = kin.R_W_camera;
    in.camera_joints = kin.q(kCameraArm);
    history.record(in.camera_joints);

    ViewSearchWorker::Result found;
    if (worker.poll(&found) && !in.ee_visible) {  // seen meanwhile: not needed any more
      if (!found.error.empty()) {
        node::warn("viewpoint search failed: " + found.error);
      } else if (found.kind == ViewSearchWorker::Job::kCandidate) {
        in.candidate = found.candidate;
      } else {
        in.recovery = &found.plan;
        node::info(found.plan.posture_index >= 0
                       ? "recovery path planned in " + std::to_string(int(found.wall_ms)) + " ms (" +
                             std::to_string(found.plan.path.size()) + " waypoints)"
                       : "recovery planning found no path (" + std::to_string(int(found.wall_ms)) + " ms)");
      }
    }
    const ArbiterOutput& out = arbiter.update(in);
    want_candidate = want_candidate || out.request_candidate;
    want_recovery = want_recovery || out.request_recovery;
    if (want_recovery) {
      if (worker.request(ViewSearchWorker::Job::kRecovery, measured.theta(), out, history.poses())) {
        want_recovery = want_candidate = false;
        ++plans;
      }
    } else if (want_candidate) {
      if (worker.request(ViewSearchWorker::Job::kCandidate, measured.theta(), out, history.poses())) {
        want_candidate = false;
        ++searches;
      }
    }
    if (in.ee_visible) want_candidate = want_recovery = false;

    vpsc_msgs_ViewpointGoal g{};
    node::fillHeader(g.header, "world", node::nowStamp());
    g.mode = modeMsg(out.mode);
    g.outer_cone_rad = out.goal.outer_cone_rad;
    g.inner_cone_rad = out.goal.inner_cone_rad;
    g.goal_distance_m = out.goal.goal_distance_m;
    g.target = node::toMsg(out.goal.target_W);
    g.ee_blend = out.goal.ee_blend;
    g.nudge = node::toMsg(out.goal.nudge_camera);
    g.camera_position_goal_active = out.goal.camera_position_goal_active;
    g.camera_position_goal = node::toMsg(out.goal.camera_position_goal_W);
    g.camera_posture_goal_active = out.goal.camera_posture_goal_active;
    const int n_posture =
        out.goal.camera_posture_goal_active ? static_cast<int>(out.goal.camera_posture_goal.size()) : 0;
    for (int i = 0; i < n_posture; ++i) posture_goal[i] = out.goal.camera_posture_goal[i];
    g.camera_posture_goal = {static_cast<uint32_t>(n_posture), static_cast<uint32_t>(n_posture), posture_goal,
                             false};
    g.recovering = out.recovering;
    weight_msgs.resize(out.weights ? std::min<size_t>(out.weights->size(), 24) : 0);
    for (size_t i = 0; i < weight_msgs.size(); ++i) {
      node::copyString(weight_msgs[i].name, (*out.weights)[i].first);
      weight_msgs[i].weight = (*out.weights)[i].second;
    }
    g.weights = {static_cast<uint32_t>(weight_msgs.size()), static_cast<uint32_t>(weight_msgs.size()),
                 weight_msgs.data(), false};
    goals.write(g);
    status.countCycle();

    if (!mode_published || last_mode.mode != g.mode || last_mode.recovering != out.recovering ||
        last_mode.returning != out.returning) {
      mode_published = true;
      last_mode.mode = g.mode;
      last_mode.recovering = out.recovering;
      last_mode.returning = out.returning;
      node::fillHeader(last_mode.header, "", node::nowStamp());
      mode.write(last_mode);
    }
    std::ostringstream msg;
    msg << "mode " << viewpointModeName(out.mode) << (out.recovering ? ", recovering" : "")
        << (out.returning ? ", returning" : "");
    if (!visibility_fresh) msg << "; visibility stale: assuming visible (no viewpoint search)";
    if (*out.input_warning) msg << "; " << out.input_warning;
    status.set(visibility_fresh && !*out.input_warning ? vpsc_msgs_STATUS_OK : vpsc_msgs_STATUS_WARN,
               msg.str());
  }
  node::info("stopped: " + std::to_string(searches) + " viewpoint searches, " + std::to_string(plans) +
             " recovery plans");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return vpsc::node::runMain("vpsc-arbiter", kUsage, [&] { return run(argc, argv); });
}
