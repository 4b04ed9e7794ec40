// Solver parameters (params/solver.yaml), strictly validated. Format and meaning of every key in
// docs/params.md#solver-parameters-paramssolveryaml.
#pragma once

#include <string>
#include <vector>

#include "vpsc/groove.hpp"
#include "vpsc/objective_params.hpp"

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
  double collision_clearance_m = 0.005;         ///< a result closer than this counts as a collision (held)
  /// What the objective terms read (sections collision, look_at, occlusion, nudge and the two coupling
  /// switches); each term is built with its blocks only (objective_params.hpp).
  ObjectiveTermParams terms;
  /// Velocity feed-forward cap, m/s: the smoothness terms (velocity, acceleration, jerk) act on motion beyond
  /// the joint motion that follows the EE goal's own motion since the previous update (damped least squares),
  /// with the goal's speed capped here so that jumps in the goal are still smoothed. 0 disables the
  /// feed-forward (the paper's terms, which make the arm lag a moving goal).
  double feedforward_max_speed_m_s = 0.5;
  std::vector<ObjectiveSettings> objectives;
  GradientMode gradient_mode = GradientMode::kAnalytic;  ///< not settable from the file

  double dt() const { return 1.0 / update_rate_hz; }
  /// Loads and validates; throws ConfigError naming the file and key (unknown objective names list the
  /// registered ones). The file may name a base with `extends:` (YamlMap::loadFileWithExtends): its
  /// top-level keys replace the base's whole, and every key must be given by one of the files.
  static SolverParams loadFile(const std::string& path);
};

}  // namespace vpsc
