// vpsc-bench-distance: capsule-primitive distance queries, vpsc's closed-form/convex-search code against FCL
// 0.7 (GJK), on the same seeded random pairs. The measurement behind the choice of distance code
// (docs/solver.md#collision-distances-closed-form-checked-against-fcl).
#include <fcl/fcl.h>

#include <chrono>
#include <cstdio>
#include <random>
#include <vector>

#include "vpsc/geometry.hpp"

namespace {

using Clock = std::chrono::steady_clock;

struct Query {
  Eigen::Vector3d a, b;
  double radius;
  vpsc::Shape shape;
  Eigen::Vector3d c, d;  // a second capsule axis for capsule-capsule
};

std::shared_ptr<fcl::CollisionGeometryd> fclShape(const vpsc::Shape& s) {
  switch (s.type) {
    case vpsc::ShapeType::kBox:
      return std::make_shared<fcl::Boxd>(2.0 * s.half_extents);
    case vpsc::ShapeType::kSphere:
      return std::make_shared<fcl::Sphered>(s.radius);
    case vpsc::ShapeType::kCylinder:
      return std::make_shared<fcl::Cylinderd>(s.radius, 2.0 * s.half_length);
  }
  return nullptr;
}

fcl::Transform3d capsulePose(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  fcl::Transform3d X = fcl::Transform3d::Identity();
  X.translation() = 0.5 * (a + b);
  X.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), b - a).toRotationMatrix();
  return X;
}

/// A rotation drawn uniformly (a normalised 4-D Gaussian is uniform on the unit quaternions) from the seeded
/// generator (Eigen's ::Random() reads the global rand(), whose sequence depends on every other caller).
Eigen::Matrix3d randomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const double w = n(rng), x = n(rng), y = n(rng), z = n(rng);  // declarators: drawn in this order
  return Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
}

}  // namespace

int main() {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  auto point = [&] { return Eigen::Vector3d(u(rng), u(rng), u(rng)); };
  constexpr int kQueries = 20000;
  std::printf("vpsc-bench-distance: %d random separated pairs per row, single thread\n", kQueries);
  std::printf("%-20s %12s %12s %8s %14s\n", "pair", "vpsc_ns", "fcl_ns", "ratio", "max_diff_m");
  for (int type = -1; type < 3; ++type) {
    std::vector<Query> queries;
    while (static_cast<int>(queries.size()) < kQueries) {
      Query q;
      q.a = point();
      q.b = q.a + 0.3 * point();
      q.radius = 0.05;
      q.c = point();
      q.d = q.c + 0.3 * point();
      q.shape.type = static_cast<vpsc::ShapeType>(type < 0 ? 0 : type);
      q.shape.X_W_shape.translation() = 0.5 * point();
      q.shape.X_W_shape.linear() = randomRotation(rng);
      q.shape.half_extents = Eigen::Vector3d(0.1, 0.15, 0.2);
      q.shape.radius = 0.12;
      q.shape.half_length = 0.2;
      const double ours =
          type < 0 ? vpsc::closestSegmentSegment(q.a, q.b, q.c, q.d).distance - 2 * q.radius
                   : vpsc::signedDistanceSegmentShape(q.shape, q.a, q.b).signed_distance - q.radius;
      if (ours > 1e-3) queries.push_back(q);  // FCL's distance() is for separated pairs
    }
    double sink = 0;
    auto t0 = Clock::now();
    std::vector<double> ours(kQueries);
    for (int i = 0; i < kQueries; ++i) {
      const Query& q = queries[i];
      ours[i] = type < 0 ? vpsc::closestSegmentSegment(q.a, q.b, q.c, q.d).distance - 2 * q.radius
                         : vpsc::signedDistanceSegmentShape(q.shape, q.a, q.b).signed_distance - q.radius;
      sink += ours[i];
    }
    const double ours_ns = std::chrono::duration<double, std::nano>(Clock::now() - t0).count() / kQueries;
    // FCL objects are built outside the timed loop, as a long-lived model would keep them.
    std::vector<fcl::CollisionObjectd> caps, others;
    caps.reserve(kQueries);
    others.reserve(kQueries);
    for (const Query& q : queries) {
      caps.emplace_back(std::make_shared<fcl::Capsuled>(q.radius, (q.b - q.a).norm()), capsulePose(q.a, q.b));
      if (type < 0) {
        others.emplace_back(std::make_shared<fcl::Capsuled>(q.radius, (q.d - q.c).norm()),
                            capsulePose(q.c, q.d));
      } else {
        others.emplace_back(fclShape(q.shape), fcl::Transform3d(q.shape.X_W_shape.matrix()));
      }
    }
    fcl::DistanceRequestd request;
    request.gjk_solver_type = fcl::GST_INDEP;
    request.enable_nearest_points = true;  // the gradient needs the nearest points
    double max_diff = 0;
    t0 = Clock::now();
    for (int i = 0; i < kQueries; ++i) {
      fcl::DistanceResultd result;
      fcl::distance(&caps[i], &others[i], request, result);
      max_diff = std::max(max_diff, std::abs(result.min_distance - ours[i]));
      sink += result.min_distance;
    }
    const double fcl_ns = std::chrono::duration<double, std::nano>(Clock::now() - t0).count() / kQueries;
    const char* name = type < 0    ? "capsule-capsule"
                       : type == 0 ? "capsule-box"
                       : type == 1 ? "capsule-sphere"
                                   : "capsule-cylinder";
    std::printf("%-20s %12.0f %12.0f %8.1f %14.2e\n", name, ours_ns, fcl_ns, fcl_ns / ours_ns, max_diff);
    if (sink == 42.0) std::printf("\n");  // keep the loops from being optimised away
  }
  return 0;
}
