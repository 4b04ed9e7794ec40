// vpsc-solver: the dual-arm viewpoint solver as a DDS component. EE goal (vpsc/ee_goal) + viewpoint goal
// (vpsc/viewpoint_goal) + joint states (vpsc/joint_states) -> joint commands for both arms
// (vpsc/joint_commands), the camera pose (vpsc/camera_pose) and a status per cycle (vpsc/solver_status).
// It starts from the measured joint states, re-syncs to them whenever the arms are not where it commanded
// them (an arm that held position, a restart), and holds position -- saying which input -- when an input is
// stale. What it decides is SolverCycle's (vpsc/solver_cycle.hpp); its DDS side is SolverNode.
#include "node.hpp"
#include "solver_node.hpp"
#include "vpsc/cli.hpp"

namespace {

using namespace vpsc;

struct Options {
  node::CommonOptions common;
  bool lockstep = false;
};

cli::Command commandLine(Options& o) {
  return node::commandLine(
      {"vpsc-solver",
       "",
       "EE goal + viewpoint goal + joint states -> joint commands, camera pose, solver status.\n"
       "Params (params/nodes/solver.yaml): pair, scene, solver (objectives file), rate_hz (10-1000),\n"
       "trigger (timer | ee_goal), ee_goal_timeout_s, viewpoint_goal_timeout_s, joint_state_timeout_s,\n"
       "resync_tolerance_rad.",
       {cli::flag(
           "--lockstep", &o.lockstep,
           "run exactly the cycles vpsc-bag play --lockstep sends (deterministic replay of a recording) "
           "instead of the timer/trigger; no wall-clock time budget per solve")}},
      node::kUsesPairAndScene, &o.common);
}

int run(const Options& options) {
  const node::ParamsFile file(options.common);
  const SolverNodeParams params = SolverNodeParams::load(file.map());
  const RobotPair pair = RobotPair::loadFile(file.pairFile());
  const Scene scene = Scene::loadFile(file.sceneFile());
  solver_node::SolverNode node(pair, scene, SolverParams::loadFile(params.solver_file), params,
                               options.lockstep);
  return node.run();
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  const cli::Command command = commandLine(options);
  return node::runMain("vpsc-solver", cli::help(command),
                       [&] { return cli::parse(command, argc, argv) ? run(options) : 0; });
}
