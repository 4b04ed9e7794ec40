// The one C++17 translation unit of the bridge (websocketpp 0.8 does not compile under C++20; the CMake
// target sets the standard for this file alone). Every websocketpp and asio call here takes an error_code:
// the throwing overloads would escape run() and end the process through std::terminate (a port in use did).
#include "websocket_server.hpp"

#include <atomic>
#include <map>
#include <mutex>
#include <set>
#include <thread>
#include <utility>

#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include "vpsc/errors.hpp"

namespace vpsc::foxglove_bridge {

namespace {
using Server = websocketpp::server<websocketpp::config::asio>;
using Handle = websocketpp::connection_hdl;
using Message = Server::message_ptr;

// After stop() has asked every client to close, the loop ends after this long even if a stalled client
// never answers the close handshake (websocketpp's own close timeout is 5 s).
constexpr int kStopGraceMs = 500;
// close() waits this long before it closes: the frames queued just before (the status error saying why) go
// out first, and the client's last frames are read. websocketpp drops the TCP connection right after the
// close frame for some codes (1008 among them); unread data in the socket then turns that into a reset,
// which can discard on the client's side what it had not read yet -- the very reason it is closed.
constexpr int kCloseDelayMs = 200;
// Connections closed for the handshake cap are reported at most this often (a flood must not flood the log).
constexpr int kOverflowReportMs = 1000;
}  // namespace

struct WebSocketServer::Impl {
  WebSocketServerOptions options;
  WebSocketHandlers handlers;
  Server server;
  std::thread thread;
  bool listening = false;
  uint16_t port = 0;

  // Server thread only.
  std::map<ClientId, Handle> clients;
  std::map<Handle, ClientId, std::owner_less<Handle>> ids;
  std::set<ClientId> backlogged;   // clients whose socket was full while they had frames queued
  std::set<ClientId> closed_here;  // clients the server (or its caller) closed, for the log's "by whom"
  std::unique_ptr<asio::steady_timer> poll_timer;
  std::map<ClientId, std::unique_ptr<asio::steady_timer>> close_timers;  // close() waiting for kCloseDelayMs
  // Accepted connections not yet open (mid-handshake), each holding a file descriptor until it opens, fails
  // or reaches websocketpp's open handshake timeout.
  std::set<Handle, std::owner_less<Handle>> handshaking;
  std::unique_ptr<asio::steady_timer> overflow_timer;
  bool overflow_timer_armed = false;
  uint64_t overflow_unreported = 0;
  bool poll_armed = false;
  bool stopping = false;
  ClientId next_id = 1;

  // Any thread.
  std::atomic<size_t> client_count{0};
  std::atomic<size_t> buffered_total{0};
  std::atomic<uint64_t> overflow_total{0};
  std::atomic<uint64_t> pumps{0};
  std::mutex woken_mutex;
  std::vector<ClientId> woken;
  bool woken_posted = false;
  std::once_flag stopped;

  Server::connection_ptr connection(const Handle& h) {
    websocketpp::lib::error_code ec;
    Server::connection_ptr c = server.get_con_from_hdl(h, ec);
    return ec ? nullptr : c;
  }

  std::string remoteOf(const Server::connection_ptr& c) {
    websocketpp::lib::error_code ec;
    const asio::ip::tcp::endpoint ep = c->get_raw_socket().remote_endpoint(ec);
    if (ec) return "(unknown address)";
    return ep.address().to_string() + ":" + std::to_string(ep.port());
  }

  bool validate(Handle h) {
    Server::connection_ptr c = connection(h);
    if (!c) return false;
    std::string why;
    const std::string selected = handlers.select_subprotocol(c->get_requested_subprotocols(), &why);
    if (selected.empty()) {
      c->set_status(websocketpp::http::status_code::bad_request);
      c->set_body(why + "\n");
      handlers.on_refused(remoteOf(c), "HTTP 400: " + why);
      return false;
    }
    websocketpp::lib::error_code ec;
    c->select_subprotocol(selected, ec);
    return !ec;
  }

