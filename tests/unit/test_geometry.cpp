// Distances between capsules and primitives: against brute force, against FCL (an independent reference),
// and their gradients against finite differences.
#include <fcl/fcl.h>
#include <gtest/gtest.h>

#include <random>

#include "test_support.hpp"
#include "vpsc/geometry.hpp"

namespace vpsc {
namespace {

Eigen::Vector3d randomPoint(std::mt19937_64& rng, double half) {
  std::uniform_real_distribution<double> u(-half, half);
  return Eigen::Vector3d(u(rng), u(rng), u(rng));
}

Eigen::Isometry3d randomPose(std::mt19937_64& rng, double half) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = randomPoint(rng, half);
  X.linear() = test::randomRotation(rng).toRotationMatrix();
  return X;
}

TEST(Geometry, SegmentSegmentMatchesDenseSampling) {
  std::mt19937_64 rng(1);
  for (int trial = 0; trial < 300; ++trial) {
    const Eigen::Vector3d p0 = randomPoint(rng, 1), p1 = randomPoint(rng, 1);
    Eigen::Vector3d q0 = randomPoint(rng, 1), q1 = randomPoint(rng, 1);
    if (trial % 10 == 0) q1 = q0 + (p1 - p0) * 0.7;  // parallel segments
    if (trial % 17 == 0) q1 = q0;                    // a point
    const SegmentSegmentResult r = closestSegmentSegment(p0, p1, q0, q1);
    double best = 1e9;
    constexpr int kSteps = 5000;
    for (int i = 0; i <= kSteps; ++i) {
      const Eigen::Vector3d p = p0 + (p1 - p0) * (double(i) / kSteps);
      const double t = closestParameterPointSegment(p, q0, q1);
      best = std::min(best, (p - (q0 + t * (q1 - q0))).norm());
    }
    EXPECT_LE(r.distance, best + 1e-12) << "trial " << trial;
    // Sampling s misses the true minimum by at most one step times the segment length.
    EXPECT_NEAR(r.distance, best, (p1 - p0).norm() / kSteps + 1e-12) << "trial " << trial;
    EXPECT_NEAR((r.point_on_p - r.point_on_q).norm(), r.distance, 1e-12);
  }
}

TEST(Geometry, SegmentSegmentIsNotIndependentClamping) {
  // The unconstrained optimum lies outside the unit square; clamping s and t separately gives 1.0 here.
  const auto r = closestSegmentSegment(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0),
                                       Eigen::Vector3d(2, 1, 0), Eigen::Vector3d(3, 2, 0));
  EXPECT_NEAR(r.distance, std::sqrt(2.0), 1e-12);
  EXPECT_DOUBLE_EQ(r.s, 1.0);
  EXPECT_DOUBLE_EQ(r.t, 0.0);
}

std::shared_ptr<fcl::CollisionGeometryd> fclGeometry(const Shape& s) {
  switch (s.type) {
    case ShapeType::kBox:
      return std::make_shared<fcl::Boxd>(2.0 * s.half_extents);
    case ShapeType::kSphere:
      return std::make_shared<fcl::Sphered>(s.radius);
    case ShapeType::kCylinder:
      return std::make_shared<fcl::Cylinderd>(s.radius, 2.0 * s.half_length);
  }
  return nullptr;
}

/// FCL's distance between a capsule (a, b, r) and a shape, both in the world.
double fclCapsuleShapeDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r, const Shape& s) {
  const Eigen::Vector3d axis = b - a;
  fcl::Transform3d X_cap = fcl::Transform3d::Identity();
  X_cap.translation() = 0.5 * (a + b);
  X_cap.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis).toRotationMatrix();
  fcl::CollisionObjectd cap(std::make_shared<fcl::Capsuled>(r, axis.norm()), X_cap);
  fcl::CollisionObjectd other(fclGeometry(s), fcl::Transform3d(s.X_W_shape.matrix()));
  fcl::DistanceRequestd request;
  request.gjk_solver_type = fcl::GST_INDEP;
  request.distance_tolerance = 1e-9;
  fcl::DistanceResultd result;
  fcl::distance(&cap, &other, request, result);
  return result.min_distance;
}

TEST(Geometry, CapsuleShapeDistanceMatchesFcl) {
  std::mt19937_64 rng(2);
  int compared = 0;
  for (int trial = 0; trial < 600; ++trial) {
    Shape s;
    s.type = static_cast<ShapeType>(trial % 3);
    s.X_W_shape = randomPose(rng, 0.3);
    s.half_extents = Eigen::Vector3d(0.1, 0.2, 0.15) + randomPoint(rng, 0.05);
    s.radius = 0.1 + 0.05 * std::abs(randomPoint(rng, 1).x());
    s.half_length = 0.15;
    const Eigen::Vector3d a = randomPoint(rng, 0.8), b = a + randomPoint(rng, 0.3);
    const double r = 0.04;
    const SegmentShapeResult ours = signedDistanceSegmentShape(s, a, b);
    const double clearance = ours.signed_distance - r;
    if (clearance < 1e-3)
      continue;  // FCL's penetration depth is a different quantity; compare separation only
    EXPECT_NEAR(clearance, fclCapsuleShapeDistance(a, b, r, s), 2e-5)
        << shapeTypeName(s.type) << " trial " << trial;
    ++compared;
  }
  EXPECT_GT(compared, 300);
}

