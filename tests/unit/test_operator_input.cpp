// input::toOperatorInputMsg (components/input/operator_input.hpp): what vpsc-input-bridge and vpsc-console
// publish for an accepted packet -- the receive stamp in the header, the packet's sender time as
// sender_stamp (saturated past the IDL's int32 seconds), the sequence and both controllers as sent.
#include <gtest/gtest.h>

#include <cstring>
#include <limits>

#include "operator_input.hpp"

using namespace vpsc::input;

namespace {

TEST(OperatorInputMsg, CarriesTheReceiveStampTheSenderTimeAndTheControllers) {
  OperatorSample s;
  s.sequence = 4242;
  s.sender_time_ns = 1797219135324393934ull;  // 2026-12-14T..., ns
  s.controllers[0] = {true, kPacketButtonClutch, {0.2, 1.0, -0.3}, {0.0, 0.0, 0.0, 1.0}};
  s.controllers[1] = {false, kPacketButtonNudge | kPacketButtonExploration, {-0.2, 0.9, -0.25}, {0.5, 0.5, 0.5, 0.6}};
  const vpsc_msgs_Time receive{1797219135, 325000001u};
  const vpsc_msgs_OperatorInput m = toOperatorInputMsg(s, receive);
  EXPECT_EQ(m.header.stamp.sec, receive.sec);
  EXPECT_EQ(m.header.stamp.nanosec, receive.nanosec);
  EXPECT_STREQ(m.header.frame_id, "tracking");
  EXPECT_EQ(m.sender_stamp.sec, 1797219135);
  EXPECT_EQ(m.sender_stamp.nanosec, 324393934u);
  EXPECT_EQ(m.sample_number, 4242u);
  EXPECT_TRUE(m.controllers[0].tracking_valid);
  EXPECT_FALSE(m.controllers[1].tracking_valid);
  EXPECT_EQ(m.controllers[0].buttons, 1u);
  EXPECT_EQ(m.controllers[1].buttons, 6u);
  EXPECT_EQ(m.controllers[1].pose.position.z, -0.25);
  EXPECT_EQ(m.controllers[1].pose.orientation.w, 0.6) << "as sent, not normalised";
}

TEST(OperatorInputMsg, SenderStampIsExactUpTo2038AndSaturatedAfter) {
  EXPECT_EQ(senderStamp(0).sec, 0);
  EXPECT_EQ(senderStamp(0).nanosec, 0u);
  EXPECT_EQ(senderStamp(999999999u).sec, 0);
  EXPECT_EQ(senderStamp(999999999u).nanosec, 999999999u);
  // The last representable nanosecond, 2038-01-19T03:14:07.999999999Z, and the first past it.
  const uint64_t last = 2147483647ull * 1000000000ull + 999999999ull;
  EXPECT_EQ(senderStamp(last).sec, 2147483647);
  EXPECT_EQ(senderStamp(last).nanosec, 999999999u);
  for (const uint64_t past : {last + 1, std::numeric_limits<uint64_t>::max()}) {
    const vpsc_msgs_Time t = senderStamp(past);
    EXPECT_EQ(t.sec, std::numeric_limits<int32_t>::max()) << past;
    EXPECT_EQ(t.nanosec, 999999999u) << past << ": a valid stamp (nanosec < 1e9), the latest one";
  }
}

}  // namespace
