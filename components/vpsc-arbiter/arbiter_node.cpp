#include "arbiter_node.hpp"

#include <algorithm>
#include <chrono>
#include <sstream>

namespace vpsc::node {

namespace {

// The bounds of ViewpointGoal's sequences (camera_posture_goal, weights), from idl/vpsc_msgs.idl.
constexpr size_t kMaxPostureJoints = vpsc_msgs_MAX_CAMERA_POSTURE_JOINTS;
constexpr size_t kMaxWeights = vpsc_msgs_MAX_OBJECTIVES;

vpsc_msgs_ViewpointMode modeMsg(ViewpointMode m) {
  return m == ViewpointMode::kNudge         ? vpsc_msgs_MODE_NUDGE
         : m == ViewpointMode::kExploration ? vpsc_msgs_MODE_EXPLORATION
                                            : vpsc_msgs_MODE_AUTO;
}

/// The node's monotonic clock in seconds: the time every input's receipt and every decision is measured in.
double nowSeconds() {
  return std::chrono::duration<double>(SteadyClock::now().time_since_epoch()).count();
}

}  // namespace

ArbiterDecisions recordedDecisions(const StepLog& steps, const std::string& manipulator_key,
                                   const std::string& camera_key) {
  ArbiterDecisions d;
  d.update = steps.index();
  d.dt_s = steps.dtSeconds();
  d.joints_fresh = steps.listed(dds::topics::kJointStates.name, manipulator_key) &&
                   steps.listed(dds::topics::kJointStates.name, camera_key);
  d.visibility_fresh = steps.listed(dds::topics::kVisibility.name);
  d.nudge_fresh = steps.listed(dds::topics::kCameraNudge.name);
  d.exploration_fresh = steps.listed(dds::topics::kExploration.name);
  SearchEvents search;
  search.started = (steps.events() & vpsc_msgs_STEP_SEARCH_STARTED) != 0;
  search.answer_taken = (steps.events() & vpsc_msgs_STEP_SEARCH_ANSWER_TAKEN) != 0;
  d.recorded_search = search;
  return d;
}

ArbiterNode::ArbiterNode(const ArbiterNodeParams& params, const RobotPair& pair, const Scene& scene,
                         const ViewpointParams& viewpoint, bool lockstep)
    : params_(params),
      lockstep_(lockstep),
      manipulator_key_(armKey(kManipulator)),
      camera_key_(armKey(kCameraArm)),
      cycle_(pair, scene, viewpoint, params.timeouts, params.seed,
             lockstep ? SearchTiming::kSynchronous : SearchTiming::kBackground, 1.0 / params.rate_hz),
      status_(participant_),
      joint_states_(participant_, dds::topics::kJointStates),
      visibility_(participant_, dds::topics::kVisibility),
      nudges_(participant_, dds::topics::kCameraNudge),
      exploration_(participant_, dds::topics::kExploration),
      goals_(participant_, dds::topics::kViewpointGoal),
      mode_(participant_, dds::topics::kMode),
      steps_(participant_, "vpsc-arbiter", lockstep),
      waitset_(participant_),
      measured_(pair) {
  if (lockstep_) {
    for (dds_entity_t c : {steps_.condition(), joint_states_.condition(), visibility_.condition(),
                           nudges_.condition(), exploration_.condition()}) {
      waitset_.attach(c);
    }
  }
  if (!lockstep_ && !cycle_.worker().lowPriority()) warn("could not lower the search thread's priority");
  info("arbitrating for " + pair.name + " in scene '" + scene.name + "' at " +
       std::to_string(int(params.rate_hz)) + " Hz on DDS domain " + std::to_string(participant_.domain()));
}

void ArbiterNode::takeInputs() {
  joint_states_.take([&](const vpsc_msgs_JointState& js, const dds_sample_info_t&) {
    if (!measured_.add(js, &error_)) status_.set(vpsc_msgs_STATUS_WARN, "joint state ignored: " + error_);
    steps_.saw(dds::topics::kJointStates.name, js.arm, js.header.stamp);
    if (measured_.complete())
      cycle_.takeJointStates(measured_.theta(), nowSeconds() - measured_.ageSeconds());
  });
  visibility_.take([&](const vpsc_msgs_Visibility& v, const dds_sample_info_t&) {
    cycle_.takeVisibility(v.visible, nowSeconds());
    steps_.saw(dds::topics::kVisibility.name, "", v.header.stamp);
  });
  nudges_.take([&](const vpsc_msgs_CameraNudge& n, const dds_sample_info_t&) {
    cycle_.takeNudge(fromMsg(n.direction), nowSeconds());
    steps_.saw(dds::topics::kCameraNudge.name, "", n.header.stamp);
  });
  exploration_.take([&](const vpsc_msgs_ExplorationCommand& e, const dds_sample_info_t&) {
    cycle_.takeExploration(e.enabled, fromMsg(e.target_velocity), nowSeconds());
    steps_.saw(dds::topics::kExploration.name, "", e.header.stamp);
  });
}

void ArbiterNode::recordInputsUsed(const ArbiterDecisions& d) {
  steps_.begin(d.update, nowStamp(), d.dt_s);
  if (d.joints_fresh) {
    steps_.used(dds::topics::kJointStates.name, manipulator_key_);
    steps_.used(dds::topics::kJointStates.name, camera_key_);
  }
  if (d.visibility_fresh) steps_.used(dds::topics::kVisibility.name);
  if (d.nudge_fresh) steps_.used(dds::topics::kCameraNudge.name);
  if (d.exploration_fresh) steps_.used(dds::topics::kExploration.name);
}

void ArbiterNode::run() {
  const auto period =
      std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(1.0 / params_.rate_hz));
  auto next = SteadyClock::now() + period;
  for (;;) {
    if (lockstep_) {
      if (!steps_.next(waitset_, [&] { takeInputs(); })) break;
    } else {
      if (!waitset_.waitUntil(next)) break;
      next = std::max(next + period, SteadyClock::now());
      takeInputs();
    }
    const ArbiterDecisions decisions =
        lockstep_ ? recordedDecisions(steps_, manipulator_key_, camera_key_) : cycle_.decide(nowSeconds());
    if (!lockstep_) recordInputsUsed(decisions);
    const ArbiterStep& step = cycle_.update(decisions);
    status_.tick();
    log(step);
    if (step.goal_published) {
      publishGoal(step, steps_.stamp());
      steps_.setEvents((step.search.started ? vpsc_msgs_STEP_SEARCH_STARTED : 0u) |
                       (step.search.answer_taken ? vpsc_msgs_STEP_SEARCH_ANSWER_TAKEN : 0u));
    }
    steps_.publish();
    if (step.goal_published) {
      status_.countCycle();
      if (step.mode_changed) publishMode(*step.output, steps_.stamp());
    }
    reportStatus(step);
  }
  info("stopped: " + std::to_string(cycle_.searchesStarted()) + " viewpoint searches, " +
       std::to_string(cycle_.recoveryPlansStarted()) + " recovery plans");
}

