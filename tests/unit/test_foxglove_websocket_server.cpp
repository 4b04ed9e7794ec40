// The Foxglove bridge's WebSocket transport (components/vpsc-foxglove-bridge/websocket_server.hpp) against
// raw TCP clients on the loopback, in-process: the subprotocol handshake (HTTP 400 with the reason, or the
// chosen one), a port in use, the client limit's close reason, and the back-pressure -- a client that reads
// nothing holds at most the socket threshold plus one frame inside websocketpp while a reading client keeps
// getting its frames. Every wait is for a condition (with a generous limit), never a timing.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "vpsc/errors.hpp"
#include "websocket_server.hpp"

namespace vpsc::foxglove_bridge {
namespace {

constexpr auto kPatience = std::chrono::seconds(20);  // a busy 2-core machine may be slow, never this slow

template <class F>
bool waitFor(F&& condition) {
  const auto until = std::chrono::steady_clock::now() + kPatience;
  while (!condition()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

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
  std::atomic<size_t> frame_bytes{65536};
  std::unique_ptr<WebSocketServer> server;

  explicit Harness(size_t max_clients = 16, size_t socket_buffer_bytes = 256 << 10) {
    WebSocketServerOptions o;
    o.address = "127.0.0.1";
    o.port = 0;
    o.max_clients = max_clients;
    o.socket_buffer_bytes = socket_buffer_bytes;
    WebSocketHandlers h;
    h.select_subprotocol = [](const std::vector<std::string>& offered, std::string* why) {
      for (const std::string& p : offered) {
        if (p == "foxglove.sdk.v1" || p == "foxglove.websocket.v1") return p;
      }
      *why = "speaks foxglove.sdk.v1 and foxglove.websocket.v1 only";
      return std::string();
    };
    h.on_refused = [](const std::string&, const std::string&) {};
    h.on_open = [this](ClientId id, const std::string& remote, const std::string& subprotocol) {
      std::lock_guard<std::mutex> lock(mutex);
      opened.push_back(remote + " " + subprotocol);
      ids.push_back(id);
      pulled[id] = 0;
    };
    h.on_message = [](ClientId, const std::string&, bool) {};
    h.on_close = [](ClientId, const std::string&) {};
    h.next_frame = [this](ClientId id, size_t, OutgoingFrame* out) {
      std::lock_guard<std::mutex> lock(mutex);
      // Bounded, so that a server that ignored its threshold fails the assertions instead of the machine.
      if (pulled[id] >= kMaxFramesPerClient) return false;
      out->binary = true;
      out->bytes.assign(frame_bytes, 'x');
      ++pulled[id];
      return true;
    };
    server = std::make_unique<WebSocketServer>(o, std::move(h));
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
  WebSocketServerOptions o;
  o.port = first.server->port();
  WebSocketServer second(o, WebSocketHandlers{});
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
    h.server->wake(1);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));  // let the server thread act on the wake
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

}  // namespace
}  // namespace vpsc::foxglove_bridge
