// The web server (components/web/web_server.hpp) as the Foxglove bridge uses it (plain WebSocket, named
// vpsc-foxglove-bridge) against raw TCP clients on the loopback, in-process: the subprotocol handshake
// (HTTP 400 with the reason, or the chosen one), a port in use, the client limit's close reason, and the
// back-pressure -- a client that reads nothing holds at most the socket threshold plus one frame inside
// websocketpp while a reading client keeps getting its frames. Every wait is for a condition (with a generous
// limit), never a timing.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "vpsc/errors.hpp"
#include "wait_for.hpp"
#include "web_server.hpp"

namespace vpsc::web {
namespace {

using test::kPatience;
using test::waitFor;

/// A blocking TCP client on 127.0.0.1 that speaks just enough WebSocket to test the server.
class RawClient {
 public:
  explicit RawClient(uint16_t port, int receive_buffer_bytes = 0) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    if (receive_buffer_bytes > 0) {
      ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &receive_buffer_bytes, sizeof receive_buffer_bytes);
    }
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    connected_ = ::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  }
  ~RawClient() {
    if (fd_ >= 0) ::close(fd_);
  }
  bool connected() const { return connected_; }

  /// Sends one frame: FIN set, `masked` as a client must (RFC 6455 5.3; the mask key is fixed, its value
  /// does not matter), `length` the length the header claims (the payload's own unless given).
  void sendFrame(int opcode, const std::string& payload, bool masked = true, uint64_t length = ~0ull) {
    if (length == ~0ull) length = payload.size();
    std::string f(1, static_cast<char>(0x80 | opcode));
    const char mask_bit = masked ? char(0x80) : char(0);
    if (length < 126) {
      f += static_cast<char>(mask_bit | static_cast<char>(length));
    } else if (length < 65536) {
      f += static_cast<char>(mask_bit | 126);
      f += static_cast<char>(length >> 8);
      f += static_cast<char>(length & 0xff);
    } else {
      f += static_cast<char>(mask_bit | 127);
      for (int i = 7; i >= 0; --i) f += static_cast<char>((length >> (8 * i)) & 0xff);
    }
    const char key[4] = {0x12, 0x34, 0x56, 0x78};
    if (masked) f.append(key, 4);
    for (size_t i = 0; i < payload.size(); ++i)
      f += masked ? static_cast<char>(payload[i] ^ key[i % 4]) : payload[i];
    ::send(fd_, f.data(), f.size(), MSG_NOSIGNAL);
  }
  /// Ends the TCP connection without a close frame.
  void drop() {
    ::close(fd_);
    fd_ = -1;
  }
  /// The server has closed the connection (end of stream now readable); never blocks.
  bool closedByPeer() const {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, 0) <= 0) return false;
    char c;
    return ::recv(fd_, &c, 1, MSG_PEEK | MSG_DONTWAIT) <= 0;
  }

  /// Sends the upgrade request offering `protocols` ("a, b"; empty: no Sec-WebSocket-Protocol header) and
  /// returns the response up to the end of its headers, plus a body if the server sent one with them.
  std::string handshake(const std::string& protocols) {
    std::string request =
        "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: Upgrade\r\nUpgrade: websocket\r\n"
        "Sec-WebSocket-Version: 13\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n";
    if (!protocols.empty()) request += "Sec-WebSocket-Protocol: " + protocols + "\r\n";
    request += "\r\n";
    ::send(fd_, request.data(), request.size(), MSG_NOSIGNAL);
    while (buffer_.find("\r\n\r\n") == std::string::npos && readSome()) {
    }
    const size_t end = buffer_.find("\r\n\r\n");
    if (end == std::string::npos) return buffer_;
    std::string head = buffer_.substr(0, end + 4);
    buffer_.erase(0, end + 4);
    if (head.rfind("HTTP/1.1 101", 0) != 0) {
      while (readSome()) {  // the server closes after a refusal: the body is the rest
      }
      head += buffer_;
    }
    return head;
  }

  struct Frame {
    int opcode = -1;  // -1: the connection ended first
    std::string payload;
  };
  /// The next server frame (unmasked, as a server sends them).
  Frame readFrame() {
    for (;;) {
      if (buffer_.size() >= 2) {
        size_t length = static_cast<uint8_t>(buffer_[1]) & 0x7f, header = 2;
        if (length == 126 && buffer_.size() >= 4) {
          length = (size_t(uint8_t(buffer_[2])) << 8) | uint8_t(buffer_[3]);
          header = 4;
        } else if (length == 127 && buffer_.size() >= 10) {
          length = 0;
          for (int i = 0; i < 8; ++i) length = (length << 8) | uint8_t(buffer_[2 + i]);
          header = 10;
        } else if (length >= 126) {
          header = 0;  // the extended length has not arrived yet
        }
        if (header > 0 && buffer_.size() >= header + length) {
          Frame f{static_cast<uint8_t>(buffer_[0]) & 0x0f, buffer_.substr(header, length)};
          buffer_.erase(0, header + length);
          return f;
        }
      }
      if (!readSome()) return {};
    }
  }

 private:
  bool readSome() {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(std::chrono::milliseconds(kPatience).count())) <= 0) return false;
    char chunk[65536];
    const ssize_t n = ::recv(fd_, chunk, sizeof chunk, 0);
    if (n <= 0) return false;
    buffer_.append(chunk, static_cast<size_t>(n));
    return true;
  }

  int fd_ = -1;
  bool connected_ = false;
  std::string buffer_;
};

