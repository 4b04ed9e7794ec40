// Fuzz target: a Foxglove client session (solver/foxglove/ws_protocol.hpp) as vpsc-foxglove-bridge runs it,
// fed a sequence of events decoded from the input: a client's text and binary frames (arbitrary bytes), the
// graph's messages on a few channels (one latched, one bulky), time frames, channels added and removed, and
// the socket taking frames. Properties: nothing throws; the send queue never holds more than its cap; every
// text frame the server sends is JSON with a server op; every binary frame is message data for a live
// subscription or a time frame, of the right length; the queue's byte accounting adds up.
//
// Input: records of [kind byte][length: 2 bytes, little-endian][length bytes], the last one cut short where
// the input ends. VPSC_FUZZ_WRITE_SEEDS=DIR writes seeds in that form (a subscribing, querying, misbehaving
// client).
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "ws_protocol.hpp"

namespace {

namespace ws = vpsc::foxglove::ws;

enum Kind : uint8_t { kText = 0, kBinary, kPublish, kTime, kTake, kAddChannel, kRemoveChannel, kKinds };

constexpr size_t kCap = 4096;

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "fuzz_foxglove_protocol: %s\n", what.c_str());
  std::abort();
}

ws::Channel channel(const std::string& topic, bool latched, bool bulky) {
  ws::Channel c;
  c.topic = topic;
  c.schema_name = "vpsc_msgs::JointStates";
  c.schema = "module vpsc_msgs { struct JointStates { sequence<double> position; }; };";
  c.latched = latched;
  c.bulky = bulky;
  return c;
}

struct Harness {
  ws::ChannelTable table;
  ws::Parameters parameters{{"/robot_description", std::string(1500, 'u')}, {"/x", "y"}};
  ws::ServerInfo info;
  ws::SessionLimits limits;
  std::unique_ptr<ws::ClientSession> session;
  int added = 0;

  Harness() {
    table.add(channel("vpsc/joint_states", false, false));
    table.add(channel("vpsc/foxglove/scene", true, false));
    table.add(channel("vpsc/foxglove/camera_image", false, true));
    limits.send_queue_bytes = kCap;
    limits.max_text_frame_bytes = 4096;
    limits.max_subscriptions = 4;
    limits.max_consecutive_bad_requests = 8;
    limits.socket_buffer_threshold_bytes = 2048;
    reopen();
  }

  // A closed session is what the server drops; a new client connects, so the fuzzing goes on.
  void reopen() {
    session = std::make_unique<ws::ClientSession>(table, parameters, limits);
    session->open(info);
  }

  void check() const {
    const ws::QueueStats& s = session->queue().stats();
    if (s.queued_bytes > kCap || s.max_queued_bytes > kCap) {
      fail("the send queue holds " + std::to_string(s.queued_bytes) + " bytes (max " +
           std::to_string(s.max_queued_bytes) + "), over its cap of " + std::to_string(kCap));
    }
    uint64_t per_channel = s.dropped_time.bytes;
    for (const auto& [id, count] : s.dropped_by_channel) per_channel += count.bytes;
    if (per_channel != s.dropped.bytes) fail("dropped bytes per channel do not add up to the total");
    size_t queued = 0;
    for (const ws::Frame* f : session->queue().frames()) queued += f->bytes.size();
    if (queued != s.queued_bytes) fail("queued_bytes is not the sum of the queued frames");
  }

  void checkFrame(const ws::Frame& f) const {
    static const std::set<std::string> server_ops = {"serverInfo", "advertise", "unadvertise", "status",
                                                     "parameterValues"};
    if (!f.binary) {
      const nlohmann::json j = nlohmann::json::parse(f.bytes, nullptr, false);
      if (j.is_discarded() || !j.is_object() || !j.contains("op") || !j["op"].is_string() ||
          server_ops.count(j["op"].get<std::string>()) == 0) {
        fail("the server sent a text frame that is not JSON with a server op: " + f.bytes.substr(0, 200));
      }
      return;
    }
    if (f.bytes.empty()) fail("an empty binary frame");
    const auto op = static_cast<uint8_t>(f.bytes[0]);
    if (op == ws::kOpTime) {
      if (f.bytes.size() != ws::kTimeFrameSize || f.kind != ws::Frame::Kind::kTime) fail("a bad time frame");
      return;
    }
    if (op != ws::kOpMessageData || f.bytes.size() < ws::kMessageDataHeaderSize ||
        f.kind != ws::Frame::Kind::kMessage) {
      fail("a binary frame that is neither message data nor time");
    }
    uint32_t sub = 0;
    for (int i = 3; i >= 0; --i) sub = (sub << 8) | static_cast<uint8_t>(f.bytes[1 + static_cast<size_t>(i)]);
    // Frames of an ended subscription are removed with it: what goes out belongs to a live one.
    const auto live = session->subscriptionId(f.channel);
    if (!live || *live != sub) fail("message data for subscription " + std::to_string(sub) + ", not live");
  }

