#include "vpsc/viewpoint_arbiter.hpp"

#include <algorithm>
#include <cmath>

#include "vpsc/errors.hpp"
#include "vpsc/solver.hpp"
#include "vpsc/yaml_util.hpp"

namespace vpsc {

const char* viewpointModeName(ViewpointMode mode) {
  switch (mode) {
    case ViewpointMode::kAuto:
      return "auto";
    case ViewpointMode::kNudge:
      return "nudge";
    case ViewpointMode::kExploration:
      return "exploration";
  }
  return "?";
}

ViewpointParams ViewpointParams::loadFile(const std::string& path) {
  const YamlMap root = YamlMap::loadFile(path);
  root.allowOnly({"inner_cone_rad", "outer_cone", "goal_distance", "nudge", "exploration", "viewpoint_search",
                  "weights"});
  ViewpointParams p;
  p.file = path;
  p.inner_cone_rad = root.number("inner_cone_rad", 0.0, M_PI / 2, " rad");
  const YamlMap oc = root.map("outer_cone");
  oc.allowOnly({"default_rad", "max_rad", "grow_rate_rad_s", "shrink_rate_rad_s"});
  p.outer_cone_max_rad = oc.number("max_rad", p.inner_cone_rad, M_PI, " rad");
  p.outer_cone_default_rad = oc.number("default_rad", p.inner_cone_rad, p.outer_cone_max_rad, " rad");
  p.outer_cone_grow_rate_rad_s = oc.number("grow_rate_rad_s", 0.0, 10.0, " rad/s");
  p.outer_cone_shrink_rate_rad_s = oc.number("shrink_rate_rad_s", 0.0, 10.0, " rad/s");
  const YamlMap gd = root.map("goal_distance");
  gd.allowOnly({"default_m", "min_m", "max_m", "shrink_rate_m_s", "relax_rate_m_s"});
  p.distance_min_m = gd.number("min_m", 0.05, 5.0, " m");
  p.distance_max_m = gd.number("max_m", p.distance_min_m, 5.0, " m");
  p.distance_default_m = gd.number("default_m", p.distance_min_m, p.distance_max_m, " m");
  p.distance_shrink_rate_m_s = gd.number("shrink_rate_m_s", 0.0, 5.0, " m/s");
  p.distance_relax_rate_m_s = gd.number("relax_rate_m_s", 0.0, 5.0, " m/s");
  const YamlMap nu = root.map("nudge");
  nu.allowOnly({"outer_cone_rate_rad_s", "release_s", "max_norm"});
  p.nudge_outer_cone_rate_rad_s = nu.number("outer_cone_rate_rad_s", 0.0, 10.0, " rad/s");
  p.nudge_release_s = nu.number("release_s", 0.0, 10.0, " s");
  p.nudge_max_norm = nu.number("max_norm", 1e-3, 10.0);
  const YamlMap ex = root.map("exploration");
  ex.allowOnly({"target_speed_m_s", "max_target_distance_m", "exit_duration_s"});
  p.exploration_target_speed_m_s = ex.number("target_speed_m_s", 0.0, 5.0, " m/s");
  p.exploration_max_target_distance_m = ex.number("max_target_distance_m", 0.0, 20.0, " m");
  p.exploration_exit_duration_s = ex.number("exit_duration_s", 0.0, 20.0, " s");
  const YamlMap vs = root.map("viewpoint_search");
  vs.allowOnly({"enabled", "period_s", "hold_visible_s", "cone_margin_rad", "directions", "radii_m",
                "approach_weight_m_per_rad", "clearance_m", "arm_clearance_m", "reach_fraction",
                "robust_offset_m", "wrist_length_m", "avoid_radius_m", "stall_s", "stall_progress_m", "path",
                "recovery"});
  p.search_enabled = vs.boolean("enabled");
  p.search_period_s = vs.number("period_s", 0.0, 10.0, " s");
  p.search_hold_visible_s = vs.number("hold_visible_s", 0.0, 10.0, " s");
  p.search_cone_margin_rad = vs.number("cone_margin_rad", 0.0, 1.0, " rad");
  p.sampler.directions = vs.integer("directions", 8, 100000);
  const Eigen::VectorXd radii = vs.vector("radii_m");
  if (radii.size() < 1 || radii.size() > 16) {
    throw ConfigError(vs.where("radii_m") + ": expected 1 to 16 radii, got " + std::to_string(radii.size()));
  }
  p.sampler.radii_m.clear();
  for (Eigen::Index i = 0; i < radii.size(); ++i) {
    if (!(radii[i] >= p.distance_min_m && radii[i] <= p.distance_max_m)) {
      throw ConfigError(vs.where("radii_m") + ": radius " + std::to_string(radii[i]) +
                        " m is outside goal_distance [min_m, max_m] = [" + std::to_string(p.distance_min_m) +
                        ", " + std::to_string(p.distance_max_m) + "]");
    }
    p.sampler.radii_m.push_back(radii[i]);
  }
  p.sampler.approach_weight_m_per_rad = vs.number("approach_weight_m_per_rad", 0.0, 10.0, " m/rad");
  p.sampler.clearance_m = vs.number("clearance_m", 0.0, 1.0, " m");
  p.sampler.arm_clearance_m = vs.number("arm_clearance_m", 0.0, 1.0, " m");
  p.sampler.reach_fraction = vs.number("reach_fraction", 0.1, 1.5);
  p.sampler.robust_offset_m = vs.number("robust_offset_m", 0.0, 0.5, " m");
  p.sampler.wrist_length_m = vs.number("wrist_length_m", 0.0, 2.0, " m");
  p.sampler.avoid_radius_m = vs.number("avoid_radius_m", 0.0, 2.0, " m");
  p.search_stall_s = vs.number("stall_s", 0.01, 60.0, " s");
  p.search_stall_progress_m = vs.number("stall_progress_m", 0.0, 1.0, " m");
  const YamlMap rc = vs.map("recovery");
  rc.allowOnly({"after_stalls", "after_hidden_s", "stall_progress_rad", "carrot_rad", "goals", "attempts",
                "local_postures", "local_tries", "postures", "planner"});
  p.recovery_after_stalls = rc.integer("after_stalls", 0, 100);
  p.recovery_after_hidden_s = rc.number("after_hidden_s", 0.0, 600.0, " s");
  p.recovery_stall_progress_rad = rc.number("stall_progress_rad", 0.0, 10.0, " rad");
  p.recovery_carrot_rad = rc.number("carrot_rad", 0.01, 10.0, " rad");
  p.recovery.goals = rc.integer("goals", 1, 64);
  p.recovery.attempts = rc.integer("attempts", 1, 100);
  p.recovery.local_postures = rc.integer("local_postures", 0, 32);
  p.recovery.local_tries = rc.integer("local_tries", 0, 100000);
  const YamlMap rp = rc.map("postures");
  rp.allowOnly({"view_directions", "view_radii_m", "ik_seeds", "samples", "max", "clearance_m",
                "self_clearance_m", "max_upright_error", "min_separation_rad"});
  p.recovery.postures.view_directions = rp.integer("view_directions", 0, 100000);
  const Eigen::VectorXd view_radii = rp.vector("view_radii_m");
  if (view_radii.size() > 16) {
    throw ConfigError(rp.where("view_radii_m") + ": expected at most 16 radii, got " +
                      std::to_string(view_radii.size()));
  }
  p.recovery.postures.view_radii_m.clear();
  for (Eigen::Index i = 0; i < view_radii.size(); ++i) {
    if (!(view_radii[i] > 0.0 && view_radii[i] <= 5.0)) {
      throw ConfigError(rp.where("view_radii_m") + ": radius " + std::to_string(view_radii[i]) +
                        " m is outside (0, 5]");
    }
    p.recovery.postures.view_radii_m.push_back(view_radii[i]);
  }
  p.recovery.postures.ik_seeds = rp.integer("ik_seeds", 0, 1000);
  p.recovery.postures.min_separation_rad = rp.number("min_separation_rad", 0.0, 10.0, " rad");
  p.recovery.postures.samples = rp.integer("samples", 0, 10000000);
  p.recovery.postures.max_postures = rp.integer("max", 1, 64);  // avoided_postures has 64 bits
  p.recovery.postures.clearance_m = rp.number("clearance_m", 0.0, 1.0, " m");
  p.recovery.postures.self_clearance_m = rp.number("self_clearance_m", 0.0, 1.0, " m");
  p.recovery.postures.max_upright_error = rp.number("max_upright_error", 0.0, 1.0);
  const YamlMap pl = rc.map("planner");
  pl.allowOnly({"clearance_m", "self_clearance_m", "min_manipulability", "extend_rad", "resolution_rad",
                "max_iterations", "shortcut_rounds"});
  p.recovery.planner.min_manipulability = pl.number("min_manipulability", 0.0, 1.0);
  // The postures share the planner's floor: a goal the planner may not reach is no goal.
  p.recovery.postures.min_manipulability = p.recovery.planner.min_manipulability;
  p.recovery.planner.clearance_m = pl.number("clearance_m", 0.0, 1.0, " m");
  p.recovery.planner.self_clearance_m = pl.number("self_clearance_m", 0.0, 1.0, " m");
  p.recovery.planner.extend_rad = pl.number("extend_rad", 0.01, 10.0, " rad");
  p.recovery.planner.resolution_rad =
      pl.number("resolution_rad", 0.001, p.recovery.planner.extend_rad, " rad");
  p.recovery.planner.max_iterations = pl.integer("max_iterations", 1, 1000000);
  p.recovery.planner.shortcut_rounds = pl.integer("shortcut_rounds", 0, 100000);
  const YamlMap pm = vs.map("path");
  pm.allowOnly({"enabled", "cell_m", "clearance_m", "occupied_cost_factor", "carrot_m"});
  p.path_enabled = pm.boolean("enabled");
  p.path.cell_m = pm.number("cell_m", 0.02, 0.5, " m");
  p.path.clearance_m = pm.number("clearance_m", 0.0, 0.5, " m");
  p.path.occupied_cost_factor = pm.number("occupied_cost_factor", 1.0, 1e4);
  p.path.carrot_m = pm.number("carrot_m", 0.01, 2.0, " m");
  const YamlMap w = root.map("weights");
  w.allowOnly({"auto", "nudge", "exploration", "recovery"});
  const char* sets[4] = {"auto", "nudge", "exploration", "recovery"};
  for (int m = 0; m < 4; ++m) {
    const YamlMap mw = w.map(sets[m]);
    mw.allowOnly(registeredObjectiveNames());
    WeightOverrides& out = m < 3 ? p.weights[m] : p.recovery_weights;
    for (const std::string& name : mw.keys()) out.emplace_back(name, mw.number(name, 0.0, 1e6));
  }
  return p;
}

ViewpointArbiter::ViewpointArbiter(ViewpointParams params) : params_(std::move(params)) {
  path_.reserve(256);  // plans are a few to a few tens of waypoints: no allocation when one arrives
  reset();
}

void ViewpointArbiter::reset() {
  out_ = ArbiterOutput();
  out_.goal.inner_cone_rad = params_.inner_cone_rad;
  out_.goal.outer_cone_rad = params_.outer_cone_default_rad;
  out_.goal.goal_distance_m = params_.distance_default_m;
  out_.goal.ee_blend = 1.0;
  setMode(ViewpointMode::kAuto);
  since_nudge_s_ = 1e9;
  return_elapsed_s_ = 0.0;
  since_search_s_ = 1e9;
  visible_for_s_ = 0.0;
  next_avoid_ = 0;
  stalls_ = 0;
  posture_index_ = -1;
  path_.clear();
  since_recovery_s_ = 0.0;
  replan_ = false;
}

void ViewpointArbiter::setMode(ViewpointMode mode) {
  out_.mode = mode;
}

const ArbiterOutput& ViewpointArbiter::update(const ArbiterInput& in) {
  updateState(in);
  const bool recovering = out_.mode == ViewpointMode::kAuto && out_.goal.camera_posture_goal_active;
  const WeightOverrides* weights =
      recovering ? &params_.recovery_weights : &params_.weights[static_cast<int>(out_.mode)];
  if (weights != out_.weights) {
    out_.weights = weights;
    weights_pending_ = true;
  }
  out_.recovering = recovering;
  out_.weights_changed = weights_pending_;
  weights_pending_ = false;
  return out_;
}

void ViewpointArbiter::updateState(const ArbiterInput& in) {
  out_.input_warning = "";
  out_.request_candidate = false;
  out_.request_recovery = false;
  ViewpointGoal& g = out_.goal;
  const double dt = std::isfinite(in.dt_s) ? std::clamp(in.dt_s, 0.0, 1.0) : 0.0;
  const bool pose_ok = in.ee_visual_target_W.allFinite() && in.camera_position_W.allFinite() &&
                       in.camera_rotation_W.allFinite();
  Eigen::Vector3d nudge = in.nudge_camera;
  if (!nudge.allFinite()) {
    nudge.setZero();
    out_.input_warning = "non-finite nudge ignored";
  } else if (nudge.norm() > params_.nudge_max_norm) {
    nudge *= params_.nudge_max_norm / nudge.norm();
  }
  Eigen::Vector3d look = in.exploration_input_camera;
  if (!look.allFinite()) {
    look.setZero();
    out_.input_warning = "non-finite exploration input ignored";
  } else if (look.norm() > 1.0) {
    look.normalize();
  }
  if (!pose_ok) {
    out_.input_warning = "non-finite pose input: goal held";
    return;
  }
  const Eigen::Vector3d ee = in.ee_visual_target_W;
  const Eigen::Vector3d t_now = (1.0 - g.ee_blend) * g.target_W + g.ee_blend * ee;

  if (in.exploration_requested) {
    if (out_.mode != ViewpointMode::kExploration) {
      g.target_W = t_now;  // start from where the camera looks now: no jump
      g.ee_blend = 0.0;
      out_.returning = false;
      setMode(ViewpointMode::kExploration);
    }
    g.target_W += in.camera_rotation_W * (params_.exploration_target_speed_m_s * dt * look);
    const Eigen::Vector3d off = g.target_W - ee;
    if (off.norm() > params_.exploration_max_target_distance_m) {
      g.target_W = ee + off * (params_.exploration_max_target_distance_m / off.norm());
    }
    g.nudge_camera.setZero();
    g.camera_position_goal_active = false;
    g.camera_posture_goal_active = false;
    posture_index_ = -1;
    out_.visual_target_W = g.target_W;
    return;
  }

  if (out_.mode == ViewpointMode::kExploration) {  // exit: blend t back to the end effector
    out_.returning = true;
    return_elapsed_s_ = 0.0;
    setMode(ViewpointMode::kAuto);
  }
  if (out_.returning) {
    return_elapsed_s_ += dt;
    const double T = params_.exploration_exit_duration_s;
    const double tau = T > 0.0 ? std::min(1.0, return_elapsed_s_ / T) : 1.0;
    g.ee_blend = tau * tau * (3.0 - 2.0 * tau);  // smoothstep: the look-at point starts and ends at rest
    if (tau >= 1.0) {
      g.ee_blend = 1.0;
      out_.returning = false;
    }
  }

  since_nudge_s_ = nudge.squaredNorm() > 0.0 ? 0.0 : since_nudge_s_ + dt;
  if (since_nudge_s_ <= params_.nudge_release_s) {
    setMode(ViewpointMode::kNudge);
    g.nudge_camera = nudge;
    g.camera_position_goal_active = false;  // the operator's hint overrides the search
    g.camera_posture_goal_active = false;
    posture_index_ = -1;
    g.inner_cone_rad = params_.inner_cone_rad;
    g.outer_cone_rad =
        std::min(params_.outer_cone_max_rad, g.outer_cone_rad + params_.nudge_outer_cone_rate_rad_s * dt);
    // The camera goes where the operator pushes it; the distance goal follows so it does not pull back.
    g.goal_distance_m =
        std::clamp((in.camera_position_W - t_now).norm(), params_.distance_min_m, params_.distance_max_m);
  } else {
    setMode(ViewpointMode::kAuto);
    g.nudge_camera.setZero();
    if (!out_.returning) {  // the search acts on the end effector's visibility: not while looking elsewhere
      since_search_s_ += dt;
      visible_for_s_ = in.ee_visible ? visible_for_s_ + dt : 0.0;
      if (in.candidate.found && in.candidate.position_W.allFinite() && in.candidate.waypoint_W.allFinite()) {
        if (!g.camera_position_goal_active) {  // a search starts: measure the camera's motion from here
          stall_anchor_W_ = in.camera_position_W;
          since_progress_s_ = 0.0;
        }
        candidate_W_ = in.candidate.position_W;
        g.camera_position_goal_active = true;
        g.camera_position_goal_W = in.candidate.waypoint_W;
        candidate_angle_rad_ = in.candidate.angle_from_approach_rad;
        g.goal_distance_m =
            std::clamp(in.candidate.distance_m, params_.distance_min_m, params_.distance_max_m);
      }
      if ((g.camera_position_goal_active || g.camera_posture_goal_active) &&
          visible_for_s_ >= params_.search_hold_visible_s) {
        g.camera_position_goal_active = false;  // seen for long enough: the paper's search takes over
        g.camera_posture_goal_active = false;
        posture_index_ = -1;
        g.inner_cone_rad = params_.inner_cone_rad;
      }
      if (visible_for_s_ >= params_.search_hold_visible_s) {  // a new situation: forget what failed
        out_.num_avoid = 0;
        next_avoid_ = 0;
        stalls_ = 0;
        out_.avoided_postures = 0;
        replan_ = false;
      }
      // Recovery: follow the plan when one arrives; give it up when the arm stops getting closer along it.
      if (in.recovery != nullptr && in.recovery->posture_index >= 0 && !in.recovery->path.empty() &&
          in.recovery->path.front().size() == in.camera_joints.size()) {
        bool finite = true;
        for (const CameraPosture& q : in.recovery->path) finite = finite && q.allFinite();
        if (finite) {
          posture_index_ = in.recovery->posture_index;
          path_.assign(in.recovery->path.begin(), in.recovery->path.end());
          path_segment_ = 0;
          path_fraction_ = 0.0;
          g.camera_posture_goal_active = true;
          g.camera_posture_goal = path_.front();
          g.camera_position_goal_active = false;
          recovery_best_rad_ = 1e9;
          since_progress_s_ = 0.0;
        } else {
          out_.input_warning = "non-finite recovery plan ignored";
        }
      }
      if (g.camera_posture_goal_active && !in.ee_visible) {
        double remaining = 0.0;
        followPath(in.camera_joints, &g.camera_posture_goal, &remaining);
        if (remaining < recovery_best_rad_ - params_.recovery_stall_progress_rad) {
          recovery_best_rad_ = remaining;
          since_progress_s_ = 0.0;
        } else {
          since_progress_s_ += dt;
        }
        if (since_progress_s_ >= params_.search_stall_s) {  // stuck on the way: plan again from here
          if (posture_index_ >= 0 && posture_index_ < 64) out_.avoided_postures |= 1ull << posture_index_;
          g.camera_posture_goal_active = false;
          posture_index_ = -1;
          replan_ = true;
        }
      }
      if (g.camera_position_goal_active && !in.ee_visible) {
        // Stalled = the camera has not moved stall_progress_m in stall_s, whichever candidates it was given
        // (successive candidates may differ while their way leads into the same dead end).
        if ((in.camera_position_W - stall_anchor_W_).norm() > params_.search_stall_progress_m) {
          stall_anchor_W_ = in.camera_position_W;
          since_progress_s_ = 0.0;
        }
        since_progress_s_ += dt;
        if (since_progress_s_ >= params_.search_stall_s) {  // stuck: give it up and look elsewhere
          out_.avoid_W[next_avoid_] = candidate_W_;
          next_avoid_ = (next_avoid_ + 1) % ArbiterOutput::kMaxAvoid;
          out_.num_avoid = std::min(out_.num_avoid + 1, ArbiterOutput::kMaxAvoid);
          g.camera_position_goal_active = false;
          g.inner_cone_rad = params_.inner_cone_rad;
          since_search_s_ = 1e9;  // search again now
          ++stalls_;
        }
      }
      const bool recovering = g.camera_posture_goal_active;
      since_recovery_s_ = in.ee_visible || recovering ? 0.0 : since_recovery_s_ + dt;
      const bool stalled_out = params_.recovery_after_stalls > 0 && stalls_ >= params_.recovery_after_stalls;
      const bool hidden_out =
          params_.recovery_after_hidden_s > 0.0 && since_recovery_s_ >= params_.recovery_after_hidden_s;
      if (params_.search_enabled && !in.ee_visible && !recovering && (stalled_out || hidden_out || replan_)) {
        out_.request_recovery = true;
        stalls_ = 0;
        since_recovery_s_ = 0.0;
        replan_ = false;
      } else if (params_.search_enabled && !in.ee_visible && !recovering &&
                 since_search_s_ >= params_.search_period_s) {
        out_.request_candidate = true;
        since_search_s_ = 0.0;
      }
    }
    if (!out_.returning && g.camera_posture_goal_active) {
      // The posture's view direction is not the approach direction: the cones and distance do not pull.
      g.outer_cone_rad = params_.outer_cone_max_rad;
      g.inner_cone_rad = 0.0;
      g.goal_distance_m =
          std::clamp((in.camera_position_W - t_now).norm(), params_.distance_min_m, params_.distance_max_m);
    } else if (!out_.returning && g.camera_position_goal_active) {
      // Admit the candidate's direction in the cones (the camera looks back along it at the target).
      g.outer_cone_rad = std::clamp(candidate_angle_rad_ + params_.search_cone_margin_rad, g.outer_cone_rad,
                                    params_.outer_cone_max_rad);
      g.inner_cone_rad = std::min(params_.inner_cone_rad,
                                  std::max(0.0, candidate_angle_rad_ - params_.search_cone_margin_rad));
    } else if (!out_.returning) {
      if (in.ee_visible) {
        g.outer_cone_rad =
            std::min(params_.outer_cone_max_rad, g.outer_cone_rad + params_.outer_cone_grow_rate_rad_s * dt);
        const double step = params_.distance_relax_rate_m_s * dt;
        const double d = g.goal_distance_m, d0 = params_.distance_default_m;
        g.goal_distance_m = d < d0 ? std::min(d0, d + step) : std::max(d0, d - step);
      } else if (g.outer_cone_rad > params_.inner_cone_rad) {
        g.outer_cone_rad =
            std::max(params_.inner_cone_rad, g.outer_cone_rad - params_.outer_cone_shrink_rate_rad_s * dt);
      } else {
        g.goal_distance_m =
            std::max(params_.distance_min_m, g.goal_distance_m - params_.distance_shrink_rate_m_s * dt);
      }
    }
  }
  out_.visual_target_W = (1.0 - g.ee_blend) * g.target_W + g.ee_blend * ee;
}

void ViewpointArbiter::followPath(const CameraPosture& q, CameraPosture* carrot, double* remaining_rad) {
  const int segments = static_cast<int>(path_.size()) - 1;
  if (segments < 1 || q.size() != path_.front().size()) {
    *carrot = path_.back();
    *remaining_rad = q.size() == carrot->size() ? (q - *carrot).norm() : 0.0;
    return;
  }
  // Project onto the current segment and the next few (the arm may cut a corner), never backwards.
  double best = 1e18;
  int best_segment = path_segment_;
  double best_fraction = path_fraction_;
  for (int k = path_segment_; k < std::min(segments, path_segment_ + 3); ++k) {
    const CameraPosture& a = path_[size_t(k)];
    const CameraPosture& b = path_[size_t(k) + 1];
    const double len2 = (b - a).squaredNorm();
    double t = len2 > 0.0 ? std::clamp((q - a).dot(b - a) / len2, 0.0, 1.0) : 1.0;
    if (k == path_segment_) t = std::max(t, path_fraction_);
    const double d = (q - (a + t * (b - a))).norm();
    if (d < best) {
      best = d;
      best_segment = k;
      best_fraction = t;
    }
  }
  path_segment_ = best_segment;
  path_fraction_ = best_fraction;
  // Remaining = off the path + along it to the end; the carrot is recovery_carrot_rad along from the
  // projection.
  double along = params_.recovery_carrot_rad;
  *remaining_rad = best;
  bool carrot_set = false;
  for (int k = path_segment_; k < segments; ++k) {
    const CameraPosture& a = path_[size_t(k)];
    const CameraPosture& b = path_[size_t(k) + 1];
    const double len = (b - a).norm();
    const double t0 = k == path_segment_ ? path_fraction_ : 0.0;
    const double left = (1.0 - t0) * len;
    *remaining_rad += left;
    if (!carrot_set) {
      if (left >= along && len > 0.0) {
        *carrot = a + (t0 + along / len) * (b - a);
        carrot_set = true;
      } else {
        along -= left;
      }
    }
  }
  if (!carrot_set) *carrot = path_.back();
}

}  // namespace vpsc
