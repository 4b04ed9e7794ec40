// Fuzz target: vpsc-console's core (solver/console/console_core.hpp) as the node runs it, fed a sequence of
// events decoded from the input: connections opening and closing (up to 6 clients, more than max_clients),
// their text and binary frames (arbitrary bytes, and well-formed operator-input packets with chosen sequence
// numbers and buttons, so that the accepted path is fuzzed too), plain HTTP requests and WebSocket handshakes
// (method, target and header lines from the input), safe joint commands carrying published stamps, the status
// built from it all, and the monotonic clock moving on (never back). Properties: nothing throws; at most one
// controller, an open client not being closed; only the controller's packets are published (it held control
// before and after); every text goes to an open client and is a JSON object with a server op, "you" true for
// the holder alone, the control messages alone marked latest_wins; closes carry 1008 or 1013 and a reason of
// at most 123 bytes; every HTTP response carries the security headers, and a 200 or an accepted handshake
// only for a request that carried the token; the status is a JSON object; every refusal kind is a known one.
//
// Input: records of [kind byte][length: 2 bytes, little-endian][length bytes], the last one cut short where
// the input ends. VPSC_FUZZ_WRITE_SEEDS=DIR writes seeds in that form (a controlling client, viewers,
// misbehaving clients, HTTP requests).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "console_core.hpp"
#include "console_status.hpp"
#include "operator_packet.hpp"

namespace {

namespace console = vpsc::console;
namespace http = vpsc::http;
using Json = nlohmann::json;

enum Kind : uint8_t {
  kOpen = 0,
  kClose,
  kText,
  kBinary,
  kPacket,
  kHttp,
  kHandshake,
  kAdvance,
  kSafeJointCommand,
  kStatus,
  kKinds
};

const std::string kToken = "00112233445566778899aabbccddeeff";
constexpr uint64_t kMaxId = 6;

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "fuzz_console_input: %s\n", what.c_str());
  std::abort();
}

console::ConsoleOptions options() {
  console::ConsoleOptions o;
  o.token = kToken;
  o.max_clients = 4;
  o.max_text_frame_bytes = 512;
  o.max_packet_rate_hz = 50;
  o.console_name = "vpsc-console@fuzz";
  o.pair_name = "ur5_pair";
  return o;
}

// "METHOD\nTARGET\nname: value\n...": a request from the input's bytes.
http::Request request(const std::string& body) {
  http::Request r;
  r.remote = "127.0.0.1:40000";
  r.tls = true;
  size_t at = 0, line = 0;
  while (at <= body.size()) {
    const size_t end = std::min(body.find('\n', at), body.size());
    const std::string text = body.substr(at, end - at);
    if (line == 0) {
      r.method = text;
    } else if (line == 1) {
      r.target = text;
    } else {
      const size_t colon = text.find(':');
      if (colon != std::string::npos) {
        std::string value = text.substr(colon + 1);
        while (!value.empty() && value.front() == ' ') value.erase(0, 1);
        r.headers.emplace_back(http::asciiLower(text.substr(0, colon)), value);
      }
    }
    ++line;
    at = end + 1;
  }
  return r;
}

bool carriesToken(const http::Request& r) {
  std::string decoded;
  if (r.target.find(kToken) != std::string::npos) return true;
  if (http::percentDecode(r.target, true, &decoded) && decoded.find(kToken) != std::string::npos) return true;
  for (const auto& [name, value] : r.headers) {
    if (name == "cookie" && value.find(kToken) != std::string::npos) return true;
  }
  return false;
}

void checkResponse(const http::Response& r, const http::Request& req, const char* what) {
  static const std::set<int> statuses = {200, 400, 401, 403, 404, 405, 426, 503};
  if (statuses.count(r.status) == 0) fail(std::string(what) + ": status " + std::to_string(r.status));
  if (r.header("cache-control") != "no-store" || r.header("x-content-type-options") != "nosniff" ||
      r.header("content-security-policy") != console::kContentSecurityPolicy || r.header("content-type").empty()) {
    fail(std::string(what) + ": a response without the security headers (status " + std::to_string(r.status) + ")");
  }
  if (r.status == 200 && !carriesToken(req)) fail(std::string(what) + ": 200 for a request without the token");
  if (r.status == 401 && (r.body.find(kToken) != std::string::npos || !r.header("set-cookie").empty())) {
    fail(std::string(what) + ": the token in a 401");
  }
}

