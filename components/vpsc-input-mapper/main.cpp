// vpsc-input-mapper: operator input (vpsc/operator_input: two motion controllers) -> the manipulator's EE
// goal (vpsc/ee_goal), the camera nudge (vpsc/camera_nudge) and exploration commands (vpsc/exploration), with
// the InputMapper core: clutch-engaged relative motion in the current camera view's frame. Each operator
// sample is mapped and published at once (latency); when samples pause (3 periods) the held goal is
// republished at rate_hz.
#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <sstream>

#include "arms.hpp"
#include "node.hpp"
#include "vpsc/input_mapping.hpp"

namespace {

constexpr const char* kUsage =
    "usage: vpsc-input-mapper --params FILE [--pair FILE]\n"
    "  Operator input -> EE goal, camera nudge, exploration. Params (params/nodes/input-mapper.yaml): pair,\n"
    "  rate_hz, input_timeout_s, joint_state_timeout_s, mapping {translation_scale, rotation_scale,\n"
    "  nudge_full_scale_m, nudge_deadband_m, exploration_full_scale_rad, exploration_deadband_rad,\n"
    "  max_hand_speed_m_s}.\n";

vpsc::ControllerSample sampleFrom(const vpsc_msgs_OperatorController& c) {
  vpsc::ControllerSample s;
  s.tracking_valid = c.tracking_valid;
  s.position_T = vpsc::node::positionOf(c.pose);
  s.orientation_T = vpsc::node::orientationOf(c.pose);  // the core rejects non-unit ones
  s.buttons = c.buttons;
  return s;
}

int run(int argc, char** argv) {
  using namespace vpsc;
  using node::SteadyClock;
  const node::ParamsFile file(node::parseCommonOptions(argc, argv, kUsage, node::kUsesPair));
  const YamlMap& m = file.map();
  m.allowOnly({"pair", "rate_hz", "input_timeout_s", "joint_state_timeout_s", "mapping"});
  const double rate_hz = m.number("rate_hz", 1.0, 1000.0, "Hz");
  const double input_timeout_s = m.number("input_timeout_s", 0.001, 10.0, "s");
  const double joint_state_timeout_s = m.number("joint_state_timeout_s", 0.001, 10.0, "s");
  InputMapper mapper(InputMappingParams::fromYaml(m.map("mapping")));
  const RobotPair pair = RobotPair::loadFile(file.pairFile());
  DualArmKinematics kin(pair);

  dds::Participant participant;
  node::StatusReporter status(participant);
  // Operator samples are mapped on Cyclone's receive thread, in a data-available listener: one thread
  // wake-up less per sample than waking this thread (the mapper's work is a few microseconds). The timer
  // work below runs under the same lock.
  std::mutex mutex;
  // The listener can fire as soon as the reader exists -- with an operator already streaming, before the
  // step below is assigned (calling the empty std::function aborted a restarted mapper under load). It
  // calls the step only once it is armed; samples that arrived before wait in the reader for the next one.
  struct StepHook {
    std::function<void()> step;
    std::atomic<bool> armed{false};
  } hook;
  struct ListenerDeleter {
    void operator()(dds_listener_t* l) const { dds_delete_listener(l); }
  };
  std::unique_ptr<dds_listener_t, ListenerDeleter> listener(dds_create_listener(&hook));
  dds_lset_data_available(listener.get(), [](dds_entity_t, void* arg) {
    StepHook* h = static_cast<StepHook*>(arg);
    if (h->armed.load(std::memory_order_acquire)) h->step();
  });
  dds::Reader<vpsc_msgs_OperatorInput> operator_input(participant, dds::topics::kOperatorInput,
                                                      listener.get());
  dds::Reader<vpsc_msgs_JointState> joint_states(participant, dds::topics::kJointStates);
  dds::Writer<vpsc_msgs_EndEffectorGoal> ee_goal(participant, dds::topics::kEeGoal);
  dds::Writer<vpsc_msgs_CameraNudge> nudge(participant, dds::topics::kCameraNudge);
  dds::Writer<vpsc_msgs_ExplorationCommand> exploration(participant, dds::topics::kExploration);
  dds::WaitSet waitset(participant);  // the republish timer only
  node::JointStateCache measured(pair);
  const auto period =
      std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(1.0 / rate_hz));
  auto next = SteadyClock::now() + period;
  SteadyClock::time_point input_at = node::longAgo();
  dds_instance_handle_t followed_writer = 0;  // one operator at a time: the writer being followed
  SteadyClock::time_point ignored_at = node::longAgo();
  const auto t0 = SteadyClock::now();
  std::string error;
  node::info("mapping operator input for " + pair.name + " on DDS domain " +
             std::to_string(participant.domain()));