TEST(Geometry, CapsuleCapsuleDistanceMatchesFcl) {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 300; ++trial) {
    const Eigen::Vector3d a0 = randomPoint(rng, 0.5), a1 = a0 + randomPoint(rng, 0.3);
    const Eigen::Vector3d b0 = randomPoint(rng, 0.5), b1 = b0 + randomPoint(rng, 0.3);
    const double ra = 0.03, rb = 0.05;
    const double ours = closestSegmentSegment(a0, a1, b0, b1).distance - ra - rb;
    if (ours < 1e-3) continue;
    // FCL capsule-capsule: the second capsule as a shape is not available, so compare against FCL with the
    // second capsule as an FCL object too.
    auto make = [](const Eigen::Vector3d& p, const Eigen::Vector3d& q, double rad) {
      fcl::Transform3d X = fcl::Transform3d::Identity();
      X.translation() = 0.5 * (p + q);
      X.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), q - p).toRotationMatrix();
      return fcl::CollisionObjectd(std::make_shared<fcl::Capsuled>(rad, (q - p).norm()), X);
    };
    fcl::CollisionObjectd oa = make(a0, a1, ra), ob = make(b0, b1, rb);
    fcl::DistanceRequestd request;
    request.gjk_solver_type = fcl::GST_INDEP;
    fcl::DistanceResultd result;
    fcl::distance(&oa, &ob, request, result);
    EXPECT_NEAR(ours, result.min_distance, 2e-5) << "trial " << trial;
  }
}

TEST(Geometry, SegmentShapeMatchesDenseSampling) {
  // The exact point-shape signed distance sampled densely along the segment bounds the segment's minimum.
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 150; ++trial) {
    Shape s;
    s.type = static_cast<ShapeType>(trial % 3);
    s.X_W_shape = randomPose(rng, 0.3);
    s.half_extents = Eigen::Vector3d(0.1, 0.2, 0.15);
    s.radius = 0.12;
    s.half_length = 0.15;
    const Eigen::Vector3d a = randomPoint(rng, 0.7), b = a + randomPoint(rng, 0.5);
    const double ours = signedDistanceSegmentShape(s, a, b).signed_distance;
    constexpr int kSteps = 20000;
    double best = 1e9;
    for (int i = 0; i <= kSteps; ++i) {
      best = std::min(best, signedDistancePointShape(s, a + (b - a) * (double(i) / kSteps)).signed_distance);
    }
    EXPECT_LE(ours, best + 1e-12) << shapeTypeName(s.type) << " trial " << trial;
    EXPECT_NEAR(ours, best, (b - a).norm() / kSteps + 1e-12) << shapeTypeName(s.type) << " trial " << trial;
  }
}

TEST(Geometry, SegmentShapeInsideIsNegativeAndExact) {
  Shape box;
  box.type = ShapeType::kBox;
  box.half_extents = Eigen::Vector3d(0.5, 0.3, 0.2);
  // A segment through the box centre along x: deepest point is the centre, 0.2 from the nearest face (z).
  const auto r = signedDistanceSegmentShape(box, Eigen::Vector3d(-1, 0, 0), Eigen::Vector3d(1, 0, 0));
  EXPECT_NEAR(r.signed_distance, -0.2, 1e-9);
  EXPECT_NEAR(std::abs(r.normal_W.z()), 1.0, 1e-12);
  Shape cyl;
  cyl.type = ShapeType::kCylinder;
  cyl.radius = 0.1;
  cyl.half_length = 0.5;
  const auto c = signedDistanceSegmentShape(cyl, Eigen::Vector3d(0.3, 0, -1), Eigen::Vector3d(0.3, 0, 1));
  EXPECT_NEAR(c.signed_distance, 0.2, 1e-9);
  EXPECT_NEAR(c.normal_W.x(), 1.0, 1e-9);
}

TEST(Geometry, SegmentShapeGradientMatchesFiniteDifferences) {
  std::mt19937_64 rng(4);
  for (int trial = 0; trial < 90; ++trial) {
    Shape s;
    s.type = static_cast<ShapeType>(trial % 3);
    s.X_W_shape = randomPose(rng, 0.2);
    s.half_extents = Eigen::Vector3d(0.2, 0.1, 0.15);
    s.radius = 0.12;
    s.half_length = 0.2;
    const Eigen::Vector3d a = randomPoint(rng, 0.8), b = a + randomPoint(rng, 0.4);
    const SegmentShapeResult r = signedDistanceSegmentShape(s, a, b);
    // Translating the whole segment by delta changes the distance by normal . delta (envelope theorem).
    constexpr double h = 1e-6;
    for (int axis = 0; axis < 3; ++axis) {
      const Eigen::Vector3d d = h * Eigen::Vector3d::Unit(axis);
      const double fd = (signedDistanceSegmentShape(s, a + d, b + d).signed_distance -
                         signedDistanceSegmentShape(s, a - d, b - d).signed_distance) /
                        (2 * h);
      EXPECT_NEAR(fd, r.normal_W[axis], 1e-5)
          << shapeTypeName(s.type) << " trial " << trial << " axis " << axis;
    }
  }
}

TEST(Geometry, RpyMatchesUrdfConvention) {
  const Eigen::Matrix3d R = rotationFromRpy(0.1, 0.2, 0.3);
  const Eigen::Matrix3d expected =
      (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  EXPECT_TRUE(R.isApprox(expected, 1e-15));
}

}  // namespace
}  // namespace vpsc
