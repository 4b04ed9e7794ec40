// Solver parameters (params/solver.yaml), strictly validated. Format and meaning of every key in the README.
#pragma once

#include <string>
#include <vector>

#include "vpsc/collision.hpp"
#include "vpsc/groove.hpp"

namespace vpsc {

struct ObjectiveSettings {
  std::string name;     ///< a registered objective name (see objectives.hpp)
  double weight = 0.0;  ///< >= 0
  GrooveParams groove;
};

enum class GradientMode {
  kAnalytic,           ///< exact reverse-mode gradients (the real-time path)
  kCentralDifference,  ///< 2n value evaluations per gradient; only for benchmarking and tests
};

struct SolverParams {
  std::string file;
  double update_rate_hz = 125.0;  ///< sets the per-update velocity clamp dt = 1 / rate
  int max_evaluations = 30;       ///< SLSQP objective evaluations per update
  double time_budget_ms = 2.0;    ///< wall-clock budget per update (NLopt maxtime)
  /// rad/s^2 per joint: the commanded velocity changes by at most this per second, holds brake at it, and no
  /// joint is moved faster than it could stop at its position limit. URDFs carry no acceleration limits; the
  /// safety gate refuses commands above its own (higher) limit, so this must stay below the gate's.
  double max_joint_acceleration_rad_s2 = 20.0;
  double xtol_abs = 1e-5;  ///< rad
  double xtol_rel = 0.0;
  double manipulability_min_manipulator = 0.0;  ///< floor on sqrt(det(J J^T)) of the manipulator
  double manipulability_min_camera_arm = 0.0;   ///< same for the camera arm
  CollisionMargins collision_margins;           ///< the collision penalty starts below these clearances
  double collision_clearance_m = 0.005;         ///< a result closer than this counts as a collision (held)
  double lookat_ray_length_m = 100.0;           ///< gamma of paper eq. (5)
  double occlusion_sigma_m = 0.2;               ///< width of the occlusion penalty exp(-d^2 / (2 sigma^2))
  /// The scene-occlusion term is active while the line of sight passes closer than this to a scene object.
  double scene_occlusion_margin_m = 0.05;
  double nudge_gain_m = 0.05;  ///< lambda of paper eq. (4): metres per unit of nudge per update
  /// If true, the viewpoint terms (look-at, cones, camera distance, occlusion) see the manipulator as a
  /// function of theta_m, so they may move it -- and, on an arm without redundancy, pull its end effector off
  /// the operator's goal -- to help the camera (the paper's literal formulation). If false (the default),
  /// they see the manipulator as it was at the previous update (8 ms earlier at 125 Hz): the camera arm does
  /// all the viewpoint work and the end effector follows only the operator. Collision avoidance couples both
  /// arms either way.
  bool viewpoint_moves_manipulator = false;
  /// If true, the collision term pushes both arms apart (the paper's coupling). If false (the default), in
  /// pairs of a manipulator link and a camera-arm link it sees the manipulator as it was at the previous
  /// update, so the camera arm yields and the end effector stays on the operator's goal; the manipulator
  /// still avoids the scene and itself. Safety does not depend on it: a result that would collide is held.
  bool arm_collision_moves_manipulator = false;
  /// Velocity feed-forward cap, m/s: the smoothness terms (velocity, acceleration, jerk) act on motion beyond
  /// the joint motion that follows the EE goal's own motion since the previous update (damped least squares),
  /// with the goal's speed capped here so that jumps in the goal are still smoothed. 0 disables the
  /// feed-forward (the paper's terms, which make the arm lag a moving goal).
  double feedforward_max_speed_m_s = 0.5;
  std::vector<ObjectiveSettings> objectives;
  GradientMode gradient_mode = GradientMode::kAnalytic;  ///< not settable from the file

  double dt() const { return 1.0 / update_rate_hz; }
  /// Loads and validates; throws ConfigError naming the file and key (unknown objective names list the
  /// registered ones).
  static SolverParams loadFile(const std::string& path);
};

}  // namespace vpsc