struct Harness {
  console::ConsoleCore core;
  console::GraphView view;
  std::set<uint64_t> open;     // as the server sees them
  std::set<uint64_t> closing;  // the core asked for their close; the server has not reported it yet
  std::vector<int64_t> stamps;  // published inputs' stamps, for the safe joint commands
  std::map<uint64_t, uint32_t> last_sequence;  // kPacket's, per client
  double now = 1.0;
  int64_t wall = 1797219135000000000;

  Harness()
      : core(options(), {console::webAsset("/index.html", "<!DOCTYPE html>"),
                         console::webAsset("/console.js", "export {};")}) {}

  void checkOutbox(const console::Outbox& out, uint64_t from, const std::optional<uint64_t>& before) {
    const auto controller = core.controller();
    if (controller && (open.count(*controller) == 0 || closing.count(*controller) != 0)) {
      fail("the controller " + std::to_string(*controller) + " is not an open client");
    }
    if (core.clients() > options().max_clients) fail("more clients than max_clients");
    for (const auto& in : out.operator_inputs) {
      if (in.client != from || before != from || controller != from) {
        fail("a packet of client " + std::to_string(in.client) + " published while it did not hold control");
      }
      if (in.stamp_ns != wall) fail("a published input not stamped with its receive time");
      stamps.push_back(in.stamp_ns);
      if (stamps.size() > 64) stamps.erase(stamps.begin());
    }
    for (const auto& r : out.safety_resets) {
      if (before != from) fail("a reset from a client without control");
      if (r.requested_by.size() > console::kMaxRequestedByBytes) fail("requested_by over the IDL's 63 bytes");
    }
    static const std::set<std::string> server_ops = {"hello", "control", "pong", "refused", "resetSent"};
    for (const auto& t : out.texts) {
      if (open.count(t.client) == 0) fail("a text to client " + std::to_string(t.client) + ", not open");
      const Json j = Json::parse(t.json, nullptr, false);
      if (j.is_discarded() || !j.is_object() || !j.contains("op") || !j["op"].is_string() ||
          server_ops.count(j["op"].get<std::string>()) == 0) {
        fail("a text that is not JSON with a server op: " + t.json.substr(0, 200));
      }
      if (t.latest_wins != (j["op"] == "control")) fail("latest_wins not on exactly the control messages");
      if (j["op"] == "control") {
        if (!j["you"].is_boolean() || j["you"].get<bool>() != (controller == t.client)) fail("a wrong 'you'");
        if (j["holder"].is_null() != !controller) fail("a control message naming the wrong holder");
      }
      if (j["op"] == "refused") {
        const auto& kinds = console::refusalKinds();
        if (!j["kind"].is_string() || std::find(kinds.begin(), kinds.end(), j["kind"].get<std::string>()) == kinds.end()) {
          fail("an unknown refusal kind: " + t.json.substr(0, 200));
        }
      }
    }
    for (const auto& c : out.closes) {
      if (c.code != console::kClosePolicyViolation && c.code != console::kCloseTryAgainLater) {
        fail("close code " + std::to_string(c.code));
      }
      if (c.reason.size() > console::kMaxCloseReasonBytes) fail("a close reason over 123 bytes");
      if (c.code == console::kCloseTryAgainLater) {
        open.erase(c.client);  // refused as it opened: the server closes it, the core never had it
      } else {
        closing.insert(c.client);
      }
    }
    for (const auto& [kind, n] : core.refusalCounts()) {
      const auto& kinds = console::refusalKinds();
      if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end()) fail("counted an unknown kind " + kind);
    }
  }

  void event(uint8_t kind, const uint8_t* body, size_t size) {
    const uint8_t first = size > 0 ? body[0] : 0;
    const uint64_t id = 1 + first % kMaxId;
    const std::string rest(size > 1 ? reinterpret_cast<const char*>(body) + 1 : "", size > 1 ? size - 1 : 0);
    const std::optional<uint64_t> before = core.controller();
    console::Outbox out;
    switch (kind % kKinds) {
      case kOpen:
        if (open.count(id) != 0) return;
        open.insert(id);
        core.open(id, "10.0.0." + std::to_string(id) + ":5000", now, wall, &out);
        break;
      case kClose:
        if (open.count(id) == 0) return;
        open.erase(id);
        closing.erase(id);
        core.close(id, now, wall, &out);
        break;
      case kText:
        if (open.count(id) == 0) return;
        core.text(id, rest, now, wall, &out);
        break;
      case kBinary:
        if (open.count(id) == 0) return;
        core.binary(id, rest, now, wall, &out);
        break;
      case kPacket: {
        // A well-formed packet: 4 bytes of sequence offset from the last, 1 of buttons, 1 of tracking, 1 of
        // delay (sent that many 4 ms before now: late ones and timely ones; none: sent now).
        if (open.count(id) == 0) return;
        uint32_t step = 0;
        for (size_t i = 0; i < 4 && i < rest.size(); ++i) step |= static_cast<uint32_t>(static_cast<uint8_t>(rest[i])) << (8 * i);
        vpsc::input::OperatorSample s;
        s.sequence = last_sequence[id] += (rest.size() < 4 ? 1u : step);
        s.controllers[0].buttons = rest.size() > 4 ? static_cast<uint8_t>(rest[4]) & 7u : 1u;
        s.controllers[1].tracking_valid = rest.size() > 5 && (rest[5] & 1) != 0;
        const int64_t delay_ns = rest.size() > 6 ? static_cast<int64_t>(static_cast<uint8_t>(rest[6])) * 4'000'000 : 0;
        s.sender_time_ns = static_cast<uint64_t>(std::max<int64_t>(0, std::llround(now * 1e9) - delay_ns));
        const auto p = vpsc::input::encodePacket(s);
        core.binary(id, p.data(), p.size(), now, wall, &out);
        break;
      }
      case kHttp: {
        const http::Request req = request(rest);
        checkResponse(core.http(req), req, "http");
        break;
      }
      case kHandshake: {
        const http::Request req = request(rest);
        std::vector<std::string> offered;
        if (first & 1) offered.push_back(console::kSubprotocol);
        if (first & 2) offered.push_back("foxglove.sdk.v1");
        std::string selected;
        http::Response refusal;
        if (core.judgeHandshake(req, offered, &selected, &refusal, &out)) {
          if (selected != console::kSubprotocol) fail("accepted with subprotocol '" + selected + "'");
          if (!carriesToken(req) || (first & 1) == 0 || req.path() != console::kWebSocketPath) {
            fail("a handshake accepted without the token, the subprotocol or the path");
          }
        } else {
          checkResponse(refusal, req, "handshake refusal");
          if (refusal.status == 200) fail("a handshake refused with 200");
        }
        break;
      }
      case kAdvance: {
        // Up to 2.55 s at once (the rate limit's second and the reset's second both pass), or none.
        now += first * 0.01;
        wall += static_cast<int64_t>(first) * 10'000'000 + 1;
        return;
      }
      case kSafeJointCommand: {
        const int64_t stamp = stamps.empty() || (first & 0x80) ? static_cast<int64_t>(first) * 977
                                                               : stamps[first % stamps.size()];
        core.safeJointCommand(stamp, now);
        break;
      }
      case kStatus: {
        // The graph's view from the bytes; the status must be a JSON object whatever it holds.
        view.mode = console::GraphView::ModeState{static_cast<console::GraphView::Mode>(first % 3), (first & 8) != 0,
                                                  (first & 16) != 0, now - 0.1};
        view.setComponent({rest.substr(0, 20), static_cast<console::GraphView::Level>(first % 3), rest, now});
        if (view.components.size() > 8) view.components.erase(view.components.begin());
        view.ee_goal = console::GraphView::EeGoal{(first & 1) != 0, wall, (first & 2) != 0 ? wall - 5 : 0, now};
        const Json j = Json::parse(console::statusJson(view, core, now, wall), nullptr, false);
        if (j.is_discarded() || !j.is_object() || j["op"] != "status") fail("a status that is not JSON");
        if (j["console"]["clients"] != core.clients()) fail("the status miscounts the clients");
        return;
      }
    }
    checkOutbox(out, id, before);
  }
};