/// A server on a free loopback port whose callbacks record what happened; next_frame hands every client up
/// to kMaxFramesPerClient binary frames of `frame_bytes`.
constexpr uint64_t kMaxFramesPerClient = 400;
struct Harness {
  std::mutex mutex;
  std::vector<std::string> opened;  // "remote subprotocol"
  std::map<ClientId, uint64_t> pulled;
  std::vector<ClientId> ids;
  std::vector<std::string> closes;  // the on_close reasons, in order
  uint64_t overflow_reported = 0;   // the sum of on_handshake_overflow's `closed`
  uint64_t overflow_total = 0;      // its last `total`
  std::atomic<size_t> frame_bytes{65536};
  std::atomic<uint64_t> frames_per_client{kMaxFramesPerClient};
  std::unique_ptr<WebServer> server;

  explicit Harness(size_t max_clients = 16, size_t socket_buffer_bytes = 256 << 10,
                   size_t max_handshaking = 64, long open_handshake_timeout_ms = 5000,
                   uint64_t frames = kMaxFramesPerClient)
      : frames_per_client(frames) {
    WebServerOptions o;
    o.name = "vpsc-foxglove-bridge";
    o.self_in_logs = "the bridge";
    o.address = "127.0.0.1";
    o.port = 0;
    o.max_clients = max_clients;
    o.socket_buffer_bytes = socket_buffer_bytes;
    o.max_handshaking = max_handshaking;
    // Every test client comes from 127.0.0.1: the per-address cap (tested in test_web_server.cpp) set above
    // the global one, so that these tests see the global cap alone.
    o.max_handshaking_per_address = max_handshaking + 1;
    o.open_handshake_timeout_ms = open_handshake_timeout_ms;
    WebHandlers h;
    h.judge_handshake = [](const http::Request&, const std::vector<std::string>& offered,
                           std::string* selected, http::Response* refusal) {
      for (const std::string& p : offered) {
        if (p == "foxglove.sdk.v1" || p == "foxglove.websocket.v1") {
          *selected = p;
          return true;
        }
      }
      refusal->status = 400;
      refusal->body = "speaks foxglove.sdk.v1 and foxglove.websocket.v1 only\n";
      return false;
    };
    h.on_refused = [](const std::string&, const std::string&) {};
    h.on_open = [this](ClientId id, const http::Request& request, const std::string& subprotocol) {
      std::lock_guard<std::mutex> lock(mutex);
      opened.push_back(request.remote + " " + subprotocol);
      ids.push_back(id);
      pulled[id] = 0;
    };
    h.on_message = [](ClientId, const std::string&, bool) {};
    h.on_close = [this](ClientId, const std::string& why) {
      std::lock_guard<std::mutex> lock(mutex);
      closes.push_back(why);
    };
    h.on_handshake_overflow = [this](uint64_t closed, uint64_t total) {
      std::lock_guard<std::mutex> lock(mutex);
      overflow_reported += closed;
      overflow_total = total;
    };
    h.next_frame = [this](ClientId id, size_t, OutgoingFrame* out) {
      std::lock_guard<std::mutex> lock(mutex);
      // Bounded, so that a server that ignored its threshold fails the assertions instead of the machine.
      if (pulled[id] >= frames_per_client) return false;
      out->binary = true;
      out->bytes.assign(frame_bytes, 'x');
      ++pulled[id];
      return true;
    };
    server = std::make_unique<WebServer>(o, std::move(h));
    server->listen();
    server->start();
  }
  uint64_t pulledBy(size_t nth) {
    std::lock_guard<std::mutex> lock(mutex);
    return nth < ids.size() ? pulled[ids[nth]] : 0;
  }
  size_t openCount() {
    std::lock_guard<std::mutex> lock(mutex);
    return opened.size();
  }
  size_t closeCount() {
    std::lock_guard<std::mutex> lock(mutex);
    return closes.size();
  }
  std::string closeReason(size_t nth) {
    std::lock_guard<std::mutex> lock(mutex);
    return nth < closes.size() ? closes[nth] : std::string();
  }
};

