// vpsc-kin: inspect a robot model the way vpsc sees it.
//   vpsc-kin fk <urdf> <base_link> <tip_link> q1 q2 ...   tip pose in the base frame
//   vpsc-kin info <urdf> [<base_link> <tip_link>]         chain, limits, collision capsules
//   vpsc-kin pair <pair.yaml> [<scene.yaml>]              collision pairs checked/dropped, start clearances
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "vpsc/collision.hpp"
#include "vpsc/errors.hpp"
#include "vpsc/robot_model.hpp"
#include "vpsc/robot_pair.hpp"
#include "vpsc/scene.hpp"

namespace {

constexpr const char* kUsage =
    "usage:\n"
    "  vpsc-kin fk <urdf> <base_link> <tip_link> q1 q2 ...\n"
    "      prints the pose of tip_link in the base_link frame: position x y z (m) and quaternion x y z w\n"
    "  vpsc-kin info <urdf> [<base_link> <tip_link>]\n"
    "      prints the chain between the two links (default: the URDF's root to its deepest leaf): joints,\n"
    "      limits, velocity limits, links and collision capsules\n";

int usage(const std::string& error) {
  if (!error.empty()) std::cerr << "vpsc-kin: " << error << "\n";
  std::cerr << kUsage;
  return 2;
}

double parseJointValue(const std::string& text, int index) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || !std::isfinite(v)) {
    throw vpsc::ConfigError("joint value " + std::to_string(index + 1) + " '" + text +
                            "' is not a finite number (rad)");
  }
  return v;
}

int fk(const std::vector<std::string>& args) {
  const vpsc::RobotModel model = vpsc::RobotModel::fromUrdfFile(args[0], args[1], args[2]);
  const int n = static_cast<int>(args.size()) - 3;
  if (n != model.numJoints()) {
    std::string names;
    for (const auto& j : model.joints()) names += " " + j.name;
    throw vpsc::ConfigError("the chain " + args[1] + " -> " + args[2] + " has " +
                            std::to_string(model.numJoints()) + " movable joints (" +
                            names.substr(names.empty() ? 0 : 1) + "), got " + std::to_string(n) +
                            " joint values");
  }
  Eigen::VectorXd q(n);
  for (int i = 0; i < n; ++i) q[i] = parseJointValue(args[3 + i], i);
  model.checkConfiguration(q, "joint values");
  vpsc::KinematicsData data(model);
  vpsc::forwardKinematics(model, Eigen::Isometry3d::Identity(), q, data);
  const Eigen::Isometry3d X = vpsc::linkPose(data, model.tip());
  Eigen::Quaterniond quat(X.linear());
  if (quat.w() < 0) quat.coeffs() = -quat.coeffs();
  std::printf("position_m %.6f %.6f %.6f\nquaternion_xyzw %.6f %.6f %.6f %.6f\n", X.translation().x(),
              X.translation().y(), X.translation().z(), quat.x(), quat.y(), quat.z(), quat.w());
  return 0;
}

int info(const std::vector<std::string>& args) {
  const vpsc::RobotModel model = args.size() == 1 ? vpsc::RobotModel::fromUrdfFileLongestChain(args[0])
                                                  : vpsc::RobotModel::fromUrdfFile(args[0], args[1], args[2]);
  std::printf("robot %s (%s): chain %s -> %s, %d movable joints, %zu capsules\n", model.name().c_str(),
              model.sourcePath().c_str(), model.baseLink().c_str(), model.tipLink().c_str(),
              model.numJoints(), model.capsules().size());
  std::printf("\n%-3s %-28s %-11s %12s %12s %14s\n", "#", "joint", "type", "lower_rad", "upper_rad",
              "max_vel_rad_s");
  for (int i = 0; i < model.numJoints(); ++i) {
    const auto& j = model.joints()[i];
    std::printf("%-3d %-28s %-11s %12.4f %12.4f %14.4f\n", i, j.name.c_str(), vpsc::jointTypeName(j.type),
                j.lower, j.upper, j.max_velocity);
  }
  std::printf("\n%-28s %-5s\n", "link", "body");
  for (const auto& l : model.links()) std::printf("%-28s %-5d\n", l.name.c_str(), l.body);
  std::printf("\ncapsules (endpoints in the body frame of the link's body, m)\n");
  for (const auto& c : model.capsules()) {
    std::printf("%-28s body %d  a (%.4f, %.4f, %.4f)  b (%.4f, %.4f, %.4f)  radius %.4f\n", c.link.c_str(),
                c.body, c.capsule.a.x(), c.capsule.a.y(), c.capsule.a.z(), c.capsule.b.x(), c.capsule.b.y(),
                c.capsule.b.z(), c.capsule.radius);
  }
  return 0;
}

int pair(const std::vector<std::string>& args) {
  const vpsc::RobotPair p = vpsc::RobotPair::loadFile(args[0]);
  const vpsc::Scene scene = args.size() > 1 ? vpsc::Scene::loadFile(args[1]) : vpsc::Scene{};
  vpsc::DualArmKinematics kin(p);
  const vpsc::CollisionModel collision(kin, scene);
  std::printf(
      "pair %s (%s): manipulator %s (%d joints), camera arm %s (%d joints), scene '%s' (%zu objects)\n",
      p.name.c_str(), p.file.c_str(), p.manipulator.model.name().c_str(), p.manipulatorDof(),
      p.camera_arm.model.name().c_str(), p.cameraDof(), scene.name.c_str(), scene.objects.size());
  std::printf("checked: %d arm-arm/self pairs, %d arm-scene pairs\n", collision.numArmPairs(),
              collision.numScenePairs());
  std::printf("dropped (%zu):\n", collision.droppedPairs().size());
  for (const auto& d : collision.droppedPairs()) std::printf("  %s\n", d.c_str());
  kin.update(p.startConfiguration());
  const vpsc::DistanceReport r = collision.distances(kin);
  std::printf("start configuration: %s%s\n", collision.describe(kin, r).c_str(),
              r.inCollision() ? "  ** IN COLLISION **" : "");
  return r.inCollision() ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "-h")
    return usage(args.empty() ? "missing command" : "");
  const std::string command = args[0];
  args.erase(args.begin());
  try {
    if (command == "fk") {
      if (args.size() < 3) return usage("fk needs <urdf> <base_link> <tip_link> and the joint values");
      return fk(args);
    }
    if (command == "info") {
      if (args.size() != 1 && args.size() != 3) return usage("info needs <urdf> [<base_link> <tip_link>]");
      return info(args);
    }
    if (command == "pair") {
      if (args.size() != 1 && args.size() != 2) return usage("pair needs <pair.yaml> [<scene.yaml>]");
      return pair(args);
    }
    return usage("unknown command '" + command + "' (valid: fk, info, pair)");
  } catch (const vpsc::ConfigError& e) {
    std::cerr << "vpsc-kin: " << e.what() << "\n";
    return 1;
  }
}
