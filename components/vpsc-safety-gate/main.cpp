// vpsc-safety-gate: the independent safety layer between the solver and the arms. Reads the solver's
// vpsc/joint_commands, checks each with safety::SafetyGate (joint limits, velocity, acceleration, exact
// collision, freshness) and forwards only those that pass on vpsc/safe_joint_commands, which the arm drivers
// (or vpsc-robot-sim) follow. An arm whose commands stop or are refused brakes within the acceleration limit
// and holds (the gate publishes the braking / holding commands itself at rate_hz); repeated violations latch
// the gate until a vpsc/safety_reset. Its state is on vpsc/safety_status. It shares nothing with the solver
// but these topics and the robot-pair and scene files.
#include <cmath>
#include <cstdio>
#include <sstream>
#include <thread>

#include "arms.hpp"
#include "vpsc/cli.hpp"
#include "node.hpp"
#include "safety_gate.hpp"
#include "vpsc/errors.hpp"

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

/// The command reader's history per arm. The solver's shortest cycle is 1 ms (its own clamp) and a command
/// older than max_command_age_s (0.1 s) is refused anyway, so this keeps every command of any stall after
/// which one could still be sent -- with keep-last 1 a stall lost all but the newest, and the step over the
/// gap read as a false velocity.
constexpr int kCommandHistoryDepth = 128;

struct Params {
  double rate_hz = 250.0;
  vpsc::safety::SafetyGateParams gate;
};

Params loadParams(const vpsc::node::ParamsFile& file) {
  const vpsc::YamlMap& m = file.map();
  m.allowOnly({"pair", "scene", "rate_hz", "joint_state_timeout_s", "tracking_tolerance_rad",
               "consistent_joint_states", "joint_state_jitter_s", "rest_velocity_rad_s", "rejoin_grace_s",
               "reset_tolerance_rad", "command_timeout_s", "max_command_age_s", "velocity_tolerance",
               "min_step_time_s", "max_step_time_s",
               "acceleration_limit_rad_s2", "velocity_change_tolerance_rad_s", "collision_clearance_m",
               "latch"});
  Params p;
  p.rate_hz = m.number("rate_hz", 10.0, 2000.0, " Hz");
  vpsc::safety::SafetyGateParams& g = p.gate;
  g.tick_s = 1.0 / p.rate_hz;
  g.joint_state_timeout_s = m.number("joint_state_timeout_s", 0.005, 10.0, " s");
  g.tracking_tolerance_rad = m.number("tracking_tolerance_rad", 0.01, 10.0, " rad");
  g.consistent_joint_states = m.integer("consistent_joint_states", 1, 100);
  g.joint_state_jitter_s = m.number("joint_state_jitter_s", 0.0, 1.0, " s");
  g.rest_velocity_rad_s = m.number("rest_velocity_rad_s", 0.0, 10.0, " rad/s");
  g.rejoin_grace_s = m.number("rejoin_grace_s", 0.0, 10.0, " s");
  g.reset_tolerance_rad = m.number("reset_tolerance_rad", 1e-4, 1.0, " rad");
  g.command_timeout_s = m.number("command_timeout_s", 0.005, 10.0, " s");
  g.max_command_age_s = m.number("max_command_age_s", 0.001, 10.0, " s");
  g.velocity_tolerance = m.number("velocity_tolerance", 1.0, 2.0);
  g.min_step_time_s = m.number("min_step_time_s", 1e-4, 1.0, " s");
  g.max_step_time_s = m.number("max_step_time_s", g.min_step_time_s, 1.0, " s");
  g.acceleration_limit_rad_s2 = m.number("acceleration_limit_rad_s2", 0.1, 1e4, " rad/s^2");
  g.velocity_change_tolerance_rad_s = m.number("velocity_change_tolerance_rad_s", 0.0, 1.0, " rad/s");
  g.collision_clearance_m = m.number("collision_clearance_m", 0.0, 0.5, " m");
  const vpsc::YamlMap latch = m.map("latch");
  latch.allowOnly({"violations", "window_s"});
  g.violations_to_latch = latch.integer("violations", 1, 1000);
  g.latch_window_s = latch.number("window_s", 0.01, 3600.0, " s");
  return p;
}

