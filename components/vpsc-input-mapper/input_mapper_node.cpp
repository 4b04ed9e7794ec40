#include "input_mapper_node.hpp"

#include <limits>
#include <string>

namespace vpsc {

namespace {
ControllerSample sampleFrom(const vpsc_msgs_OperatorController& c) {
  ControllerSample s;
  s.tracking_valid = c.tracking_valid;
  s.position_T = node::positionOf(c.pose);
  s.orientation_T = node::orientationOf(c.pose);  // the core rejects non-unit ones
  s.buttons = c.buttons;
  return s;
}
}  // namespace

dds_listener_t* InputMapperNode::makeListener(InputMapperNode* self) {
  dds_listener_t* listener = dds_create_listener(self);
  dds_lset_data_available(listener, [](dds_entity_t, void* arg) {
    auto* node = static_cast<InputMapperNode*>(arg);
    if (node->armed_.load(std::memory_order_acquire)) node->step();
  });
  return listener;
}

InputMapperNode::InputMapperNode(const RobotPair& pair, const InputMapperNodeParams& params)
    : pair_(pair),
      t0_(node::SteadyClock::now()),
      cycle_(pair, params, 0.0),
      status_(participant_),
      listener_(makeListener(this)),
      operator_input_(participant_, dds::topics::kOperatorInput, listener_.get()),
      joint_states_(participant_, dds::topics::kJointStates),
      ee_goal_(participant_, dds::topics::kEeGoal),
      nudge_(participant_, dds::topics::kCameraNudge),
      exploration_(participant_, dds::topics::kExploration),
      waitset_(participant_),
      measured_(pair) {}

InputMapperNode::~InputMapperNode() {
  std::lock_guard<std::mutex> lock(mutex_);
  ready_ = false;  // no more mapping from the listener while the readers go
}

double InputMapperNode::clock() const {
  return std::chrono::duration<double>(node::SteadyClock::now() - t0_).count();
}

void InputMapperNode::publish(const MapperOutput& out, const vpsc_msgs_Time& source) {
  const vpsc_msgs_Time stamp = node::nowStamp();
  vpsc_msgs_EndEffectorGoal g{};
  node::fillHeader(g.header, "world", stamp);
  g.pose = node::toMsg(out.goal.position_W, out.goal.orientation_W);
  g.engaged = out.engaged;
  g.source_stamp = source;
  ee_goal_.write(g);
  vpsc_msgs_CameraNudge n{};
  node::fillHeader(n.header, "camera_optical", stamp);
  n.direction = node::toMsg(out.nudge_camera);
  nudge_.write(n);
  vpsc_msgs_ExplorationCommand e{};
  node::fillHeader(e.header, "camera_optical", stamp);
  e.enabled = out.exploration;
  e.target_velocity = node::toMsg(out.exploration_velocity_camera);
  exploration_.write(e);
  status_.countCycle();
}

void InputMapperNode::step() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!ready_) return;
  std::string error;
  joint_states_.take([&](const vpsc_msgs_JointState& js, const dds_sample_info_t&) {
    if (!measured_.add(js, &error)) status_.set(vpsc_msgs_STATUS_WARN, "joint state ignored: " + error);
  });
  status_.tick();
  const double age_s =
      measured_.complete() ? measured_.ageSeconds() : std::numeric_limits<double>::infinity();
  if (cycle_.observeJoints(measured_.theta(), age_s)) node::info("EE goal starts at the manipulator's pose");
  operator_input_.take([&](const vpsc_msgs_OperatorInput& in, const dds_sample_info_t& info) {
    const OperatorSample sample{{sampleFrom(in.controllers[0]), sampleFrom(in.controllers[1])},
                                info.publication_handle};
    const MapperOutput* out = cycle_.onOperatorSample(sample, clock());
    if (cycle_.takeWriterSwitch())
      node::warn("following another operator input writer (the previous one went silent)");
    if (out) publish(*out, in.header.stamp);
  });
  const MapperStepEnd end = cycle_.endStep(clock());
  if (end.republish) publish(cycle_.output(), vpsc_msgs_Time{0, 0});
  status_.set(end.warn ? vpsc_msgs_STATUS_WARN : vpsc_msgs_STATUS_OK, end.status);
}

int InputMapperNode::run() {
  node::info("mapping operator input for " + pair_.name + " on DDS domain " +
             std::to_string(participant_.domain()));
  armed_.store(true, std::memory_order_release);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ready_ = true;
  }
  for (;;) {
    node::SteadyClock::time_point wake;
    {
      std::lock_guard<std::mutex> lock(mutex_);  // the listener moves the republish time when it maps
      wake = t0_ + std::chrono::duration_cast<node::SteadyClock::duration>(
                       std::chrono::duration<double>(cycle_.nextRepublishS()));
    }
    if (!waitset_.waitUntil(wake)) break;
    step();
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ready_ = false;  // no more mapping from the listener while this thread shuts down
  }
  node::info("stopped after " + std::to_string(status_.cycles()) + " goals");
  return 0;
}

}  // namespace vpsc
