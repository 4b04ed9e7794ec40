// The viewpoint arbiter (paper section IV): decides, every update, what the camera should do -- the automatic
// geometric search (auto), the operator's camera-space nudges (nudge), or free look-around (exploration) --
// and turns it into the solver's viewpoint goal and per-mode objective weights. DDS-free and allocation-free
// per update; vpsc-arbiter wraps it.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "vpsc/objectives.hpp"
#include "vpsc/recovery.hpp"
#include "vpsc/solver.hpp"  // WeightOverrides: the solver applies them (DualArmSolver::applyWeightOverrides)
#include "vpsc/visibility.hpp"

namespace vpsc {

enum class ViewpointMode { kAuto, kNudge, kExploration };
const char* viewpointModeName(ViewpointMode mode);

/// params/viewpoint.yaml (format and meaning of every key in the file's comments and
/// docs/params.md#the-viewpoint-arbiter-paramsviewpointyaml).
struct ViewpointParams {
  std::string file;
  double inner_cone_rad = 0.2;
  double outer_cone_default_rad = 0.6, outer_cone_max_rad = 1.3;
  double outer_cone_grow_rate_rad_s = 0.25, outer_cone_shrink_rate_rad_s = 0.8;
  double distance_default_m = 0.8, distance_min_m = 0.4, distance_max_m = 1.2;
  double distance_shrink_rate_m_s = 0.25, distance_relax_rate_m_s = 0.1;
  double nudge_outer_cone_rate_rad_s = 0.5, nudge_release_s = 0.1, nudge_max_norm = 1.0;
  double exploration_target_speed_m_s = 0.4, exploration_max_target_distance_m = 2.0;
  double exploration_exit_duration_s = 1.0;
  /// The ray-cast viewpoint search (ViewpointSampler): while the end effector is hidden in auto mode, a
  /// candidate viewpoint is requested every search_period_s and the camera is pulled to it; released after
  /// the end effector has been visible for search_hold_visible_s. Off: the paper's cone/distance search
  /// alone.
  bool search_enabled = true;
  double search_period_s = 0.25;
  double search_hold_visible_s = 0.5;
  double search_cone_margin_rad = 0.1;  ///< the cones are widened to admit the candidate with this margin
  /// When the camera has not moved search_stall_progress_m in search_stall_s while led to a candidate, the
  /// candidate is given up (the arm cannot get there from here) and avoided by the next searches.
  double search_stall_s = 1.0;
  double search_stall_progress_m = 0.01;
  ViewpointSamplerParams sampler;
  /// Recovery: after this many given-up candidates the camera arm follows a planned joint-space path
  /// (ViewRecovery) to one of the quickest-to-reach postures known to see the end effector, pulled to the
  /// point recovery_carrot_rad along it. When the remaining joint distance along the path does not shrink by
  /// recovery_stall_progress_rad in search_stall_s, that posture is given up and a new path is requested from
  /// where the arm is. 0 disables this trigger.
  int recovery_after_stalls = 2;
  /// The recovery also starts when the end effector has been hidden this long in auto mode without one
  /// (the search may alternate between candidates without ever stalling). 0: only after stalls.
  double recovery_after_hidden_s = 3.0;
  double recovery_stall_progress_rad = 0.02;
  double recovery_carrot_rad = 0.3;
  ViewRecoveryParams recovery;
  bool path_enabled = true;  ///< rank candidates by free-space path length and lead the camera along the path
  CameraPathParams path;
  WeightOverrides weights[3];  ///< indexed by ViewpointMode
  /// While the camera arm follows a recovery path (in auto mode): the path term leads, the view terms yield.
  WeightOverrides recovery_weights;