  void onOpen(Handle h) {
    handshaking.erase(h);
    Server::connection_ptr c = connection(h);
    if (!c) return;
    websocketpp::lib::error_code ec;
    if (stopping) {
      c->close(websocketpp::close::status::going_away, "vpsc-foxglove-bridge is stopping", ec);
      return;
    }
    if (clients.size() >= options.max_clients) {
      // Accepted only to say why: a refused handshake shows a client nothing but "400".
      const std::string why = "vpsc-foxglove-bridge: at most " + std::to_string(options.max_clients) +
                              " clients at once (max_clients)";
      c->close(websocketpp::close::status::try_again_later, why, ec);
      handlers.on_refused(remoteOf(c), "closed at once (1013): " + why);
      return;
    }
    const ClientId id = next_id++;
    clients[id] = h;
    ids[h] = id;
    client_count = clients.size();
    handlers.on_open(id, remoteOf(c), c->get_subprotocol());
    pump(id);
  }

  /// A TCP connection was accepted: it counts against max_handshaking until it opens or ends. Beyond the
  /// cap it is closed at once, unread -- the connections already waiting keep their chance, and the
  /// process's file descriptors stay free for the clients that do open.
  void onAccepted(Handle h) {
    Server::connection_ptr c = connection(h);
    if (!c) return;
    if (handshaking.size() < options.max_handshaking) {
      handshaking.insert(h);
      return;
    }
    asio::error_code ec;
    c->get_raw_socket().close(ec);  // websocketpp's read of the request then fails: onFail, never announced
    ++overflow_total;
    ++overflow_unreported;
    if (!overflow_timer_armed) reportOverflow();
  }

  /// Reports the connections closed for the cap since the last report, then again at most every
  /// kOverflowReportMs while more are closed.
  void reportOverflow() {
    if (overflow_unreported == 0 || stopping) {
      overflow_timer_armed = false;
      return;
    }
    const uint64_t n = overflow_unreported;
    overflow_unreported = 0;
    if (handlers.on_handshake_overflow) handlers.on_handshake_overflow(n, overflow_total);
    overflow_timer_armed = true;
    overflow_timer->expires_after(std::chrono::milliseconds(kOverflowReportMs));
    overflow_timer->async_wait([this](const asio::error_code& ec) {
      if (ec) {
        overflow_timer_armed = false;
        return;
      }
      reportOverflow();
    });
  }

  void onGone(Handle h, const std::string& why) {
    const auto it = ids.find(h);
    if (it == ids.end()) return;  // refused at open: never announced
    const ClientId id = it->second;
    ids.erase(it);
    clients.erase(id);
    backlogged.erase(id);
    closed_here.erase(id);
    close_timers.erase(id);
    client_count = clients.size();
    handlers.on_close(id, why);
    updateBuffered();
  }

  static std::string describeClose(int code, const std::string& reason) {
    // 1005: the close frame carried no code (as a browser's close() without arguments sends it).
    std::string s = code == websocketpp::close::status::no_status ? std::string("no close code")
                                                                  : "close code " + std::to_string(code);
    return reason.empty() ? s : s + " '" + reason + "'";
  }

  /// Who closed a connection, from its close codes: the bridge when its caller closed it, or when a close
  /// frame went out that is no acknowledgement of the client's (websocketpp closes on protocol errors by
  /// itself: 1002 an unmasked frame, 1007 invalid UTF-8, 1009 too big -- and drops the TCP connection right
  /// after those, so the client's answer is never read and its code stays 1006); 1006 on both sides: nobody
  /// sent a close frame.
  static std::string whoClosed(int local_code, const std::string& local_reason, int remote_code,
                               const std::string& remote_reason, bool closed_by_caller) {
    constexpr int kNone = websocketpp::close::status::abnormal_close;  // 1006: no close frame
    const bool local_sent = local_code != kNone;
    // websocketpp acknowledges a client's close with the client's code and reason (1000 for no code).
    const bool ack = remote_code != kNone &&
                     (remote_code == websocketpp::close::status::no_status
                          ? local_code == websocketpp::close::status::normal && local_reason.empty()
                          : local_code == remote_code && local_reason == remote_reason);
    if (closed_by_caller || (local_sent && !ack)) {
      return "closed by the bridge (" + describeClose(local_code, local_reason) + ")";
    }
    if (remote_code == kNone) return "dropped without a close frame (close code 1006)";
    return "closed by the client (" + describeClose(remote_code, remote_reason) + ")";
  }

  void onClose(Handle h) {
    handshaking.erase(h);
    Server::connection_ptr c = connection(h);
    std::string why = "closed";
    if (c) {
      const auto it = ids.find(h);
      const bool by_caller = it != ids.end() && closed_here.erase(it->second) > 0;
      why = whoClosed(c->get_local_close_code(), c->get_local_close_reason(), c->get_remote_close_code(),
                      c->get_remote_close_reason(), by_caller);
    }
    onGone(h, why);
  }