TEST(FoxgloveWebSocketServer, AHandshakeWithoutAFoxgloveSubprotocolGetsHttp400WithTheReason) {
  Harness h;
  for (const std::string offered : {"chat, superchat", ""}) {
    SCOPED_TRACE("offered: '" + offered + "'");
    RawClient c(h.server->port());
    ASSERT_TRUE(c.connected());
    const std::string response = c.handshake(offered);
    EXPECT_EQ(response.rfind("HTTP/1.1 400", 0), 0u) << response;
    EXPECT_NE(response.find("speaks foxglove.sdk.v1 and foxglove.websocket.v1 only"), std::string::npos)
        << response;
  }
  EXPECT_EQ(h.openCount(), 0u);
}

TEST(FoxgloveWebSocketServer, TheChosenSubprotocolIsAnsweredAndReported) {
  Harness h;
  RawClient c(h.server->port());
  const std::string response = c.handshake("chat, foxglove.websocket.v1, foxglove.sdk.v1");
  EXPECT_EQ(response.rfind("HTTP/1.1 101", 0), 0u) << response;
  EXPECT_NE(response.find("Sec-WebSocket-Protocol: foxglove.websocket.v1\r\n"), std::string::npos)
      << response;
  ASSERT_TRUE(waitFor([&] { return h.openCount() == 1; }));
  std::lock_guard<std::mutex> lock(h.mutex);
  EXPECT_EQ(h.opened[0].rfind("127.0.0.1:", 0), 0u) << h.opened[0];
  EXPECT_NE(h.opened[0].find(" foxglove.websocket.v1"), std::string::npos) << h.opened[0];
}

TEST(FoxgloveWebSocketServer, APortInUseIsAConfigErrorNamingTheAddress) {
  Harness first;
  WebServerOptions o;
  o.port = first.server->port();
  WebServer second(o, WebHandlers{});
  try {
    second.listen();
    ADD_FAILURE() << "a second server listened on port " << o.port;
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "address 127.0.0.1:" + std::to_string(o.port) + ": in use");
  }
}

TEST(FoxgloveWebSocketServer, AClientBeyondMaxClientsIsClosedWithTheReason) {
  Harness h(1);
  RawClient first(h.server->port());
  ASSERT_EQ(first.handshake("foxglove.sdk.v1").rfind("HTTP/1.1 101", 0), 0u);
  ASSERT_TRUE(waitFor([&] { return h.openCount() == 1; }));
  RawClient second(h.server->port());
  ASSERT_EQ(second.handshake("foxglove.sdk.v1").rfind("HTTP/1.1 101", 0), 0u);
  RawClient::Frame f = second.readFrame();
  ASSERT_EQ(f.opcode, 0x8) << "expected a close frame";
  ASSERT_GE(f.payload.size(), 2u);
  EXPECT_EQ((uint8_t(f.payload[0]) << 8) | uint8_t(f.payload[1]), 1013);  // try again later
  EXPECT_EQ(f.payload.substr(2), "vpsc-foxglove-bridge: at most 1 clients at once (max_clients)");
  EXPECT_EQ(h.openCount(), 1u);
}

