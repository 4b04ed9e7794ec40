// vpsc-input-device --device gamepad with an SDL virtual pad played from a script (the real SDL game-controller
// path, headless), its packets received here on the loopback and decoded: the clutch, the right hand moving in
// the documented direction at about its speed, nothing inside the dead zone, no hand faster than the limit,
// and a lost pad releasing the clutch in the very next packet, not engaged again until pressed afresh.
// DDS-free (no bridge, no domain): UDP ports 18900-18901.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "operator_packet.hpp"
#include "udp.hpp"

namespace {

using namespace vpsc;

const std::string kBinDir = VPSC_BIN_DIR;
const std::string kTestData = VPSC_TEST_DATA_DIR;
const std::string kSourceDir = VPSC_SOURCE_DIR;

struct Received {
  std::vector<input::OperatorSample> packets;
  std::string log;
  int exit_status = -1;
};

std::string readFile(const std::string& path) {
  std::ifstream f(path);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

/// Runs vpsc-input-device with `args` (its stderr to a log) and takes every packet it sends to `port`.
Received run(uint16_t port, const std::vector<std::string>& args) {
  input::UdpSocket socket = input::UdpSocket::bound("127.0.0.1", port);
  const std::string log = ::testing::TempDir() + "vpsc_input_device_" + std::to_string(::getpid()) + "_" +
                          std::to_string(port) + ".log";
  std::vector<std::string> argv = {kBinDir + "/vpsc-input-device", "--device", "gamepad", "--to",
                                   "127.0.0.1:" + std::to_string(port)};
  argv.insert(argv.end(), args.begin(), args.end());
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    std::vector<char*> c;
    for (std::string& a : argv) c.push_back(a.data());
    c.push_back(nullptr);
    ::execv(c[0], c.data());
    ::_exit(127);
  }
  Received r;
  int status = 0;
  for (;;) {
    uint8_t buffer[input::kPacketSize + 1];
    const long n = socket.receive(buffer, sizeof buffer, 100, nullptr);
    if (n > 0) {
      input::OperatorSample s;
      EXPECT_EQ(input::decodePacket(buffer, static_cast<size_t>(n), &s), input::PacketError::kNone);
      r.packets.push_back(s);
      continue;
    }
    if (::waitpid(pid, &status, WNOHANG) == pid) break;
  }
  r.exit_status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.log = readFile(log);
  std::filesystem::remove(log);
  return r;
}

double axis(const input::OperatorSample& s, int k) {
  return s.controllers[0].position[k];
}
bool clutch(const input::OperatorSample& s) {
  return (s.controllers[0].buttons & input::kPacketButtonClutch) != 0;
}
double seconds(const input::OperatorSample& a, const input::OperatorSample& b) {
  return (static_cast<double>(b.sender_time_ns) - static_cast<double>(a.sender_time_ns)) * 1e-9;
}
/// The packets whose right hand moved along tracking axis k since the packet before: [first, last].
std::pair<size_t, size_t> movingAlong(const std::vector<input::OperatorSample>& p, int k) {
  size_t first = 0, last = 0;
  for (size_t i = 1; i < p.size(); ++i) {
    if (axis(p[i], k) != axis(p[i - 1], k)) {
      if (!first) first = i;
      last = i;
    }
  }
  return {first, last};
}

TEST(InputDevice, VirtualGamepadDrivesTheRightHandAndLosingItReleasesTheClutch) {
  const Received r = run(18900, {"--virtual-gamepad", kTestData + "/input-device/gamepad_drive.csv", "--duration",
                                 "4.2", "--start-sequence", "1000", "--stats"});
  ASSERT_EQ(r.exit_status, 0) << r.log;
  const auto& p = r.packets;
  ASSERT_GT(p.size(), 200u) << r.log;  // 4.2 s at 90 Hz: about 378
  for (size_t i = 0; i < p.size(); ++i) {
    EXPECT_EQ(p[i].sequence, 1000 + i);  // the loopback keeps them all, in order
    EXPECT_TRUE(p[i].controllers[0].tracking_valid && p[i].controllers[1].tracking_valid);
  }
  EXPECT_NE(r.log.find("device found: vpsc virtual gamepad"), std::string::npos) << r.log;
  EXPECT_NE(r.log.find("device lost"), std::string::npos) << r.log;
  EXPECT_NE(r.log.find("device back: vpsc virtual gamepad"), std::string::npos) << r.log;
  EXPECT_NE(r.log.find("stats: packets " + std::to_string(p.size())), std::string::npos) << r.log;

  // Left stick right (0.5-1.5 s): +x only, at about 0.25 m/s; the clutch engaged before it (fresh press at 0.3 s).
  const auto [x0, x1] = movingAlong(p, 0);
  ASSERT_GT(x1, x0 + 30) << "the right hand did not move along x";
  EXPECT_TRUE(clutch(p[x0])) << "the clutch was not engaged when the motion started";
  for (size_t i = x0; i <= x1; ++i) {
    EXPECT_GE(axis(p[i], 0), axis(p[i - 1], 0)) << i;
    EXPECT_EQ(axis(p[i], 1), axis(p[i - 1], 1)) << i;
    EXPECT_EQ(axis(p[i], 2), axis(p[i - 1], 2)) << i;
  }
  const double dx = axis(p[x1], 0) - axis(p[x0 - 1], 0), dt = seconds(p[x0 - 1], p[x1]);
  // Integrated over the ticks' own steady-clock intervals, so within a tick or two of 0.25 m/s x the send times
  // (and never above: a tick integrates at most max_step_s).
  EXPECT_NEAR(dx, 0.25 * dt, 0.25 * 0.05) << "dt " << dt;
  EXPECT_NEAR(dx, 0.25, 0.25 * 0.2);  // the script's 1 s of full stick

  // Inside the dead zone (1.5-2.0 s: both sticks' axes at 0.1, radially 0.14, LT at 0.1): nothing moves, then
  // left stick up (2.0-2.6 s): -z, away from the operator.
  const auto [z0, z1] = movingAlong(p, 2);
  ASSERT_GT(z0, x1 + 30) << "the hand kept moving inside the dead zone (x stopped at packet " << x1
                         << ", z started at " << z0 << ")";
  for (size_t i = x1 + 1; i < z0; ++i) {
    for (int k = 0; k < 3; ++k) EXPECT_EQ(axis(p[i], k), axis(p[x1], k)) << "packet " << i << " axis " << k;
  }
  ASSERT_GT(z1, z0 + 20);
  for (size_t i = z0; i <= z1; ++i) EXPECT_LE(axis(p[i], 2), axis(p[i - 1], 2)) << i;
  EXPECT_NEAR(axis(p[z1], 2) - axis(p[z0 - 1], 2), -0.25 * seconds(p[z0 - 1], p[z1]), 0.25 * 0.05);

  // The pad detached at 2.6 s while moving with the clutch held: the very next packet has no clutch and no
  // motion.
  ASSERT_LT(z1 + 1, p.size());
  EXPECT_TRUE(clutch(p[z1]));
  EXPECT_FALSE(clutch(p[z1 + 1])) << "the clutch outlived the pad";
  EXPECT_EQ(axis(p[z1 + 1], 2), axis(p[z1], 2));
  // Back at 2.8 s with the shoulder held, released at 3.2 s, pressed at 3.4 s: no clutch until that press.
  size_t again = z1 + 1;
  while (again < p.size() && !clutch(p[again])) ++again;
  ASSERT_LT(again, p.size()) << "the clutch never engaged again after the fresh press";
  EXPECT_GT(seconds(p[z1 + 1], p[again]), 0.5) << "the clutch engaged again before the shoulder was re-pressed";
  // Released at 3.8 s.
  EXPECT_FALSE(clutch(p.back()));
}

TEST(InputDevice, NoHandFasterThanTheSpeedLimit) {
  // The shipped gamepad file with 2 m/s per axis (the most a file may give) and a 0.5 m/s limit.
  std::string params = readFile(kSourceDir + "/params/input-devices/gamepad.yaml");
  const auto replace = [&](const std::string& from, const std::string& to) {
    const size_t at = params.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    params.replace(at, from.size(), to);
  };
  replace("translation_speed_m_s: [0.25, 0.25, 0.25]", "translation_speed_m_s: [2, 2, 2]");
  replace("max_hand_speed_m_s: 1.0", "max_hand_speed_m_s: 0.5");
  const std::string file = ::testing::TempDir() + "vpsc_input_device_fast_" + std::to_string(::getpid()) + ".yaml";
  std::ofstream(file) << params;
  const Received r = run(18901, {"--params", file, "--virtual-gamepad",
                                 kTestData + "/input-device/gamepad_full_deflection.csv", "--duration", "1.8"});
  std::filesystem::remove(file);
  ASSERT_EQ(r.exit_status, 0) << r.log;
  const auto& p = r.packets;
  ASSERT_GT(p.size(), 60u) << r.log;
  size_t first = 0, last = 0;
  for (size_t i = 1; i < p.size(); ++i) {
    Eigen::Vector3d d;
    for (int k = 0; k < 3; ++k) d[k] = axis(p[i], k) - axis(p[i - 1], k);
    // A tick integrates at most max_step_s (0.1 s) at most at the limit.
    EXPECT_LE(d.norm(), 0.5 * 0.1 + 1e-12) << i;
    if (d.norm() > 0) {
      if (!first) first = i;
      last = i;
    }
  }
  ASSERT_GT(last, first + 30);
  double travelled = 0;
  for (size_t i = first; i <= last; ++i) {
    Eigen::Vector3d d;
    for (int k = 0; k < 3; ++k) d[k] = axis(p[i], k) - axis(p[i - 1], k);
    travelled += d.norm();
    // The direction: right, up and away at once (the stick's diagonal is radially cut to 1: x = -z = y / sqrt 2).
    EXPECT_NEAR(d.x(), -d.z(), 1e-12);
    EXPECT_NEAR(d.y(), d.x() * std::sqrt(2.0), 1e-6 * d.norm() + 1e-12);
    EXPECT_GT(d.x(), 0.0);
  }
  // At the limit (not the 5.2 m/s the gains alone would give), within a tick or two of the send times.
  EXPECT_NEAR(travelled, 0.5 * seconds(p[first - 1], p[last]), 0.5 * 0.05);
}

}  // namespace