void writeSeeds(const std::string& dir) {
  const auto record = [](uint8_t kind, const std::string& body) {
    std::string r(1, static_cast<char>(kind));
    r += static_cast<char>(body.size() & 0xff);
    r += static_cast<char>((body.size() >> 8) & 0xff);
    return r + body;
  };
  const auto text = [&](char id, const std::string& t) { return record(kText, std::string(1, id) + t); };
  const std::string cookie = "cookie: vpsc_console_token=" + kToken;
  const std::vector<std::vector<std::string>> seeds = {
      // A controlling client driving, a viewer refused, a reset, the latency measured, the status.
      {record(kOpen, "\x00"), record(kOpen, "\x01"), text('\x00', R"({"op":"hello","name":"Alice"})"),
       text('\x00', R"({"op":"takeControl"})"), text('\x01', R"({"op":"takeControl"})"),
       record(kPacket, std::string("\x00\x01\x00\x00\x00\x01\x01", 7)),
       record(kPacket, std::string("\x00\x01\x00\x00\x00\x01\x01", 7)), record(kSafeJointCommand, "\x00"),
       record(kPacket, std::string("\x01\x01\x00\x00\x00\x01\x01", 7)),
       text('\x00', R"({"op":"resetSafetyGate","confirm":true})"), record(kAdvance, "\x64"),
       text('\x00', R"({"op":"ping","clientTimeMs":12.5})"), record(kStatus, "\x05vpsc-input-mapper"),
       text('\x00', R"({"op":"releaseControl"})"), record(kClose, "\x00")},
      // Misbehaving: garbage text and packets in a row until closed, a replayed and a far-off packet.
      {record(kOpen, "\x02"), text('\x02', R"({"op":"takeControl"})"), text('\x02', "{"),
       text('\x02', R"({"op":"ping","clientTimeMs":"x"})"), text('\x02', R"({"op":"hello","name":"a\u0001"})"),
       record(kBinary, "\x02VPIN"), record(kPacket, std::string("\x02\x05\x00\x00\x00", 5)),
       record(kPacket, std::string("\x02\x00\x00\x00\x00", 5)),
       record(kPacket, std::string("\x02\x00\x00\x10\x00", 5)), text('\x02', R"({"op":"nope"})"),
       text('\x02', std::string(600, '['))},
      // HTTP requests and handshakes, good and bad.
      {record(kHttp, "\x00GET\n/?token=" + kToken), record(kHttp, "\x00HEAD\n/console.js\n" + cookie),
       record(kHttp, "\x00GET\n/console.js"), record(kHttp, "\x00POST\n/"), record(kHttp, "\x00GET\n/nope\n" + cookie),
       record(kHttp, "\x00GET\n*"), record(kHandshake, "\x01GET\n/ws\n" + cookie + "\nhost: h:1\norigin: https://h:1"),
       record(kHandshake, "\x01GET\n/ws\n" + cookie + "\nhost: h:1\norigin: https://evil"),
       record(kHandshake, "\x02GET\n/ws?token=" + kToken), record(kHandshake, "\x01GET\n/ws")},
      // More clients than max_clients.
      {record(kOpen, "\x00"), record(kOpen, "\x01"), record(kOpen, "\x02"), record(kOpen, "\x03"),
       record(kOpen, "\x04"), record(kOpen, "\x05"), record(kClose, "\x01"), record(kOpen, "\x01"),
       record(kHandshake, "\x01GET\n/ws\n" + cookie)},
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
  size_t at = 0;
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
    h.event(kind, data + at, length);
    at += length;
  }
  return 0;
}
