#include "operator_input.hpp"

#include "node.hpp"

namespace vpsc::input {

static_assert(kPacketButtonClutch == vpsc_msgs_BUTTON_CLUTCH && kPacketButtonNudge == vpsc_msgs_BUTTON_NUDGE &&
                  kPacketButtonExploration == vpsc_msgs_BUTTON_EXPLORATION,
              "the packet's button bits are the IDL's");

vpsc_msgs_OperatorInput toOperatorInputMsg(const OperatorSample& packet, const vpsc_msgs_Time& receive_stamp) {
  vpsc_msgs_OperatorInput msg{};
  node::fillHeader(msg.header, "tracking", receive_stamp);
  msg.sample_number = packet.sequence;
  for (int c = 0; c < 2; ++c) {
    const ControllerSample& cs = packet.controllers[c];
    msg.controllers[c].tracking_valid = cs.tracking_valid;
    msg.controllers[c].buttons = cs.buttons;
    msg.controllers[c].pose.position = {cs.position[0], cs.position[1], cs.position[2]};
    msg.controllers[c].pose.orientation = {cs.orientation[0], cs.orientation[1], cs.orientation[2],
                                           cs.orientation[3]};
  }
  return msg;
}

}  // namespace vpsc::input
