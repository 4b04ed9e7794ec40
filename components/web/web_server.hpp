// The project's HTTP(S) and WebSocket server: a websocketpp server (standalone asio) on one thread of its
// own, plain or TLS, knowing nothing of what it carries. It judges each WebSocket upgrade with the whole
// request through a callback, answers plain HTTP requests through another, hands each client's frames to
// callbacks and pulls what it sends from the caller's per-client queues. The Foxglove bridge and the browser
// console (vpsc-console) both serve through it. This header is free of websocketpp, so its users stay C++20;
// web_server.cpp is the one C++17 translation unit (websocketpp 0.8 does not compile under C++20).
//
// Threads: every callback runs on the server thread. wake(), close(), stop() and the counters may be called
// from any thread. A client whose socket does not drain keeps at most `socket_buffer_bytes` (plus one frame)
// inside websocketpp: the server pulls its next frame only while the connection's buffered amount is below
// that, so the caller's bounded queue is the only other place a stalled client costs memory, and no thread
// ever blocks on a socket.
//
// TLS (WebServerOptions::tls): TLS 1.2 or newer, no TLS compression, the certificate chain and the private
// key from PEM files read at listen(). A connection whose TLS handshake fails (a plain-HTTP client on the TLS
// port, garbage, a client that does not trust the certificate) is dropped and counted, disturbing nobody.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "vpsc/http_message.hpp"

namespace vpsc::web {

/// A WebSocket connection, numbered from 1 in the order they open; never reused within a process.
using ClientId = uint64_t;

struct OutgoingFrame {
  bool binary = false;  ///< false: a text frame (UTF-8, JSON for both users)
  std::string bytes;
};

/// The server's certificate and key, PEM files (as `launch-scripts/security.sh tls ...` makes them).
struct TlsFiles {
  /// The server's certificate first, then the intermediate CA certificates, if any (the root may follow;
  /// clients verify against their own copy of it).
  std::string certificate_chain_file;
  std::string private_key_file;  ///< the certificate's private key, unencrypted PEM (PKCS#8 or traditional)
};

struct WebServerOptions {
  std::string address = "127.0.0.1";  ///< IPv4, dotted decimal
  uint16_t port = 8765;               ///< 0: any free port (port() says which)
  /// Set: HTTPS and WSS only (every connection begins with a TLS handshake); unset: plain HTTP and WS.
  std::optional<TlsFiles> tls;
  /// Names this server in what it sends and logs: the close reasons ("<name> is stopping", "<name>: at most
  /// N clients at once (max_clients)"), the Server header of its HTTP responses.
  std::string name = "vpsc-web";
  /// How on_close's `why` names this side: "closed by <self_in_logs> (close code ...)".
  std::string self_in_logs = "the server";
  size_t max_clients = 16;  ///< one more is accepted only to be closed at once with a reason (1013)
  /// Accepted connections not yet open (their TLS and HTTP handshakes not done, or a plain HTTP request not
  /// yet answered) held at once; one more is closed at once, unread. Each holds a file descriptor until it
  /// opens, is answered, fails or times out.
  size_t max_handshaking = 64;
  /// Of those, at most this many from one remote IP address: one more from that address closes the OLDEST
  /// of its own (a slow-loris peer holding handshakes open pushes out only itself), never the new one, so
  /// one address can neither fill max_handshaking nor lock out its own reconnect; other addresses are never
  /// touched. Counted in handshakeEvictionCount().
  size_t max_handshaking_per_address = 8;
  /// A connection that has not sent its whole request (upgrade or plain HTTP) by then, counted from the end
  /// of its TLS handshake if any, is dropped (websocketpp's open handshake timeout). The TLS handshake itself
  /// has websocketpp's fixed 5 s (its post-init timeout); one that takes longer fails and is counted. A
  /// connection whose TLS completed but whose request dribbles in (slow loris) is dropped at this limit.
  long open_handshake_timeout_ms = 5000;
  /// A bigger client frame closes it (1009 message too big); also the largest HTTP request body read.
  size_t max_incoming_frame_bytes = 64 << 10;
  /// The server pulls a client's next frame only while websocketpp holds less than this for it unsent.
  size_t socket_buffer_bytes = 256 << 10;
  /// How often the server looks again at clients whose socket was full (ms): websocketpp reports no
  /// "written" event, so a stalled client is polled, never waited on.
  int poll_interval_ms = 5;
  /// Keepalive: every open client gets a WebSocket ping this often (ms) while it has answered the previous
  /// one; 0: no pings (the Foxglove bridge's way -- its clients are the ones that ping).
  long ping_interval_ms = 0;
  /// A client that has not answered a ping with a pong within this long (ms) is gone (a laptop lid closed, a
  /// hung tab, a network that went away): its connection is closed (1001) and, if it does not answer the
  /// close, dropped; on_close's `why` says "no pong within N ms". Used only with ping_interval_ms > 0.
  long pong_timeout_ms = 10000;
};

struct WebHandlers {
  /// Judges a WebSocket upgrade request with the whole request and the subprotocols the client offered (in
  /// its order). True accepts it: `*selected` is the subprotocol answered ("" for none; it must be one of
  /// `offered`). False refuses it: `*refusal` is sent as given (status 400-599, else sent as 500; its
  /// headers; its body) and on_refused is called with "HTTP <status>: <body>". Unset: every upgrade is
  /// accepted with no subprotocol.
  std::function<bool(const http::Request&, const std::vector<std::string>& offered, std::string* selected,
                     http::Response* refusal)>
      judge_handshake;
  /// Answers a plain HTTP request (no WebSocket upgrade). HEAD requests come here too (method "HEAD"): their
  /// response goes out without its body, with the Content-Length of the body returned. The server adds
  /// Content-Length, `Connection: close` (it serves one request per connection) and Server (unless set).
  /// Unset: every such request gets 426 Upgrade Required (websocketpp's own answer).
  std::function<http::Response(const http::Request&)> on_http;
  /// A client was refused: its upgrade judged so ("HTTP 400: ..."), or max_clients already connected (closed
  /// at once with 1013 try again later: "closed at once (1013): ..."). Optional.
  std::function<void(const std::string& remote, const std::string& why)> on_refused;
  /// Connections closed for max_handshaking: `closed` since the last call, `total` since the start. Called at
  /// most once a second (optional).
  std::function<void(uint64_t closed, uint64_t total)> on_handshake_overflow;
  /// Connections mid-handshake closed for max_handshaking_per_address (the oldest of an address that opened
  /// one more): `closed` since the last call, `total` since the start, `address` the last one's remote IP.
  /// Called at most once a second (optional).
  std::function<void(uint64_t closed, uint64_t total, const std::string& address)> on_handshake_eviction;
  /// A client is connected, with its upgrade request (remote "127.0.0.1:53422" in it) and the subprotocol
  /// selected for it ("" for none).
  std::function<void(ClientId, const http::Request& request, const std::string& subprotocol)> on_open;
  /// A frame from a client (text: valid UTF-8, websocketpp checks; binary: anything).
  std::function<void(ClientId, const std::string& payload, bool binary)> on_message;
  /// A client is gone (closed by either side, failed, or silent past pong_timeout_ms); `why` says which:
  /// "closed by the client (close code 1000 'bye')", "closed by <self_in_logs> (close code 1008 '...')",
  /// "dropped without a close frame (close code 1006)", "no pong within 10000 ms: closed by <self_in_logs>",
  /// "failed: <reason>".
  std::function<void(ClientId, const std::string& why)> on_close;
  /// The client's next frame to send, if it has one (false: nothing queued, or nothing to be sent while
  /// the socket holds `socket_buffered_bytes` unsent -- the server then asks again every poll_interval_ms
  /// until the socket has drained, without a wake()). Optional: unset, nothing is ever sent.
  std::function<bool(ClientId, size_t socket_buffered_bytes, OutgoingFrame*)> next_frame;
};

class WebServer {
 public:
  /// Throws std::runtime_error when asio cannot be initialised; vpsc::ConfigError for options out of range
  /// (max_clients 0, a negative timeout, ping_interval_ms > 0 with pong_timeout_ms <= 0), naming the field.
  WebServer(WebServerOptions options, WebHandlers handlers);
  ~WebServer();  ///< stop()
  WebServer(const WebServer&) = delete;
  WebServer& operator=(const WebServer&) = delete;

