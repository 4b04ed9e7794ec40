#include "safety_gate_node.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <thread>

namespace vpsc {

namespace {

/// The command reader's history per arm. The solver's shortest cycle is 1 ms (its own clamp) and a command
/// older than max_command_age_s (0.1 s) is refused anyway, so this keeps every command of any stall after
/// which one could still be sent -- with keep-last 1 a stall lost all but the newest, and the step over the
/// gap read as a false velocity.
constexpr int kCommandHistoryDepth = 128;

std::string invalidStamp(const vpsc_msgs_Time& t) {
  return "invalid stamp (nanosec " + std::to_string(t.nanosec) + " >= 1e9)";
}

node::Level levelOf(safety::GateNotice::Level level) {
  switch (level) {
    case safety::GateNotice::Level::kInfo:
      return node::Level::kInfo;
    case safety::GateNotice::Level::kWarn:
      return node::Level::kWarn;
    case safety::GateNotice::Level::kError:
      break;
  }
  return node::Level::kError;
}

vpsc_msgs_SafetyState stateOf(safety::GateState state) {
  switch (state) {
    case safety::GateState::kWaiting:
      return vpsc_msgs_SAFETY_WAITING;
    case safety::GateState::kForwarding:
      return vpsc_msgs_SAFETY_FORWARDING;
    case safety::GateState::kHolding:
      return vpsc_msgs_SAFETY_HOLDING;
    case safety::GateState::kLatched:
      break;
  }
  return vpsc_msgs_SAFETY_LATCHED;
}

/// The component-status line: what the gate does, then its counts.
std::string statusText(const safety::GateStatus& s, vpsc_msgs_StatusLevel* level) {
  std::ostringstream msg;
  *level = vpsc_msgs_STATUS_OK;
  if (!s.initialized) {
    msg << "waiting: " << s.waiting_for << " (forwarding nothing)";
    *level = vpsc_msgs_STATUS_WARN;
  } else if (s.latched) {
    msg << "LATCHED" << (s.silent ? " (sending nothing)" : "") << ": " << s.last_reason
        << " (vpsc-safety-gate --send-reset)";
    *level = vpsc_msgs_STATUS_ERROR;
  } else if (s.holding[kManipulator] || s.holding[kCameraArm]) {
    msg << "holding "
        << (s.holding[kManipulator] && s.holding[kCameraArm] ? "both arms"
            : s.holding[kManipulator]                        ? "the manipulator"
                                                             : "the camera arm")
        << " (no fresh safe commands)";
    *level = vpsc_msgs_STATUS_WARN;
  } else {
    msg << "forwarding";
  }
  msg << " | forwarded " << s.forwarded << ", refused " << s.refused;
  if (s.refused > 0) msg << " (last: " << safety::violationName(s.last_violation) << ")";
  if (s.implausible_joint_states > 0) msg << ", implausible joint states " << s.implausible_joint_states;
  return msg.str();
}

}  // namespace

SafetyGateNode::SafetyGateNode(const RobotPair& pair, const Scene& scene,
                               const safety::SafetyGateNodeParams& params)
    : pair_(pair),
      scene_(scene),
      cycle_(pair, scene, params),
      status_(participant_),
      commands_(participant_, dds::topics::kJointCommands, nullptr, kCommandHistoryDepth),
      joint_states_(participant_, dds::topics::kJointStates),
      resets_(participant_, dds::topics::kSafetyReset),
      safe_commands_(participant_, dds::topics::kSafeJointCommands),
      safety_status_(participant_, dds::topics::kSafetyStatus),
      waitset_(participant_),
      builders_{{pair, kManipulator}, {pair, kCameraArm}} {
  waitset_.attach(commands_.condition());
  waitset_.attach(joint_states_.condition());
  waitset_.attach(resets_.condition());
}

double SafetyGateNode::gateClock() const {
  return std::chrono::duration<double>(node::SteadyClock::now() - start_).count();
}

void SafetyGateNode::takeJointStates() {
  std::string error;
  joint_states_.take([&](const vpsc_msgs_JointState& m, const dds_sample_info_t& info) {
    const int arm = node::armFromKey(m.arm);
    if (arm < 0 || !node::validStamp(m.header.stamp) ||
        !node::readJoints(pair_, arm, m.name, m.position, &q_, &error)) {
      node::warn("joint state ignored: " + (arm < 0 ? "unknown arm '" + std::string(m.arm) + "'"
                                            : !node::validStamp(m.header.stamp) ? invalidStamp(m.header.stamp)
                                                                                : error));
      return;
    }
    cycle_.onJointState({arm, q_, node::toSeconds(m.header.stamp), info.publication_handle}, gateClock());
    logNotices();
  });
}

void SafetyGateNode::takeResets() {
  resets_.take([&](const vpsc_msgs_SafetyReset& r, const dds_sample_info_t&) {
    cycle_.onReset(std::string(r.requested_by), gateClock());
    logNotices();
  });
}

void SafetyGateNode::takeCommands() {
  commands_.take([&](const vpsc_msgs_JointCommand& c, const dds_sample_info_t& info) {
    const double now = gateClock();
    safety::ReceivedCommand received;
    safety::Command& command = received.command;
    command.writer = info.publication_handle;
    const int arm = node::armFromKey(c.arm);
    if (arm < 0) {
      received.unreadable = std::string("command for unknown arm '") + c.arm + "'";
    } else if (!node::validStamp(c.header.stamp)) {
      received.unreadable = std::string(node::armKey(arm)) + ": " + invalidStamp(c.header.stamp);
    } else {
      command.arm = arm;
      command.stamp_s = node::toSeconds(c.header.stamp);
      command.age_s = node::toSeconds(node::nowStamp()) - command.stamp_s;
      command.tag = {c.cycle, static_cast<long long>(node::toNanoseconds(c.source_stamp))};
      std::string why;
      if (node::readJoints(pair_, arm, c.name, c.position, &q_, &why)) {
        command.q = q_;
      } else {
        bool finite = true;
        for (uint32_t i = 0; i < c.position._length; ++i)
          finite = finite && std::isfinite(c.position._buffer[i]);
        if (finite) {
          received.unreadable = why;
        } else {  // the gate's own check names it (and counts it) as a non-finite command
          command.q = Eigen::Map<const Eigen::VectorXd>(c.position._buffer, c.position._length);
        }
      }
    }
    cycle_.onCommand(received, now);
    logNotices();
  });
}

void SafetyGateNode::publishOutputs() {
  for (const safety::GateOutput& out : cycle_.takeOutputs()) {
    // Stamped with the gate time it was decided at (on the wall clock), with its real-time velocity (over
    // the newest command sent at least a tick before): what the arm is asked to do in real time, whatever
    // the sender's stamps said. Stamp differences are exactly the gate's real-time steps.
    const vpsc_msgs_Time stamp =
        node::fromNanoseconds(start_wall_ns_ + static_cast<long long>(std::llround(out.t_s * 1e9)));
    safe_commands_.write(builders_[out.arm].command(
        out.q, out.v, stamp, node::fromNanoseconds(out.tag.source_stamp_ns), out.tag.cycle));
  }
}

void SafetyGateNode::publishStatus(double now_s) {
  const safety::GateStatus g = cycle_.publishStatus(now_s);
  vpsc_msgs_SafetyStatus s{};
  node::fillHeader(s.header, "", node::nowStamp());
  s.initialized = g.initialized;
  s.latched = g.latched;
  s.holding_manipulator = g.holding[kManipulator];
  s.holding_camera_arm = g.holding[kCameraArm];
  s.forwarded = g.forwarded;
  s.refused = static_cast<uint64_t>(g.refused);
  node::copyString(s.last_violation, safety::violationName(g.last_violation));
  node::copyString(s.last_reason, g.last_reason);
  s.state = stateOf(g.state);
  s.sending = g.sending();
  using V = safety::Violation;
  auto refusals = [&](V v) { return g.refusals[static_cast<int>(v)]; };
  s.refusals.not_finite = refusals(V::kNotFinite);
  s.refusals.malformed = refusals(V::kMalformed);
  s.refusals.wrong_size = refusals(V::kWrongSize);
  s.refusals.joint_limit = refusals(V::kJointLimit);
  s.refusals.velocity = refusals(V::kVelocity);
  s.refusals.acceleration = refusals(V::kAcceleration);
  s.refusals.cannot_stop = refusals(V::kCannotStop);
  s.refusals.collision = refusals(V::kCollision);
  s.refusals.stale = refusals(V::kStale);
  s.refusals.rejoin = refusals(V::kRejoin);
  s.refusals.second_writer = refusals(V::kSecondWriter);
  s.deferred = g.deferred;
  s.implausible_joint_states = g.implausible_joint_states;
  s.tracking_latches = refusals(V::kTracking);
  s.brake_dead_stops = g.brake_dead_stops;
  s.foreign_joint_states = g.foreign_joint_states;
  safety_status_.write(s);
  vpsc_msgs_StatusLevel level;
  const std::string text = statusText(g, &level);
  status_.update(level, text);
}

void SafetyGateNode::logNotices() {
  for (const safety::GateNotice& n : cycle_.takeNotices()) node::log(levelOf(n.level), n.text);
}

int SafetyGateNode::run() {
  using node::SteadyClock;
  start_ = SteadyClock::now();
  start_wall_ns_ = node::toNanoseconds(node::nowStamp());
  node::info("guarding " + pair_.name + " in scene '" + scene_.name + "' on DDS domain " +
             std::to_string(participant_.domain()) + ": " + dds::topics::kJointCommands.name + " -> " +
             dds::topics::kSafeJointCommands.name);
  auto wake = start_;  // the first tick is due at once
  while (waitset_.waitUntil(wake)) {
    takeJointStates();
    cycle_.startIfReady(gateClock());
    logNotices();
    takeResets();
    takeCommands();
    if (cycle_.step(gateClock())) status_.countCycle();
    logNotices();
    publishOutputs();
    wake = start_ + std::chrono::duration_cast<SteadyClock::duration>(
                        std::chrono::duration<double>(cycle_.nextWakeS()));
    const double now = gateClock();
    if (cycle_.statusDue(now)) publishStatus(now);
    status_.tick();
  }
  const safety::SafetyGate& gate = cycle_.gate();
  node::info("stopped: forwarded " + std::to_string(cycle_.forwarded()) + ", refused " +
             std::to_string(gate.violations()) + " commands, deferred " + std::to_string(gate.deferred()) +
             (cycle_.droppedBeforeStart()
                  ? ", dropped " + std::to_string(cycle_.droppedBeforeStart()) + " before the start"
                  : std::string()));
  return 0;
}

int sendSafetyReset(const std::string& by, double timeout_s) {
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

}  // namespace vpsc
