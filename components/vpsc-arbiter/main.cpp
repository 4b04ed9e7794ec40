// vpsc-arbiter: viewpoint-mode arbitration as a DDS component. Visibility (vpsc/visibility) + the operator's
// camera nudge (vpsc/camera_nudge) and exploration commands (vpsc/exploration) + joint states -> the
// viewpoint goal (vpsc/viewpoint_goal) at a fixed rate and the mode (vpsc/mode, on change). ArbiterCycle
// (vpsc/arbiter_cycle.hpp) decides around the ViewpointArbiter core; the ray-cast viewpoint search and the
// camera arm's recovery planning (up to ~2 s) run on a worker thread, and their answers go into the first
// update after they are ready, so the goal stream never waits. ArbiterNode (arbiter_node.hpp) is the DDS
// side.

#include "arbiter_node.hpp"
#include "node.hpp"
#include "vpsc/arbiter_cycle.hpp"
#include "vpsc/cli.hpp"

namespace {

using namespace vpsc;

struct Options {
  node::CommonOptions common;
  bool lockstep = false;
};

cli::Command commandLine(Options& o) {
  return node::commandLine(
      {"vpsc-arbiter",
       "",
       "Visibility + nudge + exploration -> viewpoint goal and mode. Params (params/nodes/arbiter.yaml):\n"
       "pair, scene, viewpoint (the arbiter's file), rate_hz, visibility_timeout_s, operator_timeout_s,\n"
       "joint_state_timeout_s, seed.",
       {cli::flag("--lockstep", &o.lockstep,
                  "run exactly the updates vpsc-bag play --lockstep sends (deterministic replay of a "
                  "recording); the viewpoint search then runs synchronously, its answers used where the "
                  "recording used them")}},
      node::kUsesPairAndScene, &o.common);
}

int run(const Options& options) {
  const node::ParamsFile file(options.common);
  ArbiterNodeParams params = ArbiterNodeParams::load(file.map());
  params.pair_file = file.pairFile();  // --pair / --scene override the file's
  params.scene_file = file.sceneFile();
  const ViewpointParams viewpoint = ViewpointParams::loadFile(params.viewpoint_file);
  const RobotPair pair = RobotPair::loadFile(params.pair_file);
  const Scene scene = Scene::loadFile(params.scene_file);
  node::ArbiterNode(params, pair, scene, viewpoint, options.lockstep).run();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  const cli::Command command = commandLine(options);
  return node::runMain("vpsc-arbiter", cli::help(command),
                       [&] { return cli::parse(command, argc, argv) ? run(options) : 0; });
}