/// --send-reset: one reset request, then the gate's answer on vpsc/safety_status.
int sendReset(const std::string& by, double timeout_s) {
  using namespace vpsc;
  dds::Participant participant;
  dds::Writer<vpsc_msgs_SafetyReset> resets(participant, dds::topics::kSafetyReset);
  dds::Reader<vpsc_msgs_SafetyStatus> status(participant, dds::topics::kSafetyStatus);
  const auto deadline = node::SteadyClock::now() + std::chrono::duration_cast<node::SteadyClock::duration>(
                                                       std::chrono::duration<double>(timeout_s));
  auto wait = [&](const auto& done) {
    while (node::SteadyClock::now() < deadline && !dds::shutdownRequested()) {
      if (done()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  };
  if (!wait([&] { return resets.matchedReaders() > 0; })) {
    std::fprintf(stderr, "vpsc-safety-gate --send-reset: no safety gate on DDS domain %d within %.1f s\n",
                 participant.domain(), timeout_s);
    return 1;
  }
  // Repeated every 0.5 s until the gate answers: a reliable sample can still be lost while the gate's
  // reader has not matched this writer yet (discovery is not symmetric); a second request is harmless.
  vpsc_msgs_SafetyReset request{};
  const vpsc_msgs_Time first_sent = node::nowStamp();
  node::copyString(request.requested_by, by);
  bool answered = false, latched = true;
  std::string reason;
  auto last_sent = node::SteadyClock::now() - std::chrono::seconds(1);
  wait([&] {
    if (node::secondsSince(last_sent) >= 0.5) {
      node::fillHeader(request.header, "", node::nowStamp());
      resets.write(request);
      last_sent = node::SteadyClock::now();
    }
    status.take([&](const vpsc_msgs_SafetyStatus& s, const dds_sample_info_t&) {
      if (node::toNanoseconds(s.header.stamp) < node::toNanoseconds(first_sent)) return;  // from before
      answered = true;
      latched = s.latched;
      reason = s.last_reason;
    });
    return answered && !latched;
  });
  if (!answered) {
    std::fprintf(stderr, "vpsc-safety-gate --send-reset: the gate did not answer within %.1f s\n", timeout_s);
    return 1;
  }
  if (latched) {
    std::fprintf(stderr, "vpsc-safety-gate --send-reset: the gate is still latched: %s\n", reason.c_str());
    return 1;
  }
  std::printf("safety gate reset: unlatched, following commands from the measured configuration\n");
  return 0;
}

int run(int argc, char** argv) {
  using namespace vpsc;
  using node::SteadyClock;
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
    return sendReset(by, timeout_s);
  }
  const node::CommonOptions options = node::parseCommonOptions(argc, argv, kUsage);
  const node::ParamsFile file(options);
  const Params p = loadParams(file);
  const RobotPair pair = RobotPair::loadFile(file.pairFile());
  const Scene scene = Scene::loadFile(file.sceneFile());
  safety::SafetyGate gate(pair, scene, p.gate);

  dds::Participant participant;
  node::StatusReporter status(participant);
  dds::Reader<vpsc_msgs_JointCommand> commands(participant, dds::topics::kJointCommands, nullptr,
                                               kCommandHistoryDepth);
  dds::Reader<vpsc_msgs_JointState> joint_states(participant, dds::topics::kJointStates);
  dds::Reader<vpsc_msgs_SafetyReset> resets(participant, dds::topics::kSafetyReset);
  dds::Writer<vpsc_msgs_JointCommand> safe_commands(participant, dds::topics::kSafeJointCommands);
  dds::Writer<vpsc_msgs_SafetyStatus> safety_status(participant, dds::topics::kSafetyStatus);
  dds::WaitSet waitset(participant);
  waitset.attach(commands.condition());
  waitset.attach(joint_states.condition());
  waitset.attach(resets.condition());
  node::JointMessageBuilder builders[2] = {{pair, kManipulator}, {pair, kCameraArm}};

  const auto start = SteadyClock::now();
  const dds_time_t start_wall_ns = node::toNanoseconds(node::nowStamp());
  auto gateClock = [&] { return std::chrono::duration<double>(SteadyClock::now() - start).count(); };
  auto steadyAt = [&](double gate_s) {
    return start + std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(gate_s));
  };
  unsigned long long forwarded = 0, dropped_before_start = 0;
  std::string said_reason, said_waiting;
  bool status_dirty = true;
  safety::GateState published_state = safety::GateState::kWaiting;
  bool published_holding[2] = {true, true}, published_silent = false;
  long said_implausible = 0, said_foreign = 0;
  auto last_status = SteadyClock::now() - std::chrono::seconds(10);
  auto last_implausible_warning = node::longAgo();
  Eigen::VectorXd q;

  auto publishOutputs = [&] {
    for (const safety::GateOutput& out : gate.takeOutputs()) {
      if (out.forwarded) ++forwarded;
      // Stamped with the gate time it was decided at (on the wall clock), with its real-time velocity (over
      // the newest command sent at least a tick before): what the arm is asked to do in real time, whatever
      // the sender's stamps said. Stamp differences are exactly the gate's real-time steps.
      const vpsc_msgs_Time stamp =
          node::fromNanoseconds(start_wall_ns + static_cast<long long>(std::llround(out.t_s * 1e9)));
      safe_commands.write(builders[out.arm].command(out.q, out.v, stamp,
                                                    node::fromNanoseconds(out.tag.source_stamp_ns),
                                                    out.tag.cycle));
    }
  };
  auto noteReason = [&] {
    const std::string& reason = gate.lastReason();
    if (reason == said_reason) return;
    node::warn((gate.latched() ? "LATCHED: " : "refused: ") + reason);
    said_reason = reason;
    status_dirty = true;
  };
  const auto tick_period =
      std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(1.0 / p.rate_hz));
  auto next_tick = SteadyClock::now();
  node::info("guarding " + pair.name + " in scene '" + scene.name + "' on DDS domain " +
             std::to_string(participant.domain()) + ": " + dds::topics::kJointCommands.name + " -> " +
             dds::topics::kSafeJointCommands.name);

  auto wake = next_tick;
  while (waitset.waitUntil(wake)) {
    std::string error;
    joint_states.take([&](const vpsc_msgs_JointState& m, const dds_sample_info_t& info) {
      const int arm = node::armFromKey(m.arm);
      if (arm < 0 || !node::validStamp(m.header.stamp) ||
          !node::readJoints(pair, arm, m.name, m.position, &q, &error)) {
        node::warn("joint state ignored: " + (arm < 0 ? std::string("unknown arm '") + m.arm + "'"
                                              : !node::validStamp(m.header.stamp) ? "invalid stamp (nanosec " +
                                                    std::to_string(m.header.stamp.nanosec) + " >= 1e9)"
                                                                                  : error));
        return;
      }
      const bool was_latched = gate.latched();
      const safety::JointStateVerdict v =
          gate.observeJointState(arm, q, gateClock(), node::toSeconds(m.header.stamp), info.publication_handle);
      if (v == safety::JointStateVerdict::kReanchored) {
        node::warn(std::string(node::armKey(arm)) +
                   ": joint states believed again after consistent samples away from the previous ones");
      }
      if (gate.latched() && !was_latched) {
        node::log(node::Level::kError, "LATCHED: " + gate.lastReason());
        said_reason = gate.lastReason();
        status_dirty = true;
      }
    });
    if ((gate.implausibleJointStates() != said_implausible || gate.foreignJointStates() != said_foreign) &&
        node::secondsSince(last_implausible_warning) >= 1.0) {
      node::warn("joint states not believed so far: " + std::to_string(gate.implausibleJointStates()) +
                 " implausible (a jump beyond the velocity limit), " + std::to_string(gate.foreignJointStates()) +
                 " from a second writer");
      said_implausible = gate.implausibleJointStates();
      said_foreign = gate.foreignJointStates();
      last_implausible_warning = SteadyClock::now();
      status_dirty = true;
    }
    if (!gate.initialized()) {
      if (gate.startIfReady(gateClock())) {
        node::info("joint states of both arms: starting from the measured configuration" +
                   std::string(gate.inContact() ? " (" + gate.lastReason() + ")" : ""));
        status_dirty = true;
      } else {
        said_waiting = gate.notReadyToStart(gateClock());
      }
    }

    resets.take([&](const vpsc_msgs_SafetyReset& r, const dds_sample_info_t&) {
      const std::string by(r.requested_by);
      const std::string refused = gate.requestReset(gateClock());
      if (refused.empty()) {
        node::info("reset by '" + by + "': starting from the measured configuration" +
                   std::string(gate.inContact() ? " (" + gate.lastReason() + ")" : ""));
        said_reason.clear();
      } else {
        node::warn("reset from '" + by + "' refused: " + refused);
      }
      status_dirty = true;  // answer every request
    });

    commands.take([&](const vpsc_msgs_JointCommand& c, const dds_sample_info_t& info) {
      const double now = gateClock();
      if (!gate.initialized()) {
        ++dropped_before_start;  // nothing to check against yet; the arms hold where they are
        return;
      }
      const std::uint64_t writer = info.publication_handle;
      const int arm = node::armFromKey(c.arm);
      std::string why;
      if (arm < 0) {
        gate.refuseMalformed(std::string("command for unknown arm '") + c.arm + "'", now, writer);
      } else if (!node::validStamp(c.header.stamp)) {
        gate.refuseMalformed(std::string(node::armKey(arm)) + ": invalid stamp (nanosec " +
                                 std::to_string(c.header.stamp.nanosec) + " >= 1e9)",
                             now, writer);
      } else {
        safety::Command command;
        command.arm = arm;
        command.stamp_s = node::toSeconds(c.header.stamp);
        command.age_s = node::toSeconds(node::nowStamp()) - command.stamp_s;
        command.writer = writer;
        command.tag = {c.cycle, static_cast<long long>(node::toNanoseconds(c.source_stamp))};
        if (node::readJoints(pair, arm, c.name, c.position, &q, &why)) {
          command.q = q;
          gate.submit(command, now);
        } else {
          bool finite = true;
          for (uint32_t i = 0; i < c.position._length; ++i)
            finite = finite && std::isfinite(c.position._buffer[i]);
          if (finite) {
            gate.refuseMalformed(why, now, writer);
          } else {  // the gate's own check names it (and counts it) as a non-finite command
            command.q = Eigen::Map<const Eigen::VectorXd>(c.position._buffer, c.position._length);
            gate.submit(command, now);
          }
        }
      }
      noteReason();
    });

    const auto now_steady = SteadyClock::now();
    const bool tick_due = now_steady >= next_tick;
    if (tick_due) {
      next_tick += tick_period;
      if (next_tick < now_steady) next_tick = now_steady + tick_period;
      status.countCycle();
      const bool was_holding[2] = {gate.holding(kManipulator), gate.holding(kCameraArm)};
      gate.tick(gateClock());
      for (int arm = 0; arm < 2; ++arm) {
        if (gate.holding(arm) && !was_holding[arm] && !gate.latched()) {
          node::warn(std::string(node::armKey(arm)) + ": no command sent within " +
                     std::to_string(p.gate.command_timeout_s).substr(0, 5) + " s: braking to a hold");
        }
      }
    } else {
      gate.poll(gateClock());
    }
    noteReason();
    publishOutputs();
    const double release_s = gate.nextReleaseS();
    wake = std::isfinite(release_s) ? std::min(next_tick, steadyAt(release_s)) : next_tick;

    if (gate.state() != published_state || gate.holding(kManipulator) != published_holding[0] ||
        gate.holding(kCameraArm) != published_holding[1] || gate.silent() != published_silent) {
      status_dirty = true;  // the solver re-syncs on these: publish at once
    }
    if (status_dirty || node::secondsSince(last_status) >= 1.0) {
      published_state = gate.state();
      published_holding[0] = gate.holding(kManipulator);
      published_holding[1] = gate.holding(kCameraArm);
      published_silent = gate.silent();
      vpsc_msgs_SafetyStatus s{};
      node::fillHeader(s.header, "", node::nowStamp());
      s.initialized = gate.initialized();
      s.latched = gate.latched();
      s.holding_manipulator = gate.holding(kManipulator);
      s.holding_camera_arm = gate.holding(kCameraArm);
      s.forwarded = forwarded;
      s.refused = static_cast<uint64_t>(gate.violations());
      node::copyString(s.last_violation, safety::violationName(gate.lastViolation()));
      node::copyString(s.last_reason, gate.lastReason());
      switch (gate.state()) {
        case safety::GateState::kWaiting:
          s.state = vpsc_msgs_SAFETY_WAITING;
          break;
        case safety::GateState::kForwarding:
          s.state = vpsc_msgs_SAFETY_FORWARDING;
          break;
        case safety::GateState::kHolding:
          s.state = vpsc_msgs_SAFETY_HOLDING;
          break;
        case safety::GateState::kLatched:
          s.state = vpsc_msgs_SAFETY_LATCHED;
          break;
      }
      s.sending = gate.initialized() && !gate.silent();
      using V = safety::Violation;
      s.refusals.not_finite = gate.refusals(V::kNotFinite);
      s.refusals.malformed = gate.refusals(V::kMalformed);
      s.refusals.wrong_size = gate.refusals(V::kWrongSize);
      s.refusals.joint_limit = gate.refusals(V::kJointLimit);
      s.refusals.velocity = gate.refusals(V::kVelocity);
      s.refusals.acceleration = gate.refusals(V::kAcceleration);
      s.refusals.cannot_stop = gate.refusals(V::kCannotStop);
      s.refusals.collision = gate.refusals(V::kCollision);
      s.refusals.stale = gate.refusals(V::kStale);
      s.refusals.rejoin = gate.refusals(V::kRejoin);
      s.refusals.second_writer = gate.refusals(V::kSecondWriter);
      s.deferred = gate.deferred();
      s.implausible_joint_states = gate.implausibleJointStates();
      s.tracking_latches = gate.refusals(V::kTracking);
      s.brake_dead_stops = gate.brakeDeadStops();
      s.foreign_joint_states = gate.foreignJointStates();
      safety_status.write(s);
      last_status = SteadyClock::now();
      std::ostringstream msg;
      vpsc_msgs_StatusLevel level = vpsc_msgs_STATUS_OK;
      if (!gate.initialized()) {
        msg << "waiting: " << said_waiting << " (forwarding nothing)";
        level = vpsc_msgs_STATUS_WARN;
      } else if (gate.latched()) {
        msg << "LATCHED" << (gate.silent() ? " (sending nothing)" : "") << ": " << gate.lastReason()
            << " (vpsc-safety-gate --send-reset)";
        level = vpsc_msgs_STATUS_ERROR;
      } else if (s.holding_manipulator || s.holding_camera_arm) {
        msg << "holding "
            << (s.holding_manipulator && s.holding_camera_arm ? "both arms"
                : s.holding_manipulator                       ? "the manipulator"
                                                              : "the camera arm")
            << " (no fresh safe commands)";
        level = vpsc_msgs_STATUS_WARN;
      } else {
        msg << "forwarding";
      }
      msg << " | forwarded " << forwarded << ", refused " << gate.violations();
      if (gate.violations() > 0) msg << " (last: " << safety::violationName(gate.lastViolation()) << ")";
      if (gate.implausibleJointStates() > 0) msg << ", implausible joint states " << gate.implausibleJointStates();
      status.update(level, msg.str());
      status_dirty = false;
    }
    status.tick();
  }
  node::info("stopped: forwarded " + std::to_string(forwarded) + ", refused " +
             std::to_string(gate.violations()) + " commands, deferred " + std::to_string(gate.deferred()) +
             (dropped_before_start ? ", dropped " + std::to_string(dropped_before_start) + " before the start"
                                   : std::string()));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return vpsc::node::runMain("vpsc-safety-gate", kUsage, [&] { return run(argc, argv); });
}
