#include "vpsc/geometry.hpp"

#include <algorithm>
#include <cmath>

namespace vpsc {
namespace {

constexpr double kDegenerateLengthSquared = 1e-18;  // m^2: segments shorter than 1 nm are points

double clamp01(double x) {
  return std::min(1.0, std::max(0.0, x));
}

/// Signed distance and outward gradient of a point given in the shape's own frame.
PointShapeResult signedDistanceLocal(const Shape& shape, const Eigen::Vector3d& x) {
  PointShapeResult out;
  switch (shape.type) {
    case ShapeType::kSphere: {
      const double n = x.norm();
      out.signed_distance = n - shape.radius;
      out.gradient_W = n > 1e-15 ? Eigen::Vector3d(x / n) : Eigen::Vector3d::UnitZ();
      return out;
    }
    case ShapeType::kBox: {
      const Eigen::Vector3d q = x.cwiseAbs() - shape.half_extents;
      const Eigen::Vector3d outside = q.cwiseMax(0.0);
      const double outside_norm = outside.norm();
      Eigen::Vector3d sign;
      for (int i = 0; i < 3; ++i) sign[i] = x[i] < 0.0 ? -1.0 : 1.0;
      if (outside_norm > 0.0) {
        out.signed_distance = outside_norm;
        out.gradient_W = sign.cwiseProduct(outside) / outside_norm;
      } else {
        int axis = 0;
        const double deepest = q.maxCoeff(&axis);
        out.signed_distance = deepest;
        out.gradient_W = Eigen::Vector3d::Zero();
        out.gradient_W[axis] = sign[axis];
      }
      return out;
    }
    case ShapeType::kCylinder: {
      const double rho = std::hypot(x.x(), x.y());
      const double dr = rho - shape.radius;
      const double dz = std::abs(x.z()) - shape.half_length;
      const Eigen::Vector3d e_r =
          rho > 1e-15 ? Eigen::Vector3d(x.x() / rho, x.y() / rho, 0.0) : Eigen::Vector3d::UnitX();
      const Eigen::Vector3d e_z(0.0, 0.0, x.z() < 0.0 ? -1.0 : 1.0);
      const double out_r = std::max(dr, 0.0);
      const double out_z = std::max(dz, 0.0);
      const double outside_norm = std::hypot(out_r, out_z);
      if (outside_norm > 0.0) {
        out.signed_distance = outside_norm;
        out.gradient_W = (out_r * e_r + out_z * e_z) / outside_norm;
      } else {
        out.signed_distance = std::max(dr, dz);
        out.gradient_W = dr > dz ? e_r : e_z;
      }
      return out;
    }
  }
  return out;
}

}  // namespace

const char* shapeTypeName(ShapeType type) {
  switch (type) {
    case ShapeType::kBox:
      return "box";
    case ShapeType::kSphere:
      return "sphere";
    case ShapeType::kCylinder:
      return "cylinder";
  }
  return "unknown";
}

double Shape::boundingRadius() const {
  switch (type) {
    case ShapeType::kBox:
      return half_extents.norm();
    case ShapeType::kSphere:
      return radius;
    case ShapeType::kCylinder:
      return std::hypot(radius, half_length);
  }
  return 0.0;
}

SegmentSegmentResult closestSegmentSegment(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                           const Eigen::Vector3d& q0, const Eigen::Vector3d& q1) {
  const Eigen::Vector3d d1 = p1 - p0;
  const Eigen::Vector3d d2 = q1 - q0;
  const Eigen::Vector3d r = p0 - q0;
  const double a = d1.squaredNorm();
  const double e = d2.squaredNorm();
  const double f = d2.dot(r);
  double s = 0.0;
  double t = 0.0;
  if (a <= kDegenerateLengthSquared && e <= kDegenerateLengthSquared) {
    // Both are points.
  } else if (a <= kDegenerateLengthSquared) {
    t = clamp01(f / e);
  } else {
    const double c = d1.dot(r);
    if (e <= kDegenerateLengthSquared) {
      s = clamp01(-c / a);
    } else {
      // Minimise |r + s d1 - t d2|^2 over the unit square: the unconstrained optimum for s clamped, then the
      // optimal t for that s; if t leaves [0, 1], fix t at the bound and re-solve s. Convexity makes this
      // exact.
      const double b = d1.dot(d2);
      const double denom = a * e - b * b;
      s = denom > 1e-15 * a * e ? clamp01((b * f - c * e) / denom) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = clamp01(-c / a);
      } else if (t > 1.0) {
        t = 1.0;
        s = clamp01((b - c) / a);
      }
    }
  }
  SegmentSegmentResult out;
  out.s = s;
  out.t = t;
  out.point_on_p = p0 + s * d1;
  out.point_on_q = q0 + t * d2;
  out.distance = (out.point_on_p - out.point_on_q).norm();
  return out;
}

double closestParameterPointSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                    const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  const double len2 = d.squaredNorm();
  if (len2 <= kDegenerateLengthSquared) return 0.0;
  return clamp01((p - a).dot(d) / len2);
}

PointShapeResult signedDistancePointShape(const Shape& shape, const Eigen::Vector3d& p_W) {
  PointShapeResult local = signedDistanceLocal(shape, shape.X_W_shape.inverse() * p_W);
  local.gradient_W = shape.X_W_shape.linear() * local.gradient_W;
  return local;
}

SegmentShapeResult signedDistanceSegmentShape(const Shape& shape, const Eigen::Vector3d& p0_W,
                                              const Eigen::Vector3d& p1_W) {
  SegmentShapeResult out;
  if (shape.type == ShapeType::kSphere) {
    const Eigen::Vector3d c = shape.X_W_shape.translation();
    out.s = closestParameterPointSegment(c, p0_W, p1_W);
    out.point_on_segment_W = p0_W + out.s * (p1_W - p0_W);
    const Eigen::Vector3d diff = out.point_on_segment_W - c;
    const double n = diff.norm();
    out.signed_distance = n - shape.radius;
    out.normal_W = n > 1e-15 ? Eigen::Vector3d(diff / n) : Eigen::Vector3d::UnitZ();
    return out;
  }
  // Work in the shape frame: the segment becomes a0 + s u.
  const Eigen::Isometry3d X_shape_W = shape.X_W_shape.inverse();
  const Eigen::Vector3d a0 = X_shape_W * p0_W;
  const Eigen::Vector3d u = X_shape_W * p1_W - a0;
  auto distance_at = [&](double s) { return signedDistanceLocal(shape, a0 + s * u).signed_distance; };
  double s = 0.0;
  if (u.squaredNorm() > kDegenerateLengthSquared) {
    // Golden-section search on a convex function of s; 45 steps shrink [0, 1] below 4e-10 (sub-nanometre on
    // a link-sized segment).
    constexpr double kInvPhi = 0.6180339887498949;
    double lo = 0.0, hi = 1.0;
    double x1 = hi - kInvPhi * (hi - lo), x2 = lo + kInvPhi * (hi - lo);
    double f1 = distance_at(x1), f2 = distance_at(x2);
    for (int i = 0; i < 45; ++i) {
      if (f1 <= f2) {
        hi = x2;
        x2 = x1;
        f2 = f1;
        x1 = hi - kInvPhi * (hi - lo);
        f1 = distance_at(x1);
      } else {
        lo = x1;
        x1 = x2;
        f1 = f2;
        x2 = lo + kInvPhi * (hi - lo);
        f2 = distance_at(x2);
      }
    }
    s = 0.5 * (lo + hi);
    // The minimum of a convex function on [0, 1] may sit at an end; the bracket converges there too, but
    // check the ends exactly so the returned parameter is the true minimiser.
    if (distance_at(0.0) <= distance_at(s)) s = 0.0;
    if (distance_at(1.0) < distance_at(s)) s = 1.0;
  }
  const PointShapeResult at = signedDistanceLocal(shape, a0 + s * u);
  out.s = s;
  out.signed_distance = at.signed_distance;
  out.point_on_segment_W = p0_W + s * (p1_W - p0_W);
  out.normal_W = shape.X_W_shape.linear() * at.gradient_W;
  return out;
}

Eigen::Matrix3d rotationFromRpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

}  // namespace vpsc
