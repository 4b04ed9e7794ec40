// vpsc-safety-gate: the independent safety layer between the solver and the arms. Reads the solver's
// vpsc/joint_commands, checks each with safety::SafetyGate (joint limits, velocity, acceleration, exact
// collision, freshness) and forwards only those that pass on vpsc/safe_joint_commands, which the arm drivers
// (or vpsc-robot-sim) follow. An arm whose commands stop or are refused brakes within the acceleration limit
// and holds (the gate publishes the braking / holding commands itself at rate_hz); repeated violations latch
// the gate until a vpsc/safety_reset. Its state is on vpsc/safety_status. It shares nothing with the solver
// but these topics and the robot-pair and scene files.
#include <string>

#include "vpsc/cli.hpp"
#include "node.hpp"
#include "safety_gate_node.hpp"

namespace {

constexpr const char* kUsage =
    "usage: vpsc-safety-gate --params FILE [--pair FILE] [--scene FILE]\n"
    "       vpsc-safety-gate --send-reset [--by NAME] [--timeout S]\n"
    "  Gate: checks vpsc/joint_commands and forwards the safe ones on vpsc/safe_joint_commands; brakes and\n"
    "  holds otherwise; state on vpsc/safety_status. Params (params/nodes/safety-gate.yaml): pair, scene,\n"
    "  rate_hz, joint_state_timeout_s, tracking_tolerance_rad, consistent_joint_states,\n"
    "  joint_state_jitter_s, rest_velocity_rad_s, rejoin_grace_s, reset_tolerance_rad, command_timeout_s,\n"
    "  max_command_age_s, velocity_tolerance, min_step_time_s, max_step_time_s, acceleration_limit_rad_s2,\n"
    "  velocity_change_tolerance_rad_s, collision_clearance_m, latch {violations, window_s}.\n"
    "  --send-reset: asks the running gate to clear its latch (from where it holds the arms; latched on\n"
    "  tracking, from the measured joints);\n"
    "  exits 0  once it reports unlatched, 1 if it refused or did not answer within --timeout (default 5 "
    "s).\n";

int run(int argc, char** argv) {
  using namespace vpsc;
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) != "--send-reset") continue;
    std::string by = "vpsc-safety-gate --send-reset";
    double timeout_s = 5.0;
    cli::Args args(argc, argv);
    while (!args.done()) {
      const std::string a = args.next();
      if (a == "--send-reset") continue;
      if (a == "--by") {
        by = args.value(a);
      } else if (a == "--timeout") {
        timeout_s = cli::parseNumber(a, args.value(a), 0.1, 600.0);
      } else {
        throw cli::UsageError("unknown option '" + a + "' with --send-reset (see --help)");
      }
    }
    return sendSafetyReset(by, timeout_s);
  }
  const node::ParamsFile file(node::parseCommonOptions(argc, argv, kUsage));
  const safety::SafetyGateNodeParams params = safety::SafetyGateNodeParams::fromYaml(file.map());
  const RobotPair pair = RobotPair::loadFile(file.pairFile());
  const Scene scene = Scene::loadFile(file.sceneFile());
  return SafetyGateNode(pair, scene, params).run();
}

}  // namespace

int main(int argc, char** argv) {
  return vpsc::node::runMain("vpsc-safety-gate", kUsage, [&] { return run(argc, argv); });
}
