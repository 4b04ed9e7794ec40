// Geometric visibility of the end effector from the arm camera, and the viewpoint search built on it: is the
// tool inside the camera's field of view, and are the lines of sight from the optical centre to points spread
// over it free of the scene and of both arms' collision geometry? Exact ray-primitive intersection (segment
// against box, cylinder, sphere and capsule), no allocation per query.
//
// The end effector's own geometry (the capsules on the manipulator's tip body) is excluded: the rays end on
// it. Everything else blocks, including the manipulator's other links and the camera arm itself.
#pragma once

#include <string>
#include <vector>

#include "vpsc/collision.hpp"
#include "vpsc/dual_arm.hpp"
#include "vpsc/objectives.hpp"
#include "vpsc/scene.hpp"

namespace vpsc {

/// The result of one visibility query. `visible` is the success criterion of the evaluation: every sample
/// point inside the image and every ray to it clear.
struct VisibilityReport {
  bool visible = false;
  bool target_in_view = false;  ///< the visual target (the first point) projects inside the image
  int num_points = 0;
  int points_in_view = 0;  ///< in front of the camera and inside the image
  int clear_rays = 0;      ///< in view and unblocked
  double clear_fraction = 0.0;
  /// What blocks (the first blocked ray's first hit found): a scene object index or a capsule index into
  /// DualArmKinematics::capsules; both -1 when nothing blocks.
  int blocking_object = -1;
  int blocking_capsule = -1;
  Eigen::Vector2d target_pixel =
      Eigen::Vector2d::Zero();  ///< the visual target in the image, px (u right, v down)
};

/// One line of sight of a query (VisibilityChecker::checkRays): for viewers that draw the rays.
struct VisibilityRay {
  Eigen::Vector3d point_W = Eigen::Vector3d::Zero();  ///< the sample point on the tool, m
  Eigen::Vector3d end_W = Eigen::Vector3d::Zero();  ///< where the cast segment ends (just short of the point)
  bool in_view = false;  ///< in front of the camera and inside the image (rays out of view are not cast)
  bool blocked = false;
  int blocking_object = -1;   ///< the first hit found: a scene object index, or
  int blocking_capsule = -1;  ///< a capsule index into DualArmKinematics::capsules
};

class VisibilityChecker {
 public:
  /// Keeps references to the pair (through kin) and the scene. Throws ConfigError if the camera's optical
  /// centre lies inside a capsule of its own body (every ray would be blocked by the housing).
  VisibilityChecker(const DualArmKinematics& kin, const Scene& scene);

  /// The arm camera's view at the configuration kin was last updated to.
  VisibilityReport check(const DualArmKinematics& kin) const;

  /// check(kin), with every ray's result in *rays (cleared first; one per sample point, in the pair's order).
  /// Allocates: for viewers (the Foxglove channels), not for the control loop.
  VisibilityReport checkRays(const DualArmKinematics& kin, std::vector<VisibilityRay>* rays) const;

  /// The view from a free camera (optical frame R_W_camera: x right, y down, z forward, the pair's
  /// intrinsics) with the manipulator at kin's configuration; the camera arm blocks only if
  /// include_camera_arm (vpsc-scene-check samples free viewpoints without it).
  VisibilityReport checkFrom(const DualArmKinematics& kin, const Eigen::Vector3d& p_W_camera,
                             const Eigen::Matrix3d& R_W_camera, bool include_camera_arm) const;

  /// Whether the segment [from, to] passes through a scene object or a checked capsule; the hit into
  /// *object / *capsule. Exposed for tests and tools.
  bool segmentBlocked(const DualArmKinematics& kin, const Eigen::Vector3d& from_W,
                      const Eigen::Vector3d& to_W, bool include_camera_arm, int* object, int* capsule) const;

  /// "scene object 'fridge_shelf'", "manipulator link 'forearm_link'", "camera arm link 'right_l2'",
  /// "out of view" or "nothing".
  std::string describeBlocker(const DualArmKinematics& kin, const VisibilityReport& report) const;

