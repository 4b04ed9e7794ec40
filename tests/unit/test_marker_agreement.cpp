// Do the two visibility backends agree? Over seeded random camera poses around the end effector in each of
// the paper's three task scenes, the marker backend (ArUco detection on the rendered frame, with the arms'
// self-occlusion from the robot model, as vpsc-visibility runs it) and the ray casting (VisibilityChecker
// with the scene) must give the same visible / not visible in at least 95% of the poses. Every disagreement
// is put down to a cause, printed, so a drop in agreement says what changed.
#include <gtest/gtest.h>

#include <map>
#include <random>

#include "marker_visibility.hpp"
#include "renderer.hpp"
#include "vpsc/visibility.hpp"

using namespace vpsc;
using namespace vpsc::camera;

namespace {

const std::string kParams = VPSC_PARAMS_DIR;
constexpr int kPosesPerScene = 250;
constexpr double kMinSidePx = 10.0;  // params/nodes/visibility.yaml

double pointSegmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double t = ab.squaredNorm() > 0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

/// Why the marker backend saw it when the rays did not, or the other way round.
std::string disagreementCause(const DualArmKinematics& kin, const VisibilityChecker& checker,
                              const CameraIntrinsics& in, const Eigen::Vector3d& p_W_camera,
                              const Eigen::Matrix3d& R_W_camera, const VisibilityReport& ray) {
  if (!ray.visible) {
    if (ray.points_in_view < ray.num_points) return "marker seen, tool partly out of the image";
    return "partial occlusion: marker seen, part of the tool hidden";
  }
  // The rays see the whole tool; how did the best marker look from here?
  const RobotPair& pair = kin.pair();
  Eigen::Isometry3d X_W_tip = Eigen::Isometry3d::Identity();
  X_W_tip.linear() = kin.R_W_tip;
  X_W_tip.translation() = kin.p_W_tip;
  const double f = in.focalLengthPx(), h = 0.5 * pair.markers.side_m;
  double best_cos = -1.0, best_side = 0.0;
  bool best_blocked = false;
  for (const MarkerPlacement& placement : pair.markers.placements) {
    const Eigen::Isometry3d X = X_W_tip * placement.X_tip_marker;
    const double c = X.linear().col(2).dot((p_W_camera - X.translation()).normalized());
    if (c <= best_cos) continue;
    best_cos = c;
    Eigen::Vector2d px[4];
    bool blocked = false;
    int object = -1, capsule = -1;
    const Eigen::Vector3d corners[4] = {{-h, h, 0}, {h, h, 0}, {h, -h, 0}, {-h, -h, 0}};
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d p_W = X * corners[i];
      const Eigen::Vector3d p_C = R_W_camera.transpose() * (p_W - p_W_camera);
      px[i] = f * p_C.head<2>() / p_C.z();
      blocked = blocked || checker.segmentBlocked(kin, p_W_camera, p_W, false, &object, &capsule);
    }
    best_side = 0.0;
    for (int i = 0; i < 4; ++i) best_side += 0.25 * (px[(i + 1) % 4] - px[i]).norm();
    best_blocked = blocked;
  }
  if (best_cos < std::cos(60.0 * M_PI / 180.0)) return "grazing angle: no marker within 60 deg of facing";
  if (best_blocked) return "partial occlusion: part of the marker hidden";
  if (best_side < 2.0 * kMinSidePx) return "marker too small: under 2 x min_side_px";
  return "not detected, marker facing, unblocked and large";
}

struct Tally {
  int poses = 0, agree = 0, both_visible = 0, both_hidden = 0;
  std::map<std::string, int> causes;
};

Tally runScene(const std::string& pair_name, const std::string& scene_name, unsigned seed) {
  const RobotPair pair = RobotPair::loadFile(kParams + "/pairs/" + pair_name + ".yaml");
  const Scene scene = Scene::loadFile(kParams + "/scenes/" + scene_name + ".yaml");
  DualArmKinematics kin(pair);
  Eigen::VectorXd q = pair.startConfiguration();
  q.head(pair.manipulatorDof()) = scene.manipulatorConfiguration(pair);
  kin.update(q);
  const VisibilityChecker checker(kin, scene);
  const Scene no_scene;
  const VisibilityChecker arms_only(kin, no_scene);
  SceneRenderer renderer(pair, scene, {640, 360, 4});
  const MarkerVisibility detector(markerParamsOf(pair, kMinSidePx), renderer.intrinsics());
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const Eigen::Vector3d target = kin.p_W_visual_target;
  Tally t;
  cv::Mat image;
  while (t.poses < kPosesPerScene) {
    // A camera 0.3-1.0 m from the tool, looking at it within 20 degrees (some poses have it at the edge of
    // the image or outside), upright, not inside or within 5 cm of an object or the manipulator.
    const Eigen::Vector3d dir = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
    const double distance = 0.3 + 0.7 * uniform(rng);
    const Eigen::Vector3d p = target + distance * dir;
    Eigen::Vector3d off = Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    off = (off - off.dot(dir) * dir).normalized() * std::tan(20.0 * M_PI / 180.0 * uniform(rng)) * distance;
    bool free = true;
    for (const Shape& s : scene.objects) free = free && signedDistancePointShape(s, p).signed_distance > 0.05;
    for (const WorldCapsule& c : kin.capsules) {
      if (c.arm == kManipulator) free = free && pointSegmentDistance(p, c.a_W, c.b_W) > c.radius + 0.05;
    }
    if (!free) continue;
    ++t.poses;
    const Eigen::Matrix3d R = uprightLookRotation((target + off - p).normalized());
    const VisibilityReport ray = checker.checkFrom(kin, p, R, false);
    renderer.render(kin, p, R, false, image);
    const VisibilityReport arms = arms_only.checkFrom(kin, p, R, false);
    const MarkerObservation marker =
        withArmOcclusion(detector.observe(image), arms, arms_only.describeBlocker(kin, arms));
    if (ray.visible == marker.visible) {
      ++t.agree;
      ++(ray.visible ? t.both_visible : t.both_hidden);
    } else {
      ++t.causes[disagreementCause(kin, checker, renderer.intrinsics(), p, R, ray)];
    }
  }
  return t;
}

}  // namespace

class MarkerAgreement : public ::testing::TestWithParam<std::tuple<std::string, std::string>> {};

TEST_P(MarkerAgreement, MarkerAndRayCastingAgreeOnAtLeast95PercentOfRandomPoses) {
  const auto& [pair, scene] = GetParam();
  const Tally t = runScene(pair, scene, 20261215u + static_cast<unsigned>(scene.size() + 7 * pair.size()));
  const double agreement = double(t.agree) / t.poses;
  std::printf("%s / %s: %d poses, agreement %.1f%% (both visible %d, both not %d), disagreements %d:\n",
              pair.c_str(), scene.c_str(), t.poses, 100.0 * agreement, t.both_visible, t.both_hidden,
              t.poses - t.agree);
  for (const auto& [cause, n] : t.causes) std::printf("  %3d  %s\n", n, cause.c_str());
  EXPECT_GE(agreement, 0.95) << pair << " / " << scene;
  // Not a trivial agreement: both verdicts occur.
  EXPECT_GE(t.both_visible, 5) << pair << " / " << scene;
  EXPECT_GE(t.both_hidden, 5) << pair << " / " << scene;
}

INSTANTIATE_TEST_SUITE_P(PairsAndScenes, MarkerAgreement,
                         ::testing::Combine(::testing::Values("ur5_sawyer", "jaco7_pair"),
                                            ::testing::Values("box", "refrigerator", "light_bulb")));