  void onFail(Handle h) {
    handshaking.erase(h);
    Server::connection_ptr c = connection(h);
    onGone(h, c ? "failed: " + c->get_ec().message() : std::string("failed"));
  }

  void onMessage(Handle h, Message m) {
    const auto it = ids.find(h);
    if (it == ids.end()) return;
    handlers.on_message(it->second, m->get_payload(), m->get_opcode() == websocketpp::frame::opcode::binary);
  }

  /// Sends the client's queued frames while its socket keeps up.
  void pump(ClientId id) {
    const auto it = clients.find(id);
    if (it == clients.end()) return;
    Server::connection_ptr c = connection(it->second);
    if (!c || c->get_state() != websocketpp::session::state::open) return;
    for (;;) {
      const size_t buffered = c->get_buffered_amount();
      if (buffered >= options.socket_buffer_bytes) {
        backlogged.insert(id);
        armPoll();
        break;
      }
      OutgoingFrame f;
      if (!handlers.next_frame(id, buffered, &f)) {
        backlogged.erase(id);
        break;
      }
      // The frame's bytes move into websocketpp's message (it copies them once more, framing them).
      Server::message_ptr m =
          c->get_message(f.binary ? websocketpp::frame::opcode::binary : websocketpp::frame::opcode::text, 0);
      m->get_raw_payload() = std::move(f.bytes);
      if (c->send(m)) break;  // closing or failed: the close/fail handler follows
    }
    updateBuffered();
    ++pumps;
  }

  void updateBuffered() {
    size_t total = 0;
    for (const auto& [id, h] : clients) {
      if (Server::connection_ptr c = connection(h)) total += c->get_buffered_amount();
    }
    buffered_total = total;
  }

  void armPoll() {
    if (poll_armed || stopping) return;
    poll_armed = true;
    poll_timer->expires_after(std::chrono::milliseconds(options.poll_interval_ms));
    poll_timer->async_wait([this](const asio::error_code& ec) {
      poll_armed = false;
      if (ec || stopping) return;
      const std::set<ClientId> again = std::move(backlogged);
      backlogged.clear();
      for (const ClientId id : again) pump(id);
    });
  }

  void drainWoken() {
    std::vector<ClientId> list;
    {
      std::lock_guard<std::mutex> lock(woken_mutex);
      list.swap(woken);
      woken_posted = false;
    }
    if (stopping) return;
    if (!list.empty() && list.front() == 0) {  // wakeAll
      std::vector<ClientId> all;
      for (const auto& [id, h] : clients) all.push_back(id);
      for (const ClientId id : all) pump(id);
      return;
    }
    for (const ClientId id : list) pump(id);
  }

  void post(ClientId id) {
    std::lock_guard<std::mutex> lock(woken_mutex);
    if (id == 0) {
      woken.assign(1, 0);
    } else if (woken.empty() || woken.front() != 0) {
      woken.push_back(id);
    }
    if (!woken_posted) {
      woken_posted = true;
      asio::post(server.get_io_service(), [this] { drainWoken(); });
    }
  }
};

WebSocketServer::WebSocketServer(WebSocketServerOptions options, WebSocketHandlers handlers)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.options = std::move(options);
  s.handlers = std::move(handlers);
  s.server.clear_access_channels(websocketpp::log::alevel::all);
  s.server.clear_error_channels(websocketpp::log::elevel::all);
  websocketpp::lib::error_code ec;
  s.server.init_asio(ec);
  if (ec) throw std::runtime_error("WebSocket server: cannot initialise asio: " + ec.message());
  s.poll_timer = std::make_unique<asio::steady_timer>(s.server.get_io_service());
  s.overflow_timer = std::make_unique<asio::steady_timer>(s.server.get_io_service());
  s.server.set_open_handshake_timeout(s.options.open_handshake_timeout_ms);
  s.server.set_reuse_addr(true);  // a restarted bridge may bind while old connections linger in TIME_WAIT
  s.server.set_user_agent("vpsc-foxglove-bridge");
  s.server.set_max_message_size(s.options.max_incoming_frame_bytes);
  s.server.set_max_http_body_size(s.options.max_incoming_frame_bytes);
  s.server.set_socket_init_handler([](Handle, asio::ip::tcp::socket& socket) {
    asio::error_code e;
    socket.set_option(asio::ip::tcp::no_delay(true), e);  // small frames (joint states) go out at once
  });
  s.server.set_tcp_pre_init_handler([&s](Handle h) { s.onAccepted(h); });
  s.server.set_validate_handler([&s](Handle h) { return s.validate(h); });
  s.server.set_open_handler([&s](Handle h) { s.onOpen(h); });
  s.server.set_close_handler([&s](Handle h) { s.onClose(h); });
  s.server.set_fail_handler([&s](Handle h) { s.onFail(h); });
  s.server.set_message_handler([&s](Handle h, Message m) { s.onMessage(h, std::move(m)); });
}

