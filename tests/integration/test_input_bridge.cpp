// The input PC's link: operator-input UDP packets -> vpsc-input-bridge -> DDS, on this machine (loopback).
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <random>

#include "vpsc/crc32.hpp"
#include "graph_fixture.hpp"
#include "operator_packet.hpp"
#include "udp.hpp"
#include "vpsc/robot_pair.hpp"

namespace vpsc::test {
namespace {

uint16_t testPort() {
  return static_cast<uint16_t>(20000 + getpid() % 20000);
}

/// The sender's clock in these packets: 5 s behind this host's (from the first use on), so that the bridge's
/// clock offset has a known lower bound (the offset itself; the bound adds the quickest packet's delay).
constexpr int64_t kSenderBehindNs = 5000000000;

/// The sender time of packet `sequence`: the clock 5 s behind at the first call, + 1 us per sequence number
/// (each packet's own, a duplicate's the same; at most 14 us ahead of a real send time here).
uint64_t senderTimeNs(uint32_t sequence) {
  static const int64_t base_ns = node::toNanoseconds(node::nowStamp()) - kSenderBehindNs;
  return static_cast<uint64_t>(base_ns) + 1000u * static_cast<uint64_t>(sequence);
}

input::OperatorSample sample(uint32_t sequence) {
  input::OperatorSample s;
  s.sequence = sequence;
  s.sender_time_ns = senderTimeNs(sequence);
  for (auto& c : s.controllers) c.tracking_valid = true;
  s.controllers[0].position[1] = 1.0;
  return s;
}

TEST(InputBridge, ForwardsValidPacketsInOrderAndCountsEveryRejection) {
  Graph g("bridge");
  dds::Participant participant;
  // Every forwarded sample is taken on arrival, in a data-available listener on Cyclone's receive thread:
  // the control-stream reader keeps only the latest sample, so a test thread polling under load could miss
  // one that was overwritten before its turn.
  std::mutex mutex;
  std::vector<uint32_t> received;
  std::map<uint32_t, vpsc_msgs_Time> sender_stamps;  // sample_number -> its sender_stamp
  dds::Reader<vpsc_msgs_OperatorInput>* reader = nullptr;
  std::function<void()> on_data = [&] {
    std::lock_guard<std::mutex> lock(mutex);
    if (!reader) return;
    reader->take([&](const vpsc_msgs_OperatorInput& m, const dds_sample_info_t&) {
      received.push_back(m.sample_number);
      sender_stamps[m.sample_number] = m.sender_stamp;
    });
  };
  struct ListenerDeleter {
    void operator()(dds_listener_t* l) const { dds_delete_listener(l); }
  };
  std::unique_ptr<dds_listener_t, ListenerDeleter> listener(dds_create_listener(&on_data));
  dds_lset_data_available(listener.get(),
                          [](dds_entity_t, void* arg) { (*static_cast<std::function<void()>*>(arg))(); });
  dds::Reader<vpsc_msgs_OperatorInput> inputs(participant, dds::topics::kOperatorInput, listener.get());
  {
    std::lock_guard<std::mutex> lock(mutex);
    reader = &inputs;
  }
  dds::Reader<vpsc_msgs_ComponentStatus> status(participant, dds::topics::kComponentStatus);
  const uint16_t port = testPort();
  // restart_after_s 30 instead of the shipped 1: the ~250 datagrams below take 1-3 s on a busy machine (3 ms
  // apart, each sleep longer under load), and a first sender silent for restart_after_s would lose its stream
  // to the second PC's packet or to the far jump -- the rules under test are those of an active stream.
  const std::string params = g.logDir() + "/input-bridge-slow-restart.yaml";
  std::ofstream(params) << "listen_address: 127.0.0.1\nport: 7870\nrestart_after_s: 30.0\nsilence_warning_s: 0.5\n";
  g.start("input-bridge", {"--port", std::to_string(port)}, params);
  ASSERT_TRUE(waitFor([] {}, [&] { return inputs.matchedWriters() > 0; }, 30.0)) << "logs in " << g.logDir();
  // The bridge's writer learns of this reader from the same discovery round, not always in the same
  // instant: a moment for it before the first packet.
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  input::UdpSocket pc = input::UdpSocket::connectedTo("127.0.0.1", port);
  input::UdpSocket other_pc = input::UdpSocket::connectedTo("127.0.0.1", port);
  auto count = [&] {
    std::lock_guard<std::mutex> lock(mutex);
    return received.size();
  };
  auto send = [&](input::UdpSocket& s, const uint8_t* d, size_t n) {
    ASSERT_TRUE(s.send(d, n));
    std::this_thread::sleep_for(std::chrono::milliseconds(3));
  };
  auto sendPacket = [&](const input::Packet& p) { send(pc, p.data(), p.size()); };

  sendPacket(input::encodePacket(sample(10)));
  // The status's clock offset, with the first packet (later, the rejection counts below fill the status's
  // 191 characters, and the offset, last, is cut): this host - sender <= the least receive - send, so at
  // least the 5 s the sender's clock is behind (less the 14 us its times run ahead; the packet's delay on top,
  // bounded here only by the test's own wait).
  std::string first_status;
  ASSERT_TRUE(waitFor(
      [&] {
        status.take([&](const vpsc_msgs_ComponentStatus& m, const dds_sample_info_t&) {
          if (std::string(m.component_name) == "vpsc-input-bridge") first_status = m.message;
        });
      },
      [&] { return first_status.find("accepted 1,") != std::string::npos; }, 10.0))
      << "status '" << first_status << "'; logs in " << g.logDir();
  const size_t at = first_status.find("; clock offset <= ");
  ASSERT_NE(at, std::string::npos) << first_status;
  const double offset_ms = std::stod(first_status.substr(at + std::strlen("; clock offset <= ")));
  EXPECT_GE(offset_ms, 5000.0 - 0.015) << first_status;
  EXPECT_LT(offset_ms, 5000.0 + 30000.0) << first_status;
  EXPECT_EQ(first_status.substr(first_status.size() - 3), " ms") << first_status;
  sendPacket(input::encodePacket(sample(10)));  // duplicate
  sendPacket(input::encodePacket(sample(9)));   // out of order
  input::Packet p = input::encodePacket(sample(11));
  send(pc, p.data(), 100);  // truncated
  std::vector<uint8_t> big(p.begin(), p.end());
  big.resize(200, 0);
  send(pc, big.data(), big.size());  // oversized
  input::Packet bad = p;
  bad[60] ^= 0x10;  // damaged: the CRC no longer matches
  sendPacket(bad);
  bad = p;
  bad[0] = 'X';
  sendPacket(bad);  // not ours
  bad = p;
  bad[4] = 2;
  sendPacket(bad);  // a future version
  input::OperatorSample weird = sample(11);
  input::Packet field = input::encodePacket(weird);
  field[24] = 2;  // tracking flag 2, CRC recomputed: a well-formed packet with a bad field
  const uint32_t crc = crc32(field.data(), 152);
  for (int i = 0; i < 4; ++i) field[152 + i] = static_cast<uint8_t>(crc >> (8 * i));
  sendPacket(field);
  std::mt19937 rng(42);  // random datagrams: counted, never forwarded, never a crash
  for (int i = 0; i < 200; ++i) {
    std::vector<uint8_t> junk(rng() % 300);
    for (auto& b : junk) b = static_cast<uint8_t>(rng());
    if (!junk.empty()) send(pc, junk.data(), junk.size());
  }
  const input::Packet from_other = input::encodePacket(sample(50));
  send(other_pc, from_other.data(), from_other.size());  // a second input PC while the first is active
  sendPacket(input::encodePacket(sample(11)));
  input::OperatorSample nan = sample(12);
  nan.controllers[0].position[0] = std::nan("");  // forwarded: the mapper judges poses
  sendPacket(input::encodePacket(nan));
  input::OperatorSample reserved = sample(13);
  reserved.controllers[1].buttons = 1u << 3;  // a reserved button bit: a bad field
  sendPacket(input::encodePacket(reserved));
  // One valid packet 2^31 - 1 ahead: neither a lock-out of the operator's stream nor 2^31 - 2 lost packets.
  sendPacket(input::encodePacket(sample(12u + 0x7FFFFFFFu)));
  sendPacket(input::encodePacket(sample(13)));
  sendPacket(input::encodePacket(sample(14)));

  std::string message;
  const bool done = waitFor(
      [&] {
        status.take([&](const vpsc_msgs_ComponentStatus& m, const dds_sample_info_t&) {
          if (std::string(m.component_name) == "vpsc-input-bridge") message = m.message;
        });
      },
      [&] { return count() >= 5 && message.find("accepted 5,") != std::string::npos; }, 10.0);
  ASSERT_TRUE(done) << "received " << count() << "; status '" << message << "'; logs in " << g.logDir();
  std::lock_guard<std::mutex> lock(mutex);
  EXPECT_EQ(received, (std::vector<uint32_t>{10, 11, 12, 13, 14}));
  // Each sample carries its packet's sender time, the sender's clock (5 s behind), as sent.
  for (const uint32_t n : received) {
    EXPECT_EQ(static_cast<uint64_t>(node::toNanoseconds(sender_stamps[n])), senderTimeNs(n)) << "sample " << n;
  }
  for (const char* kind : {"gaps 0;", "duplicate 1", "order 1", "truncated", "oversized 1", "crc 1", "magic",
                           "version 1", "field 2", "sender 1", "jump 1"}) {
    EXPECT_NE(message.find(kind), std::string::npos) << kind << " not in '" << message << "'";
  }
  EXPECT_TRUE(g.child("input-bridge").running()) << g.log("input-bridge");
}

TEST(InputBridge, ManipulatorFollowsTheInputPcOverUdpAndHoldsWhenItStops) {
  const RobotPair pair = ur5Pair();
  Graph g("bridge-follow");
  Observer o(pair);
  const uint16_t port = testPort();
  g.start("input-bridge", {"--port", std::to_string(port)});
  startCore(g, o);
  int visible_run = 0;
  o.on_visibility = [&](bool v, const std::string&) { visible_run = v ? visible_run + 1 : 0; };
  ASSERT_TRUE(waitFor([&] { o.poll(); }, [&] { return visible_run >= 125; }, 40.0))
      << "logs in " << g.logDir();
  const Eigen::Vector3d goal0 = o.goal_W;
  DualArmKinematics kin(pair);
  kin.update(o.measured.theta());
  const Eigen::Vector3d camera_right_W = kin.R_W_camera.col(0);

  node::ChildProcess sender(
      kBinDir + "/vpsc-input-send",
      {"--to", "127.0.0.1:" + std::to_string(port), "--scenario", kTestData + "/scenarios/reach_right.yaml"},
      g.env(), g.logDir() + "/input-send.log");
  ASSERT_TRUE(waitFor([&] { o.poll(); }, [&] { return !sender.running(); }, 60.0));
  EXPECT_EQ(sender.exitCode(), 0) << node::readFile(g.logDir() + "/input-send.log");
  const bool reached = waitFor(
      [&] { o.poll(); },
      [&] { return (eePose(pair, o.measured.theta()).translation() - o.goal_W).norm() < 0.005; }, 10.0);
  EXPECT_TRUE(reached) << "logs in " << g.logDir();
  const Eigen::Vector3d moved_goal = o.goal_W - goal0;
  EXPECT_GE(moved_goal.norm(), 0.09);
  EXPECT_LE(moved_goal.norm(), 0.1 + 1e-3);
  EXPECT_GT(moved_goal.normalized().dot(camera_right_W), 0.8) << "goal moved " << moved_goal.transpose();
  // The input PC has stopped: the bridge says so, and the arm stays where the goal froze.
  ASSERT_TRUE(waitFor(
      [&] { o.poll(); },
      [&] { return o.status_message["vpsc-input-bridge"].find("no valid packet") != std::string::npos; },
      5.0))
      << o.status_message["vpsc-input-bridge"];
  const Eigen::Vector3d held = eePose(pair, o.measured.theta()).translation();
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(1);
  while (std::chrono::steady_clock::now() < until) o.poll();
  EXPECT_LT((eePose(pair, o.measured.theta()).translation() - held).norm(), 0.002);
}

}  // namespace
}  // namespace vpsc::test