 private:
  VisibilityReport checkImpl(const DualArmKinematics& kin, const Eigen::Vector3d& p_W_camera,
                             const Eigen::Matrix3d& R_W_camera, bool include_camera_arm,
                             std::vector<VisibilityRay>* rays) const;
  const Scene& scene_;
  std::vector<int> blocking_capsules_;  ///< kin capsule indices that can block (not on the tip body)
  std::vector<double> object_bound_radius_;
};

/// Whether the segment [p0, p1] (world) intersects the solid shape. Exact.
bool segmentIntersectsShape(const Shape& shape, const Eigen::Vector3d& p0_W, const Eigen::Vector3d& p1_W);

/// Where could the camera see the end effector from? Samples upright viewpoints on spheres around the visual
/// target (near-uniform directions, a few radii), keeps those that are clear of the scene and the
/// manipulator, within the camera arm's reach, and fully visible (the same test as VisibilityChecker::check,
/// the camera arm itself excluded), and returns the one that is cheapest to go to: the distance from the
/// camera's current position plus approach_weight times the angle from the manipulator's approach direction
/// (the paper's prior: views along the approach direction are usually free). This replaces the paper's
/// assumption that the approach direction is free -- its stated limitation -- with a ray-cast estimate.
class CameraPathPlanner;

struct ViewpointCandidate {
  bool found = false;
  Eigen::Vector3d position_W = Eigen::Vector3d::Zero();  ///< camera optical centre, m
  /// Where to pull the camera now: the candidate itself, or the point some way along the free-space path to
  /// it (CameraPathPlanner::carrot).
  Eigen::Vector3d waypoint_W = Eigen::Vector3d::Zero();
  double path_length_m = 0.0;  ///< from the camera to the candidate (straight line, or along the path)
  double angle_from_approach_rad = 0.0;  ///< between (target -> candidate) and -f_m
  double distance_m = 0.0;               ///< candidate to visual target
  int evaluated = 0;                     ///< candidates ray cast
};

struct ViewpointSamplerParams {
  int directions = 256;  ///< per radius
  std::vector<double> radii_m = {0.45, 0.6, 0.8};
  double approach_weight_m_per_rad = 0.3;
  double clearance_m = 0.1;  ///< from scene objects
  /// From the manipulator's and the camera arm's base capsules. (Raising it to the solver's arm-arm margin,
  /// 0.1 m, excludes most views into the refrigerator, where the manipulator's own arm fills the opening.)
  double arm_clearance_m = 0.06;
  double reach_fraction = 0.85;   ///< of the camera arm's chain length from its first joint
  double robust_offset_m = 0.05;  ///< the view must also hold from 4 points this far around the candidate
  /// The camera arm's wrist behind the camera: a segment this long from the candidate away from the target
  /// must keep clearance_m from the scene, the manipulator and the camera arm's base links.
  double wrist_length_m = 0.25;
  double avoid_radius_m = 0.15;  ///< candidates this close to an avoided (failed) one are skipped
};

class ViewpointSampler {
 public:
  ViewpointSampler(const DualArmKinematics& kin, const VisibilityChecker& checker, const Scene& scene,
                   ViewpointSamplerParams params);
  /// The best candidate for kin's configuration, skipping those near the `avoid` points (candidates the
  /// camera failed to reach). Allocation-free.
  /// With a planner (updated from the camera's position), candidates are ranked by path length through
  /// free space and the waypoint leads along the path.
  ViewpointCandidate best(const DualArmKinematics& kin, const Eigen::Vector3d* avoid = nullptr,
                          int num_avoid = 0, const CameraPathPlanner* planner = nullptr) const;
  const Eigen::Vector3d& shoulder_W() const { return p_W_shoulder_; }
  double cameraArmReach() const { return reach_m_; }

 private:
  const VisibilityChecker& checker_;
  const Scene& scene_;
  ViewpointSamplerParams params_;
  std::vector<Eigen::Vector3d> directions_;
  bool segmentClear(const DualArmKinematics& kin, const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;
  Eigen::Vector3d p_W_shoulder_ = Eigen::Vector3d::Zero();
  double reach_m_ = 0.0;
};

/// n near-uniform unit directions (a Fibonacci sphere), deterministic.
std::vector<Eigen::Vector3d> fibonacciSphere(int n);

/// An upright camera looking along `forward` (unit): optical frame x right, y down, z forward; image up is
/// world z projected (world x when looking straight up or down).
Eigen::Matrix3d uprightLookRotation(const Eigen::Vector3d& forward);

/// Paths for the camera through free space: a voxel grid over the camera arm's reach (scene objects and the
/// manipulator are obstacles, inflated by a clearance), with shortest-path lengths from the camera's current
/// position (Dijkstra over the 26-neighbourhood). The viewpoint search ranks candidates by this path length
/// instead of the straight-line distance, and the camera is led along the path (a "carrot" some way ahead),
/// so that it goes around a wall instead of pressing against it. Allocation-free after construction.
struct CameraPathParams {
  double cell_m = 0.06;
  double clearance_m = 0.08;  ///< cells closer than this to an obstacle cost occupied_cost_factor per metre
  double occupied_cost_factor = 20.0;
  double carrot_m = 0.25;  ///< the camera is pulled to the point this far along the path
};

class CameraPathPlanner {
 public:
  /// The grid covers the cube of half-width reach_m around p_W_centre (the camera arm's shoulder).
  CameraPathPlanner(const Scene& scene, const Eigen::Vector3d& p_W_centre, double reach_m,
                    CameraPathParams params);
  /// Recomputes the obstacles (scene, and the manipulator at kin's configuration) and the path lengths from
  /// p_W_from.
  void update(const DualArmKinematics& kin, const Eigen::Vector3d& p_W_from);
  /// Path length from the last update's start to p, m; +inf if p is outside the grid or inside an obstacle.
  double pathLength(const Eigen::Vector3d& p_W) const;
  /// The point carrot_m along the path from the start towards p (p itself if nearer or outside the grid).
  Eigen::Vector3d carrot(const Eigen::Vector3d& p_W) const;
  int numCells() const { return static_cast<int>(cost_.size()); }

 private:
  int cellIndex(const Eigen::Vector3d& p_W) const;  ///< -1 outside the grid
  Eigen::Vector3d cellCentre(int index) const;
  const Scene& scene_;
  CameraPathParams params_;
  Eigen::Vector3d origin_W_;  ///< corner of cell 0
  int n_ = 0;                 ///< cells per axis
  std::vector<float> cost_;   ///< per metre: 1 free, factor near obstacles, <0 inside
  std::vector<float> dist_;
  std::vector<int> parent_;
  std::vector<std::pair<float, int>> heap_;
  int start_ = -1;
};

}  // namespace vpsc
