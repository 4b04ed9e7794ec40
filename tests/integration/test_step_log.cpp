// The lockstep handshake of StepLog (components/runtime/steps.hpp) against a player on the same DDS domain:
// this test plays vpsc-bag play --lockstep's part (steps on vpsc/lockstep, acknowledgements on vpsc/steps).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "graph_fixture.hpp"
#include "steps.hpp"

namespace vpsc::test {
namespace {

using Clock = std::chrono::steady_clock;

vpsc_msgs_ComponentStep stepOf(const char* component, unsigned long long index) {
  vpsc_msgs_ComponentStep s{};
  node::copyString(s.component_name, component);
  s.index = index;
  s.header.stamp.sec = static_cast<int32_t>(1000 + index);  // as recorded: each step its own stamp
  s.dt_s = 0.01;
  return s;  // no inputs: the step runs as soon as it arrives
}

/// Waits up to timeout_s for an acknowledgement of `index` on `acks`.
bool acknowledged(dds::Reader<vpsc_msgs_ComponentStep>& acks, unsigned long long index, double timeout_s) {
  const auto give_up =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
  bool seen = false;
  while (!seen && Clock::now() < give_up) {
    acks.take([&](const vpsc_msgs_ComponentStep& s, const dds_sample_info_t&) {
      seen |= s.index == index && std::string(s.component_name) == "vpsc-solver";
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return seen;
}

// The first acknowledgement can be lost: the component's steps writer may not yet have discovered the
// player's reader when the player has discovered the writer (discovery is not symmetric). The player then
// resends the step; the component must acknowledge it again instead of ignoring it as done -- otherwise the
// replay waits for an acknowledgement that never comes (CI failed "did not complete step 4 within 10 s").
TEST(StepLog, AResendOfTheStepJustRunIsAcknowledgedAgainAndTheReplayGoesOn) {
  Graph graph("step_log");
  dds::Participant component_side;
  node::StepLog log(component_side, "vpsc-solver", /*lockstep=*/true);
  dds::WaitSet waitset(component_side);
  waitset.attach(log.condition());

  dds::Participant player_side;
  dds::Writer<vpsc_msgs_ComponentStep> steps(player_side, dds::topics::kLockstep);
  dds::Reader<vpsc_msgs_ComponentStep> acks(player_side, dds::topics::kSteps);
  const auto discovery_deadline = Clock::now() + std::chrono::seconds(20);
  while ((steps.matchedReaders() == 0 || acks.matchedWriters() == 0) && Clock::now() < discovery_deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_GT(steps.matchedReaders(), 0);
  ASSERT_GT(acks.matchedWriters(), 0);

  std::atomic<int> runs{0};
  std::atomic<unsigned long long> last_run{0};
  std::thread component([&] {
    for (int i = 0; i < 3; ++i) {  // the component's loop: run three steps, acknowledging each
      if (!log.next(
              waitset, [] {}, 60.0))
        return;
      last_run = log.index();
      ++runs;
      log.publish();
    }
  });

  steps.write(stepOf("vpsc-solver", 4));
  const bool first_ack = acknowledged(acks, 4, 20.0);
  steps.write(stepOf("vpsc-solver", 4));  // as if the first acknowledgement had been lost
  const bool second_ack = acknowledged(acks, 4, 20.0);
  steps.write(stepOf("vpsc-solver", 5));
  const bool next_ack = acknowledged(acks, 5, 20.0);
  // The same index with another stamp is another step (a recording with a restarted component), not a
  // resend: it is not acknowledged as if it had run.
  vpsc_msgs_ComponentStep other = stepOf("vpsc-solver", 5);
  other.header.stamp.sec += 100;
  steps.write(other);
  const bool other_acked = acknowledged(acks, 5, 2.0);
  steps.write(stepOf("vpsc-solver", 6));
  const bool last_ack = acknowledged(acks, 6, 20.0);
  if (!last_ack) dds::requestShutdown();  // so the component thread ends and the failure is reported
  component.join();

  EXPECT_TRUE(first_ack);
  EXPECT_TRUE(second_ack) << "a resend of the step just run was not acknowledged again";
  EXPECT_TRUE(next_ack);
  EXPECT_FALSE(other_acked) << "a different step with a repeated index was acknowledged without running";
  EXPECT_TRUE(last_ack);
  EXPECT_EQ(runs.load(), 3) << "the resend must not run the step a second time";
  EXPECT_EQ(last_run.load(), 6u);
}

}  // namespace
}  // namespace vpsc::test
