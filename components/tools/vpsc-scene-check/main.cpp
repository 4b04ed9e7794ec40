// vpsc-scene-check: shows what each task scene demands of the camera, and finds manipulator task
// configurations for new scenes.
//
//   vpsc-scene-check [check] [--scenes a,b] [--pairs p,q] [--samples N] [--radii r1,r2]
//     For each scene and robot pair: places the manipulator at the scene's task configuration, checks it is
//     collision-free, samples free camera viewpoints on spheres around the visual target (each looking at it,
//     upright) and prints the fraction that see the end effector (all visibility rays clear) and the mean
//     direction of those that do, beside the scene's expected_view_direction.
//   vpsc-scene-check solve --pair P --scene S --goal x,y,z,roll,pitch,yaw [--goal ...]
//     Drives the manipulator from the pair's start configuration through the goals (tool-link pose, world
//     frame, m and rad) with the solver (scene collisions on, camera terms off) and prints the configuration.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "vpsc/cli.hpp"
#include "vpsc/errors.hpp"
#include "vpsc/solver.hpp"
#include "vpsc/visibility.hpp"

namespace {

using namespace vpsc;

std::string paramsPath(const std::string& rel) {
  return std::string(VPSC_PARAMS_DIR) + "/" + rel;
}

struct CheckArgs {
  std::vector<std::string> scenes = {"refrigerator", "light_bulb", "box"};
  std::vector<std::string> pairs = {"ur5_sawyer", "jaco7_pair"};
  long samples = 4000;
  std::vector<double> radii = {0.4, 0.6, 0.8, 1.0};
  double max_fraction = -1.0;  ///< < 0: not checked
};
struct SolveArgs {
  std::string pair_file, scene_file, params_file = paramsPath("solver.yaml");
  std::vector<std::vector<double>> goals;  ///< x, y, z (m), roll, pitch, yaw (rad) each
  std::vector<double> start;               ///< manipulator start configuration (rad); empty: the pair's
};

cli::Program commandLine(CheckArgs& c, SolveArgs& s) {
  std::vector<double> goal;  // the option's declaration; each value goes to s.goals
  return {
      "vpsc-scene-check",
      "What each task scene demands of the camera, and manipulator task configurations for new scenes.",
      {{"vpsc-scene-check",
        "check",
        "For each scene and robot pair: places the manipulator at the scene's task configuration, checks it\n"
        "is collision-free, samples free camera viewpoints on spheres around the visual target and prints\n"
        "the fraction that see the end effector and the mean direction of those that do, beside the\n"
        "scene's expected_view_direction. Exit 3 when a check fails.",
        {cli::list("--scenes", "S1,S2", &c.scenes, "scenes (params/scenes/NAME.yaml)"),
         cli::list("--pairs", "P1,P2", &c.pairs, "robot pairs (params/pairs/NAME.yaml)"),
         cli::integer("--samples", "N", &c.samples, 10, 1000000, "viewpoints per radius"),
         cli::numbers("--radii", "R1,R2", &c.radii, 0.05, 5.0, "m", "sphere radii around the visual target"),
         cli::number("--max-fraction", "F", &c.max_fraction, 0.0, 1.0, "",
                     "exit 3 if a scene is visible from more than F of the viewpoints or its mean direction "
                     "is more than 35 deg from the expected one")
             .defaultText("not checked")}},
       {"vpsc-scene-check",
        "solve",
        "Drives the manipulator from its start configuration through the goals (tool-link poses, world\n"
        "frame) with the solver (scene collisions on, camera terms off) and prints the configuration.",
        {cli::path("--pair", "FILE", &s.pair_file, "the robot-pair file").required(),
         cli::path("--scene", "FILE", &s.scene_file, "the scene file").required(),
         cli::path("--params", "FILE", &s.params_file, "the solver params").defaultText("params/solver.yaml"),
         cli::numbers("--start", "Q1,Q2,...", &s.start, -20.0, 20.0, "rad",
                      "the manipulator's start configuration")
             .defaultText("the pair's"),
         cli::numbers("--goal", "X,Y,Z,ROLL,PITCH,YAW", &goal, -10.0, 10.0, "m and rad",
                      "a tool-link pose to reach, in turn", 6)
             .required()
             .repeatable()
             .storeWith([&s](const cli::Value& v) { s.goals.push_back(v.numbers); })}}},
      "check"};
}

/// Smallest clearance over the checked pairs that do not involve the camera arm (whose start configuration
/// is irrelevant to the task), with the pair's description.
double manipulatorClearance(const DualArmKinematics& kin, const CollisionModel& collision,
                            std::string* what) {
  const CollisionMargins far{10.0, 10.0, 10.0};
  double best = 1e9;
  collision.forEachClosePair(kin, far, [&](const Contact& c) {
    if (kin.capsules[c.capsule].arm != kManipulator) return;
    if (c.other_capsule >= 0 && kin.capsules[c.other_capsule].arm != kManipulator) return;
    if (c.clearance_m < best) {
      best = c.clearance_m;
      *what = collision.capsuleName(kin, c.capsule) + " <-> " +
              (c.other_capsule >= 0 ? collision.capsuleName(kin, c.other_capsule)
                                    : collision.scene().objects[c.object].name);
    }
  });
  return best;
}

int runCheck(const CheckArgs& args) {
  const std::vector<std::string>&scenes = args.scenes, &pairs = args.pairs;
  const long samples = args.samples;
  const std::vector<double>& radii = args.radii;
  const double max_fraction = args.max_fraction;
  bool ok = true;
  long queries = 0;
  double query_seconds = 0.0;
  std::printf("%-13s %-11s %8s %9s %-22s %-22s %9s  %s\n", "scene", "pair", "samples", "visible",
              "mean view direction", "expected", "angle", "most common blocker");
  for (const std::string& scene_name : scenes) {
    const Scene scene = Scene::loadFile(paramsPath("scenes/" + scene_name + ".yaml"));
    for (const std::string& pair_name : pairs) {
      const RobotPair pair = RobotPair::loadFile(paramsPath("pairs/" + pair_name + ".yaml"));
      DualArmKinematics kin(pair);
      Eigen::VectorXd theta = pair.startConfiguration();
      theta.head(pair.manipulatorDof()) = scene.manipulatorConfiguration(pair);
      kin.update(theta);
      const CollisionModel collision(kin, scene);
      std::string closest;
      const double clearance = manipulatorClearance(kin, collision, &closest);
      if (clearance < 0.0) {
        std::printf("%-13s %-11s check failed: the task configuration is in collision: %s %.4f m\n",
                    scene_name.c_str(), pair_name.c_str(), closest.c_str(), clearance);
        ok = false;
        continue;
      }
      const VisibilityChecker checker(kin, scene);
      const Eigen::Vector3d target = kin.p_W_visual_target;
      long total = 0, visible = 0;
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      std::map<std::string, long> blockers;
      const double golden = M_PI * (3.0 - std::sqrt(5.0));
      for (double r : radii) {
        for (long i = 0; i < samples; ++i) {  // Fibonacci sphere: near-uniform directions
          const double z = 1.0 - 2.0 * (double(i) + 0.5) / double(samples);
          const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
          const Eigen::Vector3d u(rho * std::cos(golden * double(i)), rho * std::sin(golden * double(i)), z);
          const Eigen::Vector3d camera = target + r * u;
          ++total;
          bool inside = false;
          for (const Shape& s : scene.objects)
            inside = inside || signedDistancePointShape(s, camera).signed_distance < 0.0;
          if (inside) {
            ++blockers["(camera inside an object)"];
            continue;
          }
          const auto q0 = std::chrono::steady_clock::now();
          const VisibilityReport rep = checker.checkFrom(kin, camera, uprightLookRotation(-u), false);
          query_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - q0).count();
          ++queries;
          if (rep.visible) {
            ++visible;
            mean += u;
          } else {
            ++blockers[checker.describeBlocker(kin, rep)];
          }
        }
      }
      const double fraction = double(visible) / double(total);
      std::string worst = "-";
      long worst_n = 0;
      for (const auto& kv : blockers) {
        if (kv.second > worst_n) worst = kv.first, worst_n = kv.second;
      }
      char mean_s[64] = "-", expected_s[64] = "-", angle_s[32] = "-";
      double angle = 0.0;
      if (visible > 0) {
        mean.normalize();
        std::snprintf(mean_s, sizeof mean_s, "[%+.2f %+.2f %+.2f]", mean.x(), mean.y(), mean.z());
      }
      if (scene.expected_view_direction.norm() > 0.5) {
        const Eigen::Vector3d& e = scene.expected_view_direction;
        std::snprintf(expected_s, sizeof expected_s, "[%+.2f %+.2f %+.2f]", e.x(), e.y(), e.z());
        if (visible > 0) {
          angle = std::acos(std::clamp(mean.dot(e), -1.0, 1.0)) * 180.0 / M_PI;
          std::snprintf(angle_s, sizeof angle_s, "%.1f deg", angle);
        }
      }
      std::printf("%-13s %-11s %8ld %8.1f%% %-22s %-22s %9s  %s (%.0f%%)\n", scene_name.c_str(),
                  pair_name.c_str(), total, 100.0 * fraction, mean_s, expected_s, angle_s, worst.c_str(),
                  100.0 * double(worst_n) / double(total));
      if (max_fraction >= 0.0 && (fraction > max_fraction || visible == 0 || angle > 35.0)) {
        std::fprintf(stderr,
                     "check failed: %s / %s: visible from %.1f%% (max %.1f%%), %.1f deg from the expected "
                     "direction (max 35)\n",
                     scene_name.c_str(), pair_name.c_str(), 100.0 * fraction, 100.0 * max_fraction, angle);
        ok = false;
      }
    }
  }
  if (queries > 0) {
    std::printf(
        "visibility queries: %ld in %.3f s, %.0f per second (%.1f us each; a benchmark figure, not "
        "checked)\n",
        queries, query_seconds, double(queries) / query_seconds, 1e6 * query_seconds / double(queries));
  }
  return ok ? 0 : 3;
}

