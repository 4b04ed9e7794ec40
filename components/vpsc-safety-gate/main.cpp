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
#include "cli.hpp"
#include "node.hpp"
#include "safety_gate.hpp"
#include "vpsc/errors.hpp"

namespace {

constexpr const char* kUsage =
    "usage: vpsc-safety-gate --params FILE [--pair FILE] [--scene FILE]\n"
    "       vpsc-safety-gate --send-reset [--by NAME] [--timeout S]\n"
    "  Gate: checks vpsc/joint_commands and forwards the safe ones on vpsc/safe_joint_commands; brakes and\n"
    "  holds otherwise; state on vpsc/safety_status. Params (params/nodes/safety-gate.yaml): pair, scene,\n"
    "  rate_hz, joint_state_timeout_s, tracking_tolerance_rad, command_timeout_s, max_command_age_s,\n"
    "  velocity_tolerance, min_step_time_s, max_step_time_s, acceleration_limit_rad_s2,\n"
    "  velocity_change_tolerance_rad_s, collision_clearance_m, latch {violations, window_s}.\n"
    "  --send-reset: asks the running gate to clear its latch (restarting from the measured joints);\n"
    "  exits 0  once it reports unlatched, 1 if it refused or did not answer within --timeout (default 5 "
    "s).\n";

struct Params {
  double rate_hz = 250.0, joint_state_timeout_s = 0.1, tracking_tolerance_rad = 0.25;
  vpsc::safety::SafetyGateParams gate;
};

Params loadParams(const vpsc::node::ParamsFile& file) {
  const vpsc::YamlMap& m = file.map();
  m.allowOnly({"pair", "scene", "rate_hz", "joint_state_timeout_s", "tracking_tolerance_rad",
               "command_timeout_s", "max_command_age_s", "velocity_tolerance", "min_step_time_s",
               "max_step_time_s", "acceleration_limit_rad_s2", "velocity_change_tolerance_rad_s",
               "collision_clearance_m", "latch"});
  Params p;
  p.rate_hz = m.number("rate_hz", 10.0, 2000.0, " Hz");
  p.joint_state_timeout_s = m.number("joint_state_timeout_s", 0.005, 10.0, " s");
  p.tracking_tolerance_rad = m.number("tracking_tolerance_rad", 0.01, 10.0, " rad");
  vpsc::safety::SafetyGateParams& g = p.gate;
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
  dds::Reader<vpsc_msgs_JointCommand> commands(participant, dds::topics::kJointCommands);
  dds::Reader<vpsc_msgs_JointState> joint_states(participant, dds::topics::kJointStates);
  dds::Reader<vpsc_msgs_SafetyReset> resets(participant, dds::topics::kSafetyReset);
  dds::Writer<vpsc_msgs_JointCommand> safe_commands(participant, dds::topics::kSafeJointCommands);
  dds::Writer<vpsc_msgs_SafetyStatus> safety_status(participant, dds::topics::kSafetyStatus);
  dds::WaitSet waitset(participant);
  waitset.attach(commands.condition());
  waitset.attach(resets.condition());
  node::JointMessageBuilder builders[2] = {{pair, kManipulator}, {pair, kCameraArm}};
  node::JointStateCache measured(pair);

  const auto start = SteadyClock::now();
  auto gateClock = [&] { return std::chrono::duration<double>(SteadyClock::now() - start).count(); };
  unsigned long long forwarded = 0, refused = 0, dropped_before_start = 0;
  std::string last_violation = "none", last_reason, said_reason;
  bool status_dirty = true, published_holding[2] = {true, true}, published_latched = false;
  auto last_status = SteadyClock::now() - std::chrono::seconds(10);
  Eigen::VectorXd q;

  auto publishSafe = [&](int arm, const vpsc_msgs_Time& stamp, const vpsc_msgs_Time& source,
                         unsigned long long cycle) {
    safe_commands.write(builders[arm].command(gate.safe(arm), gate.safeVelocity(arm), stamp, source, cycle));
  };
  auto noteRefusal = [&](const safety::GateDecision& d) {
    ++refused;
    last_violation = safety::violationName(d.violation);
    last_reason = gate.latched() ? gate.lastReason() : d.reason;
    if (last_reason != said_reason) node::warn("refused: " + last_reason);
    said_reason = last_reason;
    status_dirty = true;
  };
  auto startFromMeasured = [&](const std::string& why) {
    gate.reset(measured.theta(), gateClock());
    node::info(why + ": starting from the measured configuration");
    said_reason.clear();
    status_dirty = true;
  };
  const auto tick_period =
      std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(1.0 / p.rate_hz));
  auto next_tick = SteadyClock::now();
  node::info("guarding " + pair.name + " in scene '" + scene.name + "' on DDS domain " +
             std::to_string(participant.domain()) + ": " + dds::topics::kJointCommands.name + " -> " +
             dds::topics::kSafeJointCommands.name);

