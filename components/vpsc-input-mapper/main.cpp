// vpsc-input-mapper: operator input (vpsc/operator_input: two motion controllers) -> the manipulator's EE
// goal (vpsc/ee_goal), the camera nudge (vpsc/camera_nudge) and exploration commands (vpsc/exploration), with
// the InputMapper core: clutch-engaged relative motion in the current camera view's frame. Each operator
// sample is mapped and published at once (latency); when samples pause (3 periods) the held goal is
// republished at rate_hz. The rules are InputMapperCycle's (solver/include/vpsc/input_mapper_cycle.hpp).
#include "input_mapper_node.hpp"
#include "node.hpp"
#include "vpsc/cli.hpp"

namespace {

using namespace vpsc;

cli::Command commandLine(node::CommonOptions& o) {
  return node::commandLine(
      {"vpsc-input-mapper",
       "",
       "Operator input -> EE goal, camera nudge, exploration. Params (params/nodes/input-mapper.yaml): "
       "pair,\n"
       "rate_hz, input_timeout_s, joint_state_timeout_s, mapping {translation_scale, rotation_scale,\n"
       "nudge_full_scale_m, nudge_deadband_m, exploration_full_scale_rad, exploration_deadband_rad,\n"
       "max_hand_speed_m_s}.",
       {}},
      node::kUsesPair, &o);
}

int run(const node::CommonOptions& options) {
  const node::ParamsFile file(options);
  const InputMapperNodeParams params = InputMapperNodeParams::fromYaml(file.map());
  const RobotPair pair = RobotPair::loadFile(file.pairFile());
  return InputMapperNode(pair, params).run();
}

}  // namespace

int main(int argc, char** argv) {
  node::CommonOptions options;
  const cli::Command command = commandLine(options);
  return node::runMain("vpsc-input-mapper", cli::help(command),
                       [&] { return cli::parse(command, argc, argv) ? run(options) : 0; });
}