int runSolve(const SolveArgs& args) {
  const std::string &pair_file = args.pair_file, &scene_file = args.scene_file,
                    &params_file = args.params_file;
  std::vector<Eigen::Matrix<double, 6, 1>> goals;
  for (const std::vector<double>& g : args.goals)
    goals.push_back(Eigen::Map<const Eigen::Matrix<double, 6, 1>>(g.data()));
  const std::vector<double>& start = args.start;
  const RobotPair pair = RobotPair::loadFile(pair_file);
  const Scene scene = Scene::loadFile(scene_file);
  SolverParams params = SolverParams::loadFile(params_file);
  params.time_budget_ms = 1e4;  // deterministic: the evaluation cap alone ends each update
  DualArmSolver solver(pair, scene, params);
  {
    // The camera arm's start configuration may collide with a new scene; park it at a seeded random
    // configuration that is clear of the scene and the manipulator.
    std::mt19937_64 rng(1);
    Eigen::VectorXd theta = pair.startConfiguration();
    if (!start.empty()) {
      const Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(start.data(), Eigen::Index(start.size()));
      pair.manipulator.model.checkConfiguration(q, "--start");
      theta.head(pair.manipulatorDof()) = q;
    }
    DualArmKinematics kin(pair);
    const CollisionModel& collision = solver.collision();
    for (int attempt = 0; attempt < 100000; ++attempt) {
      kin.update(theta);
      if (!collision.distances(kin).inCollision(0.05)) break;
      theta.tail(pair.cameraDof()) = pair.camera_arm.model.sampleConfiguration(rng);
    }
    solver.reset(theta);
  }
  for (const char* term : {"camera_upright", "manipulator_occlusion", "look_at", "cone_outer", "cone_inner",
                           "camera_distance", "camera_nudge"}) {
    solver.setObjectiveWeight(term, 0.0);
  }
  ViewpointGoal view;
  view.target_W = solver.kinematics().p_W_visual_target;
  for (const auto& g : goals) {
    EeGoal goal;
    goal.position_W = g.head<3>();
    goal.orientation_W = Eigen::Quaterniond(rotationFromRpy(g[3], g[4], g[5]));
    const SolveResult* last = nullptr;
    for (int k = 0; k < 4000; ++k) last = &solver.solve(goal, view);
    const DualArmKinematics& kin = solver.kinematics();
    const double pos_mm = 1000.0 * (kin.p_W_tip - goal.position_W).norm();
    const double ori_deg =
        Eigen::AngleAxisd(Eigen::Quaterniond(kin.R_W_tip) * goal.orientation_W.inverse()).angle() * 180.0 /
        M_PI;
    std::printf("goal [%.3f %.3f %.3f | %.3f %.3f %.3f]: error %.3f mm, %.3f deg, status %s\n", g[0], g[1],
                g[2], g[3], g[4], g[5], pos_mm, ori_deg, solveStatusName(last->status));
    for (const ObjectiveValue& o : last->objectives) {
      if (o.weighted != 0.0)
        std::printf("    %-22s chi %10.5f  weighted %9.4f\n", o.name->c_str(), o.chi, o.weighted);
    }
    std::printf("    manipulability %.4f %.4f; %s\n", last->manipulability[0], last->manipulability[1],
                solver.collision().describe(kin, last->distances).c_str());
  }
  const DualArmKinematics& kin = solver.kinematics();
  std::string closest;
  const double clearance = manipulatorClearance(kin, solver.collision(), &closest);
  std::printf("manipulator clearance %.4f m (%s)\n", clearance, closest.c_str());
  std::printf("visual target [%.4f %.4f %.4f]\n", kin.p_W_visual_target.x(), kin.p_W_visual_target.y(),
              kin.p_W_visual_target.z());
  std::printf("  %s: [", pair.name.c_str());
  const Eigen::VectorXd q = solver.history().theta1.head(pair.manipulatorDof());
  for (int i = 0; i < q.size(); ++i) std::printf("%s%.4f", i ? ", " : "", q[i]);
  std::printf("]\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CheckArgs check;
  SolveArgs solve;
  const cli::Program program = commandLine(check, solve);
  try {
    const cli::Command* command = cli::parse(program, argc, argv);
    if (!command) return 0;
    return command->subcommand == "solve" ? runSolve(solve) : runCheck(check);
  } catch (const cli::UsageError& e) {
    std::cerr << "vpsc-scene-check: " << e.what() << "\n" << cli::help(program);
    return 2;
  } catch (const ConfigError& e) {
    std::cerr << "vpsc-scene-check: " << e.what() << "\n";
    return 1;
  }
}