  while (waitset.waitUntil(next_tick)) {
    std::string error;
    joint_states.take([&](const vpsc_msgs_JointState& m, const dds_sample_info_t&) {
      if (!measured.add(m, &error)) node::warn("joint state ignored: " + error);
    });
    const bool measured_fresh = measured.complete() && measured.ageSeconds() <= p.joint_state_timeout_s;
    if (!gate.initialized() && measured_fresh) startFromMeasured("joint states of both arms");
    // The arms far from where the gate has them (a restarted driver, an arm moved by hand): commanding them
    // back would be a motion nobody planned. Hold where they are, latched.
    if (gate.initialized() && !gate.latched() && measured_fresh) {
      double worst = 0.0;
      int worst_arm = 0;
      for (int arm = 0; arm < 2; ++arm) {
        const int offset = arm == kManipulator ? 0 : pair.manipulatorDof();
        const double e =
            (measured.theta().segment(offset, gate.safe(arm).size()) - gate.safe(arm)).cwiseAbs().maxCoeff();
        if (e > worst) worst = e, worst_arm = arm;
      }
      if (worst > p.tracking_tolerance_rad) {
        std::ostringstream why;
        why.precision(3);
        why << node::armKey(worst_arm) << " measured " << worst << " rad from the safe command (tolerance "
            << p.tracking_tolerance_rad << " rad; a restarted driver or an arm moved by hand?)";
        gate.reset(measured.theta(), gateClock());
        gate.latch(why.str());
        ++refused;
        last_violation = "tracking";
        last_reason = gate.lastReason();
        node::log(node::Level::kError, last_reason + "; holding where the arms are");
        status_dirty = true;
      }
    }

    resets.take([&](const vpsc_msgs_SafetyReset& r, const dds_sample_info_t&) {
      const std::string by(r.requested_by);
      const bool at_rest = gate.holding(kManipulator) && gate.holding(kCameraArm) &&
                           gate.safeVelocity(kManipulator).isZero(0.0) &&
                           gate.safeVelocity(kCameraArm).isZero(0.0);
      if (!gate.latched() && !at_rest) {
        node::warn("reset from '" + by + "' ignored: not latched and the arms are moving");
      } else if (!measured_fresh) {
        node::warn("reset from '" + by + "' refused: no fresh joint states of both arms");
      } else {
        startFromMeasured("reset by '" + by + "'");
        last_violation = "none";
        last_reason.clear();
      }
      status_dirty = true;  // answer every request
    });

    commands.take([&](const vpsc_msgs_JointCommand& c, const dds_sample_info_t&) {
      const double now = gateClock();
      if (!gate.initialized()) {
        ++dropped_before_start;  // nothing to check against yet; the arms hold where they are
        return;
      }
      const int arm = node::armFromKey(c.arm);
      std::string why;
      if (arm < 0) {
        noteRefusal(gate.refuseMalformed(std::string("command for unknown arm '") + c.arm + "'", now));
        return;
      }
      const double stamp_s = node::toSeconds(c.header.stamp);
      const double age_s = node::toSeconds(node::nowStamp()) - stamp_s;
      if (!node::readJoints(pair, arm, c.name, c.position, &q, &why)) {
        bool finite = true;
        for (uint32_t i = 0; i < c.position._length; ++i)
          finite = finite && std::isfinite(c.position._buffer[i]);
        if (finite) {
          noteRefusal(gate.refuseMalformed(why, now));
        } else {  // the gate's own check names it (and counts it) as a non-finite command
          q = Eigen::Map<const Eigen::VectorXd>(c.position._buffer, c.position._length);
          noteRefusal(gate.submit(arm, q, now, stamp_s, age_s));
        }
        return;
      }
      const safety::GateDecision d = gate.submit(arm, q, now, stamp_s, age_s);
      if (!d.forwarded) {
        noteRefusal(d);
        return;
      }
      ++forwarded;
      publishSafe(arm, c.header.stamp, c.source_stamp, c.cycle);
    });

    const auto now_steady = SteadyClock::now();
    const bool tick_due = now_steady >= next_tick;
    if (tick_due) {
      next_tick += tick_period;
      if (next_tick < now_steady) next_tick = now_steady + tick_period;
      status.countCycle();
    }
    if (tick_due && gate.initialized()) {
      const bool was_holding[2] = {gate.holding(kManipulator), gate.holding(kCameraArm)};
      gate.tick(gateClock());
      const vpsc_msgs_Time stamp = node::nowStamp();
      for (int arm = 0; arm < 2; ++arm) {
        if (!gate.holding(arm)) continue;
        publishSafe(arm, stamp, vpsc_msgs_Time{0, 0}, 0);  // the drivers need a steady stream while holding
        if (!was_holding[arm]) {
          node::warn(std::string(node::armKey(arm)) + ": no command within " +
                     std::to_string(p.gate.command_timeout_s).substr(0, 5) + " s: braking to a hold");
          status_dirty = true;
        }
      }
    }

    if (gate.holding(kManipulator) != published_holding[0] ||
        gate.holding(kCameraArm) != published_holding[1] || gate.latched() != published_latched) {
      status_dirty = true;  // the solver re-syncs on these: publish at once
    }
    if (status_dirty || node::secondsSince(last_status) >= 1.0) {
      published_holding[0] = gate.holding(kManipulator);
      published_holding[1] = gate.holding(kCameraArm);
      published_latched = gate.latched();
      vpsc_msgs_SafetyStatus s{};
      node::fillHeader(s.header, "", node::nowStamp());
      s.initialized = gate.initialized();
      s.latched = gate.latched();
      s.holding_manipulator = gate.holding(kManipulator);
      s.holding_camera_arm = gate.holding(kCameraArm);
      s.forwarded = forwarded;
      s.refused = refused;
      node::copyString(s.last_violation, last_violation);
      node::copyString(s.last_reason, last_reason);
      safety_status.write(s);
      last_status = SteadyClock::now();
      std::ostringstream msg;
      vpsc_msgs_StatusLevel level = vpsc_msgs_STATUS_OK;
      if (!gate.initialized()) {
        msg << "waiting for joint states of both arms (forwarding nothing)";
        level = vpsc_msgs_STATUS_WARN;
      } else if (gate.latched()) {
        msg << "LATCHED: " << last_reason << " (vpsc-safety-gate --send-reset)";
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
      msg << " | forwarded " << forwarded << ", refused " << refused;
      if (refused > 0) msg << " (last: " << last_violation << ")";
      status.update(level, msg.str());
      status_dirty = false;
    }
    status.tick();
  }
  node::info("stopped: forwarded " + std::to_string(forwarded) + ", refused " + std::to_string(refused) +
             " commands" +
             (dropped_before_start ? ", dropped " + std::to_string(dropped_before_start) + " before the start"
                                   : std::string()));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return vpsc::node::runMain("vpsc-safety-gate", kUsage, [&] { return run(argc, argv); });
}
