// vpsc-arbiter: viewpoint-mode arbitration as a DDS component. Visibility (vpsc/visibility) + the operator's
// camera nudge (vpsc/camera_nudge) and exploration commands (vpsc/exploration) + joint states -> the
// viewpoint goal (vpsc/viewpoint_goal) at a fixed rate and the mode (vpsc/mode, on change). The
// ViewpointArbiter core decides; the ray-cast viewpoint search and the camera arm's recovery planning (up to
// ~2 s) run on a worker thread, and their answers go into the first update after they are ready, so the goal
// stream never waits.

#include <sstream>

#include "arms.hpp"
#include "node.hpp"
#include "steps.hpp"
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
    "usage: vpsc-arbiter --params FILE [--pair FILE] [--scene FILE] [--lockstep]\n"
    "  Visibility + nudge + exploration -> viewpoint goal and mode. Params (params/nodes/arbiter.yaml):\n"
    "  pair, scene, viewpoint (the arbiter's file), rate_hz, visibility_timeout_s, operator_timeout_s,\n"
    "  joint_state_timeout_s, seed.\n"
    "  --lockstep: run exactly the updates vpsc-bag play --lockstep sends (deterministic replay of a\n"
    "  recording); the viewpoint search then runs synchronously, its answers used where the recording\n"
    "  used them.\n";

vpsc_msgs_ViewpointMode modeMsg(ViewpointMode m) {
  return m == ViewpointMode::kNudge         ? vpsc_msgs_MODE_NUDGE
         : m == ViewpointMode::kExploration ? vpsc_msgs_MODE_EXPLORATION
                                            : vpsc_msgs_MODE_AUTO;
}

