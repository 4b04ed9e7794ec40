// The shipped DDS config (params/dds/loopback.xml) on the receive path, between two processes (the test and
// a forked publisher; within one process Cyclone DDS would deliver without the network). Cyclone keeps each
// received datagram in a receive buffer (Sizing/ReceiveBufferSize) until the samples in it are delivered, and
// starts a new buffer when the current one has less than ReceiveBufferChunkSize left; a buffer's pages become
// resident as it fills, however slowly (the soak's steady resident growth with the default 1 MiB,
// docs/reliability.md#soak-run-launch-scriptssoaksh). The fragments of a sample larger than one buffer are
// kept across several.
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "graph_fixture.hpp"

namespace vpsc::test {
namespace {

constexpr const char* kTopic = "vpsc_test/receive_buffers";

long residentKb() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  }
  return -1;
}

uint8_t patternByte(uint32_t sample, size_t i) {
  return static_cast<uint8_t>(i * 7 + sample * 13);
}

dds_qos_t* reliableLast1() {
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
  return qos;
}

struct Images {
  uint32_t count = 0, width = 0, height = 0;  ///< bgr8
  /// The publisher sends the first `before_go` samples, then waits for a byte on this pipe (-1: no wait).
  uint32_t before_go = 0;
  int go_fd = -1;
};

/// The forked publisher: bgr8 images of a known pattern (header.stamp.sec = the sample's index), each sent
/// once the previous one is acknowledged (no bursts, so no loss and no retransmission: what the receive
/// buffers hold is the same on any machine). Exit status 0 when every sample was acknowledged.
[[noreturn]] void publish(const Images& spec) {
  int rc = 1;
  try {
    dds::Participant participant;
    dds::Entity topic(dds::check(
        dds_create_topic(participant.get(), &vpsc_msgs_Image_desc, kTopic, nullptr, nullptr), "topic"));
    dds_qos_t* qos = reliableLast1();
    dds::Entity writer(dds::check(dds_create_writer(participant.get(), topic.get(), qos, nullptr), "writer"));
    dds_delete_qos(qos);
    const bool matched = waitFor([] {},
                                 [&] {
                                   dds_publication_matched_status_t st{};
                                   dds_get_publication_matched_status(writer.get(), &st);
                                   return st.current_count > 0;
                                 },
                                 30.0);
    std::vector<uint8_t> data(size_t(spec.width) * 3 * spec.height);
    rc = matched ? 0 : 2;
    for (uint32_t k = 0; rc == 0 && k < spec.count; ++k) {
      if (k == spec.before_go && spec.go_fd >= 0) {
        char go = 0;
        if (read(spec.go_fd, &go, 1) != 1) rc = 3;
      }
      for (size_t i = 0; i < data.size(); ++i) data[i] = patternByte(k, i);
      vpsc_msgs_Image m{};
      m.header.stamp.sec = static_cast<int32_t>(k);
      m.width = spec.width;
      m.height = spec.height;
      m.step = spec.width * 3;
      std::strcpy(m.encoding, "bgr8");
      m.data._buffer = data.data();
      m.data._length = m.data._maximum = static_cast<uint32_t>(data.size());
      m.data._release = false;
      if (dds_write(writer.get(), &m) < 0) rc = 4;
      if (rc == 0 && dds_wait_for_acks(writer.get(), DDS_SECS(20)) != DDS_RETCODE_OK) rc = 5;
    }
  } catch (...) {
    rc = 6;
  }
  _exit(rc);
}

/// What the receiving side saw: the samples taken (each checked against the pattern) and its resident
/// memory when it told the publisher to go on and at the end.
struct Received {
  uint32_t samples = 0, intact = 0;
  int64_t last_index = -1;
  long resident_at_go_kb = -1, resident_at_end_kb = -1;
  int publisher_status = -1;
};