  /// Loads and validates; throws ConfigError naming the file, key, value and valid range. Objective names in
  /// `weights` are checked against the registered objectives.
  static ViewpointParams loadFile(const std::string& path);
};

/// One update's inputs. Directions in the camera optical frame (x right, y down, z forward).
struct ArbiterInput {
  double dt_s = 0.008;
  bool ee_visible = false;  ///< the visibility sensor's verdict for the current state
  /// Operator nudge g (zero: none). Scaled down to nudge.max_norm if longer.
  Eigen::Vector3d nudge_camera = Eigen::Vector3d::Zero();
  bool exploration_requested = false;  ///< the operator holds exploration mode on
  /// Look-at point velocity input in exploration, |.| <= 1 (times exploration.target_speed_m_s).
  Eigen::Vector3d exploration_input_camera = Eigen::Vector3d::Zero();
  Eigen::Vector3d ee_visual_target_W = Eigen::Vector3d::Zero();  ///< the tool's visual target now, m
  Eigen::Vector3d camera_position_W = Eigen::Vector3d::Zero();
  Eigen::Matrix3d camera_rotation_W = Eigen::Matrix3d::Identity();  ///< optical frame in world
  /// The viewpoint search's answer, if the previous output requested one (else found = false).
  ViewpointCandidate candidate;
  /// The camera arm's joints now (for the recovery's progress along its path).
  CameraPosture camera_joints;
  /// The recovery plan, if the previous output requested one (nullptr, or posture_index -1: none found).
  /// Copied; it need not outlive the update.
  const RecoveryPlan* recovery = nullptr;
};

struct ArbiterOutput {
  ViewpointMode mode = ViewpointMode::kAuto;
  ViewpointGoal goal;  ///< r_o, r_i, d, t (target_W + ee_blend), g (scaled)
  /// The weight overrides of the mode, or of the recovery while one is followed (owned by the params).
  const WeightOverrides* weights = nullptr;
  bool recovering = false;  ///< the camera arm follows a recovery path
  /// The weights changed (mode or recovery, or the arbiter was reset) since the previous update: re-apply.
  bool weights_changed = true;
  bool returning = false;  ///< after exploration: t is blending back to the end effector
  /// The visual target the camera is asked to look at, world frame (t of the goal, evaluated).
  Eigen::Vector3d visual_target_W = Eigen::Vector3d::Zero();
  const char* input_warning = "";  ///< non-empty if an input was rejected (non-finite) this update
  /// Ask the viewpoint search for a candidate and pass it in the next update's input.
  bool request_candidate = false;
  /// Candidates given up on since the end effector was last seen: the search should skip their surroundings.
  static constexpr int kMaxAvoid = 8;
  Eigen::Vector3d avoid_W[kMaxAvoid];
  int num_avoid = 0;
  /// Ask for a recovery plan (ViewRecovery::plan, skipping avoided_postures) in the next input.
  bool request_recovery = false;
  unsigned long long avoided_postures = 0;  ///< bit i: posture i was given up
};

class ViewpointArbiter {
 public:
  explicit ViewpointArbiter(ViewpointParams params);
  /// Back to auto with default r_o and d, looking at the end effector.
  void reset();
  /// One update. Never throws; non-finite inputs are ignored (reported in input_warning).
  const ArbiterOutput& update(const ArbiterInput& input);
  const ArbiterOutput& output() const { return out_; }
  const ViewpointParams& params() const { return params_; }

 private:
  void setMode(ViewpointMode mode);
  void updateState(const ArbiterInput& input);
  ViewpointParams params_;
  bool weights_pending_ = true;
  ArbiterOutput out_;
  double since_nudge_s_ = 1e9;
  double return_elapsed_s_ = 0.0;
  double since_search_s_ = 1e9;
  double visible_for_s_ = 0.0;
  double candidate_angle_rad_ = 0.0;
  Eigen::Vector3d stall_anchor_W_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d candidate_W_ =
      Eigen::Vector3d::Zero();  ///< the active candidate (the goal may be a waypoint)
  double since_progress_s_ = 0.0;
  int next_avoid_ = 0;
  int stalls_ = 0;  ///< candidates given up since the end effector was last seen
  /// Follows path_ (the active recovery plan): the projection of the camera arm's joints onto it only moves
  /// forward, and the goal is the point recovery_carrot_rad further on.
  void followPath(const CameraPosture& q, CameraPosture* carrot, double* remaining_rad);
  int posture_index_ = -1;
  std::vector<CameraPosture> path_;
  int path_segment_ = 0;
  double path_fraction_ = 0.0;
  double recovery_best_rad_ = 1e9;
  double since_recovery_s_ = 0.0;
  bool replan_ = false;  ///< a recovery path was given up: ask for a new one at once  ///< hidden in auto
                         ///< mode since the last recovery request (or sight)
};

}  // namespace vpsc