void ArbiterNode::publishGoal(const ArbiterStep& step, const vpsc_msgs_Time& stamp) {
  const ArbiterOutput& out = *step.output;
  vpsc_msgs_ViewpointGoal g{};
  fillHeader(g.header, "world", stamp);
  g.cycle = step.decisions.update;
  g.mode = modeMsg(out.mode);
  g.outer_cone_rad = out.goal.outer_cone_rad;
  g.inner_cone_rad = out.goal.inner_cone_rad;
  g.goal_distance_m = out.goal.goal_distance_m;
  g.target = toMsg(out.goal.target_W);
  g.ee_blend = out.goal.ee_blend;
  g.nudge = toMsg(out.goal.nudge_camera);
  g.camera_position_goal_active = out.goal.camera_position_goal_active;
  g.camera_position_goal = toMsg(out.goal.camera_position_goal_W);
  g.camera_posture_goal_active = out.goal.camera_posture_goal_active;
  const size_t n_posture =
      out.goal.camera_posture_goal_active
          ? std::min(static_cast<size_t>(out.goal.camera_posture_goal.size()), kMaxPostureJoints)
          : 0;
  for (size_t i = 0; i < n_posture; ++i) posture_goal_[i] = out.goal.camera_posture_goal[Eigen::Index(i)];
  g.camera_posture_goal = {static_cast<uint32_t>(n_posture), static_cast<uint32_t>(n_posture), posture_goal_,
                           false};
  g.recovering = out.recovering;
  weight_msgs_.resize(out.weights ? std::min(out.weights->size(), kMaxWeights) : 0);
  for (size_t i = 0; i < weight_msgs_.size(); ++i) {
    copyString(weight_msgs_[i].name, (*out.weights)[i].first);
    weight_msgs_[i].weight = (*out.weights)[i].second;
  }
  g.weights = {static_cast<uint32_t>(weight_msgs_.size()), static_cast<uint32_t>(weight_msgs_.size()),
               weight_msgs_.data(), false};
  goals_.write(g);
}

void ArbiterNode::publishMode(const ArbiterOutput& out, const vpsc_msgs_Time& stamp) {
  vpsc_msgs_ModeState m{};
  m.mode = modeMsg(out.mode);
  m.recovering = out.recovering;
  m.returning = out.returning;
  fillHeader(m.header, "", stamp);
  mode_.write(m);
}

void ArbiterNode::reportStatus(const ArbiterStep& step) {
  if (!step.goal_published) {
    status_.set(vpsc_msgs_STATUS_WARN, step.joints_complete
                                           ? "joint states stale: no viewpoint goal published"
                                           : "waiting for joint states of both arms");
    return;
  }
  const ArbiterOutput& out = *step.output;
  std::ostringstream msg;
  msg << "mode " << viewpointModeName(out.mode) << (out.recovering ? ", recovering" : "")
      << (out.returning ? ", returning" : "");
  if (!step.decisions.visibility_fresh) msg << "; visibility stale: assuming visible (no viewpoint search)";
  if (*out.input_warning) msg << "; " << out.input_warning;
  status_.set(
      step.decisions.visibility_fresh && !*out.input_warning ? vpsc_msgs_STATUS_OK : vpsc_msgs_STATUS_WARN,
      msg.str());
}

void ArbiterNode::log(const ArbiterStep& step) {
  if (step.replay_diverged) {
    warn("lockstep: update " + std::to_string(step.decisions.update) +
         " started a viewpoint search in the recording but asks for none here: the replay diverged");
  }
  const ViewSearchWorker::Result* a = step.answer;
  if (a == nullptr) return;
  if (!a->error.empty()) {
    warn("viewpoint search failed: " + a->error);
  } else if (a->kind == ViewSearchWorker::Job::kRecovery) {
    info(a->plan.posture_index >= 0
             ? "recovery path planned in " + std::to_string(int(a->wall_ms)) + " ms (" +
                   std::to_string(a->plan.path.size()) + " waypoints)"
             : "recovery planning found no path (" + std::to_string(int(a->wall_ms)) + " ms)");
  }
}

}  // namespace vpsc::node
