// Visibility ray casting and the viewpoint sampler on hand-made cases.
#include <gtest/gtest.h>

#include <random>

#include "test_support.hpp"
#include "vpsc/errors.hpp"
#include "vpsc/visibility.hpp"

namespace vpsc {
namespace {

using test::paramsPath;

Shape makeBox(const std::string& name, const Eigen::Vector3d& centre, const Eigen::Vector3d& size) {
  Shape s;
  s.name = name;
  s.type = ShapeType::kBox;
  s.X_W_shape.translation() = centre;
  s.half_extents = 0.5 * size;
  return s;
}

TEST(SegmentShape, BoxSphereCylinderHitsAndMisses) {
  Shape box = makeBox("b", Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0.2, 0.2, 0.2));
  EXPECT_TRUE(segmentIntersectsShape(box, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(2, 0, 0)));
  EXPECT_FALSE(
      segmentIntersectsShape(box, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.85, 0, 0)));  // stops short
  EXPECT_FALSE(
      segmentIntersectsShape(box, Eigen::Vector3d(0, 0.15, 0), Eigen::Vector3d(2, 0.15, 0)));  // passes by
  EXPECT_TRUE(
      segmentIntersectsShape(box, Eigen::Vector3d(1, 0, -1), Eigen::Vector3d(1, 0, 1)));  // along z only
  box.X_W_shape.linear() = rotationFromRpy(0, 0, M_PI / 4);  // rotated: the corner now reaches y = 0.141
  EXPECT_TRUE(segmentIntersectsShape(box, Eigen::Vector3d(0, 0.13, 0), Eigen::Vector3d(2, 0.13, 0)));

  Shape sphere;
  sphere.type = ShapeType::kSphere;
  sphere.X_W_shape.translation() = Eigen::Vector3d(0, 0, 1);
  sphere.radius = 0.1;
  EXPECT_TRUE(segmentIntersectsShape(sphere, Eigen::Vector3d(-1, 0, 1.05), Eigen::Vector3d(1, 0, 1.05)));
  EXPECT_FALSE(segmentIntersectsShape(sphere, Eigen::Vector3d(-1, 0, 1.15), Eigen::Vector3d(1, 0, 1.15)));

  Shape cyl;
  cyl.type = ShapeType::kCylinder;
  cyl.radius = 0.1;
  cyl.half_length = 0.5;  // along z, centred at the origin
  EXPECT_TRUE(segmentIntersectsShape(cyl, Eigen::Vector3d(-1, 0.05, 0.4), Eigen::Vector3d(1, 0.05, 0.4)));
  EXPECT_FALSE(
      segmentIntersectsShape(cyl, Eigen::Vector3d(-1, 0.05, 0.6), Eigen::Vector3d(1, 0.05, 0.6)));  // above
  EXPECT_FALSE(
      segmentIntersectsShape(cyl, Eigen::Vector3d(-1, 0.12, 0), Eigen::Vector3d(1, 0.12, 0)));  // beside
  EXPECT_TRUE(
      segmentIntersectsShape(cyl, Eigen::Vector3d(0, 0, -2), Eigen::Vector3d(0, 0, 2)));  // along the axis
  EXPECT_TRUE(
      segmentIntersectsShape(cyl, Eigen::Vector3d(0.01, 0, 0), Eigen::Vector3d(0.02, 0, 0)));  // inside
}

TEST(SegmentShape, AgreesWithDenseSampling) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int type = 0; type < 3; ++type) {
    Shape s;
    s.type = static_cast<ShapeType>(type);
    s.X_W_shape.linear() = rotationFromRpy(0.3, -0.5, 0.9);
    s.X_W_shape.translation() = Eigen::Vector3d(0.1, -0.2, 0.05);
    s.half_extents = Eigen::Vector3d(0.3, 0.2, 0.1);
    s.radius = 0.25;
    s.half_length = 0.3;
    int hits = 0;
    for (int i = 0; i < 400; ++i) {
      const Eigen::Vector3d a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng));
      bool sampled = false;
      for (int k = 0; k <= 4000 && !sampled; ++k) {
        sampled = signedDistancePointShape(s, a + (b - a) * (k / 4000.0)).signed_distance < -1e-4;
      }
      const bool exact = segmentIntersectsShape(s, a, b);
      if (sampled) {
        EXPECT_TRUE(exact) << shapeTypeName(s.type) << " segment " << i;
      }
      hits += exact;
    }
    EXPECT_GT(hits, 20) << shapeTypeName(s.type);  // the sample exercises both outcomes
    EXPECT_LT(hits, 380) << shapeTypeName(s.type);
  }
}

