// One accepted operator-input packet as the graph's vpsc/operator_input sample: what vpsc-input-bridge (UDP
// from the input PC) and vpsc-console (the browser's WebSocket) both publish, so that the mapper sees the same
// sample whichever way the packet came.
#pragma once

#include "operator_packet.hpp"
#include "vpsc_msgs.h"

namespace vpsc::input {

/// The sample for `packet` (decoded and accepted: input::decodePacket, input::PacketSequence), in frame
/// "tracking", stamped `receive_stamp` -- the receiving host's wall clock when the packet arrived (the
/// mapper measures the input's age from it); sample_number = the packet's sequence number; sender_stamp =
/// the packet's sender time (senderStamp); both controllers' tracking_valid, buttons and pose (position m,
/// orientation xyzw, as sent: not normalised) copied.
vpsc_msgs_OperatorInput toOperatorInputMsg(const OperatorSample& packet, const vpsc_msgs_Time& receive_stamp);

/// A packet's sender time (ns since the Unix epoch on the sender's clock, any 64-bit value) as an IDL Time:
/// exact up to 2^31 - 1 s (2038-01-19T03:14:07Z), saturated at {2^31 - 1, 999999999} beyond -- the IDL's sec
/// is an int32, and a sender's time is for latency tracing only, so one past it is kept as "late", not
/// refused or wrapped to a time in 1901.
vpsc_msgs_Time senderStamp(uint64_t sender_time_ns);

}  // namespace vpsc::input
