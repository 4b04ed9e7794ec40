// vpsc-arbiter: viewpoint-mode arbitration as a DDS component. Visibility (vpsc/visibility) + the operator's
// camera nudge (vpsc/camera_nudge) and exploration commands (vpsc/exploration) + joint states -> the
// viewpoint goal (vpsc/viewpoint_goal) at a fixed rate and the mode (vpsc/mode, on change). ArbiterCycle
// (vpsc/arbiter_cycle.hpp) decides around the ViewpointArbiter core; the ray-cast viewpoint search and the
// camera arm's recovery planning (up to ~2 s) run on a worker thread, and their answers go into the first
// update after they are ready, so the goal stream never waits. ArbiterNode (arbiter_node.hpp) is the DDS
// side.

#include "arbiter_node.hpp"
#include "vpsc/arbiter_cycle.hpp"

namespace {

constexpr const char* kUsage =
    "usage: vpsc-arbiter --params FILE [--pair FILE] [--scene FILE] [--lockstep]\n"
    "  Visibility + nudge + exploration -> viewpoint goal and mode. Params (params/nodes/arbiter.yaml):\n"
    "  pair, scene, viewpoint (the arbiter's file), rate_hz, visibility_timeout_s, operator_timeout_s,\n"
    "  joint_state_timeout_s, seed.\n"
    "  --lockstep: run exactly the updates vpsc-bag play --lockstep sends (deterministic replay of a\n"
    "  recording); the viewpoint search then runs synchronously, its answers used where the recording\n"
    "  used them.\n";

int run(int argc, char** argv) {
  using namespace vpsc;
  bool lockstep = false;
  const node::ParamsFile file(node::parseCommonOptions(
      argc, argv, kUsage, node::kUsesPairAndScene,
      [&](const std::string& flag, const auto&) { return flag == "--lockstep" && (lockstep = true); }));
  ArbiterNodeParams params = ArbiterNodeParams::load(file.map());
  params.pair_file = file.pairFile();  // --pair / --scene override the file's
  params.scene_file = file.sceneFile();
  const ViewpointParams viewpoint = ViewpointParams::loadFile(params.viewpoint_file);
  const RobotPair pair = RobotPair::loadFile(params.pair_file);
  const Scene scene = Scene::loadFile(params.scene_file);
  node::ArbiterNode(params, pair, scene, viewpoint, lockstep).run();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return vpsc::node::runMain("vpsc-arbiter", kUsage, [&] { return run(argc, argv); });
}