Received receive(const Images& spec) {
  int go[2] = {-1, -1};
  if (pipe(go) != 0) throw std::runtime_error("pipe");
  Images child_spec = spec;
  child_spec.go_fd = spec.before_go > 0 ? go[0] : -1;
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork");
  if (pid == 0) {
    close(go[1]);
    publish(child_spec);
  }
  close(go[0]);
  Received r;
  {
    dds::Participant participant;
    dds::Entity topic(dds::check(
        dds_create_topic(participant.get(), &vpsc_msgs_Image_desc, kTopic, nullptr, nullptr), "topic"));
    dds_qos_t* qos = reliableLast1();
    dds::Entity reader(dds::check(dds_create_reader(participant.get(), topic.get(), qos, nullptr), "reader"));
    dds_delete_qos(qos);
    void* samples[1] = {nullptr};
    dds_sample_info_t info[1];
    bool told = spec.before_go == 0;
    waitFor(
        [&] {
          for (;;) {
            const dds_return_t n = dds_take(reader.get(), samples, info, 1, 1);
            if (n <= 0) break;
            if (info[0].valid_data) {
              const auto* m = static_cast<const vpsc_msgs_Image*>(samples[0]);
              const uint32_t k = static_cast<uint32_t>(m->header.stamp.sec);
              bool ok = m->width == spec.width && m->height == spec.height &&
                        m->data._length == size_t(spec.width) * 3 * spec.height;
              for (size_t i = 0; ok && i < m->data._length; ++i) ok = m->data._buffer[i] == patternByte(k, i);
              ++r.samples;
              r.intact += ok;
              r.last_index = k;
            }
            dds_return_loan(reader.get(), samples, n);
          }
          if (!told && r.last_index + 1 >= int64_t(spec.before_go)) {
            r.resident_at_go_kb = residentKb();
            told = write(go[1], "g", 1) == 1;
          }
        },
        [&] { return r.last_index + 1 >= int64_t(spec.count); }, 120.0);
    r.resident_at_end_kb = residentKb();
  }
  close(go[1]);
  int status = 0;
  if (waitpid(pid, &status, 0) == pid && WIFEXITED(status)) r.publisher_status = WEXITSTATUS(status);
  return r;
}

// The receive buffers' resident cost, from samples of three datagrams each (40 kB; Cyclone's default
// MaxMessageSize is 14720 B): the first two wait in the buffer for the third, so every sample moves the
// buffer on by about 30 kB and 120 samples fill and replace several buffers. Measured on this 2-core VM
// (2026-12-17): 1.26-1.68 MB of resident growth with Cyclone's default 1 MiB buffer, 0.26 MB with the
// shipped 256 KiB; the bound is twice that.
TEST(DdsReceiveBuffers, CostLittleResidentMemory) {
  Graph g("dds-receive-buffers");  // a private domain and the shipped loopback config
  Images spec;
  spec.count = 120;
  spec.width = 200, spec.height = 67;  // 40,200 B
  spec.before_go = 5;                  // the reader's own first allocations are made by then
  const Received r = receive(spec);
  ASSERT_EQ(r.publisher_status, 0) << "the publisher did not get every sample acknowledged";
  ASSERT_EQ(r.last_index + 1, int64_t(spec.count));
  EXPECT_EQ(r.intact, r.samples);
  const long growth_kb = r.resident_at_end_kb - r.resident_at_go_kb;
  RecordProperty("resident_growth_kb", std::to_string(growth_kb));
  EXPECT_LE(growth_kb, 512) << "resident memory " << r.resident_at_go_kb << " kB after " << spec.before_go
                            << " samples, " << r.resident_at_end_kb << " kB after " << spec.count
                            << ": the receive buffers (params/dds/loopback.xml, Sizing/ReceiveBufferSize) "
                               "cost more than 0.5 MB";
}

// The largest message the graph carries: a 1280x720 bgr8 image (vpsc-camera-capture's, 2,764,800 B, about
// 200 datagrams, kept across several receive buffers), every byte intact.
TEST(DdsReceiveBuffers, TheLargestImageGetsThroughIntact) {
  Graph g("dds-largest-image");
  Images spec;
  spec.count = 10;
  spec.width = 1280, spec.height = 720;
  const Received r = receive(spec);
  ASSERT_EQ(r.publisher_status, 0) << "the publisher did not get every image acknowledged";
  EXPECT_EQ(r.last_index + 1, int64_t(spec.count));
  EXPECT_GT(r.samples, 0u);
  EXPECT_EQ(r.intact, r.samples) << "images arrived damaged";
}

}  // namespace
}  // namespace vpsc::test
