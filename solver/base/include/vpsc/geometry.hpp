// Exact distances between capsules (robot links) and convex primitives (the static scene), with the
// closest points needed for analytic gradients.
//
// Conventions: all quantities in one common frame (callers pass world-frame points, suffix _W); lengths in
// metres. A capsule is the set of points within `radius` of the segment a-b (a == b is a sphere). Signed
// distances are negative inside. Gradients come from the envelope theorem: at the minimising segment
// parameter, the derivative of the distance with respect to a rigid motion of the segment is the derivative
// with respect to the closest point held fixed on the segment, which is `normal` (unit, pointing from the
// other body towards the segment).
#pragma once

#include <Eigen/Geometry>
#include <string>

namespace vpsc {

/// A capsule: all points within `radius` of the segment [a, b]. Endpoints in the frame named by the owner.
struct Capsule {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

/// Closest points between two segments P(s) = p0 + s (p1 - p0) and Q(t) = q0 + t (q1 - q0), s, t in [0, 1].
struct SegmentSegmentResult {
  double distance = 0.0;  ///< |P(s) - Q(t)|, m
  double s = 0.0;
  double t = 0.0;
  Eigen::Vector3d point_on_p = Eigen::Vector3d::Zero();
  Eigen::Vector3d point_on_q = Eigen::Vector3d::Zero();
};

/// Exact minimum distance between two segments (handles parallel and degenerate segments). The two segment
/// parameters are solved jointly: clamping them independently (as some implementations do) is wrong whenever
/// the unconstrained minimum lies outside the unit square.
SegmentSegmentResult closestSegmentSegment(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                           const Eigen::Vector3d& q0, const Eigen::Vector3d& q1);

/// Closest point on the segment [a, b] to point p; returns the parameter s in [0, 1].
double closestParameterPointSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                    const Eigen::Vector3d& b);

/// Static convex scene primitives.
enum class ShapeType { kBox, kSphere, kCylinder };

const char* shapeTypeName(ShapeType type);

/// A convex primitive placed in the world. Box: `half_extents`; sphere: `radius`; cylinder: `radius` and
/// `half_length` along its local z axis (a solid, flat-ended cylinder).
struct Shape {
  std::string name;
  ShapeType type = ShapeType::kBox;
  Eigen::Isometry3d X_W_shape = Eigen::Isometry3d::Identity();
  Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();
  double radius = 0.0;
  double half_length = 0.0;

  /// Radius of a sphere about the shape origin that encloses the shape (for broad-phase culling).
  double boundingRadius() const;
};

/// Signed distance from a point to a shape, with its gradient (unit outward normal at the closest point).
struct PointShapeResult {
  double signed_distance = 0.0;
  Eigen::Vector3d gradient_W = Eigen::Vector3d::UnitZ();
};
PointShapeResult signedDistancePointShape(const Shape& shape, const Eigen::Vector3d& p_W);

/// Minimum signed distance between the segment [p0, p1] (a capsule's axis) and a shape. Subtract the capsule
/// radius to get the capsule-shape clearance.
struct SegmentShapeResult {
  double signed_distance = 0.0;  ///< m, negative when the segment enters the shape
  double s = 0.0;                ///< minimising segment parameter
  Eigen::Vector3d point_on_segment_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal_W = Eigen::Vector3d::UnitZ();  ///< d(signed_distance)/d(point_on_segment)
};

/// Exact for spheres (closed form). Boxes and cylinders: the signed distance of a convex body along a segment
/// is a convex function of the segment parameter, minimised by golden-section search to |ds| < 4e-10, so the
/// distance is exact to round-off and the gradient exact by the envelope theorem.
SegmentShapeResult signedDistanceSegmentShape(const Shape& shape, const Eigen::Vector3d& p0_W,
                                              const Eigen::Vector3d& p1_W);

/// Rotation from roll-pitch-yaw as URDF defines it: R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Matrix3d rotationFromRpy(double roll, double pitch, double yaw);

}  // namespace vpsc
