// vpsc-solver: the dual-arm viewpoint solver as a DDS component. EE goal (vpsc/ee_goal) + viewpoint goal
// (vpsc/viewpoint_goal) + joint states (vpsc/joint_states) -> joint commands for both arms
// (vpsc/joint_commands), the camera pose (vpsc/camera_pose) and a status per cycle (vpsc/solver_status).
// It starts from the measured joint states, re-syncs to them whenever the arms are not where it commanded
// them (an arm that held position, a restart), and holds position -- saying which input -- when an input is
// stale. What it decides is SolverCycle's (vpsc/solver_cycle.hpp); its DDS side is SolverNode.
#include "solver_node.hpp"

namespace {

constexpr const char* kUsage =
    "usage: vpsc-solver --params FILE [--pair FILE] [--scene FILE] [--lockstep]\n"
    "  EE goal + viewpoint goal + joint states -> joint commands, camera pose, solver status.\n"
    "  --lockstep: run exactly the cycles vpsc-bag play --lockstep sends (deterministic replay of a\n"
    "  recording) instead of the timer/trigger; no wall-clock time budget per solve.\n"
    "  Params (params/nodes/solver.yaml): pair, scene, solver (objectives file), rate_hz (10-1000),\n"
    "  trigger (timer | ee_goal), ee_goal_timeout_s, viewpoint_goal_timeout_s, joint_state_timeout_s,\n"
    "  resync_tolerance_rad.\n";

int run(int argc, char** argv) {
  using namespace vpsc;
  bool lockstep = false;
  const node::ParamsFile file(node::parseCommonOptions(
      argc, argv, kUsage, node::kUsesPairAndScene,
      [&](const std::string& flag, const auto&) { return flag == "--lockstep" && (lockstep = true); }));
  const SolverNodeParams params = SolverNodeParams::load(file.map());
  const RobotPair pair = RobotPair::loadFile(file.pairFile());
  const Scene scene = Scene::loadFile(file.sceneFile());
  solver_node::SolverNode node(pair, scene, SolverParams::loadFile(params.solver_file), params, lockstep);
  return node.run();
}

}  // namespace

int main(int argc, char** argv) {
  return vpsc::node::runMain("vpsc-solver", kUsage, [&] { return run(argc, argv); });
}