TEST(FoxgloveWebSocketServer, AClientThatReadsNothingHoldsAtMostTheThresholdPlusOneFrame) {
  constexpr size_t kThreshold = 128 << 10, kFrame = 64 << 10;
  Harness h(16, kThreshold);
  h.frame_bytes = kFrame;
  // A small receive buffer, never read: the kernel's buffers fill, then websocketpp's, then the server stops.
  RawClient stalled(h.server->port(), 16 << 10);
  ASSERT_EQ(stalled.handshake("foxglove.sdk.v1").rfind("HTTP/1.1 101", 0), 0u);
  ASSERT_TRUE(waitFor([&] { return h.openCount() == 1; }));
  h.server->wake(1);
  ASSERT_TRUE(waitFor([&] { return h.server->bufferedBytes() >= kThreshold; }))
      << "the stalled client's socket never filled; buffered " << h.server->bufferedBytes();
  // However often it is woken, the server pulls no frame while the socket holds the threshold: at most the
  // one frame that crossed it is above.
  for (int i = 0; i < 100; ++i) {
    const uint64_t looks = h.server->pumpCount();
    h.server->wake(1);
    // bufferedBytes() is as of the server's last look: wait for one after this wake.
    ASSERT_TRUE(waitFor([&] { return h.server->pumpCount() > looks; })) << "after wake " << i;
    ASSERT_LE(h.server->bufferedBytes(), kThreshold + kFrame) << "after wake " << i;
  }
  // A reading client meanwhile gets its frames: the stalled one blocks nobody, and the two together hold at
  // most the bound of each.
  RawClient reader(h.server->port());
  ASSERT_EQ(reader.handshake("foxglove.sdk.v1").rfind("HTTP/1.1 101", 0), 0u);
  ASSERT_TRUE(waitFor([&] { return h.openCount() == 2; }));
  for (int i = 0; i < 200; ++i) {
    h.server->wakeAll();
    const RawClient::Frame f = reader.readFrame();
    ASSERT_EQ(f.opcode, 0x2) << "frame " << i;
    ASSERT_EQ(f.payload.size(), kFrame);
    ASSERT_LE(h.server->bufferedBytes(), 2 * (kThreshold + kFrame)) << "frame " << i;
  }
  EXPECT_GE(h.pulledBy(1), 200u);
}

/// The close code of a close frame's payload.
int closeCode(const RawClient::Frame& f) {
  return f.payload.size() >= 2 ? (uint8_t(f.payload[0]) << 8) | uint8_t(f.payload[1]) : -1;
}

TEST(FoxgloveWebSocketServer, AProtocolErrorIsLoggedAsClosedByTheBridgeWithItsCode) {
  Harness h(16, 256 << 10, 64, 5000, /*frames=*/0);
  struct Case {
    const char* what;
    int opcode;
    std::string payload;
    bool masked;
    uint64_t claimed_length;
    int code;
  };
  const std::vector<Case> cases = {
      {"an unmasked frame", 0x1, "hello", false, ~0ull, 1002},
      {"a text frame of invalid UTF-8", 0x1, "\xff\xfe\xfd", true, ~0ull, 1007},
      {"a frame over max_incoming_frame_bytes (64 KiB)", 0x2, "", true, 1u << 20, 1009},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    SCOPED_TRACE(c.what);
    RawClient client(h.server->port());
    ASSERT_EQ(client.handshake("foxglove.sdk.v1").rfind("HTTP/1.1 101", 0), 0u);
    ASSERT_TRUE(waitFor([&] { return h.openCount() == i + 1; }));
    client.sendFrame(c.opcode, c.payload, c.masked, c.claimed_length);
    const RawClient::Frame f = client.readFrame();
    ASSERT_EQ(f.opcode, 0x8) << "expected a close frame";
    EXPECT_EQ(closeCode(f), c.code);
    ASSERT_TRUE(waitFor([&] { return h.closeCount() == i + 1; }));
    const std::string why = h.closeReason(i);
    EXPECT_EQ(why.rfind("closed by the bridge (close code " + std::to_string(c.code), 0), 0u) << why;
  }
}