struct Fixture {
  RobotPair pair = RobotPair::loadFile(paramsPath("pairs/ur5_sawyer.yaml"));
  Scene scene;
  DualArmKinematics kin{pair};
  Fixture() {
    scene.name = "test";
    Eigen::VectorXd theta = pair.startConfiguration();
    kin.update(theta);
  }
  /// A free camera 0.6 m from the visual target along `from` (unit), looking at it.
  void camera(const Eigen::Vector3d& from, Eigen::Vector3d* p, Eigen::Matrix3d* R) const {
    *p = kin.p_W_visual_target + 0.6 * from;
    *R = uprightLookRotation(-from);
  }
};

TEST(Visibility, ClearViewThenABoxExactlyBetweenBlocks) {
  Fixture f;
  Eigen::Vector3d p;
  Eigen::Matrix3d R;
  // From above and a little to the side: the UR5 start configuration has its wrist above the tool, so pick
  // a direction whose line of sight is clear of the arm.
  const Eigen::Vector3d from = Eigen::Vector3d(0.4, -0.8, 0.45).normalized();
  f.camera(from, &p, &R);
  {
    const VisibilityChecker checker(f.kin, f.scene);
    const VisibilityReport r = checker.checkFrom(f.kin, p, R, false);
    ASSERT_TRUE(r.visible) << checker.describeBlocker(f.kin, r);
    EXPECT_EQ(r.num_points, 6);
    EXPECT_EQ(r.clear_rays, 6);
    EXPECT_DOUBLE_EQ(r.clear_fraction, 1.0);
    EXPECT_NEAR(r.target_pixel.x(), 640.0, 1e-6);  // looking straight at it: the image centre
    EXPECT_NEAR(r.target_pixel.y(), 360.0, 1e-6);
  }
  f.scene.objects.push_back(
      makeBox("blocker", 0.5 * (p + f.kin.p_W_visual_target), Eigen::Vector3d(0.1, 0.1, 0.1)));
  const VisibilityChecker checker(f.kin, f.scene);
  const VisibilityReport r = checker.checkFrom(f.kin, p, R, false);
  EXPECT_FALSE(r.visible);
  EXPECT_TRUE(r.target_in_view);
  EXPECT_EQ(r.points_in_view, 6);
  EXPECT_LT(r.clear_rays, 6);
  EXPECT_EQ(r.blocking_object, 0);
  EXPECT_EQ(checker.describeBlocker(f.kin, r), "scene object 'blocker'");
}

TEST(Visibility, TargetBehindTheCameraOrBesideTheImageIsOutOfView) {
  Fixture f;
  const VisibilityChecker checker(f.kin, f.scene);
  const Eigen::Vector3d from = Eigen::Vector3d(0.4, -0.8, 0.45).normalized();
  Eigen::Vector3d p;
  Eigen::Matrix3d R;
  f.camera(from, &p, &R);
  const Eigen::Matrix3d away = uprightLookRotation(from);  // looking away from the tool
  VisibilityReport r = checker.checkFrom(f.kin, p, away, false);
  EXPECT_FALSE(r.visible);
  EXPECT_FALSE(r.target_in_view);
  EXPECT_EQ(r.points_in_view, 0);
  EXPECT_EQ(checker.describeBlocker(f.kin, r), "out of view");
  // Turned by 45 degrees about image-up: beyond the 41-degree half-width of a 1280x720, 90-degree-diagonal
  // image, so the target is out of view although it is in front of the camera.
  const Eigen::Matrix3d turned = R * Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitY()).toRotationMatrix();
  r = checker.checkFrom(f.kin, p, turned, false);
  EXPECT_FALSE(r.target_in_view);
  // Turned by 35 degrees it is in view, near the image edge.
  const Eigen::Matrix3d in =
      R * Eigen::AngleAxisd(35.0 * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
  r = checker.checkFrom(f.kin, p, in, false);
  EXPECT_TRUE(r.target_in_view);
  EXPECT_GT(std::abs(r.target_pixel.x() - 640.0), 400.0);
}

