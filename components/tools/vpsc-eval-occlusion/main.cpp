// vpsc-eval-occlusion: the paper's Table I evaluation of the viewpoint search (section VI-A; method notes
// section 4), with the prior-work baseline (ADC, method notes section 5) and an ablation on the same starts.
//
// Per robot pair and scene: N random camera-arm starts (uniform within the joint limits, rejecting any in
// collision), the manipulator at the scene's task configuration holding its end-effector pose; then a closed
// loop at the solver's update rate in simulated time: visibility -> arbiter -> solver -> simulated arms, for
// up to 10 s. A trial succeeds when the end effector is fully visible (every visibility ray clear, in the
// image) before the time limit with no collision at any step. Deterministic for a given --seed: the solvers
// run on their evaluation cap alone (no wall-clock budget) and every trial has its own seeded generator.
//
// --visibility marker closes the loop through the camera instead: the arm camera's view is rendered
// (camera::SceneRenderer, params/nodes/camera-sim.yaml's size and rate) and the verdict the arbiter gets, and
// the success criterion, is the marker backend's on it (ArUco detection with the arms' self-occlusion,
// params/nodes/visibility.yaml) -- what vpsc-visibility reports on hardware. The ray casting is then only
// measured: whether it also called the view clear when the marker backend first did.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "marker_visibility.hpp"
#include "renderer.hpp"
#include "vpsc/arbiter_cycle.hpp"
#include "vpsc/cli.hpp"
#include "vpsc/errors.hpp"
#include "vpsc/recovery.hpp"
#include "vpsc/simulated_arms.hpp"
#include "vpsc/solver.hpp"
#include "vpsc/statistics.hpp"
#include "vpsc/view_search_worker.hpp"
#include "vpsc/viewpoint_arbiter.hpp"
#include "vpsc/visibility.hpp"
#include "vpsc/yaml_util.hpp"

