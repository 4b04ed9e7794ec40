// vpsc-bag play, the real executable on a private DDS domain, against a reader in this test.
#include <gtest/gtest.h>
#include <signal.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "bag_file.hpp"
#include "graph_fixture.hpp"
#include "mcap.hpp"

namespace vpsc::test {
namespace {

/// Writes dir/two_samples_1000_s_apart.mcap: the vpsc/mode sample small.mcap recorded, twice, 1000 s apart.
/// vpsc/mode is latched (reliable, transient-local; play gives each topic its recorded QoS), so the first
/// reaches a reader however late the two discover each other, and what play sends before it exits is
/// acknowledged.
std::string writeTwoSamples1000SecondsApart(const std::string& dir) {
  const bag::BagFile small(kTestData + "/bags/small.mcap");
  const bag::Channel* mode = small.file().channelOf(dds::topics::kMode.name);
  if (!mode) throw std::runtime_error("small.mcap has no " + std::string(dds::topics::kMode.name));
  const bag::Message* recorded = nullptr;
  for (const bag::Message& m : small.file().messages) {
    if (m.channel_id == mode->id) recorded = &m;
  }
  if (!recorded) throw std::runtime_error("small.mcap has no sample of " + mode->topic);
  const std::string file = dir + "/two_samples_1000_s_apart.mcap";
  const bag::Schema& schema = small.file().schemas.at(mode->schema_id);
  bag::McapWriter w(file);
  const uint16_t channel = w.addChannel(w.addSchema(schema.name, schema.encoding, schema.data), mode->topic,
                                        mode->message_encoding, mode->metadata);
  const auto* bytes = reinterpret_cast<const uint8_t*>(recorded->data.data());
  const uint64_t t0_ns = recorded->log_time_ns, gap_ns = 1000ull * 1000000000ull;
  w.write(channel, t0_ns, t0_ns, bytes, recorded->data.size());
  w.write(channel, t0_ns + gap_ns, t0_ns + gap_ns, bytes, recorded->data.size());
  w.close();
  return file;
}

/// Plays the two-sample file with `options`, waits for the first sample, sends SIGINT while play waits 1000 s
/// for the second, and expects that nothing more arrives, the exit code and the last log line.
void expectSigintStopsTheWait(const std::string& name, const std::vector<std::string>& options,
                              int expected_exit_code, const std::string& expected_log) {
  Graph g(name);
  const std::string file = writeTwoSamples1000SecondsApart(g.logDir());
  dds::Participant participant;
  dds::Reader<vpsc_msgs_ModeState> reader(participant, dds::topics::kMode);
  int received = 0;
  auto take = [&] { reader.take([&](const vpsc_msgs_ModeState&, const dds_sample_info_t&) { ++received; }); };
  std::vector<std::string> args = {"play", file};
  args.insert(args.end(), options.begin(), options.end());
  node::ChildProcess play(kBinDir + "/vpsc-bag", args, g.env(), g.logDir() + "/play.log");
  auto first_arrived = [&] { return received >= 1; };
  ASSERT_TRUE(waitFor(take, first_arrived, 60.0))
      << "the first sample did not arrive within 60 s; log: " << node::readFile(play.logFile());
  play.signal(SIGINT);
  ASSERT_TRUE(play.waitExit(30.0)) << "still running 30 s after SIGINT; log: "
                                   << node::readFile(play.logFile());
  // Anything it wrote before exiting was acknowledged (play waits for its reliable readers); give a straggler
  // 5 s all the same.
  auto more_arrived = [&] { return received > 1; };
  waitFor(take, more_arrived, 5.0);
  const std::string log = node::readFile(play.logFile());
  EXPECT_EQ(received, 1) << "the second sample, 1000 s later in the recording, was sent on SIGINT; log: "
                         << log;
  EXPECT_EQ(play.exitCode(), expected_exit_code) << log;
  EXPECT_NE(log.find(expected_log), std::string::npos) << log;
}

// A signal while play waits for the next message's time must end it there. It used to cut the wait short
// and then send that message at once -- 8 s early in the case that was found -- before stopping.
TEST(BagPlay, ASignalWhilePlayWaitsStopsItWithoutSendingTheNextMessage) {
  // Stopped before the end: exit 130, as an interrupted lockstep replay.
  expectSigintStopsTheWait("bag_play", {}, 130,
                           "play: stopped by a signal after 1 of 2 messages; nothing more was sent");
}

TEST(BagPlay, ALoopedPlayStopsTheSameWayAndExitsZero) {
  // --loop ends only by a signal: that is its normal end.
  expectSigintStopsTheWait("bag_play_loop", {"--loop"}, 0,
                           "play: sent 1 messages (--loop, stopped by a signal)");
}

}  // namespace
}  // namespace vpsc::test
