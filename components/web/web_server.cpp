// The one C++17 translation unit of the web server (websocketpp 0.8 does not compile under C++20; the CMake
// target sets the standard for this file alone). Plain and TLS are one implementation, a template on the
// websocketpp config (ServerImpl<Config>). Every websocketpp and asio call here takes an error_code: the
// throwing overloads would escape run() and end the process through std::terminate (a port in use did).
#include "web_server.hpp"

#include <openssl/err.h>
#include <openssl/ssl.h>
#include <openssl/x509v3.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>
#include <type_traits>
#include <utility>

#include <websocketpp/config/asio.hpp>
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include "vpsc/errors.hpp"

namespace vpsc::web {

namespace {
using Handle = websocketpp::connection_hdl;
using SslContext = asio::ssl::context;

// After stop() has asked every client to close, the loop ends after this long even if a stalled client
// never answers the close handshake (websocketpp's own close timeout is 5 s).
constexpr int kStopGraceMs = 500;
// close() waits this long before it closes: the frames queued just before (the status error saying why) go
// out first, and the client's last frames are read. websocketpp drops the TCP connection right after the
// close frame for some codes (1008 among them); unread data in the socket then turns that into a reset,
// which can discard on the client's side what it had not read yet -- the very reason it is closed.
constexpr int kCloseDelayMs = 200;
// A client silent past its pong timeout gets a close frame, and this long to answer it before its connection
// is dropped: it is presumed gone, so websocketpp's 5 s close handshake timeout would only hold its socket.
constexpr int kGoneCloseGraceMs = 500;
// Connections closed for the handshake cap are reported at most this often (a flood must not flood the log).
constexpr int kOverflowReportMs = 1000;

std::string describeClose(int code, const std::string& reason) {
  // 1005: the close frame carried no code (as a browser's close() without arguments sends it).
  std::string s = code == websocketpp::close::status::no_status ? std::string("no close code")
                                                                : "close code " + std::to_string(code);
  return reason.empty() ? s : s + " '" + reason + "'";
}

/// OpenSSL's queued errors as one line ("" when none), emptying the queue.
std::string openSslErrors() {
  std::string all;
  while (const unsigned long e = ERR_get_error()) {
    char buffer[256];
    ERR_error_string_n(e, buffer, sizeof buffer);
    if (!all.empty()) all += "; ";
    all += buffer;
  }
  return all;
}

/// The whole file, or a ConfigError "<what> FILE: cannot read: <reason>" (missing, unreadable, a directory,
/// a device or FIFO, bigger than any PEM chain).
std::string readPemFile(const std::string& what, const std::string& path) {
  constexpr std::uintmax_t kMaxPemBytes = 1 << 20;
  if (path.empty()) throw ConfigError(what + ": no file given");
  std::error_code fs_error;
  const std::filesystem::file_status status = std::filesystem::status(path, fs_error);
  if (status.type() == std::filesystem::file_type::not_found) {
    throw ConfigError(what + " " + path + ": cannot read: No such file or directory");
  }
  if (fs_error) throw ConfigError(what + " " + path + ": cannot read: " + fs_error.message());
  if (status.type() == std::filesystem::file_type::directory) {
    throw ConfigError(what + " " + path + ": cannot read: it is a directory");
  }
  if (status.type() != std::filesystem::file_type::regular) {
    throw ConfigError(what + " " + path + ": cannot read: not a regular file (a device, FIFO or socket)");
  }
  const std::uintmax_t size = std::filesystem::file_size(path, fs_error);
  if (!fs_error && size > kMaxPemBytes) {
    throw ConfigError(what + " " + path + ": cannot read: " + std::to_string(size) +
                      " bytes, no PEM file is that big (at most 1 MiB)");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(what + " " + path + ": cannot read: " + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ConfigError(what + " " + path + ": cannot read: " + std::strerror(errno));
  return text.str();
}

/// The TLS context every connection shares: TLS 1.2 or newer, no compression, the chain and key loaded and
/// checked against each other. Throws ConfigError naming the file and what is wrong.
std::shared_ptr<SslContext> makeTlsContext(const TlsFiles& files) {
  const std::string chain_what = "TLS certificate chain";
  const std::string key_what = "TLS private key";
  const std::string chain_text = readPemFile(chain_what, files.certificate_chain_file);
  const std::string key_text = readPemFile(key_what, files.private_key_file);
  if (chain_text.find("-----BEGIN CERTIFICATE-----") == std::string::npos) {
    throw ConfigError(chain_what + " " + files.certificate_chain_file +
                      ": no PEM certificate in it (expected '-----BEGIN CERTIFICATE-----')");
  }
  if (key_text.find("ENCRYPTED") != std::string::npos) {
    throw ConfigError(key_what + " " + files.private_key_file +
                      ": the key is encrypted; give an unencrypted PEM key (readable only by its user)");
  }
  if (key_text.find("-----BEGIN") == std::string::npos ||
      key_text.find("PRIVATE KEY-----") == std::string::npos) {
    throw ConfigError(key_what + " " + files.private_key_file +
                      ": no PEM private key in it (expected '-----BEGIN PRIVATE KEY-----')");
  }

  auto context = std::make_shared<SslContext>(SslContext::tls_server);
  asio::error_code ec;
  context->set_options(SslContext::default_workarounds | SslContext::no_sslv2 | SslContext::no_sslv3 |
                           SslContext::no_tlsv1 | SslContext::no_tlsv1_1 | SslContext::no_compression |
                           SslContext::single_dh_use,
                       ec);
  if (ec) throw ConfigError("TLS: cannot set the context's options: " + ec.message());
  SSL_CTX* native = context->native_handle();
  if (SSL_CTX_set_min_proto_version(native, TLS1_2_VERSION) != 1) {
    throw ConfigError("TLS: cannot require TLS 1.2 or newer: " + openSslErrors());
  }
  // A key that wants a pass phrase must fail here, never prompt on the terminal (OpenSSL's default).
  SSL_CTX_set_default_passwd_cb(native, [](char*, int, int, void*) { return 0; });
  ERR_clear_error();
  if (SSL_CTX_use_certificate_chain_file(native, files.certificate_chain_file.c_str()) != 1) {
    throw ConfigError(chain_what + " " + files.certificate_chain_file +
                      ": not a valid PEM certificate chain: " + openSslErrors());
  }
  // The server certificate must be a server's: a CA certificate served as one (its key then on the server,
  // able to sign for any name) or one not meant for TLS servers is refused, whatever a browser would say.
  if (X509* leaf = SSL_CTX_get0_certificate(native)) {
    if (X509_check_ca(leaf) != 0) {
      throw ConfigError(chain_what + " " + files.certificate_chain_file +
                        ": its first certificate is a CA certificate (basicConstraints CA:TRUE), not a server "
                        "certificate: give the server's own (security.sh tls makes DIR/tls/console.pem)");
    }
    const bool has_eku = (X509_get_extension_flags(leaf) & EXFLAG_XKUSAGE) != 0;
    if (!has_eku || (X509_get_extended_key_usage(leaf) & XKU_SSL_SERVER) == 0) {
      throw ConfigError(chain_what + " " + files.certificate_chain_file +
                        ": its first certificate lacks the serverAuth extended key usage (not a TLS server "
                        "certificate): give one made by security.sh tls (DIR/tls/console.pem)");
    }
  }
  if (SSL_CTX_use_PrivateKey_file(native, files.private_key_file.c_str(), SSL_FILETYPE_PEM) != 1) {
    const std::string why = openSslErrors();
    // OpenSSL checks a key against the certificate already loaded as it loads it.
    if (why.find("values mismatch") != std::string::npos ||
        why.find("key values mismatch") != std::string::npos) {
      throw ConfigError(key_what + " " + files.private_key_file + ": does not match the certificate in " +
                        files.certificate_chain_file);
    }
    throw ConfigError(key_what + " " + files.private_key_file + ": not a valid PEM private key: " + why);
  }
  if (SSL_CTX_check_private_key(native) != 1) {
    openSslErrors();
    throw ConfigError(key_what + " " + files.private_key_file + ": does not match the certificate in " +
                      files.certificate_chain_file);
  }
  return context;
}

/// `status` if a response may carry it (100-599, not 101: a switch of protocols is the server's to make),
/// else 500.
int sendableStatus(int status) {
  return status >= 100 && status <= 599 && status != 101 ? status : 500;
}

/// A header field the handler gave may not split the response: a token for a name, no CR, LF or NUL.
bool headerIsSendable(const std::string& name, const std::string& value) {
  if (name.empty()) return false;
  for (const char c : name) {
    const bool token = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                       std::strchr("!#$%&'*+-.^_`|~", c) != nullptr;
    if (!token || c == '\0') return false;
  }
  for (const char c : value) {
    if (c == '\r' || c == '\n' || c == '\0') return false;
  }
  return true;
}

/// The body without its trailing blanks, for a log line.
std::string trimmedForLog(const std::string& body) {
  size_t end = body.size();
  while (end > 0 && (body[end - 1] == '\n' || body[end - 1] == '\r' || body[end - 1] == ' ')) --end;
  return body.substr(0, end);
}

void checkOptions(const WebServerOptions& o) {
  auto need = [](bool ok, const std::string& what) {
    if (!ok) throw ConfigError("web server option " + what);
  };
  need(o.max_clients >= 1, "max_clients = " + std::to_string(o.max_clients) + ": must be at least 1");
  need(o.max_handshaking >= 1,
       "max_handshaking = " + std::to_string(o.max_handshaking) + ": must be at least 1");
  need(o.max_handshaking_per_address >= 1,
       "max_handshaking_per_address = " + std::to_string(o.max_handshaking_per_address) +
           ": must be at least 1");
  need(o.open_handshake_timeout_ms > 0,
       "open_handshake_timeout_ms = " + std::to_string(o.open_handshake_timeout_ms) + ": must be > 0");
  need(o.max_incoming_frame_bytes > 0, "max_incoming_frame_bytes = 0: must be > 0");
  need(o.socket_buffer_bytes > 0, "socket_buffer_bytes = 0: must be > 0");
  need(o.poll_interval_ms > 0, "poll_interval_ms = " + std::to_string(o.poll_interval_ms) + ": must be > 0");
  need(o.ping_interval_ms >= 0,
       "ping_interval_ms = " + std::to_string(o.ping_interval_ms) + ": must be >= 0 (0: no pings)");
  need(o.ping_interval_ms == 0 || o.pong_timeout_ms > 0,
       "pong_timeout_ms = " + std::to_string(o.pong_timeout_ms) + ": must be > 0 with ping_interval_ms > 0");
  need(!o.name.empty(), "name: must not be empty");
  if (o.tls) {
    need(!o.tls->certificate_chain_file.empty(), "tls.certificate_chain_file: must name a PEM file");
    need(!o.tls->private_key_file.empty(), "tls.private_key_file: must name a PEM file");
  }
}
}  // namespace

/// What WebServer forwards to: one ServerImpl per websocketpp config.
struct WebServer::Impl {
  virtual ~Impl() = default;
  virtual void listen() = 0;
  virtual uint16_t port() const = 0;
  virtual void start() = 0;
  virtual void stop() = 0;
  virtual void post(ClientId id) = 0;
  virtual void close(ClientId client, uint16_t code, const std::string& reason) = 0;

  WebServerOptions options;
  WebHandlers handlers;
  // Any thread.
  std::atomic<size_t> client_count{0};
  std::atomic<size_t> buffered_total{0};
  std::atomic<uint64_t> overflow_total{0};
  std::atomic<uint64_t> eviction_total{0};
  std::atomic<uint64_t> tls_failures{0};
  std::atomic<uint64_t> pong_timeouts{0};
  std::atomic<uint64_t> http_answered{0};
  std::atomic<uint64_t> pumps{0};
};

namespace {

template <class Config>
struct ServerImpl final : WebServer::Impl {
  using Server = websocketpp::server<Config>;
  using ConnectionPtr = typename Server::connection_ptr;
  using Message = typename Server::message_ptr;
  static constexpr bool kTls = std::is_same<Config, websocketpp::config::asio_tls>::value;

  struct Client {
    Handle handle;
    bool awaiting_pong = false;
    std::unique_ptr<asio::steady_timer> pong_timer;
  };

  Server server;
  std::thread thread;
  bool listening = false;
  uint16_t bound_port = 0;
  std::shared_ptr<SslContext> tls_context;

  // Server thread only.
  std::map<ClientId, Client> clients;
  std::map<Handle, ClientId, std::owner_less<Handle>> ids;
  std::set<ClientId> backlogged;   // clients whose socket was full while they had frames queued
  std::set<ClientId> closed_here;  // clients the server (or its caller) closed, for the log's "by whom"
  std::unique_ptr<asio::steady_timer> poll_timer;
  std::unique_ptr<asio::steady_timer> ping_timer;
  std::map<ClientId, std::unique_ptr<asio::steady_timer>> close_timers;  // close() waiting for kCloseDelayMs
  // Connections forgotten for their pong timeout, given kGoneCloseGraceMs to answer the close frame; members
  // (not owned by their own handlers) so that they go before the io_context that runs them.
  std::map<uint64_t, std::unique_ptr<asio::steady_timer>> gone_timers;
  uint64_t gone_serial = 0;
  // Accepted connections not yet open (mid-handshake, or a plain HTTP request being answered), each holding a
  // file descriptor until it opens, fails, is answered or reaches the open handshake timeout. An answered
  // HTTP connection ends without any handler of websocketpp's: its entry expires with the connection.
  // Each with its remote IP address and its place in the order of acceptance (for the per-address cap).
  struct Pending {
    std::string address;
    uint64_t order = 0;
  };
  std::map<Handle, Pending, std::owner_less<Handle>> handshaking;
  uint64_t accept_serial = 0;
  std::unique_ptr<asio::steady_timer> overflow_timer;
  bool overflow_timer_armed = false;
  uint64_t overflow_unreported = 0;
  uint64_t eviction_unreported = 0;
  std::string last_evicted_address;
  bool poll_armed = false;
  bool stopping = false;
  ClientId next_id = 1;
  uint64_t ping_serial = 0;

  std::mutex woken_mutex;
  std::vector<ClientId> woken;
  bool woken_posted = false;
  std::once_flag stopped;

  ServerImpl(WebServerOptions given_options, WebHandlers given_handlers) {
    options = std::move(given_options);
    handlers = std::move(given_handlers);
    server.clear_access_channels(websocketpp::log::alevel::all);
    server.clear_error_channels(websocketpp::log::elevel::all);
    websocketpp::lib::error_code ec;
    server.init_asio(ec);
    if (ec) throw std::runtime_error("web server: cannot initialise asio: " + ec.message());
    poll_timer = std::make_unique<asio::steady_timer>(server.get_io_service());
    ping_timer = std::make_unique<asio::steady_timer>(server.get_io_service());
    overflow_timer = std::make_unique<asio::steady_timer>(server.get_io_service());
    server.set_open_handshake_timeout(options.open_handshake_timeout_ms);
    server.set_reuse_addr(true);  // a restarted server may bind while old connections linger in TIME_WAIT
    server.set_user_agent(options.name);
    server.set_max_message_size(options.max_incoming_frame_bytes);
    server.set_max_http_body_size(options.max_incoming_frame_bytes);
    server.set_socket_init_handler([](Handle, auto& socket) {
      asio::error_code e;
      socket.lowest_layer().set_option(asio::ip::tcp::no_delay(true), e);  // small frames go out at once
    });
    if constexpr (kTls) {
      server.set_tls_init_handler([this](Handle) { return tls_context; });
    }
    server.set_tcp_pre_init_handler([this](Handle h) { onAccepted(h); });
    server.set_validate_handler([this](Handle h) { return validate(h); });
    if (handlers.on_http) server.set_http_handler([this](Handle h) { onHttp(h); });
    server.set_open_handler([this](Handle h) { onOpen(h); });
    server.set_close_handler([this](Handle h) { onClose(h); });
    server.set_fail_handler([this](Handle h) { onFail(h); });
    server.set_pong_handler([this](Handle h, std::string) { onPong(h); });
    server.set_message_handler([this](Handle h, Message m) { onMessage(h, std::move(m)); });
  }

  ~ServerImpl() override { stop(); }

  ConnectionPtr connection(const Handle& h) {
    websocketpp::lib::error_code ec;
    ConnectionPtr c = server.get_con_from_hdl(h, ec);
    return ec ? nullptr : c;
  }

  std::string remoteOf(const ConnectionPtr& c) {
    asio::error_code ec;
    const asio::ip::tcp::endpoint ep = c->get_raw_socket().remote_endpoint(ec);
    if (ec) return "(unknown address)";
    return ep.address().to_string() + ":" + std::to_string(ep.port());
  }

  http::Request requestOf(const ConnectionPtr& c) {
    const auto& r = c->get_request();
    http::Request request;
    request.method = r.get_method();
    request.target = r.get_uri();
    for (const auto& [name, value] : r.get_headers())
      request.headers.emplace_back(http::asciiLower(name), value);
    request.remote = remoteOf(c);
    request.tls = kTls;
    return request;
  }

  /// Puts `response` on the connection: status, the handler's header fields, the body (none for HEAD, with
  /// the Content-Length it would have). A header field that could split the response turns it into a 500.
  void applyResponse(const ConnectionPtr& c, const http::Response& response, bool head_only) {
    for (const auto& [name, value] : response.headers) {
      if (!headerIsSendable(name, value)) {
        applyResponse(
            c,
            http::Response{500,
                           "internal error: a response header field ('" + name + "') is not sendable\n",
                           {{"Content-Type", "text/plain; charset=utf-8"}}},
            head_only);
        return;
      }
    }
    c->set_status(static_cast<websocketpp::http::status_code::value>(sendableStatus(response.status)));
    for (const auto& [name, value] : response.headers) c->append_header(name, value);
    if (head_only) {
      c->set_body(std::string());
    } else {
      c->set_body(response.body);
    }
    c->replace_header("Content-Length", std::to_string(response.body.size()));
  }

  void refused(const std::string& remote, const std::string& why) {
    if (handlers.on_refused) handlers.on_refused(remote, why);
  }

  bool validate(Handle h) {
    ConnectionPtr c = connection(h);
    if (!c) return false;
    if (!handlers.judge_handshake) return true;
    const http::Request request = requestOf(c);
    const std::vector<std::string>& offered = c->get_requested_subprotocols();
    std::string selected;
    http::Response refusal;
    bool accepted = false;
    try {
      accepted = handlers.judge_handshake(request, offered, &selected, &refusal);
    } catch (const std::exception& e) {
      refusal =
          http::Response{500, std::string("internal error judging the request: ") + e.what() + "\n", {}};
      accepted = false;
    }
    if (accepted && !selected.empty() &&
        std::find(offered.begin(), offered.end(), selected) == offered.end()) {
      refusal = http::Response{
          500,
          "internal error: the subprotocol selected ('" + selected + "') is not one the client offered\n",
          {}};
      accepted = false;
    }
    if (!accepted) {
      if (refusal.status < 400 || refusal.status > 599) refusal.status = 500;
      applyResponse(c, refusal, false);
      refused(request.remote, "HTTP " + std::to_string(refusal.status) + ": " + trimmedForLog(refusal.body));
      return false;
    }
    if (selected.empty()) return true;
    websocketpp::lib::error_code ec;
    c->select_subprotocol(selected, ec);
    return !ec;
  }

  void onHttp(Handle h) {
    ConnectionPtr c = connection(h);
    if (!c) return;
    const http::Request request = requestOf(c);
    http::Response response;
    try {
      response = handlers.on_http(request);
    } catch (const std::exception& e) {
      response = http::Response{500,
                                std::string("internal error: ") + e.what() + "\n",
                                {{"Content-Type", "text/plain; charset=utf-8"}}};
    }
    applyResponse(c, response, request.method == "HEAD");
    c->replace_header("Connection", "close");  // websocketpp ends the connection after the response
    ++http_answered;
  }

  void onOpen(Handle h) {
    handshaking.erase(h);
    ConnectionPtr c = connection(h);
    if (!c) return;
    websocketpp::lib::error_code ec;
    if (stopping) {
      c->close(websocketpp::close::status::going_away, options.name + " is stopping", ec);
      return;
    }
    if (clients.size() >= options.max_clients) {
      // Accepted only to say why: a refused handshake shows a client nothing but "400".
      const std::string why = options.name + ": at most " + std::to_string(options.max_clients) +
                              " clients at once (max_clients)";
      c->close(websocketpp::close::status::try_again_later, why, ec);
      refused(remoteOf(c), "closed at once (1013): " + why);
      return;
    }
    const ClientId id = next_id++;
    Client& client = clients[id];
    client.handle = h;
    if (options.ping_interval_ms > 0) {
      client.pong_timer = std::make_unique<asio::steady_timer>(server.get_io_service());
    }
    ids[h] = id;
    client_count = clients.size();
    if (handlers.on_open) handlers.on_open(id, requestOf(c), c->get_subprotocol());
    pump(id);
  }

  /// A TCP connection was accepted: it counts against max_handshaking until it opens or ends. Its address
  /// already holding max_handshaking_per_address: the oldest of those is closed (a slow peer loses its own
  /// stalest attempt; the newest -- a browser's reconnect -- gets its chance). Beyond the global cap the new
  /// one is closed at once, unread -- the connections already waiting keep their chance, and the process's
  /// file descriptors stay free for the clients that do open.
  void onAccepted(Handle h) {
    ConnectionPtr c = connection(h);
    if (!c) return;
    for (auto it = handshaking.begin(); it != handshaking.end();) {  // answered HTTP connections, gone
      it = it->first.expired() ? handshaking.erase(it) : std::next(it);
    }
    asio::error_code ec;
    const asio::ip::tcp::endpoint remote = c->get_raw_socket().remote_endpoint(ec);
    const std::string address = ec ? std::string() : remote.address().to_string();
    if (!address.empty()) {
      size_t same = 0;
      auto oldest = handshaking.end();
      for (auto it = handshaking.begin(); it != handshaking.end(); ++it) {
        if (it->second.address != address) continue;
        ++same;
        if (oldest == handshaking.end() || it->second.order < oldest->second.order) oldest = it;
      }
      if (same >= options.max_handshaking_per_address && oldest != handshaking.end()) {
        const Handle evicted = oldest->first;
        handshaking.erase(oldest);  // before its fail handler: not counted as a failed TLS handshake
        if (ConnectionPtr old = connection(evicted)) {
          asio::error_code ignored;
          old->get_raw_socket().close(ignored);  // its pending read or TLS handshake fails: onFail
        }
        ++eviction_total;
        ++eviction_unreported;
        last_evicted_address = address;
        if (!overflow_timer_armed) reportOverflow();
      }
    }
    if (handshaking.size() < options.max_handshaking) {
      handshaking.emplace(h, Pending{address, ++accept_serial});
      return;
    }
    c->get_raw_socket().close(ec);  // websocketpp's read of the request then fails: onFail, never announced
    ++overflow_total;
    ++overflow_unreported;
    if (!overflow_timer_armed) reportOverflow();
  }

  /// Reports the connections closed for the caps since the last report, then again at most every
  /// kOverflowReportMs while more are closed.
  void reportOverflow() {
    if ((overflow_unreported == 0 && eviction_unreported == 0) || stopping) {
      overflow_timer_armed = false;
      return;
    }
    const uint64_t n = overflow_unreported;
    overflow_unreported = 0;
    if (n > 0 && handlers.on_handshake_overflow) handlers.on_handshake_overflow(n, overflow_total);
    const uint64_t evicted = eviction_unreported;
    eviction_unreported = 0;
    if (evicted > 0 && handlers.on_handshake_eviction) {
      handlers.on_handshake_eviction(evicted, eviction_total, last_evicted_address);
    }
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

  /// The client is gone for its caller: forgotten, announced through on_close.
  void forget(ClientId id, const std::string& why) {
    const auto it = clients.find(id);
    if (it == clients.end()) return;
    ids.erase(it->second.handle);
    clients.erase(it);
    backlogged.erase(id);
    closed_here.erase(id);
    close_timers.erase(id);
    client_count = clients.size();
    if (handlers.on_close) handlers.on_close(id, why);
    updateBuffered();
  }

  void onGone(Handle h, const std::string& why) {
    const auto it = ids.find(h);
    if (it == ids.end()) return;  // refused at open, or already forgotten (silent past its pong timeout)
    forget(it->second, why);
  }

  /// Who closed a connection, from its close codes: this server when its caller closed it, or when a close
  /// frame went out that is no acknowledgement of the client's (websocketpp closes on protocol errors by
  /// itself: 1002 an unmasked frame, 1007 invalid UTF-8, 1009 too big -- and drops the TCP connection right
  /// after those, so the client's answer is never read and its code stays 1006); 1006 on both sides: nobody
  /// sent a close frame.
  std::string whoClosed(int local_code, const std::string& local_reason, int remote_code,
                        const std::string& remote_reason, bool closed_by_caller) const {
    constexpr int kNone = websocketpp::close::status::abnormal_close;  // 1006: no close frame
    const bool local_sent = local_code != kNone;
    // websocketpp acknowledges a client's close with the client's code and reason (1000 for no code).
    const bool ack = remote_code != kNone &&
                     (remote_code == websocketpp::close::status::no_status
                          ? local_code == websocketpp::close::status::normal && local_reason.empty()
                          : local_code == remote_code && local_reason == remote_reason);
    if (closed_by_caller || (local_sent && !ack)) {
      return "closed by " + options.self_in_logs + " (" + describeClose(local_code, local_reason) + ")";
    }
    if (remote_code == kNone) return "dropped without a close frame (close code 1006)";
    return "closed by the client (" + describeClose(remote_code, remote_reason) + ")";
  }

  void onClose(Handle h) {
    handshaking.erase(h);
    ConnectionPtr c = connection(h);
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
    const bool was_handshaking = handshaking.erase(h) > 0;  // not one closed at once for the cap
    ConnectionPtr c = connection(h);
    if (kTls && was_handshaking && c) {
      const websocketpp::lib::error_code ec = c->get_ec();
      namespace socket_error = websocketpp::transport::asio::socket::error;
      if (ec == websocketpp::transport::asio::socket::make_error_code(socket_error::tls_handshake_failed) ||
          ec == websocketpp::transport::asio::socket::make_error_code(socket_error::tls_handshake_timeout)) {
        ++tls_failures;
      }
    }
    onGone(h, c ? "failed: " + c->get_ec().message() : std::string("failed"));
  }

  void onMessage(Handle h, Message m) {
    const auto it = ids.find(h);
    if (it == ids.end() || !handlers.on_message) return;
    handlers.on_message(it->second, m->get_payload(), m->get_opcode() == websocketpp::frame::opcode::binary);
  }

  // ---- keepalive ----

  void armPing() {
    if (options.ping_interval_ms <= 0 || stopping) return;
    ping_timer->expires_after(std::chrono::milliseconds(options.ping_interval_ms));
    ping_timer->async_wait([this](const asio::error_code& ec) {
      if (ec || stopping) return;
      pingAll();
      armPing();
    });
  }

  /// A ping to every open client that has answered its previous one; each starts its pong timer.
  void pingAll() {
    for (auto& [id, client] : clients) {
      if (client.awaiting_pong) continue;
      ConnectionPtr c = connection(client.handle);
      if (!c || c->get_state() != websocketpp::session::state::open) continue;
      websocketpp::lib::error_code ec;
      c->ping(std::to_string(++ping_serial), ec);
      if (ec) continue;  // closing: its close handler follows
      client.awaiting_pong = true;
      client.pong_timer->expires_after(std::chrono::milliseconds(options.pong_timeout_ms));
      const ClientId client_id = id;
      client.pong_timer->async_wait([this, client_id](const asio::error_code& e) {
        if (!e && !stopping) onPongTimeout(client_id);
      });
    }
  }

  /// Any pong is a sign of life (RFC 6455 5.5.3: an unsolicited one is a heartbeat).
  void onPong(Handle h) {
    const auto it = ids.find(h);
    if (it == ids.end()) return;
    Client& client = clients.at(it->second);
    client.awaiting_pong = false;
    if (client.pong_timer) client.pong_timer->cancel();
  }

  /// The client is gone: announced at once (its place is free), sent a close frame, and dropped if it does
  /// not answer that within kGoneCloseGraceMs.
  void onPongTimeout(ClientId id) {
    const auto it = clients.find(id);
    if (it == clients.end() || !it->second.awaiting_pong) return;
    const Handle h = it->second.handle;
    const std::string reason = "no pong within " + std::to_string(options.pong_timeout_ms) + " ms";
    ++pong_timeouts;
    forget(id, reason + ": closed by " + options.self_in_logs);
    ConnectionPtr c = connection(h);
    if (!c) return;
    websocketpp::lib::error_code ec;
    c->close(websocketpp::close::status::going_away, reason, ec);
    const uint64_t serial = ++gone_serial;
    auto grace = std::make_unique<asio::steady_timer>(server.get_io_service());
    grace->expires_after(std::chrono::milliseconds(kGoneCloseGraceMs));
    grace->async_wait([this, serial, h](const asio::error_code& e) {
      if (e) return;
      gone_timers.erase(serial);
      ConnectionPtr gone = connection(h);
      if (gone && gone->get_state() != websocketpp::session::state::closed) {
        gone->terminate(websocketpp::error::make_error_code(websocketpp::error::close_handshake_timeout));
      }
    });
    gone_timers[serial] = std::move(grace);
  }

  // ---- sending ----

  /// Sends the client's queued frames while its socket keeps up.
  void pump(ClientId id) {
    const auto it = clients.find(id);
    if (it == clients.end()) return;
    ConnectionPtr c = connection(it->second.handle);
    if (!c || c->get_state() != websocketpp::session::state::open) return;
    for (;;) {
      const size_t buffered = c->get_buffered_amount();
      if (buffered >= options.socket_buffer_bytes) {
        backlogged.insert(id);
        armPoll();
        break;
      }
      OutgoingFrame f;
      if (!handlers.next_frame || !handlers.next_frame(id, buffered, &f)) {
        // A caller may hold a frame it hands over only into a drained socket (the console's newest camera
        // frame): while the socket still holds bytes, look again as for a full one -- no wake() follows.
        if (buffered > 0) {
          backlogged.insert(id);
          armPoll();
        } else {
          backlogged.erase(id);
        }
        break;
      }
      // The frame's bytes move into websocketpp's message (it copies them once more, framing them).
      Message m =
          c->get_message(f.binary ? websocketpp::frame::opcode::binary : websocketpp::frame::opcode::text, 0);
      m->get_raw_payload() = std::move(f.bytes);
      if (c->send(m)) break;  // closing or failed: the close/fail handler follows
    }
    updateBuffered();
    ++pumps;
  }

  void updateBuffered() {
    size_t total = 0;
    for (const auto& [id, client] : clients) {
      if (ConnectionPtr c = connection(client.handle)) total += c->get_buffered_amount();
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
      for (const auto& [id, client] : clients) all.push_back(id);
      for (const ClientId id : all) pump(id);
      return;
    }
    for (const ClientId id : list) pump(id);
  }

  // ---- WebServer's interface ----

  void post(ClientId id) override {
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

  void listen() override {
    const std::string where = "address " + options.address + ":" + std::to_string(options.port);
    asio::error_code ec;
    const asio::ip::address_v4 address = asio::ip::make_address_v4(options.address, ec);
    if (ec) throw ConfigError(where + ": '" + options.address + "' is not an IPv4 address");
    if constexpr (kTls) tls_context = makeTlsContext(*options.tls);
    server.listen(asio::ip::tcp::endpoint(address, options.port), ec);
    if (ec == asio::error::address_in_use) throw ConfigError(where + ": in use");
    if (ec) throw ConfigError(where + ": cannot listen: " + ec.message());
    server.start_accept(ec);
    if (ec) throw ConfigError(where + ": cannot accept connections: " + ec.message());
    const asio::ip::tcp::endpoint local = server.get_local_endpoint(ec);
    bound_port = ec ? options.port : local.port();
    listening = true;
  }

  uint16_t port() const override { return bound_port; }

  void start() override {
    asio::post(server.get_io_service(), [this] { armPing(); });
    thread = std::thread([this] {
      // Every call here takes an error_code, but a callback of the caller's may still throw: run() would end
      // with it, so the loop is resumed (the failed callback's connection stays as websocketpp left it).
      for (;;) {
        try {
          server.run();
          return;
        } catch (const std::exception&) {
          if (stopping) return;
        }
      }
    });
  }

  void stop() override {
    std::call_once(stopped, [this] {
      if (!thread.joinable()) return;
      asio::post(server.get_io_service(), [this] {
        stopping = true;
        websocketpp::lib::error_code ec;
        if (listening) server.stop_listening(ec);
        poll_timer->cancel();
        ping_timer->cancel();
        overflow_timer->cancel();
        for (auto& [id, client] : clients) {
          closed_here.insert(id);
          if (client.pong_timer) client.pong_timer->cancel();
          if (ConnectionPtr c = connection(client.handle))
            c->close(websocketpp::close::status::going_away, options.name + " is stopping", ec);
        }
        // A client that never answers the close handshake must not hold the process.
        poll_timer->expires_after(std::chrono::milliseconds(kStopGraceMs));
        poll_timer->async_wait([this](const asio::error_code&) { server.stop(); });
      });
      thread.join();
    });
  }

  void close(ClientId client, uint16_t code, const std::string& reason) override {
    asio::post(server.get_io_service(), [this, client, code, reason] {
      if (stopping || clients.count(client) == 0 || close_timers.count(client) > 0) return;
      auto timer = std::make_unique<asio::steady_timer>(server.get_io_service());
      timer->expires_after(std::chrono::milliseconds(kCloseDelayMs));
      timer->async_wait([this, client, code, reason](const asio::error_code& e) {
        if (e || stopping) return;
        close_timers.erase(client);
        const auto it = clients.find(client);
        if (it == clients.end()) return;
        if (ConnectionPtr c = connection(it->second.handle)) {
          websocketpp::lib::error_code ec;
          closed_here.insert(client);
          c->close(code, reason, ec);
        }
      });
      close_timers[client] = std::move(timer);
    });
  }
};

}  // namespace

WebServer::WebServer(WebServerOptions options, WebHandlers handlers) {
  checkOptions(options);
  if (options.tls) {
    impl_ =
        std::make_unique<ServerImpl<websocketpp::config::asio_tls>>(std::move(options), std::move(handlers));
  } else {
    impl_ = std::make_unique<ServerImpl<websocketpp::config::asio>>(std::move(options), std::move(handlers));
  }
}

WebServer::~WebServer() {
  stop();
}

void WebServer::listen() {
  impl_->listen();
}

bool WebServer::listen(std::string* error) {
  try {
    impl_->listen();
    return true;
  } catch (const ConfigError& e) {
    if (error) *error = e.what();
    return false;
  }
}

uint16_t WebServer::port() const {
  return impl_->port();
}

bool WebServer::tls() const {
  return impl_->options.tls.has_value();
}

void WebServer::start() {
  impl_->start();
}

void WebServer::stop() {
  impl_->stop();
}

void WebServer::wake(ClientId client) {
  if (client != 0) impl_->post(client);
}

void WebServer::wakeAll() {
  impl_->post(0);
}

void WebServer::close(ClientId client, uint16_t code, const std::string& reason) {
  impl_->close(client, code, reason);
}

size_t WebServer::clientCount() const {
  return impl_->client_count;
}

size_t WebServer::bufferedBytes() const {
  return impl_->buffered_total;
}

uint64_t WebServer::handshakeOverflowCount() const {
  return impl_->overflow_total;
}

uint64_t WebServer::handshakeEvictionCount() const {
  return impl_->eviction_total;
}

uint64_t WebServer::tlsHandshakeFailures() const {
  return impl_->tls_failures;
}

uint64_t WebServer::pongTimeouts() const {
  return impl_->pong_timeouts;
}

uint64_t WebServer::httpRequestsAnswered() const {
  return impl_->http_answered;
}

uint64_t WebServer::pumpCount() const {
  return impl_->pumps;
}

}  // namespace vpsc::web