TEST(FoxgloveWebSocketServer, AClientsCloseAndADroppedConnectionAreLoggedAsSuch) {
  Harness h(16, 256 << 10, 64, 5000, /*frames=*/0);
  {
    RawClient client(h.server->port());
    ASSERT_EQ(client.handshake("foxglove.sdk.v1").rfind("HTTP/1.1 101", 0), 0u);
    ASSERT_TRUE(waitFor([&] { return h.openCount() == 1; }));
    client.sendFrame(0x8, std::string("\x03\xe8", 2) + "bye");  // 1000 normal closure
    const RawClient::Frame f = client.readFrame();
    ASSERT_EQ(f.opcode, 0x8) << "expected the close acknowledgement";
    EXPECT_EQ(closeCode(f), 1000);
    ASSERT_TRUE(waitFor([&] { return h.closeCount() == 1; }));
    EXPECT_EQ(h.closeReason(0), "closed by the client (close code 1000 'bye')");
  }
  {
    RawClient client(h.server->port());
    ASSERT_EQ(client.handshake("foxglove.sdk.v1").rfind("HTTP/1.1 101", 0), 0u);
    ASSERT_TRUE(waitFor([&] { return h.openCount() == 2; }));
    client.drop();
    ASSERT_TRUE(waitFor([&] { return h.closeCount() == 2; }));
    EXPECT_EQ(h.closeReason(1), "dropped without a close frame (close code 1006)");
  }
  {
    RawClient client(h.server->port());
    ASSERT_EQ(client.handshake("foxglove.sdk.v1").rfind("HTTP/1.1 101", 0), 0u);
    ASSERT_TRUE(waitFor([&] { return h.openCount() == 3; }));
    h.server->close(3, 1008, "too many bad requests");
    const RawClient::Frame f = client.readFrame();
    ASSERT_EQ(f.opcode, 0x8) << "expected a close frame";
    EXPECT_EQ(closeCode(f), 1008);
    ASSERT_TRUE(waitFor([&] { return h.closeCount() == 3; }));
    EXPECT_EQ(h.closeReason(2), "closed by the bridge (close code 1008 'too many bad requests')");
  }
}

TEST(FoxgloveWebSocketServer, ConnectionsBeyondTheHandshakeCapAreClosedAtOnceAndCounted) {
  constexpr size_t kCap = 8, kIdle = 20;
  // A handshake timeout far beyond the test, so that only the cap closes connections here.
  Harness h(2, 256 << 10, kCap, 600000, /*frames=*/0);
  std::vector<std::unique_ptr<RawClient>> idle;  // connect, never send a request
  for (size_t i = 0; i < kIdle; ++i) {
    idle.push_back(std::make_unique<RawClient>(h.server->port()));
    ASSERT_TRUE(idle.back()->connected()) << i;
  }
  ASSERT_TRUE(waitFor([&] { return h.server->handshakeOverflowCount() == kIdle - kCap; }))
      << h.server->handshakeOverflowCount();
  // The newest are the ones closed (the kernel hands accepted connections over in order).
  ASSERT_TRUE(waitFor([&] {
    size_t closed = 0;
    for (size_t i = kCap; i < kIdle; ++i) closed += idle[i]->closedByPeer() ? 1 : 0;
    return closed == kIdle - kCap;
  }));
  for (size_t i = 0; i < kCap; ++i) EXPECT_FALSE(idle[i]->closedByPeer()) << i;
  // Reported (at most once a second), all of them in the end.
  ASSERT_TRUE(waitFor([&] {
    std::lock_guard<std::mutex> lock(h.mutex);
    return h.overflow_reported == kIdle - kCap;
  }));
  {
    std::lock_guard<std::mutex> lock(h.mutex);
    EXPECT_EQ(h.overflow_total, kIdle - kCap);
  }
  // One of the waiting connections goes: a proper client takes its place and opens.
  idle[0]->drop();
  bool opened = false;
  ASSERT_TRUE(waitFor([&] {
    // Until the server has seen the drop, a new connection is still beyond the cap and closed: try again.
    RawClient proper(h.server->port());
    opened = proper.handshake("foxglove.sdk.v1").rfind("HTTP/1.1 101", 0) == 0;
    return opened && waitFor([&] { return h.openCount() == 1; });
  }));
  for (size_t i = 1; i < kCap; ++i) EXPECT_FALSE(idle[i]->closedByPeer()) << i;
}

TEST(FoxgloveWebSocketServer, AConnectionThatNeverHandshakesIsDroppedAtTheHandshakeTimeout) {
  Harness h(2, 256 << 10, 1, 1000, /*frames=*/0);
  RawClient idle(h.server->port());
  ASSERT_TRUE(idle.connected());
  ASSERT_TRUE(waitFor([&] { return idle.closedByPeer(); }));
  // Its place is free again: a proper client opens without being closed for the cap.
  RawClient proper(h.server->port());
  ASSERT_EQ(proper.handshake("foxglove.sdk.v1").rfind("HTTP/1.1 101", 0), 0u);
  ASSERT_TRUE(waitFor([&] { return h.openCount() == 1; }));
}

}  // namespace
}  // namespace vpsc::web
