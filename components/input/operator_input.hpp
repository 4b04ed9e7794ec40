// One accepted operator-input packet as the graph's vpsc/operator_input sample: what vpsc-input-bridge (UDP
// from the input PC) and vpsc-console (the browser's WebSocket) both publish, so that the mapper sees the same
// sample whichever way the packet came.
#pragma once

#include "operator_packet.hpp"
#include "vpsc_msgs.h"

namespace vpsc::input {

/// The sample for `packet` (decoded and accepted: input::decodePacket, input::PacketSequence), in frame
/// "tracking", stamped `receive_stamp` -- the receiving host's wall clock when the packet arrived (the
/// mapper measures the input's age from it); sample_number = the packet's sequence number; both controllers'
/// tracking_valid, buttons and pose (position m, orientation xyzw, as sent: not normalised) copied.
vpsc_msgs_OperatorInput toOperatorInputMsg(const OperatorSample& packet, const vpsc_msgs_Time& receive_stamp);

}  // namespace vpsc::input
