// vpsc-safety-gate: the independent safety layer between the solver and the arms. Reads the solver's
// vpsc/joint_commands, checks each with safety::SafetyGate (joint limits, velocity, acceleration, exact
// collision, freshness) and forwards only those that pass on vpsc/safe_joint_commands, which the arm drivers
// (or vpsc-robot-sim) follow. An arm whose commands stop or are refused brakes within the acceleration limit
// and holds (the gate publishes the braking / holding commands itself at rate_hz); repeated violations latch
// the gate until a vpsc/safety_reset. Its state is on vpsc/safety_status. It shares nothing with the solver
// but these topics and the robot-pair and scene files.
#include <string>

#include "node.hpp"
#include "safety_gate_node.hpp"
#include "vpsc/cli.hpp"

namespace {

using namespace vpsc;

/// The two modes share one table: --params (run the gate) and --send-reset (ask a running gate to clear its
/// latch) exclude each other, and each mode's own options are refused in the other.
struct Options {
  node::CommonOptions common;
  bool send_reset = false;
  std::string by = "vpsc-safety-gate --send-reset";
  double timeout_s = 5.0;
  bool reset_option_given = false;  ///< --by or --timeout: only with --send-reset
};

cli::Command commandLine(Options& o) {
  cli::Command command = node::commandLine(
      {"vpsc-safety-gate",
       "",
       "Gate: checks vpsc/joint_commands and forwards the safe ones on vpsc/safe_joint_commands; brakes and\n"
       "holds otherwise; state on vpsc/safety_status. Params (params/nodes/safety-gate.yaml): pair, scene,\n"
       "rate_hz, joint_state_timeout_s, tracking_tolerance_rad, consistent_joint_states,\n"
       "joint_state_jitter_s, rest_velocity_rad_s, rejoin_grace_s, reset_tolerance_rad, command_timeout_s,\n"
       "max_command_age_s, velocity_tolerance, min_step_time_s, max_step_time_s, acceleration_limit_rad_s2,\n"
       "velocity_change_tolerance_rad_s, collision_clearance_m, latch {violations, window_s}.\n"
       "--send-reset: asks the running gate to clear its latch (from where it holds the arms; latched on\n"
       "tracking, from the measured joints); exits 0 once it reports unlatched, 1 if it refused or did not\n"
       "answer within --timeout.",
       {}},
      node::kUsesPairAndScene, &o.common);
  for (cli::Option& option : command.options) {
    if (option.name == "--params") option.oneOf("mode");
  }
  command.options.push_back(
      cli::flag("--send-reset", &o.send_reset, "ask the running gate to clear its latch, then exit")
          .oneOf("mode")
          .required());
  const auto remember = [&o](std::function<void(const cli::Value&)> store) {
    return [&o, store](const cli::Value& v) {
      o.reset_option_given = true;
      store(v);
    };
  };
  cli::Option by = cli::text("--by", "NAME", &o.by, "with --send-reset: who asks (in the gate's log)");
  by.storeWith(remember(by.store));
  cli::Option timeout =
      cli::number("--timeout", "S", &o.timeout_s, 0.1, 600.0, "s", "with --send-reset: how long to wait");
  timeout.storeWith(remember(timeout.store));
  command.options.push_back(std::move(by));
  command.options.push_back(std::move(timeout));
  return command;
}

int run(const Options& o) {
  if (o.send_reset) {
    if (!o.common.pair_file.empty() || !o.common.scene_file.empty()) {
      throw cli::UsageError("--pair and --scene are for the gate, not with --send-reset");
    }
    return sendSafetyReset(o.by, o.timeout_s);
  }
  if (o.reset_option_given) throw cli::UsageError("--by and --timeout go with --send-reset");
  const node::ParamsFile file(o.common);
  const safety::SafetyGateNodeParams params = safety::SafetyGateNodeParams::fromYaml(file.map());
  const RobotPair pair = RobotPair::loadFile(file.pairFile());
  const Scene scene = Scene::loadFile(file.sceneFile());
  return SafetyGateNode(pair, scene, params).run();
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  const cli::Command command = commandLine(options);
  return node::runMain("vpsc-safety-gate", cli::help(command),
                       [&] { return cli::parse(command, argc, argv) ? run(options) : 0; });
}
