// The bridge's WebSocket transport: a websocketpp server (standalone asio) on one thread of its own, knowing
// nothing of Foxglove's protocol -- it negotiates a subprotocol through a callback, hands each client's
// frames to callbacks and pulls what it sends from the caller's per-client queues. This header is free of
// websocketpp, so the rest of the bridge stays C++20; websocket_server.cpp is the one C++17 translation unit
// (websocketpp 0.8 does not compile under C++20).
//
// Threads: every callback runs on the server thread. wake(), close(), stop(), clientCount() and
// bufferedBytes() may be called from any thread. A client whose socket does not drain keeps at most
// `socket_buffer_bytes` (plus one frame) inside websocketpp: the server pulls its next frame only while the
// connection's buffered amount is below that, so the caller's bounded queue is the only other place a stalled
// client costs memory, and no thread ever blocks on a socket.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace vpsc::foxglove_bridge {

/// A connection, numbered from 1 in the order they open; never reused within a process.
using ClientId = uint64_t;

struct OutgoingFrame {
  bool binary = false;  ///< false: a text frame (JSON)
  std::string bytes;
};

struct WebSocketServerOptions {
  std::string address = "127.0.0.1";  ///< IPv4, dotted decimal
  uint16_t port = 8765;               ///< 0: any free port (port() says which)
  size_t max_clients = 16;            ///< one more is accepted only to be closed at once with a reason
  /// Accepted connections not yet open (their handshake not done) held at once; one more is closed at once,
  /// unread. Each holds a file descriptor until it opens, fails or times out.
  size_t max_handshaking = 64;
  /// A connection that has not completed its handshake by then is dropped (websocketpp's open timeout).
  long open_handshake_timeout_ms = 5000;
  size_t max_incoming_frame_bytes = 64 << 10;  ///< a bigger client frame closes it (1009 message too big)
  /// The server pulls a client's next frame only while websocketpp holds less than this for it unsent.
  size_t socket_buffer_bytes = 256 << 10;
  /// How often the server looks again at clients whose socket was full (ms): websocketpp reports no
  /// "written" event, so a stalled client is polled, never waited on.
  int poll_interval_ms = 5;
};

struct WebSocketHandlers {
  /// Which of the client's offered subprotocols to select; "" refuses the handshake (HTTP 400, `why` as
  /// its body).
  std::function<std::string(const std::vector<std::string>& offered, std::string* why)> select_subprotocol;
  /// A client was refused: no subprotocol in common (HTTP 400), or max_clients already connected (closed at
  /// once with 1013 try again later).
  std::function<void(const std::string& remote, const std::string& why)> on_refused;
  /// Connections closed for max_handshaking: `closed` since the last call, `total` since the start. Called at
  /// most once a second (optional).
  std::function<void(uint64_t closed, uint64_t total)> on_handshake_overflow;
  /// A client is connected (remote "127.0.0.1:53422"), with the subprotocol selected for it.
  std::function<void(ClientId, const std::string& remote, const std::string& subprotocol)> on_open;
  /// A frame from a client (text: JSON; binary: the client's binary ops).
  std::function<void(ClientId, const std::string& payload, bool binary)> on_message;
  /// A client is gone (closed by either side, or failed); `why` as websocketpp reports it.
  std::function<void(ClientId, const std::string& why)> on_close;
  /// The client's next frame to send, if it has one (false: nothing queued, or nothing to be sent while
  /// the socket holds `socket_buffered_bytes` unsent).
  std::function<bool(ClientId, size_t socket_buffered_bytes, OutgoingFrame*)> next_frame;
};

class WebSocketServer {
 public:
  WebSocketServer(WebSocketServerOptions options, WebSocketHandlers handlers);
  ~WebSocketServer();  ///< stop()
  WebSocketServer(const WebSocketServer&) = delete;
  WebSocketServer& operator=(const WebSocketServer&) = delete;

  /// Binds and listens (before start()). Throws vpsc::ConfigError "address 127.0.0.1:8765: in use" when
  /// another process listens there, "address A:P: cannot listen: <reason>" for any other failure.
  void listen();
  /// The port it listens on (after listen()).
  uint16_t port() const;
  /// Runs the server on its own thread.
  void start();
  /// Closes every connection (1001 going away), stops listening and joins the thread. Idempotent.
  void stop();

  /// The client has frames queued: pull them (soon, on the server thread). Unknown ids are ignored.
  void wake(ClientId client);
  /// wake() for every client.
  void wakeAll();
  /// Closes a client's connection with a WebSocket close code and reason (1008 policy violation, ...), after
  /// a short delay in which the frames already queued for it are still sent.
  void close(ClientId client, uint16_t code, const std::string& reason);

  size_t clientCount() const;
  /// Bytes websocketpp holds unsent over all clients, as of the server's last look.
  size_t bufferedBytes() const;
  /// Connections closed at once because max_handshaking were mid-handshake.
  uint64_t handshakeOverflowCount() const;
  /// How often the server has looked at a client's queue (pulled frames or found its socket full); it
  /// counts after bufferedBytes() is updated, so a caller can wait for a look that followed its wake().
  uint64_t pumpCount() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vpsc::foxglove_bridge
