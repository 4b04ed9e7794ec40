#include "vpsc/arbiter_cycle.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "vpsc/errors.hpp"
#include "vpsc/yaml_util.hpp"

namespace vpsc {

ArbiterNodeParams ArbiterNodeParams::load(const YamlMap& m) {
  m.allowOnly({"pair", "scene", "viewpoint", "rate_hz", "visibility_timeout_s", "operator_timeout_s",
               "joint_state_timeout_s", "seed"});
  ArbiterNodeParams p;
  p.file = m.file();
  p.pair_file = resolveRelativeTo(m.file(), m.string("pair"));
  p.scene_file = resolveRelativeTo(m.file(), m.string("scene"));
  p.viewpoint_file = resolveRelativeTo(m.file(), m.string("viewpoint"));
  p.rate_hz = m.number("rate_hz", 1.0, 1000.0, "Hz");
  p.timeouts.visibility_s = m.number("visibility_timeout_s", 0.001, 10.0, "s");
  p.timeouts.operator_s = m.number("operator_timeout_s", 0.001, 10.0, "s");
  p.timeouts.joint_state_s = m.number("joint_state_timeout_s", 0.001, 10.0, "s");
  p.seed = static_cast<unsigned long>(m.integer("seed", 0, 2147483647));
  return p;
}

ArbiterNodeParams ArbiterNodeParams::loadFile(const std::string& path) {
  return load(YamlMap::loadFile(path));
}

namespace {
constexpr double kNever = -std::numeric_limits<double>::infinity();  // receive time before the first sample
}  // namespace

ArbiterCycle::ArbiterCycle(const RobotPair& pair, const Scene& scene, const ViewpointParams& viewpoint,
                           const ArbiterTimeouts& timeouts, unsigned long seed, SearchTiming timing,
                           double period_s)
    : timeouts_(timeouts),
      timing_(timing),
      period_s_(period_s),
      kin_(pair),
      arbiter_(viewpoint),
      worker_(pair, scene, viewpoint, seed,
              timing == SearchTiming::kBackground ? ViewSearchWorker::Threading::kBackground
                                                  : ViewSearchWorker::Threading::kSynchronous),
      theta_(Eigen::VectorXd::Zero(pair.dof())),
      visibility_at_s_(kNever),
      nudge_at_s_(kNever),
      exploration_at_s_(kNever),
      joints_at_s_(kNever),
      last_decide_s_(std::numeric_limits<double>::quiet_NaN()) {}

void ArbiterCycle::takeVisibility(bool visible, double received_s) {
  visible_ = visible;
  visibility_at_s_ = received_s;
}

void ArbiterCycle::takeNudge(const Eigen::Vector3d& direction_camera, double received_s) {
  nudge_camera_ = direction_camera;
  nudge_at_s_ = received_s;
}

void ArbiterCycle::takeExploration(bool enabled, const Eigen::Vector3d& target_velocity_camera,
                                   double received_s) {
  explore_ = enabled;
  look_camera_ = target_velocity_camera;
  exploration_at_s_ = received_s;
}

void ArbiterCycle::takeJointStates(const Eigen::VectorXd& theta, double received_s) {
  if (theta.size() != theta_.size()) {  // a caller's bug: the node's cache always assembles both arms
    throw std::invalid_argument("ArbiterCycle::takeJointStates: " + std::to_string(theta.size()) +
                                " joints, the pair has " + std::to_string(theta_.size()));
  }
  theta_ = theta;
  joints_complete_ = true;
  joints_at_s_ = received_s;
}

ArbiterDecisions ArbiterCycle::decide(double now_s) {
  ArbiterDecisions d;
  d.update = next_update_++;
  d.dt_s = std::isnan(last_decide_s_) ? period_s_ : std::min(now_s - last_decide_s_, kMaxDtS);
  last_decide_s_ = now_s;
  d.joints_fresh = joints_complete_ && now_s - joints_at_s_ <= timeouts_.joint_state_s;
  d.visibility_fresh = now_s - visibility_at_s_ <= timeouts_.visibility_s;
  d.nudge_fresh = now_s - nudge_at_s_ <= timeouts_.operator_s;
  d.exploration_fresh = now_s - exploration_at_s_ <= timeouts_.operator_s;
  return d;
}

bool ArbiterCycle::startJob(ViewSearchWorker::Job job, const ArbiterOutput& out) {
  if (!worker_.request(job, theta_, out, history_.poses())) return false;  // busy: ask again next update
  ++(job == ViewSearchWorker::Job::kRecovery ? plans_ : searches_);
  step_.search.started = true;
  return true;
}

const ArbiterStep& ArbiterCycle::update(const ArbiterDecisions& decisions) {
  using Job = ViewSearchWorker::Job;
  step_ = ArbiterStep();
  step_.decisions = decisions;
  step_.joints_complete = joints_complete_;
  // A recorded step lists the joint states only once both arms were delivered, so the second condition only
  // guards a recording that disagrees with this pair.
  if (!decisions.joints_fresh || !joints_complete_) return step_;

  kin_.update(theta_);
  ArbiterInput in;
  in.dt_s = decisions.dt_s;
  // Without a visibility sensor, the paper's geometric terms still aim the camera along the approach
  // direction; only the search (which acts on "hidden") is off.
  in.ee_visible = decisions.visibility_fresh ? visible_ : true;
  if (decisions.nudge_fresh) in.nudge_camera = nudge_camera_;
  in.exploration_requested = decisions.exploration_fresh && explore_;
  if (in.exploration_requested) in.exploration_input_camera = look_camera_;
  in.ee_visual_target_W = kin_.p_W_visual_target;
  in.camera_position_W = kin_.p_W_camera;
  in.camera_rotation_W = kin_.R_W_camera;
  in.camera_joints = kin_.q(kCameraArm);
  history_.record(in.camera_joints);

  // Simulated time: the previous update's request runs now, on these arms (with the previous output's
  // given-up candidates and postures, which the arbiter still holds).
  if (timing_ == SearchTiming::kAtNextUpdate && pending_ != Job::kNone) {
    startJob(pending_, arbiter_.output());
    pending_ = Job::kNone;
  }
  // The search's answer goes into the first update after it is ready; in a replay, into the update that
  // took it in the recording (the synchronous worker has had it ready since its request).
  const bool may_take = !decisions.recorded_search || decisions.recorded_search->answer_taken;
  if (may_take && worker_.poll(&found_)) {
    step_.search.answer_taken = true;
    if (!in.ee_visible) step_.answer = &found_;  // seen meanwhile: not needed any more
    if (!in.ee_visible && found_.error.empty()) {
      if (found_.kind == Job::kCandidate) {
        in.candidate = found_.candidate;
      } else {
        in.recovery = &found_.plan;
      }
    }
  }
  const ArbiterOutput& out = arbiter_.update(in);
  step_.output = &out;
  step_.goal_published = true;

  if (timing_ == SearchTiming::kAtNextUpdate) {
    pending_ = out.request_recovery ? Job::kRecovery : out.request_candidate ? Job::kCandidate : Job::kNone;
  } else {
    // A request the busy worker refuses stays wanted until it is free (or the tool is seen).
    want_candidate_ = want_candidate_ || out.request_candidate;
    want_recovery_ = want_recovery_ || out.request_recovery;
    const bool may_start = !decisions.recorded_search || decisions.recorded_search->started;
    if (decisions.recorded_search && may_start && !want_recovery_ && !want_candidate_) {
      step_.replay_diverged = true;
    }
    if (want_recovery_ && may_start) {
      if (startJob(Job::kRecovery, out)) want_recovery_ = want_candidate_ = false;
    } else if (want_candidate_ && may_start) {
      if (startJob(Job::kCandidate, out)) want_candidate_ = false;
    }
    if (in.ee_visible) want_candidate_ = want_recovery_ = false;
  }

  step_.mode_changed = !mode_published_ || out.mode != last_mode_ || out.recovering != last_recovering_ ||
                       out.returning != last_returning_;
  mode_published_ = true;
  last_mode_ = out.mode;
  last_recovering_ = out.recovering;
  last_returning_ = out.returning;
  return step_;
}

void ArbiterCycle::reset(unsigned long seed) {
  if (timing_ == SearchTiming::kBackground) {
    throw std::logic_error("ArbiterCycle::reset: a background search may be running");
  }
  arbiter_.reset();
  history_.reset();
  worker_.startEpisode(seed);
  want_candidate_ = want_recovery_ = false;
  pending_ = ViewSearchWorker::Job::kNone;
  mode_published_ = false;
}

}  // namespace vpsc