  void event(uint8_t kind, const uint8_t* body, size_t size, uint64_t step) {
    const uint8_t first = size > 0 ? body[0] : 0;
    switch (kind % kKinds) {
      case kText:
        session->onText(reinterpret_cast<const char*>(body), size);
        break;
      case kBinary:
        session->onBinary(body, size);
        break;
      case kPublish: {
        // The first byte picks the channel (ids from 1, also ones removed or never added), the rest is the
        // payload, prefixed with 2.5 kB for a bulky image so that the queue overflows.
        const uint32_t id = first % 8u;
        std::string payload(size > 0 ? reinterpret_cast<const char*>(body) + 1 : "", size > 0 ? size - 1 : 0);
        const ws::Channel* c = table.find(id);
        if (c != nullptr && c->bulky) payload = std::string(2500, 'i') + payload;
        if (c != nullptr && c->latched) {
          table.setLatched(id, step, std::make_shared<const std::string>(payload));
        }
        session->publish(id, step, reinterpret_cast<const uint8_t*>(payload.data()), payload.size());
        break;
      }
      case kTime:
        session->sendTime(step);
        break;
      case kTake: {
        ws::Frame f;
        const size_t buffered = static_cast<size_t>(first) * 16u;
        for (int n = 0; n <= first % 4 && session->takeFrame(buffered, &f); ++n) checkFrame(f);
        break;
      }
      case kAddChannel: {
        if (added >= 16) break;  // ids grow, the table stays small
        const uint32_t id =
            table.add(channel("vpsc/extra_" + std::to_string(added++), first & 1u, first & 2u));
        session->advertise({id, id + 1000});
        break;
      }
      case kRemoveChannel: {
        const uint32_t id = first % 8u;
        session->unadvertise({id});
        table.remove(id);
        break;
      }
    }
    check();
    if (session->closeRequested()) {
      if (session->closeReason().empty()) fail("a close without a reason");
      ws::Frame f;
      while (session->takeFrame(0, &f)) checkFrame(f);
      reopen();
    }
  }
};

void writeSeeds(const std::string& dir) {
  const auto record = [](uint8_t kind, const std::string& body) {
    std::string r(1, static_cast<char>(kind));
    r += static_cast<char>(body.size() & 0xff);
    r += static_cast<char>((body.size() >> 8) & 0xff);
    return r + body;
  };
  const std::vector<std::vector<std::string>> seeds = {
      {record(kText, R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1},{"id":2,"channelId":3}]})"),
       record(kPublish, "\x01payload"), record(kPublish, std::string("\x03", 1) + "image"), record(kTime, ""),
       record(kTake, std::string("\x03", 1)), record(kText, R"({"op":"unsubscribe","subscriptionIds":[1]})")},
      {record(kText, R"({"op":"getParameters","parameterNames":[],"id":"a"})"),
       record(kText, R"({"op":"subscribeParameterUpdates","parameterNames":["/robot_description"]})"),
       record(kText, R"({"op":"unsubscribeParameterUpdates","parameterNames":[]})"), record(kTake, "")},
      {record(kPublish, "\x02scene"),
       record(kText, R"({"op":"subscribe","subscriptions":[{"id":5,"channelId":2}]})"),
       record(kAddChannel, "\x01"), record(kRemoveChannel, "\x02"), record(kTake, "")},
      {record(kText, R"({"op":"setParameters","parameters":[]})"), record(kText, R"({"op":"advertise"})"),
       record(kBinary, std::string("\x01\x01\x00\x00\x00x", 6)), record(kText, "{"),
       record(kText, R"({"op":7})")},
  };
  for (size_t i = 0; i < seeds.size(); ++i) {
    std::string bytes;
    for (const std::string& r : seeds[i]) bytes += r;
    std::ofstream(dir + "/session-" + std::to_string(i), std::ios::binary) << bytes;
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (const char* dir = std::getenv("VPSC_FUZZ_WRITE_SEEDS")) writeSeeds(dir);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Harness h;
  h.check();
  size_t at = 0;
  uint64_t step = 0;
  while (at < size) {
    const uint8_t kind = data[at++];
    size_t length = 0;
    if (at + 2 <= size) {
      length = static_cast<size_t>(data[at]) | (static_cast<size_t>(data[at + 1]) << 8);
      at += 2;
    } else {
      at = size;
    }
    if (length > size - at) length = size - at;
    h.event(kind, data + at, length, ++step);
    at += length;
  }
  return 0;
}
