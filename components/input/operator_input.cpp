#include "operator_input.hpp"

#include <cstdint>
#include <limits>

#include "node.hpp"

namespace vpsc::input {

static_assert(kPacketButtonClutch == vpsc_msgs_BUTTON_CLUTCH && kPacketButtonNudge == vpsc_msgs_BUTTON_NUDGE &&
                  kPacketButtonExploration == vpsc_msgs_BUTTON_EXPLORATION,
              "the packet's button bits are the IDL's");

vpsc_msgs_Time senderStamp(uint64_t sender_time_ns) {
  constexpr uint64_t kNsPerS = 1000000000u;
  constexpr uint64_t kMaxSec = static_cast<uint64_t>(std::numeric_limits<int32_t>::max());
  if (sender_time_ns / kNsPerS > kMaxSec) return {std::numeric_limits<int32_t>::max(), 999999999u};
  return {static_cast<int32_t>(sender_time_ns / kNsPerS), static_cast<uint32_t>(sender_time_ns % kNsPerS)};
}

vpsc_msgs_OperatorInput toOperatorInputMsg(const OperatorSample& packet, const vpsc_msgs_Time& receive_stamp) {
  vpsc_msgs_OperatorInput msg{};
  node::fillHeader(msg.header, "tracking", receive_stamp);
  msg.sample_number = packet.sequence;
  msg.sender_stamp = senderStamp(packet.sender_time_ns);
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