WebSocketServer::~WebSocketServer() {
  stop();
}

void WebSocketServer::listen() {
  Impl& s = *impl_;
  const std::string where = "address " + s.options.address + ":" + std::to_string(s.options.port);
  asio::error_code ec;
  const asio::ip::address_v4 address = asio::ip::make_address_v4(s.options.address, ec);
  if (ec) throw ConfigError(where + ": '" + s.options.address + "' is not an IPv4 address");
  s.server.listen(asio::ip::tcp::endpoint(address, s.options.port), ec);
  if (ec == asio::error::address_in_use) throw ConfigError(where + ": in use");
  if (ec) throw ConfigError(where + ": cannot listen: " + ec.message());
  s.server.start_accept(ec);
  if (ec) throw ConfigError(where + ": cannot accept connections: " + ec.message());
  const asio::ip::tcp::endpoint local = s.server.get_local_endpoint(ec);
  s.port = ec ? s.options.port : local.port();
  s.listening = true;
}

uint16_t WebSocketServer::port() const {
  return impl_->port;
}

void WebSocketServer::start() {
  Impl& s = *impl_;
  s.thread = std::thread([&s] {
    // Every call here takes an error_code, but a callback of the caller's may still throw: run() would end
    // with it, so the loop is resumed (the failed callback's connection stays as websocketpp left it).
    for (;;) {
      try {
        s.server.run();
        return;
      } catch (const std::exception&) {
        if (s.stopping) return;
      }
    }
  });
}

void WebSocketServer::stop() {
  Impl& s = *impl_;
  std::call_once(s.stopped, [&s] {
    if (!s.thread.joinable()) return;
    asio::post(s.server.get_io_service(), [&s] {
      s.stopping = true;
      websocketpp::lib::error_code ec;
      if (s.listening) s.server.stop_listening(ec);
      s.poll_timer->cancel();
      s.overflow_timer->cancel();
      for (const auto& [id, h] : s.clients) {
        s.closed_here.insert(id);
        if (Server::connection_ptr c = s.connection(h))
          c->close(websocketpp::close::status::going_away, "vpsc-foxglove-bridge is stopping", ec);
      }
      // A client that never answers the close handshake must not hold the process.
      s.poll_timer->expires_after(std::chrono::milliseconds(kStopGraceMs));
      s.poll_timer->async_wait([&s](const asio::error_code&) { s.server.stop(); });
    });
    s.thread.join();
  });
}

void WebSocketServer::wake(ClientId client) {
  if (client != 0) impl_->post(client);
}

void WebSocketServer::wakeAll() {
  impl_->post(0);
}

void WebSocketServer::close(ClientId client, uint16_t code, const std::string& reason) {
  Impl& s = *impl_;
  asio::post(s.server.get_io_service(), [&s, client, code, reason] {
    if (s.stopping || s.clients.count(client) == 0 || s.close_timers.count(client) > 0) return;
    auto timer = std::make_unique<asio::steady_timer>(s.server.get_io_service());
    timer->expires_after(std::chrono::milliseconds(kCloseDelayMs));
    timer->async_wait([&s, client, code, reason](const asio::error_code& e) {
      if (e || s.stopping) return;
      s.close_timers.erase(client);
      const auto it = s.clients.find(client);
      if (it == s.clients.end()) return;
      if (Server::connection_ptr c = s.connection(it->second)) {
        websocketpp::lib::error_code ec;
        s.closed_here.insert(client);
        c->close(code, reason, ec);
      }
    });
    s.close_timers[client] = std::move(timer);
  });
}

size_t WebSocketServer::clientCount() const {
  return impl_->client_count;
}

size_t WebSocketServer::bufferedBytes() const {
  return impl_->buffered_total;
}

uint64_t WebSocketServer::handshakeOverflowCount() const {
  return impl_->overflow_total;
}

uint64_t WebSocketServer::pumpCount() const {
  return impl_->pumps;
}

}  // namespace vpsc::foxglove_bridge
