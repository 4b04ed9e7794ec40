// The parameter blocks of the objective terms: each block holds what one section of the solver params file
// (params/solver.yaml) gives the terms, and each term (objectives.hpp) is built with only the blocks it
// reads. The blocks are loaded and validated with their sections in solver_params.cpp; this header knows
// neither the loader nor the solver, so the terms depend on their own settings only.
#pragma once

#include "vpsc/collision.hpp"

namespace vpsc {

/// Top-level `viewpoint_moves_manipulator`; read by every viewpoint term (look-at, cones, camera distance,
/// manipulator and scene occlusion, keep-apart). If true, they see the manipulator as a function of theta_m,
/// so they may move it -- and, on an arm without redundancy, pull its end effector off the operator's goal --
/// to help the camera (the paper's literal formulation). If false (the default), they see the manipulator as
/// it was at the previous update (8 ms earlier at 125 Hz; SolveHistory): the camera arm does all the
/// viewpoint work and the end effector follows only the operator. Collision avoidance couples both arms
/// either way (CollisionTermParams).
struct ViewpointCoupling {
  bool moves_manipulator = false;
};

/// Section `collision` (its margins) and top-level `arm_collision_moves_manipulator`; read by the collision
/// term. (The section's clearance_m is the solver's result check, not the term's: SolverParams.)
struct CollisionTermParams {
  CollisionMargins margins;  ///< the collision penalty of a pair starts below its kind's clearance
  /// If true, the collision term pushes both arms apart (the paper's coupling). If false (the default), in
  /// pairs of a manipulator link and a camera-arm link it sees the manipulator as it was at the previous
  /// update, so the camera arm yields and the end effector stays on the operator's goal; the manipulator
  /// still avoids the scene and itself. Safety does not depend on it: a result that would collide is held.
  bool arm_collision_moves_manipulator = false;
};

/// Section `look_at`; read by the look-at term.
struct LookAtParams {
  double ray_length_m = 100.0;  ///< gamma of paper eq. (5): the length of the viewing segment
};

/// Section `occlusion`: sigma_m is read by manipulator_occlusion and keep_apart, scene_margin_m by
/// scene_occlusion.
struct OcclusionParams {
  double sigma_m = 0.2;  ///< width of the occlusion penalty exp(-d^2 / (2 sigma^2))
  /// The scene-occlusion term is active while the line of sight passes closer than this to a scene object.
  double scene_margin_m = 0.05;
};

/// Section `nudge`; read by the camera-nudge term.
struct NudgeParams {
  double gain_m =
      0.05;  ///< lambda of paper eq. (4): metres the camera goal moves per unit of nudge per update
};

/// Every block, as the solver params file gives them; makeObjective hands each term the blocks it reads.
struct ObjectiveTermParams {
  ViewpointCoupling viewpoint;
  CollisionTermParams collision;
  LookAtParams look_at;
  OcclusionParams occlusion;
  NudgeParams nudge;
};

}  // namespace vpsc
