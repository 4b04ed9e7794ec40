// vpsc-bench-solver: tracks an end-effector trajectory with the full dual-arm problem at 125 Hz and prints
// solve-time and accuracy figures. Not a test: it measures, and never fails on a timing.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "trajectory.hpp"
#include "vpsc/cli.hpp"
#include "vpsc/errors.hpp"
#include "vpsc/solver.hpp"
#include "vpsc/statistics.hpp"

namespace {

using namespace vpsc;
using bench::TimedGoal;

struct Options {
  std::string pair_file;  ///< empty: both shipped pairs
  std::string scene_file = std::string(VPSC_PARAMS_DIR) + "/scenes/tabletop_occluder.yaml";
  std::string params_file = std::string(VPSC_PARAMS_DIR) + "/solver.yaml";
  std::string goals_file, out_file;
  double duration_s = 20.0;
  double slowdown = 1.0;
  bool no_scale = false;
  bool check = false;
};

cli::Command commandLine(Options& o) {
  return {
      "vpsc-bench-solver",
      "",
      "Tracks an end-effector trajectory with the full dual-arm problem at 125 Hz and prints solve-time and\n"
      "accuracy figures. A benchmark: it never fails on a timing.",
      {cli::path("--pair", "FILE", &o.pair_file, "the robot-pair file")
           .defaultText("both params/pairs/ur5_sawyer.yaml and jaco7_pair.yaml"),
       cli::path("--scene", "FILE", &o.scene_file, "the scene file")
           .defaultText("params/scenes/tabletop_occluder.yaml"),
       cli::path("--params", "FILE", &o.params_file, "the solver params").defaultText("params/solver.yaml"),
       cli::path("--goals", "FILE", &o.goals_file,
                 "track t,x,y,z,qx,qy,qz,qw rows (world frame) instead of the scripted sweep; needs --pair"),
       cli::number("--duration", "S", &o.duration_s, 0.0, 3600.0, "s", "length of the scripted sweep")
           .excludingLo(),
       cli::number("--slowdown", "K", &o.slowdown, 0.1, 100.0, "",
                   "run the scripted sweep K times slower (1: peak speed about 0.17 m/s)"),
       cli::path("--out", "FILE", &o.out_file,
                 "write one CSV row per update (time, solve us, evaluations, errors, status) for plotting"),
       cli::flag("--no-scale", &o.no_scale,
                 "skip the scale rows (extra obstacle boxes) and the central-difference row"),
       cli::flag("--check", &o.check,
                 "exit 3 if any update violated a joint or velocity limit or ended in collision")}};
}

struct Case {
  std::string label;
  std::string pair_file;
  int extra_boxes = 0;
  GradientMode mode = GradientMode::kAnalytic;
};

struct Stats {
  std::vector<double> solve_us, evals, ee_mm, ori_deg, lookat_mm;
  int clamp_updates = 0, violations = 0, collisions = 0, held = 0;
  double min_arm_arm = 1e9, min_arm_scene = 1e9;
};

/// Nearest-rank percentile; 0.0 when there are no values.
double percentile(const std::vector<double>& v, double p) {
  return vpsc::percentile(v, p, 0.0);
}

/// Boxes 0.1-0.3 m in size, seeded, outside both arms' reach (1.3-2.5 m from either base): they load the
/// collision broad phase without changing the task.
void addObstacleBoxes(Scene& scene, const RobotPair& pair, int count) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> ux(-2.5, 3.0), uy(-3.5, 2.5), uz(0.05, 1.5), us(0.1, 0.3),
      ua(-M_PI, M_PI);
  const Eigen::Vector3d b0 = pair.manipulator.X_W_base.translation(),
                        b1 = pair.camera_arm.X_W_base.translation();
  int added = 0;
  while (added < count) {
    const Eigen::Vector3d c(ux(rng), uy(rng), uz(rng));
    const double d = std::min((c - b0).norm(), (c - b1).norm());
    if (d < 1.3 || d > 2.5) continue;
    Shape box;
    box.name = "extra_box_" + std::to_string(added++);
    box.type = ShapeType::kBox;
    box.X_W_shape.translation() = c;
    box.X_W_shape.linear() = Eigen::AngleAxisd(ua(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    box.half_extents = 0.5 * Eigen::Vector3d(us(rng), us(rng), us(rng));
    scene.objects.push_back(box);
  }
}

int objectiveIndex(const SolverParams& p, const std::string& name) {
  for (size_t i = 0; i < p.objectives.size(); ++i) {
    if (p.objectives[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

Stats runCase(const Case& c, const Scene& base_scene, const SolverParams& base_params,
              const std::string& goals_file, double duration_s, double slowdown, std::ofstream* csv) {
  const RobotPair pair = RobotPair::loadFile(c.pair_file);
  Scene scene = base_scene;
  addObstacleBoxes(scene, pair, c.extra_boxes);
  SolverParams params = base_params;
  params.gradient_mode = c.mode;
  if (c.mode == GradientMode::kCentralDifference) {
    // Give numeric gradients the same evaluation budget, so the time ratio is the cost of the gradients.
    params.time_budget_ms = 1000.0;
  }
  DualArmSolver solver(pair, scene, params);
  DualArmKinematics kin(pair);
  kin.update(pair.startConfiguration());
  const std::vector<TimedGoal> goals =
      goals_file.empty() ? bench::scriptedSweep(kin.p_W_tip, Eigen::Quaterniond(kin.R_W_tip), duration_s,
                                                params.update_rate_hz, slowdown)
                         : bench::resample(bench::readGoalsCsv(goals_file), params.update_rate_hz);
  const int lookat = objectiveIndex(params, "look_at");
  ViewpointGoal view;
  view.outer_cone_rad = 0.9;
  view.goal_distance_m = 0.8;
  Stats st;
  const double dt = params.dt();
  for (const TimedGoal& g : goals) {
    const Eigen::VectorXd previous = solver.history().theta1;
    const SolveResult& r = solver.solve(EeGoal{g.position_W, g.orientation_W}, view);
    kin.update(r.theta);
    const double ee_mm = 1000.0 * (kin.p_W_tip - g.position_W).norm();
    const double ori_deg =
        180.0 / M_PI *
        Eigen::AngleAxisd(Eigen::Quaterniond(kin.R_W_tip) * g.orientation_W.conjugate()).angle();
    const double lookat_mm = lookat >= 0 ? 1000.0 * r.objectives[lookat].chi : 0.0;
    st.solve_us.push_back(r.solve_time_us);
    st.evals.push_back(r.evaluations);
    st.ee_mm.push_back(ee_mm);
    st.ori_deg.push_back(std::min(ori_deg, 360.0 - ori_deg));
    st.lookat_mm.push_back(lookat_mm);
    if (r.joints_at_velocity_clamp > 0) ++st.clamp_updates;
    if (r.held()) ++st.held;
    int k = 0;
    bool violation = false;
    for (const RobotModel* m : {&pair.manipulator.model, &pair.camera_arm.model}) {
      for (const JointInfo& j : m->joints()) {
        violation |= r.theta[k] < j.lower || r.theta[k] > j.upper ||
                     std::abs(r.theta[k] - previous[k]) > j.max_velocity * dt * (1 + 1e-12);
        ++k;
      }
    }
    if (violation) ++st.violations;
    if (r.distances.inCollision()) ++st.collisions;
    st.min_arm_arm = std::min(st.min_arm_arm, r.distances.min_arm_arm_m);
    st.min_arm_scene = std::min(st.min_arm_scene, r.distances.min_arm_scene_m);
    if (csv) {
      *csv << c.label << ',' << g.t << ',' << r.solve_time_us << ',' << r.evaluations << ',' << ee_mm << ','
           << st.ori_deg.back() << ',' << lookat_mm << ',' << r.distances.min_arm_arm_m << ','
           << r.distances.min_arm_scene_m << ',' << r.joints_at_velocity_clamp << ',' << r.manipulability[0]
           << ',' << r.manipulability[1] << ',' << solveStatusName(r.status) << '\n';
    }
  }
  return st;
}

void printRow(const Case& c, const Stats& s) {
  std::printf("%-30s %7.0f %7.0f %7.0f %6.1f %7.3f %7.3f %7.3f %7.3f %6d %5d %5d %8.1f %8.1f %7.2f %5d\n",
              c.label.c_str(), percentile(s.solve_us, 0.5), percentile(s.solve_us, 0.99),
              percentile(s.solve_us, 1.0), percentile(s.evals, 0.5), percentile(s.ee_mm, 0.5),
              percentile(s.ee_mm, 0.99), percentile(s.ori_deg, 0.5), percentile(s.ori_deg, 0.99),
              s.clamp_updates, s.violations, s.collisions, 1000 * s.min_arm_arm, 1000 * s.min_arm_scene,
              percentile(s.lookat_mm, 0.5), s.held);
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  const cli::Command command = commandLine(options);
  try {
    if (!cli::parse(command, argc, argv)) return 0;
  } catch (const cli::UsageError& e) {
    std::cerr << "vpsc-bench-solver: " << e.what() << "\n" << cli::help(command);
    return 2;
  }
  const std::string &pair_file = options.pair_file, &goals_file = options.goals_file;
  const std::string &scene_file = options.scene_file, &params_file = options.params_file;
  const std::string& out_file = options.out_file;
  const double duration_s = options.duration_s, slowdown = options.slowdown;
  const bool scale = !options.no_scale, check = options.check;
  if (!goals_file.empty() && pair_file.empty()) {
    std::cerr << "vpsc-bench-solver: --goals needs --pair (goals are world-frame poses of one robot pair)\n";
    return 2;
  }
  try {
    const Scene scene = Scene::loadFile(scene_file);
    const SolverParams params = SolverParams::loadFile(params_file);
    const std::string ur5 = std::string(VPSC_PARAMS_DIR) + "/pairs/ur5_sawyer.yaml";
    const std::string jaco = std::string(VPSC_PARAMS_DIR) + "/pairs/jaco7_pair.yaml";
    std::vector<Case> cases;
    const std::string main_pair = pair_file.empty() ? ur5 : pair_file;
    const std::string main_name = RobotPair::loadFile(main_pair).name;
    cases.push_back({main_name, main_pair});
    if (pair_file.empty()) cases.push_back({"jaco7_pair", jaco});
    if (scale) {
      cases.push_back({main_name + " central-diff", main_pair, 0, GradientMode::kCentralDifference});
      if (goals_file.empty()) {
        for (int boxes : {1, 10, 100})
          cases.push_back({main_name + " +" + std::to_string(boxes) + " boxes", main_pair, boxes});
      }
    }
    std::ofstream csv;
    if (!out_file.empty()) {
      csv.open(out_file);
      if (!csv) throw ConfigError(out_file + ": cannot write");
      csv << "case,t_s,solve_us,evaluations,ee_error_mm,orientation_error_deg,lookat_error_mm,min_arm_arm_m,"
             "min_arm_scene_m,joints_at_velocity_clamp,manipulability_manipulator,manipulability_camera_arm,"
             "status\n";
    }
    char source[64];
    std::snprintf(source, sizeof source, "scripted sweep (slowdown %.2g)", slowdown);
    std::printf("vpsc-bench-solver: %s, %s, %.0f Hz, max %d evaluations, budget %.1f ms, single thread\n",
                goals_file.empty() ? source : goals_file.c_str(), scene.name.c_str(), params.update_rate_hz,
                params.max_evaluations, params.time_budget_ms);
    std::printf("%-30s %7s %7s %7s %6s %7s %7s %7s %7s %6s %5s %5s %8s %8s %7s %5s\n", "case", "med_us",
                "p99_us", "max_us", "evals", "ee_mm", "ee_p99", "ori_deg", "ori_p99", "clamp", "viol", "coll",
                "arm_mm", "scene_mm", "look_mm", "held");
    double analytic_median = 0.0;
    int unsafe_updates = 0;
    for (const Case& c : cases) {
      const Stats s =
          runCase(c, scene, params, goals_file, duration_s, slowdown, out_file.empty() ? nullptr : &csv);
      printRow(c, s);
      unsafe_updates += s.violations + s.collisions;
      std::fflush(stdout);
      if (c.mode == GradientMode::kAnalytic && analytic_median == 0.0)
        analytic_median = percentile(s.solve_us, 0.5);
      if (c.mode == GradientMode::kCentralDifference) {
        std::printf(
            "  -> central differences cost %.1fx the analytic gradients per solve (median %.0f us vs %.0f "
            "us)\n",
            percentile(s.solve_us, 0.5) / analytic_median, percentile(s.solve_us, 0.5), analytic_median);
      }
    }
    std::printf(
        "columns: solve time median/p99/max (us), SLSQP evaluations (median), EE position error median/p99 "
        "(mm),\n"
        "orientation error median/p99 (deg), updates with a joint at the velocity clamp, updates violating "
        "joint or\n"
        "velocity limits, updates in collision, minimum arm-arm and arm-scene clearance (mm), look-at error "
        "median\n"
        "(mm from the viewing ray), updates whose result was held.\n");
    std::printf("safety: %d updates with a limit violation or a collision\n", unsafe_updates);
    if (check && unsafe_updates > 0) return 3;
  } catch (const ConfigError& e) {
    std::cerr << "vpsc-bench-solver: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