int run(int argc, char** argv) {
  using node::SteadyClock;
  bool lockstep = false;
  const node::ParamsFile file(node::parseCommonOptions(
      argc, argv, kUsage, node::kUsesPairAndScene,
      [&](const std::string& flag, const auto&) { return flag == "--lockstep" && (lockstep = true); }));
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
  ViewSearchWorker worker(
      pair, scene, view_params, seed,
      lockstep ? ViewSearchWorker::Threading::kSynchronous : ViewSearchWorker::Threading::kBackground);
  JointHistory history;

  dds::Participant participant;
  node::StatusReporter status(participant);
  dds::Reader<vpsc_msgs_JointState> joint_states(participant, dds::topics::kJointStates);
  dds::Reader<vpsc_msgs_Visibility> visibility(participant, dds::topics::kVisibility);
  dds::Reader<vpsc_msgs_CameraNudge> nudges(participant, dds::topics::kCameraNudge);
  dds::Reader<vpsc_msgs_ExplorationCommand> exploration(participant, dds::topics::kExploration);
  dds::Writer<vpsc_msgs_ViewpointGoal> goals(participant, dds::topics::kViewpointGoal);
  dds::Writer<vpsc_msgs_ModeState> mode(participant, dds::topics::kMode);
  node::StepLog steps(participant, "vpsc-arbiter", lockstep);
  dds::WaitSet waitset(participant);  // normally nothing attached: the loop runs on its timer
  if (lockstep) {
    for (dds_entity_t c : {steps.condition(), joint_states.condition(), visibility.condition(),
                           nudges.condition(), exploration.condition()}) {
      waitset.attach(c);
    }
  }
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
  if (!lockstep && !worker.lowPriority()) node::warn("could not lower the search thread's priority");
  auto take_inputs = [&] {
    joint_states.take([&](const vpsc_msgs_JointState& js, const dds_sample_info_t&) {
      if (!measured.add(js, &error)) status.set(vpsc_msgs_STATUS_WARN, "joint state ignored: " + error);
      steps.saw(dds::topics::kJointStates.name, js.arm, js.header.stamp);
    });
    visibility.take([&](const vpsc_msgs_Visibility& v, const dds_sample_info_t&) {
      visible = v.visible;
      visibility_at = SteadyClock::now();
      steps.saw(dds::topics::kVisibility.name, "", v.header.stamp);
    });
    nudges.take([&](const vpsc_msgs_CameraNudge& n, const dds_sample_info_t&) {
      nudge = node::fromMsg(n.direction);  // the core rejects non-finite and scales down long ones
      nudge_at = SteadyClock::now();
      steps.saw(dds::topics::kCameraNudge.name, "", n.header.stamp);
    });
    exploration.take([&](const vpsc_msgs_ExplorationCommand& e, const dds_sample_info_t&) {
      explore = e.enabled;
      look = node::fromMsg(e.target_velocity);
      exploration_at = SteadyClock::now();
      steps.saw(dds::topics::kExploration.name, "", e.header.stamp);
    });
  };
  const std::string manipulator_key = node::armKey(kManipulator), camera_key = node::armKey(kCameraArm);
  unsigned long long update = 0;
  node::info("arbitrating for " + pair.name + " in scene '" + scene.name + "' at " +
             std::to_string(int(rate_hz)) + " Hz on DDS domain " + std::to_string(participant.domain()));

  for (;;) {
    double dt;
    bool joints_fresh, visibility_fresh, nudge_fresh, exploration_fresh;
    if (lockstep) {
      if (!steps.next(waitset, take_inputs)) break;
      update = steps.index();
      dt = steps.dtSeconds();
      joints_fresh = steps.listed(dds::topics::kJointStates.name, manipulator_key) &&
                     steps.listed(dds::topics::kJointStates.name, camera_key);
      visibility_fresh = steps.listed(dds::topics::kVisibility.name);
      nudge_fresh = steps.listed(dds::topics::kCameraNudge.name);
      exploration_fresh = steps.listed(dds::topics::kExploration.name);
    } else {
      if (!waitset.waitUntil(next)) break;
      next = std::max(next + period, SteadyClock::now());
      take_inputs();
      const auto now = SteadyClock::now();
      dt = std::min(std::chrono::duration<double>(now - last).count(), 0.1);
      last = now;
      ++update;
      joints_fresh = measured.complete() && measured.ageSeconds() <= joint_state_timeout_s;
      visibility_fresh = node::secondsSince(visibility_at) <= visibility_timeout_s;
      nudge_fresh = node::secondsSince(nudge_at) <= operator_timeout_s;
      exploration_fresh = node::secondsSince(exploration_at) <= operator_timeout_s;
      steps.begin(update, node::nowStamp(), dt);
      if (joints_fresh) {
        steps.used(dds::topics::kJointStates.name, manipulator_key);
        steps.used(dds::topics::kJointStates.name, camera_key);
      }
      if (visibility_fresh) steps.used(dds::topics::kVisibility.name);
      if (nudge_fresh) steps.used(dds::topics::kCameraNudge.name);
      if (exploration_fresh) steps.used(dds::topics::kExploration.name);
    }
    const vpsc_msgs_Time stamp = steps.stamp();
    status.tick();
    if (!joints_fresh) {
      status.set(vpsc_msgs_STATUS_WARN, measured.complete()
                                            ? "joint states stale: no viewpoint goal published"
                                            : "waiting for joint states of both arms");
      steps.publish();
      continue;
    }
    kin.update(measured.theta());
    ArbiterInput in;
    in.dt_s = dt;
    // Without a visibility sensor, the paper's geometric terms still aim the camera along the approach
    // direction; only the search (which acts on "hidden") is off.
    in.ee_visible = visibility_fresh ? visible : true;
    if (nudge_fresh) in.nudge_camera = nudge;
    in.exploration_requested = exploration_fresh && explore;
    if (in.exploration_requested) in.exploration_input_camera = look;
    in.ee_visual_target_W = kin.p_W_visual_target;
    in.camera_position_W = kin.p_W_camera;
    in.camera_rotation_W = kin.R_W_camera;
    in.camera_joints = kin.q(kCameraArm);
    history.record(in.camera_joints);

    // The search's answer goes into the first update after it is ready; in lockstep, into the update that
    // used it in the recording (the synchronous worker has it ready since its request).
    uint32_t events = 0;
    ViewSearchWorker::Result found;
    const bool answer =
        (!lockstep || (steps.events() & vpsc_msgs_STEP_SEARCH_ANSWER_TAKEN)) && worker.poll(&found);
    if (answer) events |= vpsc_msgs_STEP_SEARCH_ANSWER_TAKEN;
    if (answer && !in.ee_visible) {  // seen meanwhile: not needed any more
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
    // A job starts when the worker is free; in lockstep, where the recording says one started.
    const bool may_start = !lockstep || (steps.events() & vpsc_msgs_STEP_SEARCH_STARTED);
    if (lockstep && may_start && !want_recovery && !want_candidate) {
      node::warn("lockstep: update " + std::to_string(update) +
                 " started a viewpoint search in the recording but asks for none here: the replay diverged");
    }
    if (want_recovery && may_start) {
      if (worker.request(ViewSearchWorker::Job::kRecovery, measured.theta(), out, history.poses())) {
        want_recovery = want_candidate = false;
        ++plans;
        events |= vpsc_msgs_STEP_SEARCH_STARTED;
      }
    } else if (want_candidate && may_start) {
      if (worker.request(ViewSearchWorker::Job::kCandidate, measured.theta(), out, history.poses())) {
        want_candidate = false;
        ++searches;
        events |= vpsc_msgs_STEP_SEARCH_STARTED;
      }
    }
    if (in.ee_visible) want_candidate = want_recovery = false;

    vpsc_msgs_ViewpointGoal g{};
    node::fillHeader(g.header, "world", stamp);
    g.cycle = update;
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
    steps.setEvents(events);
    steps.publish();
    status.countCycle();

    if (!mode_published || last_mode.mode != g.mode || last_mode.recovering != out.recovering ||
        last_mode.returning != out.returning) {
      mode_published = true;
      last_mode.mode = g.mode;
      last_mode.recovering = out.recovering;
      last_mode.returning = out.returning;
      node::fillHeader(last_mode.header, "", stamp);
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
