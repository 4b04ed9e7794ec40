// The objective terms of the dual-arm optimisation (paper section V-A; method notes section 2). Each term
// computes a scalar chi(theta) and, on request, its exact gradient; the solver applies the term's Groove loss
// and weight. Terms are registered by name so that an objective set is just a list in a params file. A term
// is built with the parameter blocks it reads (objective_params.hpp), never the whole solver params.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "vpsc/collision.hpp"
#include "vpsc/dual_arm.hpp"
#include "vpsc/objective_params.hpp"

namespace vpsc {

/// The manipulator's end-effector goal for one update, world frame.
struct EeGoal {
  Eigen::Vector3d position_W = Eigen::Vector3d::Zero();               ///< m, of the manipulator tip link
  Eigen::Quaterniond orientation_W = Eigen::Quaterniond::Identity();  ///< unit
};

/// A camera-arm configuration (rad), stored without heap allocation (arms of up to 12 joints).
using CameraPosture = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 12, 1>;

/// What the viewpoint arbiter decides for one update.
struct ViewpointGoal {
  /// Visual target t = (1 - ee_blend) * target_W + ee_blend * (the tool's visual target point). 1 tracks the
  /// end effector (auto and nudge modes); exploration moves target_W and blends back on exit.
  Eigen::Vector3d target_W = Eigen::Vector3d::Zero();
  double ee_blend = 1.0;         ///< in [0, 1]
  double outer_cone_rad = 0.6;   ///< r_o, in [inner_cone_rad, pi]
  double inner_cone_rad = 0.2;   ///< r_i, in [0, pi]
  double goal_distance_m = 0.8;  ///< d, camera to visual target, > 0
  Eigen::Vector3d nudge_camera =
      Eigen::Vector3d::Zero();  ///< g, in the camera optical frame (x right, y down, z forward)
  /// A viewpoint the camera should move to (the ray-cast viewpoint search's candidate), world frame, m; the
  /// camera_position term pulls the optical centre there while active.
  bool camera_position_goal_active = false;
  Eigen::Vector3d camera_position_goal_W = Eigen::Vector3d::Zero();
  /// A camera-arm configuration to move to (the recovery of the viewpoint search: a configuration known to
  /// see the end effector); the camera_posture term pulls the camera arm's joints there while active.
  bool camera_posture_goal_active = false;
  CameraPosture camera_posture_goal;
};

/// History the smoothness and nudge terms read: the last three solutions and the previous camera frame.
struct SolveHistory {
  Eigen::VectorXd theta1, theta2, theta3;  ///< previous, second previous, third previous solution
  Eigen::Vector3d camera_position_prev_W = Eigen::Vector3d::Zero();
  Eigen::Matrix3d camera_rotation_prev_W = Eigen::Matrix3d::Identity();
  /// The manipulator at theta1 as the viewpoint terms see it when they are decoupled from it (see
  /// ViewpointCoupling): the tool's visual target, its manipulation axis, and the
  /// world endpoints of every capsule (indexed like DualArmKinematics::capsules).
  Eigen::Vector3d visual_target_prev_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d manipulation_axis_prev_W = Eigen::Vector3d::UnitZ();
  std::vector<Eigen::Vector3d> capsule_a_prev_W, capsule_b_prev_W;
  /// Joint motion per update that following the operator's goal motion needs (manipulator part; zero for the
  /// camera arm), for this update (ff0) and the two before (ff1, ff2); all zero when disabled. The smoothness
  /// terms act on the residual motion r_k = theta_k - theta_{k+1} - ff_k: velocity |r_0|, acceleration
  /// |r_0 - r_1|, jerk |r_0 - 2 r_1 + r_2| -- the paper's terms exactly when ff = 0.
  Eigen::VectorXd ff0, ff1, ff2;
};

/// Gradient of one chi: virtual wrenches on both arms' bodies plus direct dependence on theta.
struct ChiGradient {
  explicit ChiGradient(const DualArmKinematics& kin);
  void setZero();
  BodyWrenches wrench[2];
  Eigen::VectorXd theta;  ///< direct d chi / d theta (smoothness terms), size dof
};

struct ObjectiveContext {
  const DualArmKinematics& kin;
  const CollisionModel& collision;
  const EeGoal& ee_goal;
  const ViewpointGoal& view;
  const SolveHistory& history;
  const Eigen::VectorXd& theta;
  const std::vector<int>& occluder_capsules;  ///< indices into kin.capsules (manipulator occlusion links)
};

class Objective {
 public:
  virtual ~Objective() = default;
  /// chi(theta) for the state in ctx.kin (already updated to ctx.theta). If grad is non-null it has been
  /// zeroed and receives d chi / d theta in wrench form. Must not allocate.
  virtual double chi(const ObjectiveContext& ctx, ChiGradient* grad) const = 0;
};

/// Builds a term with the blocks of `params` that it reads (copied: the term keeps them).
using ObjectiveFactory = std::function<std::unique_ptr<Objective>(const ObjectiveTermParams& params)>;

/// Registered objective names, in the paper's order (1..12; objective 10 is two terms, cone_outer and
/// cone_inner), then the project's additions: keep_apart (the ADC baseline's term), scene_occlusion and
/// camera_position and camera_posture (the ray-cast viewpoint search).
const std::vector<std::string>& registeredObjectiveNames();
/// Creates a registered objective with the blocks of `params` it reads; throws ConfigError for an unknown
/// name.
std::unique_ptr<Objective> makeObjective(const std::string& name, const ObjectiveTermParams& params);

}  // namespace vpsc