  /// Reads the TLS files (if any), binds and listens (before start()). Throws vpsc::ConfigError:
  /// "address 127.0.0.1:8765: in use" when another process listens there, "address A:P: cannot listen:
  /// <reason>" for any other failure; for TLS, "TLS certificate chain FILE: <what is wrong>" (missing,
  /// unreadable, not PEM, no certificate in it, its first certificate a CA's (basicConstraints CA:TRUE) or
  /// without the serverAuth extended key usage), "TLS private key FILE: <what is wrong>" (missing,
  /// unreadable, not a PEM key, encrypted, does not match the certificate).
  void listen();
  /// listen() reporting the error through `error` (its message as listen()'s exception would say it) instead
  /// of throwing; false on failure.
  bool listen(std::string* error);
  /// The port it listens on (after listen()).
  uint16_t port() const;
  /// Whether the server speaks TLS (options.tls was set).
  bool tls() const;
  /// Runs the server on its own thread.
  void start();
  /// Closes every connection (1001 going away), stops listening and joins the thread. Idempotent.
  void stop();

  /// The client has frames queued: pull them (soon, on the server thread). Unknown ids are ignored.
  void wake(ClientId client);
  /// wake() for every client.
  void wakeAll();
  /// Closes a client's connection with a WebSocket close code and reason (1008 policy violation, ...), after
  /// a short delay (200 ms) in which the frames already queued for it are still sent. Unknown ids and clients
  /// already closing are ignored.
  void close(ClientId client, uint16_t code, const std::string& reason);

  size_t clientCount() const;
  /// Bytes websocketpp holds unsent over all clients, as of the server's last look.
  size_t bufferedBytes() const;
  /// Connections closed at once because max_handshaking were mid-handshake.
  uint64_t handshakeOverflowCount() const;
  /// Connections mid-handshake closed because their address opened one more past max_handshaking_per_address.
  uint64_t handshakeEvictionCount() const;
  /// TLS handshakes that failed or timed out (always 0 without TLS).
  uint64_t tlsHandshakeFailures() const;
  /// Clients closed for not answering a ping within pong_timeout_ms.
  uint64_t pongTimeouts() const;
  /// Plain HTTP requests answered (through on_http; HEAD included).
  uint64_t httpRequestsAnswered() const;
  /// How often the server has looked at a client's queue (pulled frames or found its socket full); it
  /// counts after bufferedBytes() is updated, so a caller can wait for a look that followed its wake().
  uint64_t pumpCount() const;

  struct Impl;  ///< the websocketpp side, one template for plain and TLS (web_server.cpp)

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace vpsc::web