namespace {

using namespace vpsc;

const std::map<std::string, std::map<std::string, int>> kPaperTableI = {
    {"ur5_sawyer", {{"refrigerator", 491}, {"light_bulb", 500}, {"box", 494}}},
    {"jaco7_pair", {{"refrigerator", 500}, {"light_bulb", 500}, {"box", 500}}}};
constexpr int kPaperTrials = 500;
constexpr double kAdcCameraDistance_m = 1.2;  // method notes section 5

struct Options {
  long trials = 500;
  unsigned long seed = 1;
  std::vector<std::string> scenes = {"refrigerator", "light_bulb", "box"};
  std::vector<std::string> pairs = {"ur5_sawyer", "jaco7_pair"};
  std::vector<std::string> methods = {"vsms", "adc", "vsms-no-distance"};
  double time_limit_s = 10.0;
  int threads = 0;
  std::string out;
  std::string params_dir = VPSC_PARAMS_DIR;
  bool check = false;
  long trace = -1;                      ///< trial index to trace (one line per 0.1 s on stderr), -1: none
  std::vector<long> only;               ///< trial indices to run; empty: all of 0 .. trials-1
  std::string visibility = "ray_cast";  ///< or "marker": rendered images + the ArUco backend
  double min_success = 0.0;  ///< --check: vsms must clear at least this fraction of each scene's trials
};

struct TrialResult {
  bool success = false;
  bool clear_at_start = false;
  bool collision = false;
  double time_to_clear_s = -1.0;
  double max_ee_deviation_mm = 0.0;
  int steps = 0;
  std::string failure;  ///< "" on success
  /// Wall-clock times of the recovery's work in this trial, ms (not in the CSV: they vary run to run). The
  /// simulation charges them no time; a real-time host must run them off its control loop.
  std::vector<double> plan_ms;
  double library_ms = 0.0;  ///< the posture library's build, if this trial triggered it
  // --visibility marker:
  bool ray_cast_clear_at_success = false;  ///< the ray casting also saw the whole tool then
  int frames = 0;                          ///< camera frames rendered and detected
};

/// The marker backend as the graph runs it: the camera's size, anti-aliasing and rate of
/// nodes/camera-sim.yaml, the detector threshold and arm check of nodes/visibility.yaml.
struct CameraLoop {
  CameraLoop(const RobotPair& pair, const Scene& scene, DualArmKinematics& kin, const std::string& params_dir)
      : arms_only(kin, no_scene) {
    const YamlMap sim = YamlMap::loadFile(params_dir + "/nodes/camera-sim.yaml");
    const Eigen::VectorXd size = sim.vector("image_size", 2);
    options.width_px = static_cast<int>(size[0]);
    options.height_px = static_cast<int>(size[1]);
    options.samples = sim.integer("samples", 1, 8);
    rate_hz = sim.number("rate_hz", 1.0, 120.0, "Hz");
    const YamlMap marker = YamlMap::loadFile(params_dir + "/nodes/visibility.yaml").map("marker");
    arm_occlusion = marker.boolean("arm_occlusion");
    renderer = std::make_unique<camera::SceneRenderer>(pair, scene, options);
    detector = std::make_unique<camera::MarkerVisibility>(
        camera::markerParamsOf(pair, marker.number("min_side_px", 1.0, 1000.0, "px")),
        renderer->intrinsics());
  }
  /// The marker backend's verdict on the arm camera's view at kin's configuration.
  bool visible(const DualArmKinematics& kin) {
    renderer->renderArmCamera(kin, image);
    camera::MarkerObservation o = detector->observe(image);
    if (arm_occlusion) {
      const VisibilityReport arms = arms_only.check(kin);
      o = camera::withArmOcclusion(o, arms, arms_only.describeBlocker(kin, arms));
    }
    return o.visible;
  }
  Scene no_scene;
  VisibilityChecker arms_only;
  camera::RenderOptions options;
  double rate_hz = 30.0;
  bool arm_occlusion = true;
  std::unique_ptr<camera::SceneRenderer> renderer;
  std::unique_ptr<camera::MarkerVisibility> detector;
  cv::Mat image;
};

struct Trial {
  long index = 0;  ///< the trial's number in the full run (it determines the start)
  unsigned long seed = 0;
  Eigen::VectorXd start;             ///< [theta_m; theta_c]
  std::vector<TrialResult> results;  ///< per method
};

/// Everything one worker needs for one pair and scene; the pair and scene are shared read-only.
struct Worker {
  Worker(const RobotPair& pair, const Scene& scene, const Options& opt,
         const std::vector<std::string>& methods)
      : kin(pair), collision(kin, scene), checker(kin, scene), sim(pair) {
    const ViewpointParams view_params = ViewpointParams::loadFile(opt.params_dir + "/viewpoint.yaml");
    if (opt.visibility == "marker") camera = std::make_unique<CameraLoop>(pair, scene, kin, opt.params_dir);
    SolverParams vsms = SolverParams::loadFile(opt.params_dir + "/solver.yaml");
    SolverParams adc = SolverParams::loadFile(opt.params_dir + "/adc.yaml");
    vsms.time_budget_ms = adc.time_budget_ms = 1e6;  // deterministic: the evaluation cap ends each update
    for (const std::string& m : methods) {
      solvers.push_back(std::make_unique<DualArmSolver>(pair, scene, m == "adc" ? adc : vsms));
      if (m == "adc") solvers.back()->setArmFrozen(kManipulator, true);
      ViewpointParams v = view_params;
      if (m == "vsms-paper" || m == "vsms-no-distance") v.search_enabled = false;  // the paper's search alone
      if (m == "vsms-no-distance") v.distance_shrink_rate_m_s = 0.0;  // ... without its distance step
      // vpsc-arbiter's cycle in simulated time (the search takes none); ADC has no arbiter. Every input is
      // fresh by construction (simulatedDecisions), so the node's timeouts do not apply; the recovery
      // planner is reseeded per trial (ArbiterCycle::reset).
      cycles.push_back(m == "adc" ? nullptr
                                  : std::make_unique<ArbiterCycle>(pair, scene, v, ArbiterTimeouts(), 0,
                                                                   SearchTiming::kAtNextUpdate,
                                                                   solvers.back()->params().dt()));
    }
  }
  DualArmKinematics kin;
  CollisionModel collision;
  VisibilityChecker checker;
  SimulatedArms sim;
  unsigned long library_seed = 0;  ///< for the posture library: from the base seed, pair and scene
  std::vector<std::unique_ptr<DualArmSolver>> solvers;
  /// Per method: vpsc-arbiter's cycle with its own viewpoint search and recovery planner (nullptr: adc).
  std::vector<std::unique_ptr<ArbiterCycle>> cycles;
  std::unique_ptr<CameraLoop> camera;  ///< --visibility marker
};

/// FNV-1a of a name (std::hash is not specified to be the same across library implementations), folded to
/// 32 bits for std::seed_seq.
unsigned long stableHash(const std::string& name) {
  std::uint64_t h = 14695981039346656037ull;
  for (const char c : name) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  return static_cast<unsigned long>((h ^ (h >> 32)) & 0xffffffffull);
}

/// A camera-arm start: uniform within the limits, rejected while anything is in collision.
Eigen::VectorXd sampleStart(Worker& w, const RobotPair& pair, const Eigen::VectorXd& manipulator_q,
                            std::mt19937_64& rng) {
  Eigen::VectorXd theta(pair.dof());
  theta.head(pair.manipulatorDof()) = manipulator_q;
  for (int attempt = 0; attempt < 1000000; ++attempt) {
    theta.tail(pair.cameraDof()) = pair.camera_arm.model.sampleConfiguration(rng);
    w.kin.update(theta);
    if (!w.collision.distances(w.kin).inCollision(0.0)) return theta;
  }
  throw ConfigError("no collision-free camera-arm start found in 1e6 samples");
}

/// The decisions of update k in simulated time: the loop delivers every input when it is used (visibility
/// and joint states, no operator), and the arbiter steps at the solver's period.
ArbiterDecisions simulatedDecisions(int k, double dt) {
  ArbiterDecisions d;
  d.update = static_cast<unsigned long long>(k) + 1;
  d.dt_s = dt;
  d.joints_fresh = true;
  d.visibility_fresh = true;
  return d;
}

TrialResult runTrial(Worker& w, size_t method_index, const std::string& method, const Eigen::VectorXd& start,
                     unsigned long seed, const Options& opt, bool trace) {
  DualArmSolver& solver = *w.solvers[method_index];
  ArbiterCycle* cycle = w.cycles[method_index].get();  // nullptr: adc
  const double dt = solver.params().dt();
  const int max_steps = static_cast<int>(std::lround(opt.time_limit_s / dt));
  solver.reset(start);
  solver.applyWeightOverrides({});  // the params' weights (a previous trial may have left mode overrides)
  if (cycle != nullptr) cycle->reset(seed + 1);  // the recovery planner's samples: per trial and method
  w.sim.reset(start);
  w.kin.update(start);
  EeGoal ee_goal;
  ee_goal.position_W = w.kin.p_W_tip;
  ee_goal.orientation_W = Eigen::Quaterniond(w.kin.R_W_tip);
  ViewpointGoal adc_goal;
  adc_goal.outer_cone_rad = M_PI;
  adc_goal.inner_cone_rad = 0.0;
  adc_goal.goal_distance_m = kAdcCameraDistance_m;

  TrialResult r;
  VisibilityReport vis;
  // With the camera loop, a frame every 1 / rate_hz of simulated time; its verdict holds until the next.
  const int steps_per_frame = w.camera ? std::max(1, int(std::lround(1.0 / (w.camera->rate_hz * dt)))) : 0;
  bool seen = false;
  for (int k = 0;; ++k) {
    vis = w.checker.check(w.kin);  // w.kin is at the arms' state: set above, and after every step below
    if (!w.camera) {
      seen = vis.visible;
    } else if (k % steps_per_frame == 0) {
      seen = w.camera->visible(w.kin);
      ++r.frames;
    }
    if (k == 0) r.clear_at_start = seen;
    if (seen) {
      r.success = true;
      r.time_to_clear_s = k * dt;
      r.steps = k;
      r.ray_cast_clear_at_success = vis.visible;
      return r;
    }
    if (k >= max_steps) break;
    const ViewpointGoal* view = &adc_goal;
    if (cycle != nullptr) {
      cycle->takeVisibility(seen, k * dt);
      cycle->takeJointStates(w.sim.state(), k * dt);
      const ArbiterStep& step = cycle->update(simulatedDecisions(k, dt));
      if (const ViewSearchWorker::Result* answer = step.answer) {
        if (!answer->error.empty()) throw std::runtime_error("viewpoint search failed: " + answer->error);
        if (answer->kind == ViewSearchWorker::Job::kRecovery) {
          r.plan_ms.push_back(answer->wall_ms);
          if (trace) {
            ViewRecovery& recovery = cycle->worker().search().recovery();
            std::fprintf(stderr,
                         "%-6s t %5.2f recovery plan: %s, posture %d of %d, %zu waypoints, %.1f s at the "
                         "velocity limits, "
                         "%d iterations, %ld checks (last attempt)\n",
                         method.c_str(), k * dt, answer->plan.posture_index >= 0 ? "found" : "none",
                         answer->plan.posture_index, recovery.library().size(), answer->plan.path.size(),
                         pathDuration(w.kin.pair().camera_arm.model, answer->plan.path),
                         recovery.planner().lastIterations(), recovery.planner().lastChecks());
          }
        }
      }
      // The posture library depends only on the manipulator's configuration, which is the scene's in
      // every trial: built once per worker and searching method, lazily (before the first recovery job
      // runs, at the next update), from a seed of the pair and scene alone (every worker builds the same
      // one, so the results do not depend on the thread count).
      if (cycle->pendingJob() == ViewSearchWorker::Job::kRecovery &&
          !cycle->worker().search().recovery().built()) {
        const auto t0 = std::chrono::steady_clock::now();
        std::mt19937_64 library_rng(w.library_seed);
        cycle->worker().search().buildLibrary(start.head(w.kin.pair().manipulatorDof()), library_rng);
        r.library_ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      }
      const ArbiterOutput& out = *step.output;
      if (out.weights_changed) solver.applyWeightOverrides(*out.weights);
      view = &out.goal;
    }
    const SolveResult& res = solver.solve(ee_goal, *view);
    if (trace && k % 12 == 0) {
      const double cone =
          std::acos(std::clamp(w.kin.manipulation_axis_W.dot(w.kin.camera_forward_W), -1.0, 1.0));
      std::fprintf(stderr,
                   "%-6s t %5.2f r_o %.2f d %.2f | cam [%+.2f %+.2f %+.2f] dist %.2f cone %.2f | clear %d/%d "
                   "in view %d "
                   "%s | %s obj %.2f",
                   method.c_str(), k * dt, view->outer_cone_rad, view->goal_distance_m, w.kin.p_W_camera.x(),
                   w.kin.p_W_camera.y(), w.kin.p_W_camera.z(),
                   (w.kin.p_W_camera - w.kin.p_W_visual_target).norm(), cone, vis.clear_rays, vis.num_points,
                   vis.points_in_view, w.checker.describeBlocker(w.kin, vis).c_str(),
                   solveStatusName(res.status), res.objective);
      if (view->camera_posture_goal_active) std::fprintf(stderr, " posture");
      if (view->camera_position_goal_active) {
        std::fprintf(stderr, " goal [%+.2f %+.2f %+.2f]", view->camera_position_goal_W.x(),
                     view->camera_position_goal_W.y(), view->camera_position_goal_W.z());
      }
      for (const ObjectiveValue& o : res.objectives) {
        if (o.weighted != 0.0) std::fprintf(stderr, " %s=%.3f", o.name->c_str(), o.chi);
      }
      std::fprintf(stderr, "\n");
    }
    w.sim.step(res.theta, dt);
    w.kin.update(w.sim.state());
    // The arms reached the command exactly (it respects their limits): the solver's own clearance report at
    // that configuration is the exact one; otherwise measure it.
    const DistanceReport d = w.sim.state() == res.theta ? res.distances : w.collision.distances(w.kin);
    r.max_ee_deviation_mm =
        std::max(r.max_ee_deviation_mm, 1000.0 * (w.kin.p_W_tip - ee_goal.position_W).norm());
    if (d.inCollision(0.0)) {
      r.collision = true;
      r.failure = "collision: " + w.collision.describe(w.kin, d);
      r.steps = k + 1;
      return r;
    }
  }
  r.steps = max_steps;
  r.failure = "timeout: " + w.checker.describeBlocker(w.kin, vis);
  return r;
}

/// Nearest-rank percentile; -1.0 when there are no values.
double percentile(const std::vector<double>& v, double p) {
  return vpsc::percentile(v, p, -1.0);
}

/// --only: trial indices, each a whole number (kept as numbers, not as the list's text).
cli::Option onlyOption(std::vector<long>* only) {
  std::vector<std::string> no_default;
  cli::Option o = cli::list("--only", "LIST", &no_default,
                            "run only these trial indices (each in [0, 99999] and below --trials): e.g. the "
                            "failures listed in a CSV, with the same starts as in the full run");
  return o.storeWith([only](const cli::Value& v) {
    for (const std::string& item : v.items) only->push_back(cli::parseInteger("--only", item, 0, 99999));
  });
}

cli::Command commandLine(Options& o) {
  return {
      "vpsc-eval-occlusion",
      "",
      "The paper's Table I: random camera-arm starts per pair and scene, each run in closed loop until the\n"
      "camera sees the end effector, per method. The same seed gives the same starts and results.",
      {cli::integer("--trials", "N", &o.trials, 1, 100000, "random camera-arm starts per pair and scene"),
       cli::integer("--seed", "S", &o.seed, 0, 2147483647, "base seed; the same seed gives the same starts"),
       cli::list("--scenes", "LIST", &o.scenes, "the scenes", {"refrigerator", "light_bulb", "box"}),
       cli::list("--pairs", "LIST", &o.pairs, "the robot pairs", {"ur5_sawyer", "jaco7_pair"}),
       cli::list(
           "--methods", "LIST", &o.methods,
           "vsms is ours (one dual-arm optimisation, the paper's cone/distance search plus the ray-cast "
           "viewpoint search); adc the prior work; vsms-paper the paper's search alone; "
           "vsms-no-distance the paper's search without its distance step (cones only)",
           {"vsms", "adc", "vsms-no-distance", "vsms-paper"}),
       onlyOption(&o.only),
       cli::number("--time-limit", "S", &o.time_limit_s, 0.01, 600.0, "s", "simulated seconds per trial"),
       cli::integer("--threads", "N", &o.threads, 1, 256, "worker threads").defaultText("all cores"),
       cli::path("--out", "FILE", &o.out, "write one CSV row per trial"),
       cli::path("--params-dir", "DIR", &o.params_dir,
                 "where pairs/, scenes/, solver.yaml, adc.yaml and viewpoint.yaml are")
           .defaultText("the project's params/"),
       cli::flag("--check", &o.check,
                 "exit 3 if any trial of any method collided, or vsms found no clear view in a scene"),
       cli::number("--min-success", "F", &o.min_success, 0.0, 1.0, "",
                   "with --check: vsms must also clear at least the fraction F of each scene's trials"),
       cli::integer("--trace", "I", &o.trace, 0, 100000,
                    "print the closed loop of trial I every 0.1 s (stderr), for diagnosing failures"),
       cli::choice(
           "--visibility", "B", &o.visibility, {"ray_cast", "marker"},
           "ray_cast (geometry) or marker: the loop sees the end effector through the rendered camera "
           "and the ArUco marker backend (slower: a render per camera frame)")}};
}

/// --only sorted, and checked against --trials (which may come after it on the command line).
void checkSelection(Options& o) {
  std::sort(o.only.begin(), o.only.end());  // the CSV lists trials in order, as in the full run
  o.only.erase(std::unique(o.only.begin(), o.only.end()), o.only.end());
  for (long i : o.only) {
    if (i >= o.trials) {
      throw cli::UsageError("--only: trial " + std::to_string(i) + " is not below --trials " +
                            std::to_string(o.trials));
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  const cli::Command command = commandLine(options);
  try {
    if (!cli::parse(command, argc, argv)) return 0;
    checkSelection(options);
    const Options& opt = options;
    std::ofstream csv;
    if (!opt.out.empty()) {
      csv.open(opt.out);
      if (!csv) throw ConfigError("--out: cannot write '" + opt.out + "'");
      csv << "pair,scene,method,trial,seed,success,clear_at_start,time_to_clear_s,collision,max_ee_deviation_"
             "mm,"
             "steps,failure,camera_start_rad"
          << (opt.visibility == "marker" ? ",ray_cast_clear_at_success,frames" : "") << '\n';
    }
    const int threads = opt.threads > 0 ? opt.threads : std::max(1u, std::thread::hardware_concurrency());
    bool check_ok = true;
    const auto wall0 = std::chrono::steady_clock::now();
    for (size_t pi = 0; pi < opt.pairs.size(); ++pi) {
      const RobotPair pair = RobotPair::loadFile(opt.params_dir + "/pairs/" + opt.pairs[pi] + ".yaml");
      for (size_t si = 0; si < opt.scenes.size(); ++si) {
        const Scene scene = Scene::loadFile(opt.params_dir + "/scenes/" + opt.scenes[si] + ".yaml");
        const Eigen::VectorXd manipulator_q = scene.manipulatorConfiguration(pair);
        std::vector<Trial> trials(opt.only.empty() ? static_cast<size_t>(opt.trials) : opt.only.size());
        for (size_t i = 0; i < trials.size(); ++i) trials[i].index = opt.only.empty() ? long(i) : opt.only[i];
        const long count = static_cast<long>(trials.size());
        std::atomic<long> next{0}, done{0};
        std::mutex error_mutex;
        std::string error;
        auto work = [&] {
          try {
            Worker w(pair, scene, opt, opt.methods);
            std::seed_seq library_seq{opt.seed, stableHash(pair.name), stableHash(scene.name), 0xffffffffUL};
            w.library_seed = std::mt19937_64(library_seq)();
            for (long n; (n = next++) < count;) {
              Trial& t = trials[size_t(n)];
              const long i = t.index;
              // One generator per trial, from (seed, pair name, scene name, trial): the same starts for
              // every method, every thread count, and whichever pairs, scenes or trials are selected.
              std::seed_seq seq{opt.seed, stableHash(pair.name), stableHash(scene.name),
                                static_cast<unsigned long>(i)};
              std::mt19937_64 rng(seq);
              t.seed = rng();
              t.start = sampleStart(w, pair, manipulator_q, rng);
              for (size_t m = 0; m < opt.methods.size(); ++m)
                t.results.push_back(
                    runTrial(w, m, opt.methods[m], t.start, t.seed, opt, long(i) == opt.trace));
              ++done;
            }
          } catch (const std::exception& e) {
            std::lock_guard<std::mutex> lock(error_mutex);
            error = e.what();
            next = count;
          }
        };
        std::vector<std::thread> pool;
        for (int k = 0; k < threads; ++k) pool.emplace_back(work);
        while (done < count && error.empty()) {
          std::this_thread::sleep_for(std::chrono::milliseconds(500));
          const double elapsed =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
          std::fprintf(stderr, "\r%s / %s: %ld/%ld trials (%.0f s elapsed)   ", pair.name.c_str(),
                       scene.name.c_str(), done.load(), count, elapsed);
        }
        for (auto& th : pool) th.join();
        std::fprintf(stderr, "\r%80s\r", "");
        if (!error.empty()) throw ConfigError(error);

        // The table for this pair and scene.
        const int paper = kPaperTableI.at(pair.name).at(scene.name);
        std::printf("\n%s / %s (%ld trials; paper's Table I: %d/%d)\n", pair.name.c_str(), scene.name.c_str(),
                    count, paper, kPaperTrials);
        std::printf("  %-17s %11s %9s %13s %9s %9s %10s %11s  %s\n", "method", "successes", "clear@0",
                    "occluded ok", "median s", "p90 s", "collisions", "max EE mm", "failures by cause");
        for (size_t m = 0; m < opt.methods.size(); ++m) {
          long ok = 0, clear0 = 0, occluded = 0, occluded_ok = 0, collisions = 0;
          double max_dev = 0.0;
          std::vector<double> times;
          std::map<std::string, long> causes;
          for (const Trial& t : trials) {
            const TrialResult& r = t.results[m];
            ok += r.success;
            clear0 += r.clear_at_start;
            if (!r.clear_at_start) {
              ++occluded;
              occluded_ok += r.success;
            }
            collisions += r.collision;
            max_dev = std::max(max_dev, r.max_ee_deviation_mm);
            if (r.success) times.push_back(r.time_to_clear_s);
            if (!r.success) {
              // Group by the cause's kind and the object or link named (drop clearances).
              std::string key = r.failure.substr(0, r.failure.find(" m ("));
              if (r.collision) key = "collision";
              ++causes[key];
            }
          }
          std::string cause_text;
          for (const auto& [k, n] : causes)
            cause_text += (cause_text.empty() ? "" : "; ") + k + " x" + std::to_string(n);
          char occ[64];
          std::snprintf(occ, sizeof occ, "%ld/%ld", occluded_ok, occluded);
          char succ[64];
          std::snprintf(succ, sizeof succ, "%ld/%ld", ok, count);
          std::printf("  %-17s %11s %9ld %13s %9.2f %9.2f %10ld %11.2f  %s\n", opt.methods[m].c_str(), succ,
                      clear0, occ, percentile(times, 0.5), percentile(times, 0.9), collisions, max_dev,
                      cause_text.empty() ? "-" : cause_text.c_str());
          const long needed =
              std::max(1L, static_cast<long>(std::ceil(opt.min_success * static_cast<double>(count) - 1e-9)));
          if (collisions > 0 || (opt.methods[m] == "vsms" && ok < needed)) check_ok = false;
          std::vector<double> plans;
          double library_ms = 0.0;
          long trials_with_plans = 0;
          for (const Trial& t : trials) {
            plans.insert(plans.end(), t.results[m].plan_ms.begin(), t.results[m].plan_ms.end());
            library_ms = std::max(library_ms, t.results[m].library_ms);
            trials_with_plans += !t.results[m].plan_ms.empty();
          }
          if (opt.visibility == "marker") {
            long agreed = 0, frames = 0;
            for (const Trial& t : trials) {
              agreed += t.results[m].success && t.results[m].ray_cast_clear_at_success;
              frames += t.results[m].frames;
            }
            std::printf(
                "  %-17s marker backend on %ld rendered frames; at %ld of its %ld clear views the ray "
                "casting saw the whole tool too\n",
                "", frames, agreed, ok);
          }
          if (!plans.empty()) {
            std::printf(
                "  %-17s recovery planned in %ld trials: %zu plans, wall-clock median %.0f ms, p90 %.0f ms, "
                "max %.0f ms; posture library built in %.0f ms\n",
                "", trials_with_plans, plans.size(), percentile(plans, 0.5), percentile(plans, 0.9),
                percentile(plans, 1.0), library_ms);
          }
        }
        std::fflush(stdout);
        if (csv) {
          for (size_t i = 0; i < trials.size(); ++i) {
            const Trial& t = trials[i];
            std::ostringstream start;
            for (Eigen::Index j = pair.manipulatorDof(); j < t.start.size(); ++j)
              start << (j > pair.manipulatorDof() ? " " : "") << t.start[j];
            for (size_t m = 0; m < opt.methods.size(); ++m) {
              const TrialResult& r = t.results[m];
              csv << pair.name << ',' << scene.name << ',' << opt.methods[m] << ',' << t.index << ','
                  << t.seed << ',' << r.success << ',' << r.clear_at_start << ',' << r.time_to_clear_s << ','
                  << r.collision << ',' << r.max_ee_deviation_mm << ',' << r.steps << ",\"" << r.failure
                  << "\"," << start.str();
              if (opt.visibility == "marker") csv << ',' << r.ray_cast_clear_at_success << ',' << r.frames;
              csv << '\n';
            }
          }
        }
      }
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    std::printf("\nwall time %.1f s on %d threads\n", wall, threads);
    if (opt.check && !check_ok) {
      std::fprintf(
          stderr,
          "vpsc-eval-occlusion: --check failed: a trial collided, or vsms found too few clear views in a "
          "scene\n");
      return 3;
    }
    return 0;
  } catch (const cli::UsageError& e) {
    std::cerr << "vpsc-eval-occlusion: " << e.what() << "\n" << cli::help(command);
    return 2;
  } catch (const ConfigError& e) {
    std::cerr << "vpsc-eval-occlusion: " << e.what() << "\n";
    return 1;
  }
}
