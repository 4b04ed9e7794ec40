// vpsc-kin: inspect a robot model the way vpsc sees it.
//   vpsc-kin fk <urdf> <base_link> <tip_link> q1 q2 ...   tip pose in the base frame
//   vpsc-kin info <urdf> [<base_link> <tip_link>]         chain, limits, collision capsules
//   vpsc-kin pair <pair.yaml> [<scene.yaml>]              collision pairs checked/dropped, start clearances
//   vpsc-kin links <pair.yaml> <arm> q1 q2 ... [--stdin]   every link's world pose (JSON lines)
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "vpsc/cli.hpp"
#include "vpsc/collision.hpp"
#include "vpsc/dual_arm.hpp"
#include "vpsc/errors.hpp"
#include "vpsc/robot_model.hpp"
#include "vpsc/robot_pair.hpp"
#include "vpsc/scene.hpp"

namespace {

struct FkArgs {
  std::string urdf, base_link, tip_link;
  std::vector<std::string> joint_values;  ///< as typed: checked by parseJointValue against the chain
};
struct InfoArgs {
  std::string urdf, base_link, tip_link;
};
struct PairArgs {
  std::string pair_file, scene_file;
};
struct LinksArgs {
  std::string pair_file, arm;
  std::vector<std::string> joint_values;  ///< as typed: checked by parseJointValue against the arm
  bool from_stdin = false;
};

vpsc::cli::Program commandLine(FkArgs& fk, InfoArgs& info, PairArgs& pair, LinksArgs& links) {
  namespace cli = vpsc::cli;
  return {
      "vpsc-kin",
      "Inspects a robot model the way vpsc sees it.",
      {{"vpsc-kin",
        "fk",
        "Prints the pose of TIP_LINK in the BASE_LINK frame: position x y z (m) and quaternion x y z w.",
        {cli::path("", "URDF", &fk.urdf, "the robot's URDF file"),
         cli::text("", "BASE_LINK", &fk.base_link, "the chain's first link"),
         cli::text("", "TIP_LINK", &fk.tip_link, "the chain's last link"),
         cli::arguments("Q", &fk.joint_values, "the movable joints' values along the chain (rad or m)")
             .optional()}},
       {"vpsc-kin",
        "info",
        "Prints the chain between the two links (default: the URDF's root to its deepest leaf): joints,\n"
        "limits, velocity limits, links and collision capsules.",
        {cli::path("", "URDF", &info.urdf, "the robot's URDF file"),
         cli::text("", "BASE_LINK", &info.base_link, "the chain's first link (give both links or neither)")
             .optional(),
         cli::text("", "TIP_LINK", &info.tip_link, "the chain's last link").optional()}},
       {"vpsc-kin",
        "pair",
        "Prints the collision pairs a robot-pair file's model checks and drops, and the start\n"
        "configuration's clearances; exit 1 when it starts in collision.",
        {cli::path("", "PAIR", &pair.pair_file, "the robot-pair file (params/pairs/*.yaml)"),
         cli::path("", "SCENE", &pair.scene_file, "a scene file (params/scenes/*.yaml)").optional()}},
       {"vpsc-kin",
        "links",
        "Prints the world pose of every link of one arm of a robot pair at the joint values Q (the pair's\n"
        "base pose and the project's forward kinematics), one JSON object per line: \"frame\" \"ARM/LINK\",\n"
        "\"position_m\" [x, y, z], \"orientation_xyzw\" (w >= 0), 17 significant digits; for the camera arm\n"
        "also the camera's optical frame, \"camera_optical\" (x image right, y image down, z forward).\n"
        "Joint limits are not checked (a measured state may sit on a limit). With --stdin, one\n"
        "configuration per input line (the values separated by spaces), each object then with its\n"
        "\"configuration\" index.",
        {cli::path("", "PAIR", &links.pair_file, "the robot-pair file (params/pairs/*.yaml)"),
         cli::choice("", "ARM", &links.arm, {"manipulator", "camera_arm"}, "the arm"),
         cli::arguments("Q", &links.joint_values, "the arm's joint values in URDF order (rad or m)")
             .optional(),
         cli::flag("--stdin", &links.from_stdin,
                   "read the configurations from standard input, one per line, instead of Q")}}},
      ""};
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

int fk(const FkArgs& args) {
  const vpsc::RobotModel model = vpsc::RobotModel::fromUrdfFile(args.urdf, args.base_link, args.tip_link);
  const int n = static_cast<int>(args.joint_values.size());
  if (n != model.numJoints()) {
    std::string names;
    for (const auto& j : model.joints()) names += " " + j.name;
    throw vpsc::ConfigError("the chain " + args.base_link + " -> " + args.tip_link + " has " +
                            std::to_string(model.numJoints()) + " movable joints (" +
                            names.substr(names.empty() ? 0 : 1) + "), got " + std::to_string(n) +
                            " joint values");
  }
  Eigen::VectorXd q(n);
  for (int i = 0; i < n; ++i) q[i] = parseJointValue(args.joint_values[size_t(i)], i);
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

int info(const InfoArgs& args) {
  if (args.base_link.empty() != args.tip_link.empty()) {
    throw vpsc::cli::UsageError("info: give both BASE_LINK and TIP_LINK, or neither");
  }
  const vpsc::RobotModel model =
      args.base_link.empty() ? vpsc::RobotModel::fromUrdfFileLongestChain(args.urdf)
                             : vpsc::RobotModel::fromUrdfFile(args.urdf, args.base_link, args.tip_link);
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

int pair(const PairArgs& args) {
  const vpsc::RobotPair p = vpsc::RobotPair::loadFile(args.pair_file);
  const vpsc::Scene scene = args.scene_file.empty() ? vpsc::Scene{} : vpsc::Scene::loadFile(args.scene_file);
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

// A double with 17 significant digits: enough to read back the same value.
std::string exact(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string poseJson(const std::string& prefix, const std::string& frame, const Eigen::Isometry3d& X) {
  Eigen::Quaterniond q(X.linear());
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const Eigen::Vector3d& p = X.translation();
  return "{" + prefix + "\"frame\":\"" + frame + "\",\"position_m\":[" + exact(p.x()) + "," + exact(p.y()) +
         "," + exact(p.z()) + "],\"orientation_xyzw\":[" + exact(q.x()) + "," + exact(q.y()) + "," +
         exact(q.z()) + "," + exact(q.w()) + "]}";
}

// The joint values of one configuration: as many as the arm has joints, each a finite number.
Eigen::VectorXd armConfiguration(const vpsc::RobotModel& model, const std::string& arm,
                                 const std::vector<std::string>& values, const std::string& where) {
  const int n = static_cast<int>(values.size());
  if (n != model.numJoints()) {
    std::string names;
    for (const auto& j : model.joints()) names += " " + j.name;
    throw vpsc::ConfigError(where + "the " + arm + " (" + model.name() + ") has " +
                            std::to_string(model.numJoints()) + " movable joints (" +
                            names.substr(names.empty() ? 0 : 1) + "), got " + std::to_string(n) +
                            " joint values");
  }
  Eigen::VectorXd q(n);
  for (int i = 0; i < n; ++i) {
    try {
      q[i] = parseJointValue(values[size_t(i)], i);
    } catch (const vpsc::ConfigError& e) {
      throw vpsc::ConfigError(where + e.what());
    }
  }
  return q;
}

int links(const LinksArgs& args) {
  if (args.from_stdin != args.joint_values.empty()) {
    throw vpsc::cli::UsageError("links: give the joint values Q or --stdin, not both and not neither");
  }
  const vpsc::RobotPair pair = vpsc::RobotPair::loadFile(args.pair_file);
  const int arm = args.arm == "manipulator" ? vpsc::kManipulator : vpsc::kCameraArm;
  vpsc::DualArmKinematics kin(pair);
  const vpsc::RobotModel& model = kin.model(arm);
  // The other arm stays at its start: no pose printed here depends on it.
  Eigen::VectorXd theta = pair.startConfiguration();
  auto print = [&](const Eigen::VectorXd& q, const std::string& prefix) {
    theta.segment(kin.offset(arm), q.size()) = q;
    kin.update(theta);
    std::string out;
    for (const auto& link : model.links()) {
      out += poseJson(prefix, args.arm + "/" + link.name, vpsc::linkPose(kin.data(arm), link)) + "\n";
    }
    if (arm == vpsc::kCameraArm) {
      Eigen::Isometry3d X_W_optical = Eigen::Isometry3d::Identity();
      X_W_optical.linear() = kin.R_W_camera;
      X_W_optical.translation() = kin.p_W_camera;
      out += poseJson(prefix, "camera_optical", X_W_optical) + "\n";
    }
    std::fwrite(out.data(), 1, out.size(), stdout);
  };
  if (!args.from_stdin) {
    print(armConfiguration(model, args.arm, args.joint_values, ""), "");
    return 0;
  }
  std::string line;
  for (long index = 0, line_number = 1; std::getline(std::cin, line); ++line_number) {
    std::istringstream words(line);
    std::vector<std::string> values;
    for (std::string w; words >> w;) values.push_back(w);
    if (values.empty()) continue;  // a blank line is no configuration
    print(armConfiguration(model, args.arm, values,
                           "standard input line " + std::to_string(line_number) + ": "),
          "\"configuration\":" + std::to_string(index++) + ",");
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  FkArgs fk_args;
  InfoArgs info_args;
  PairArgs pair_args;
  LinksArgs links_args;
  const vpsc::cli::Program program = commandLine(fk_args, info_args, pair_args, links_args);
  try {
    const vpsc::cli::Command* command = vpsc::cli::parse(program, argc, argv);
    if (!command) return 0;
    if (command->subcommand == "fk") return fk(fk_args);
    if (command->subcommand == "info") return info(info_args);
    if (command->subcommand == "links") return links(links_args);
    return pair(pair_args);
  } catch (const vpsc::cli::UsageError& e) {
    std::cerr << "vpsc-kin: " << e.what() << "\n" << vpsc::cli::help(program);
    return 2;
  } catch (const vpsc::ConfigError& e) {
    std::cerr << "vpsc-kin: " << e.what() << "\n";
    return 1;
  }
}