  auto publish = [&](const MapperOutput& out, const vpsc_msgs_Time& source) {
    const vpsc_msgs_Time stamp = node::nowStamp();
    vpsc_msgs_EndEffectorGoal g{};
    node::fillHeader(g.header, "world", stamp);
    g.pose = node::toMsg(out.goal.position_W, out.goal.orientation_W);
    g.engaged = out.engaged;
    g.source_stamp = source;
    ee_goal.write(g);
    vpsc_msgs_CameraNudge n{};
    node::fillHeader(n.header, "camera_optical", stamp);
    n.direction = node::toMsg(out.nudge_camera);
    nudge.write(n);
    vpsc_msgs_ExplorationCommand e{};
    node::fillHeader(e.header, "camera_optical", stamp);
    e.enabled = out.exploration;
    e.target_velocity = node::toMsg(out.exploration_velocity_camera);
    exploration.write(e);
    status.countCycle();
  };

  bool ready = false;  // the listener waits until everything it uses is constructed
  hook.step = [&] {
    std::lock_guard<std::mutex> lock(mutex);
    if (!ready) return;
    joint_states.take([&](const vpsc_msgs_JointState& js, const dds_sample_info_t&) {
      if (!measured.add(js, &error)) status.set(vpsc_msgs_STATUS_WARN, "joint state ignored: " + error);
    });
    status.tick();
    const bool joints_ok = measured.complete() && measured.ageSeconds() <= joint_state_timeout_s;
    if (joints_ok) {
      kin.update(measured.theta());
      if (!mapper.initialized()) {
        EeGoal start;
        start.position_W = kin.p_W_tip;
        start.orientation_W = Eigen::Quaterniond(kin.R_W_tip);
        mapper.reset(start);
        node::info("EE goal starts at the manipulator's pose");
      }
    }
    bool mapped = false;
    operator_input.take([&](const vpsc_msgs_OperatorInput& in, const dds_sample_info_t& info) {
      // One operator at a time: samples from a second writer are ignored until the first one has been
      // silent for input_timeout_s (two interleaved hands would look like tracking glitches).
      if (followed_writer != 0 && info.publication_handle != followed_writer &&
          node::secondsSince(input_at) <= input_timeout_s) {
        ignored_at = SteadyClock::now();
        return;
      }
      if (followed_writer != 0 && info.publication_handle != followed_writer) {
        node::warn("following another operator input writer (the previous one went silent)");
      }
      followed_writer = info.publication_handle;
      input_at = SteadyClock::now();
      if (!mapper.initialized()) return;
      MapperInput mi;
      mi.time_s = std::chrono::duration<double>(input_at - t0).count();
      mi.controllers[0] = sampleFrom(in.controllers[0]);
      mi.controllers[1] = sampleFrom(in.controllers[1]);
      mi.R_W_camera = kin.R_W_camera;
      if (!joints_ok) mi.controllers[0].tracking_valid = false;  // no camera frame to map into: hold
      publish(mapper.update(mi), in.header.stamp);
      mapped = true;
    });
    if (!mapper.initialized()) {
      status.set(vpsc_msgs_STATUS_WARN, "waiting for joint states of both arms");
      return;
    }
    const auto now = SteadyClock::now();
    const bool input_stale = node::secondsSince(input_at) > input_timeout_s;
    if (input_stale && mapper.output().engaged) {
      MapperInput
          lost;  // both controllers invalid: disengages, the goal holds, the clutch must be re-pressed
      mapper.update(lost);
    }
    // Republish the held goal only once operator samples have paused for three periods: an extra goal just
    // before a real one would start the solver's cycle early and make the real one wait for the next.
    if (mapped) {
      next = now + 3 * period;
    } else if (now >= next) {
      publish(mapper.output(), vpsc_msgs_Time{0, 0});
      next = std::max(next + period, now);
    }
    std::string why = input_stale ? "no operator input: EE goal held" : mapper.output().status;
    if (why.empty() && node::secondsSince(ignored_at) < 1.0) why = "ignoring a second operator input writer";
    if (!joints_ok) why = "joint states stale: EE goal held";
    status.set(why.empty() ? vpsc_msgs_STATUS_OK : vpsc_msgs_STATUS_WARN,
               why.empty() ? (mapper.output().engaged ? "engaged" : "clutch released") : why);
  };
  hook.armed.store(true, std::memory_order_release);
  {
    std::lock_guard<std::mutex> lock(mutex);
    ready = true;
  }
  for (;;) {
    SteadyClock::time_point wake;
    {
      std::lock_guard<std::mutex> lock(mutex);  // the listener moves `next` when it maps a sample
      wake = next;
    }
    if (!waitset.waitUntil(wake)) break;
    hook.step();
  }
  {
    std::lock_guard<std::mutex> lock(mutex);
    ready = false;  // no more mapping from the listener while this thread shuts down
  }
  node::info("stopped after " + std::to_string(status.cycles()) + " goals");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return vpsc::node::runMain("vpsc-input-mapper", kUsage, [&] { return run(argc, argv); });
}