TEST(Visibility, IntrinsicsFromTheDiagonalFieldOfView) {
  CameraIntrinsics c;  // 1280 x 720, 90 degrees diagonal
  EXPECT_NEAR(c.focalLengthPx(), 0.5 * std::hypot(1280.0, 720.0), 1e-9);
  EXPECT_NEAR(std::atan(c.tanHalfFovX()) * 2 * 180 / M_PI, 82.1, 0.1);
  EXPECT_NEAR(std::atan(c.tanHalfFovY()) * 2 * 180 / M_PI, 52.2, 0.1);
}

TEST(Visibility, TheManipulatorsOwnLinksBlockButItsEndEffectorDoesNot) {
  Fixture f;
  const VisibilityChecker checker(f.kin, f.scene);
  // Look at the tool from beyond the forearm: the ray passes through the forearm capsule.
  const WorldCapsule* forearm = nullptr;
  for (const WorldCapsule& w : f.kin.capsules) {
    if (w.arm == kManipulator && f.pair.manipulator.model.capsules()[w.model_index].link == "forearm_link")
      forearm = &w;
  }
  ASSERT_NE(forearm, nullptr);
  const Eigen::Vector3d mid = 0.5 * (forearm->a_W + forearm->b_W);
  const Eigen::Vector3d from = (mid - f.kin.p_W_visual_target).normalized();
  const Eigen::Vector3d p = f.kin.p_W_visual_target + ((mid - f.kin.p_W_visual_target).norm() + 0.3) * from;
  const VisibilityReport r = checker.checkFrom(f.kin, p, uprightLookRotation(-from), false);
  EXPECT_FALSE(r.visible);
  ASSERT_GE(r.blocking_capsule, 0);
  EXPECT_EQ(f.pair.manipulator.model.capsules()[f.kin.capsules[r.blocking_capsule].model_index].link,
            "forearm_link");
  // The rays end inside the gripper capsule (the sample points are on the tool), which never blocks: seen
  // from the side, every ray is clear.
  const Eigen::Vector3d side = f.kin.R_W_tip * Eigen::Vector3d(1, 0, 0);
  const Eigen::Vector3d q = f.kin.p_W_visual_target + 0.5 * side;
  const VisibilityReport s = checker.checkFrom(f.kin, q, uprightLookRotation(-side), false);
  EXPECT_EQ(s.blocking_capsule < 0 || f.kin.capsules[s.blocking_capsule].body != f.kin.tipBody(), true);
}

TEST(Visibility, CameraInsideItsOwnHousingIsAConfigError) {
  RobotPair pair = RobotPair::loadFile(paramsPath("pairs/ur5_sawyer.yaml"));
  pair.camera_position_link = Eigen::Vector3d(0.0, 0.0, 0.02);  // inside the webcam housing capsule
  const DualArmKinematics kin(pair);
  const Scene scene;
  try {
    VisibilityChecker checker(kin, scene);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(
        std::string(e.what()).find("camera.position lies inside a collision capsule of link 'right_hand'"),
        std::string::npos)
        << e.what();
  }
}

TEST(ViewpointSampler, FindsAVisibleReachableViewAndAvoidsGivenUpOnes) {
  const RobotPair pair = RobotPair::loadFile(paramsPath("pairs/ur5_sawyer.yaml"));
  const Scene scene = Scene::loadFile(paramsPath("scenes/box.yaml"));
  DualArmKinematics kin(pair);
  Eigen::VectorXd theta = pair.startConfiguration();
  theta.head(pair.manipulatorDof()) = scene.manipulatorConfiguration(pair);
  kin.update(theta);
  const VisibilityChecker checker(kin, scene);
  const ViewpointSampler sampler(kin, checker, scene, ViewpointSamplerParams());
  EXPECT_GT(sampler.cameraArmReach(), 1.0);  // Sawyer: about 1.26 m from its shoulder to the tool plate
  const ViewpointCandidate c = sampler.best(kin);
  ASSERT_TRUE(c.found);
  const Eigen::Vector3d u = (c.position_W - kin.p_W_visual_target).normalized();
  EXPECT_GT(u.z(), 0.5);  // the box demands a view from above
  EXPECT_TRUE(checker.checkFrom(kin, c.position_W, uprightLookRotation(-u), false).visible);
  // Avoiding it gives another candidate, at least the avoid radius away.
  const ViewpointCandidate d = sampler.best(kin, &c.position_W, 1);
  ASSERT_TRUE(d.found);
  EXPECT_GE((d.position_W - c.position_W).norm(), ViewpointSamplerParams().avoid_radius_m);
}

}  // namespace
}  // namespace vpsc
