// The web server (components/web/web_server.hpp) over TLS and plain TCP on the loopback, in-process, against
// asio clients written here: a TLS client that verifies the server's chain (a CA and a server certificate
// for IP 127.0.0.1 made with the openssl command line in a temporary folder, as launch-scripts/security.sh
// makes them) does HTTP GET and HEAD through on_http and WebSocket upgrades judged by judge_handshake
// (accepted, seeing the request's path, query and cookie; refused with 401 and 403 and their bodies), then
// text and binary frames both ways; plain-TCP clients on the TLS port (HTTP, garbage) are dropped and
// counted while a TLS client keeps working; bad certificate and key files are ConfigErrors naming them; a
// client that stops answering pings is closed after the pong timeout while one that answers stays. The
// Foxglove bridge's own cases (plain WebSocket) are in test_foxglove_websocket_server.cpp. Every wait is for
// a condition (with a generous limit), never a timing.
#include <gtest/gtest.h>

#include <asio.hpp>
#include <asio/ssl.hpp>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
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

// ---- the certificates: made once for the whole test program ----

/// A CA, a server certificate for IP 127.0.0.1 signed by it (chain file: the server's certificate, then the
/// CA's), and the bad files: another key, the key encrypted, a file that is no PEM at all.
class Certificates {
 public:
  static const Certificates& get() {
    static Certificates c;
    return c;
  }
  std::string dir;
  std::string ca() const { return dir + "/ca.pem"; }
  std::string chain() const { return dir + "/chain.pem"; }
  std::string serverCertificate() const { return dir + "/server.pem"; }
  std::string key() const { return dir + "/server.key.pem"; }
  std::string otherKey() const { return dir + "/other.key.pem"; }
  std::string encryptedKey() const { return dir + "/encrypted.key.pem"; }
  std::string garbage() const { return dir + "/garbage.pem"; }
  std::string caKey() const { return dir + "/ca.key.pem"; }
  /// Server's key, extended key usage clientAuth only / no extended key usage at all.
  std::string clientOnlyCertificate() const { return dir + "/client_only.pem"; }
  std::string noEkuCertificate() const { return dir + "/no_eku.pem"; }
  std::string error;  // why the files could not be made ("" when they were)

 private:
  Certificates() {
    char pattern[] = "/tmp/vpsc_test_web_server_XXXXXX";
    if (::mkdtemp(pattern) == nullptr) {
      error = "mkdtemp failed";
      return;
    }
    dir = pattern;
    const std::string script =
        "set -e; cd '" + dir +
        "'\n"
        "openssl ecparam -name prime256v1 -genkey -noout -out ca.key.pem\n"
        "openssl req -x509 -new -key ca.key.pem -sha256 -days 2 -subj '/O=vpsc/CN=vpsc test CA' -out ca.pem\n"
        "openssl ecparam -name prime256v1 -genkey -noout -out server.key.pem\n"
        "openssl req -new -key server.key.pem -subj '/O=vpsc/CN=vpsc-console' -out server.csr\n"
        "printf 'subjectAltName=IP:127.0.0.1\\nbasicConstraints=CA:FALSE\\nkeyUsage=digitalSignature\\n"
        "extendedKeyUsage=serverAuth\\n' > server.ext\n"
        "openssl x509 -req -in server.csr -CA ca.pem -CAkey ca.key.pem -CAcreateserial -days 2 -sha256 "
        "-extfile server.ext -out server.pem 2> /dev/null\n"
        "cat server.pem ca.pem > chain.pem\n"
        "printf 'subjectAltName=IP:127.0.0.1\\nbasicConstraints=CA:FALSE\\nkeyUsage=digitalSignature\\n"
        "extendedKeyUsage=clientAuth\\n' > client.ext\n"
        "openssl x509 -req -in server.csr -CA ca.pem -CAkey ca.key.pem -CAcreateserial -days 2 -sha256 "
        "-extfile client.ext -out client_only.pem 2> /dev/null\n"
        "printf 'subjectAltName=IP:127.0.0.1\\nbasicConstraints=CA:FALSE\\n' > no_eku.ext\n"
        "openssl x509 -req -in server.csr -CA ca.pem -CAkey ca.key.pem -CAcreateserial -days 2 -sha256 "
        "-extfile no_eku.ext -out no_eku.pem 2> /dev/null\n"
        "openssl ecparam -name prime256v1 -genkey -noout -out other.key.pem\n"
        "openssl ec -in server.key.pem -aes256 -passout pass:secret -out encrypted.key.pem 2> /dev/null\n"
        "printf 'not a certificate\\n' > garbage.pem\n";
    std::ofstream(dir + "/make.sh") << script;
    if (std::system(("bash '" + dir + "/make.sh' > '" + dir + "/make.log' 2>&1").c_str()) != 0) {
      std::ifstream log(dir + "/make.log");
      error = "openssl failed: " + std::string(std::istreambuf_iterator<char>(log), {});
    }
  }
  ~Certificates() {
    std::error_code ec;
    if (!dir.empty()) std::filesystem::remove_all(dir, ec);
  }
};

// ---- the clients ----

/// A client on 127.0.0.1, plain TCP or TLS (verifying the server's chain against the CA and its name
/// 127.0.0.1), speaking just enough HTTP and WebSocket to test the server. Every operation has a time limit.
class Client {
 public:
  struct Frame {
    int opcode = -1;  // -1: the connection ended (or timed out) first
    std::string payload;
  };

  /// Plain TCP.
  explicit Client(uint16_t port) {
    plain_.emplace(io_);
    connect(port);
  }
  /// Plain TCP from another loopback address (127.0.0.2, ...: Linux routes all of 127/8 to lo), as a second
  /// host would connect.
  struct From {
    std::string address;
  };
  Client(uint16_t port, const From& from) {
    plain_.emplace(io_);
    asio::error_code ec;
    plain_->open(asio::ip::tcp::v4(), ec);
    if (!ec) plain_->bind(asio::ip::tcp::endpoint(asio::ip::make_address_v4(from.address), 0), ec);
    if (ec) {
      error_ = "bind " + from.address + ": " + ec.message();
      return;
    }
    connect(port);
  }
  /// TLS, verifying the chain against `ca_file`.
  Client(uint16_t port, const std::string& ca_file) : tls_context_(asio::ssl::context::tls_client) {
    asio::error_code ec;
    tls_context_->load_verify_file(ca_file, ec);
    if (ec) {
      error_ = "cannot load the CA: " + ec.message();
      return;
    }
    tls_context_->set_verify_mode(asio::ssl::verify_peer);
    tls_.emplace(io_, *tls_context_);
    tls_->set_verify_callback(asio::ssl::host_name_verification("127.0.0.1"));
    if (!connect(port)) return;
    ec = run([&](auto handler) { tls_->async_handshake(asio::ssl::stream_base::client, handler); });
    if (ec) error_ = "TLS handshake: " + ec.message();
  }

  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }

  bool write(const std::string& bytes) {
    const asio::error_code ec = run([&](auto handler) {
      if (tls_) {
        asio::async_write(*tls_, asio::buffer(bytes), handler);
      } else {
        asio::async_write(*plain_, asio::buffer(bytes), handler);
      }
    });
    return !ec;
  }

  /// Reads what arrives within `timeout` into the buffer; false when the connection ended or nothing came.
  bool readSome(std::chrono::milliseconds timeout = kPatience) {
    char chunk[65536];
    size_t n = 0;
    const asio::error_code ec = run(
        [&](auto handler) {
          if (tls_) {
            tls_->async_read_some(asio::buffer(chunk), handler);
          } else {
            plain_->async_read_some(asio::buffer(chunk), handler);
          }
        },
        timeout, &n);
    buffer_.append(chunk, n);
    if (ec) ended_ = ec != asio::error::timed_out;
    return !ec && n > 0;
  }
  /// Reads until the server ends the connection; what came.
  std::string readToEnd() {
    while (readSome()) {
    }
    std::string all = std::move(buffer_);
    buffer_.clear();
    return all;
  }
  /// The connection ended (end of stream, reset or a TLS error), as of the last read.
  bool ended() const { return ended_; }

  /// One HTTP request (the server answers and closes): the whole response.
  std::string request(const std::string& method, const std::string& target,
                      const std::string& extra_headers = "") {
    if (!write(method + " " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\n" + extra_headers + "\r\n"))
      return {};
    return readToEnd();
  }

  /// The upgrade request for `target` offering `protocols` ("" for none): the response's head (and the body
  /// of a refusal, read to the end).
  std::string handshake(const std::string& target, const std::string& protocols,
                        const std::string& extra_headers = "") {
    std::string request = "GET " + target +
                          " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: Upgrade\r\nUpgrade: websocket\r\n"
                          "Sec-WebSocket-Version: 13\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n";
    if (!protocols.empty()) request += "Sec-WebSocket-Protocol: " + protocols + "\r\n";
    request += extra_headers + "\r\n";
    if (!write(request)) return {};
    while (buffer_.find("\r\n\r\n") == std::string::npos && readSome()) {
    }
    const size_t end = buffer_.find("\r\n\r\n");
    if (end == std::string::npos) return buffer_;
    std::string head = buffer_.substr(0, end + 4);
    buffer_.erase(0, end + 4);
    if (head.rfind("HTTP/1.1 101", 0) != 0) head += readToEnd();
    return head;
  }

  /// Sends one masked frame (FIN set), as a client must.
  bool sendFrame(int opcode, const std::string& payload) {
    std::string f(1, static_cast<char>(0x80 | opcode));
    const size_t length = payload.size();
    if (length < 126) {
      f += static_cast<char>(0x80 | length);
    } else if (length < 65536) {
      f += static_cast<char>(0x80 | 126);
      f += static_cast<char>(length >> 8);
      f += static_cast<char>(length & 0xff);
    } else {
      f += static_cast<char>(0x80 | 127);
      for (int i = 7; i >= 0; --i) f += static_cast<char>((uint64_t(length) >> (8 * i)) & 0xff);
    }
    const char key[4] = {0x21, 0x43, 0x65, 0x07};
    f.append(key, 4);
    for (size_t i = 0; i < payload.size(); ++i) f += static_cast<char>(payload[i] ^ key[i % 4]);
    return write(f);
  }

  /// The next server frame within `timeout`. With `answer_pings`, pings are answered (as a browser does)
  /// and counted, and reading goes on.
  Frame readFrame(std::chrono::milliseconds timeout = kPatience, bool answer_pings = false) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      Frame f;
      if (takeFrame(&f)) {
        if (answer_pings && f.opcode == 0x9) {
          ++pings_answered;
          if (!sendFrame(0xA, f.payload)) return {};
          continue;
        }
        return f;
      }
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(until - std::chrono::steady_clock::now());
      if (left.count() <= 0 || !readSome(left)) return {};
    }
  }

  int pings_answered = 0;

 private:
  bool connect(uint16_t port) {
    asio::ip::tcp::socket& socket = tls_ ? tls_->next_layer() : *plain_;
    const asio::ip::tcp::endpoint to(asio::ip::make_address_v4("127.0.0.1"), port);
    const asio::error_code ec = run([&](auto handler) { socket.async_connect(to, handler); });
    if (ec) error_ = "connect: " + ec.message();
    return !ec;
  }

  /// Runs one asynchronous operation, started by `start(handler)`, to its end or for `timeout` at most
  /// (then cancelled: asio::error::timed_out).
  template <class Start>
  asio::error_code run(Start&& start, std::chrono::milliseconds timeout = kPatience,
                       size_t* transferred = nullptr) {
    bool done = false;
    asio::error_code result;
    size_t n = 0;
    start([&](const asio::error_code& ec, auto... bytes) {
      done = true;
      result = ec;
      ((n = static_cast<size_t>(bytes)), ...);
    });
    io_.restart();
    io_.run_for(timeout);
    if (!done) {
      asio::error_code ignored;
      (tls_ ? tls_->next_layer() : *plain_).cancel(ignored);
      io_.restart();
      io_.run();
      result = asio::error::timed_out;
    }
    if (transferred) *transferred = n;
    return result;
  }

  /// A whole server frame (unmasked) off the front of the buffer.
  bool takeFrame(Frame* out) {
    if (buffer_.size() < 2) return false;
    size_t length = static_cast<uint8_t>(buffer_[1]) & 0x7f, header = 2;
    if (length == 126) {
      if (buffer_.size() < 4) return false;
      length = (size_t(uint8_t(buffer_[2])) << 8) | uint8_t(buffer_[3]);
      header = 4;
    } else if (length == 127) {
      if (buffer_.size() < 10) return false;
      length = 0;
      for (int i = 0; i < 8; ++i) length = (length << 8) | uint8_t(buffer_[2 + i]);
      header = 10;
    }
    if (buffer_.size() < header + length) return false;
    out->opcode = static_cast<uint8_t>(buffer_[0]) & 0x0f;
    out->payload = buffer_.substr(header, length);
    buffer_.erase(0, header + length);
    return true;
  }

  asio::io_context io_;
  std::optional<asio::ssl::context> tls_context_;
  std::optional<asio::ip::tcp::socket> plain_;
  std::optional<asio::ssl::stream<asio::ip::tcp::socket>> tls_;
  std::string buffer_;
  std::string error_;
  bool ended_ = false;
};

// ---- the server under test ----

/// A server on a free loopback port recording what its callbacks saw; frames queued with send() go out
/// through next_frame. The WebSocket upgrade is judged as vpsc-console judges it: path /ws, subprotocol
/// vpsc.console.v1, the token in the query or the cookie (else 401), an Origin matching the Host (else 403).
struct Harness {
  static constexpr const char* kToken = "0123456789abcdef0123456789abcdef";

  std::mutex mutex;
  std::vector<http::Request> http_requests;
  std::vector<http::Request> judged;
  std::vector<http::Request> opened;
  std::vector<std::string> subprotocols;
  std::vector<ClientId> ids;
  std::vector<std::string> refusals;                     // on_refused's why
  std::vector<std::pair<ClientId, std::string>> closes;  // on_close
  std::vector<std::pair<std::string, bool>> received;    // frames from clients: payload, binary
  std::map<ClientId, std::deque<OutgoingFrame>> to_send;
  std::unique_ptr<WebServer> server;

  static WebServerOptions tlsOptions() {
    WebServerOptions o;
    o.address = "127.0.0.1";
    o.port = 0;
    o.name = "vpsc-test";
    o.tls = TlsFiles{Certificates::get().chain(), Certificates::get().key()};
    return o;
  }
  static WebServerOptions plainOptions() {
    WebServerOptions o = tlsOptions();
    o.tls.reset();
    return o;
  }

  explicit Harness(WebServerOptions o, bool with_http = true) {
    WebHandlers h;
    h.judge_handshake = [this](const http::Request& request, const std::vector<std::string>& offered,
                               std::string* selected, http::Response* refusal) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        judged.push_back(request);
      }
      if (request.queryParam("token") != kToken && request.cookie("vpsc_console_token") != kToken) {
        *refusal = {
            401, "open the URL vpsc-console printed\n", {{"Content-Type", "text/plain"}, {"X-Why", "token"}}};
        return false;
      }
      const std::string origin = request.header("origin");
      if (!origin.empty() && origin != "https://" + request.header("host")) {
        *refusal = {403, "cross-origin WebSocket refused\n", {{"Content-Type", "text/plain"}}};
        return false;
      }
      for (const std::string& p : offered) {
        if (p == "vpsc.console.v1") {
          *selected = p;
          return true;
        }
      }
      *refusal = {400, "vpsc.console.v1 wanted\n", {}};
      return false;
    };
    if (with_http) {
      h.on_http = [this](const http::Request& request) {
        std::lock_guard<std::mutex> lock(mutex);
        http_requests.push_back(request);
        if (request.path() == "/split")
          return http::Response{200, "x", {{"X-Bad", "a\r\nSet-Cookie: evil=1"}}};
        return http::Response{200,
                              "hello " + request.queryParam("who") + "\n",
                              {{"Content-Type", "text/plain; charset=utf-8"}, {"Cache-Control", "no-store"}}};
      };
    }
    h.on_refused = [this](const std::string&, const std::string& why) {
      std::lock_guard<std::mutex> lock(mutex);
      refusals.push_back(why);
    };
    h.on_open = [this](ClientId id, const http::Request& request, const std::string& subprotocol) {
      std::lock_guard<std::mutex> lock(mutex);
      opened.push_back(request);
      subprotocols.push_back(subprotocol);
      ids.push_back(id);
    };
    h.on_message = [this](ClientId, const std::string& payload, bool binary) {
      std::lock_guard<std::mutex> lock(mutex);
      received.emplace_back(payload, binary);
    };
    h.on_close = [this](ClientId id, const std::string& why) {
      std::lock_guard<std::mutex> lock(mutex);
      closes.emplace_back(id, why);
    };
    h.next_frame = [this](ClientId id, size_t socket_buffered_bytes, OutgoingFrame* out) {
      std::lock_guard<std::mutex> lock(mutex);
      if (only_into_a_drained_socket && socket_buffered_bytes > 0) return false;
      std::deque<OutgoingFrame>& q = to_send[id];
      if (q.empty()) return false;
      *out = std::move(q.front());
      q.pop_front();
      return true;
    };
    server = std::make_unique<WebServer>(std::move(o), std::move(h));
    server->listen();
    server->start();
  }

  /// next_frame hands a frame over only while the socket holds nothing unsent (as vpsc-console does with
  /// its newest camera frame).
  bool only_into_a_drained_socket = false;

  void send(ClientId id, bool binary, const std::string& bytes) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      to_send[id].push_back(OutgoingFrame{binary, bytes});
    }
    server->wake(id);
  }
  ClientId idOf(size_t nth) {
    std::lock_guard<std::mutex> lock(mutex);
    return nth < ids.size() ? ids[nth] : 0;
  }
  template <class T>
  size_t count(const std::vector<T>& v) {
    std::lock_guard<std::mutex> lock(mutex);
    return v.size();
  }
};

std::string withCookie() {
  return std::string("Cookie: theme=dark; vpsc_console_token=") + Harness::kToken + "\r\n";
}

class WebServerTls : public ::testing::Test {
 protected:
  void SetUp() override {
    const Certificates& c = Certificates::get();
    ASSERT_TRUE(c.error.empty()) << c.error;
  }
  const Certificates& certs = Certificates::get();
};

TEST_F(WebServerTls, AGetThroughOnHttpOverAVerifiedChainAndHeadWithoutTheBody) {
  Harness h(Harness::tlsOptions());
  EXPECT_TRUE(h.server->tls());
  Client get(h.server->port(), certs.ca());
  ASSERT_TRUE(get.ok()) << get.error();
  const std::string response = get.request("GET", "/hello?who=operator&x=1", withCookie());
  EXPECT_EQ(response.rfind("HTTP/1.1 200 OK\r\n", 0), 0u) << response;
  EXPECT_NE(response.find("\r\nContent-Type: text/plain; charset=utf-8\r\n"), std::string::npos) << response;
  EXPECT_NE(response.find("\r\nCache-Control: no-store\r\n"), std::string::npos) << response;
  EXPECT_NE(response.find("\r\nContent-Length: 15\r\n"), std::string::npos) << response;
  EXPECT_NE(response.find("\r\nConnection: close\r\n"), std::string::npos) << response;
  EXPECT_NE(response.find("\r\nServer: vpsc-test\r\n"), std::string::npos) << response;
  EXPECT_EQ(response.substr(response.find("\r\n\r\n") + 4), "hello operator\n");
  {
    std::lock_guard<std::mutex> lock(h.mutex);
    ASSERT_EQ(h.http_requests.size(), 1u);
    const http::Request& r = h.http_requests[0];
    EXPECT_EQ(r.method, "GET");
    EXPECT_EQ(r.target, "/hello?who=operator&x=1");
    EXPECT_EQ(r.path(), "/hello");
    EXPECT_TRUE(r.tls);
    EXPECT_EQ(r.remote.rfind("127.0.0.1:", 0), 0u) << r.remote;
    EXPECT_EQ(r.header("host"), "127.0.0.1");
    EXPECT_EQ(r.cookie("vpsc_console_token"), Harness::kToken);
    for (const auto& [name, value] : r.headers) EXPECT_EQ(name, http::asciiLower(name)) << name;
  }
  Client head(h.server->port(), certs.ca());
  ASSERT_TRUE(head.ok()) << head.error();
  const std::string head_response = head.request("HEAD", "/hello?who=operator");
  EXPECT_EQ(head_response.rfind("HTTP/1.1 200 OK\r\n", 0), 0u) << head_response;
  EXPECT_NE(head_response.find("\r\nContent-Length: 15\r\n"), std::string::npos) << head_response;
  EXPECT_EQ(head_response.substr(head_response.find("\r\n\r\n") + 4), "") << "HEAD has no body";
  EXPECT_EQ(h.server->httpRequestsAnswered(), 2u);
  EXPECT_EQ(h.server->tlsHandshakeFailures(), 0u);
}

TEST_F(WebServerTls, AnAcceptedUpgradeSeesPathQueryAndCookieAndFramesGoBothWays) {
  Harness h(Harness::tlsOptions());
  // The token in the cookie, with an Origin that matches the Host.
  Client cookie_client(h.server->port(), certs.ca());
  ASSERT_TRUE(cookie_client.ok()) << cookie_client.error();
  const std::string response = cookie_client.handshake("/ws?name=J%C3%BCrgen", "chat, vpsc.console.v1",
                                                       withCookie() + "Origin: https://127.0.0.1\r\n");
  ASSERT_EQ(response.rfind("HTTP/1.1 101", 0), 0u) << response;
  EXPECT_NE(response.find("Sec-WebSocket-Protocol: vpsc.console.v1\r\n"), std::string::npos) << response;
  ASSERT_TRUE(waitFor([&] { return h.count(h.opened) == 1; }));
  ClientId id = 0;
  {
    std::lock_guard<std::mutex> lock(h.mutex);
    const http::Request& r = h.opened[0];
    EXPECT_EQ(r.path(), "/ws");
    EXPECT_EQ(r.queryParam("name"), "J\xC3\xBCrgen");
    EXPECT_EQ(r.cookie("vpsc_console_token"), Harness::kToken);
    EXPECT_EQ(r.cookie("theme"), "dark");
    EXPECT_EQ(r.header("origin"), "https://127.0.0.1");
    EXPECT_TRUE(r.tls);
    EXPECT_EQ(h.subprotocols[0], "vpsc.console.v1");
    // The judge saw the same request.
    ASSERT_EQ(h.judged.size(), 1u);
    EXPECT_EQ(h.judged[0].target, "/ws?name=J%C3%BCrgen");
    id = h.ids[0];
  }
  // Client -> server: a text frame and a binary one with every byte value.
  std::string binary;
  for (int i = 0; i < 256; ++i) binary += static_cast<char>(i);
  ASSERT_TRUE(cookie_client.sendFrame(0x1, "{\"op\":\"hello\"}"));
  ASSERT_TRUE(cookie_client.sendFrame(0x2, binary));
  ASSERT_TRUE(waitFor([&] { return h.count(h.received) == 2; }));
  {
    std::lock_guard<std::mutex> lock(h.mutex);
    EXPECT_EQ(h.received[0], std::make_pair(std::string("{\"op\":\"hello\"}"), false));
    EXPECT_EQ(h.received[1], std::make_pair(binary, true));
  }
  // Server -> client: text, then a binary frame big enough for the 64-bit length.
  const std::string big(70000, '\x7f');
  h.send(id, false, "{\"op\":\"pong\"}");
  h.send(id, true, big);
  Client::Frame f = cookie_client.readFrame();
  EXPECT_EQ(f.opcode, 0x1);
  EXPECT_EQ(f.payload, "{\"op\":\"pong\"}");
  f = cookie_client.readFrame();
  EXPECT_EQ(f.opcode, 0x2);
  EXPECT_EQ(f.payload, big);

  // The token in the query instead, no Origin header (not a browser): accepted too.
  Client query_client(h.server->port(), certs.ca());
  ASSERT_TRUE(query_client.ok()) << query_client.error();
  EXPECT_EQ(query_client.handshake(std::string("/ws?token=") + Harness::kToken, "vpsc.console.v1")
                .rfind("HTTP/1.1 101", 0),
            0u);
  ASSERT_TRUE(waitFor([&] { return h.count(h.opened) == 2; }));
  EXPECT_EQ(h.server->clientCount(), 2u);
}

TEST_F(WebServerTls, RefusedUpgradesGetTheirStatusHeadersAndBody) {
  Harness h(Harness::tlsOptions());
  struct Case {
    const char* what;
    std::string target, protocols, headers;
    std::string status_line, header, body;
  };
  const std::vector<Case> cases = {
      {"no token", "/ws", "vpsc.console.v1", "", "HTTP/1.1 401 Unauthorized\r\n", "X-Why: token\r\n",
       "open the URL vpsc-console printed\n"},
      {"a wrong token", "/ws?token=00000000000000000000000000000000", "vpsc.console.v1", "",
       "HTTP/1.1 401 Unauthorized\r\n", "Content-Type: text/plain\r\n",
       "open the URL vpsc-console printed\n"},
      {"another site's Origin", "/ws", "vpsc.console.v1", withCookie() + "Origin: https://evil.example\r\n",
       "HTTP/1.1 403 Forbidden\r\n", "Content-Type: text/plain\r\n", "cross-origin WebSocket refused\n"},
      {"another subprotocol", "/ws", "chat", withCookie(), "HTTP/1.1 400 Bad Request\r\n", "",
       "vpsc.console.v1 wanted\n"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    Client client(h.server->port(), certs.ca());
    ASSERT_TRUE(client.ok()) << client.error();
    const std::string response = client.handshake(c.target, c.protocols, c.headers);
    EXPECT_EQ(response.rfind(c.status_line, 0), 0u) << response;
    if (!c.header.empty()) {
      EXPECT_NE(response.find("\r\n" + c.header), std::string::npos) << response;
    }
    EXPECT_EQ(response.substr(response.find("\r\n\r\n") + 4), c.body) << response;
  }
  EXPECT_EQ(h.count(h.opened), 0u);
  std::lock_guard<std::mutex> lock(h.mutex);
  ASSERT_EQ(h.refusals.size(), 4u);
  EXPECT_EQ(h.refusals[0], "HTTP 401: open the URL vpsc-console printed");
  EXPECT_EQ(h.refusals[2], "HTTP 403: cross-origin WebSocket refused");
  EXPECT_EQ(h.refusals[3], "HTTP 400: vpsc.console.v1 wanted");
}

TEST_F(WebServerTls, PlainClientsOnTheTlsPortAreDroppedAndCountedWhileATlsClientKeepsWorking) {
  Harness h(Harness::tlsOptions());
  Client keeper(h.server->port(), certs.ca());
  ASSERT_TRUE(keeper.ok()) << keeper.error();
  ASSERT_EQ(keeper.handshake("/ws", "vpsc.console.v1", withCookie()).rfind("HTTP/1.1 101", 0), 0u);
  ASSERT_TRUE(waitFor([&] { return h.count(h.opened) == 1; }));
  const ClientId id = h.idOf(0);

  // A browser told http:// instead of https://, then garbage (seeded).
  {
    Client http_client(h.server->port());
    ASSERT_TRUE(http_client.ok()) << http_client.error();
    const std::string answer = http_client.request("GET", "/", withCookie());
    EXPECT_TRUE(http_client.ended());
    EXPECT_EQ(answer.find("HTTP/"), std::string::npos) << "no HTTP answer on the TLS port: " << answer;
  }
  ASSERT_TRUE(waitFor([&] { return h.server->tlsHandshakeFailures() == 1; }))
      << h.server->tlsHandshakeFailures();
  {
    std::mt19937 random(21);
    std::string garbage;
    for (int i = 0; i < 512; ++i) garbage += static_cast<char>(random() & 0xff);
    Client garbage_client(h.server->port());
    ASSERT_TRUE(garbage_client.ok()) << garbage_client.error();
    garbage_client.write(garbage);
    garbage_client.readToEnd();
    EXPECT_TRUE(garbage_client.ended());
  }
  ASSERT_TRUE(waitFor([&] { return h.server->tlsHandshakeFailures() == 2; }))
      << h.server->tlsHandshakeFailures();
  // A TLS client that does not trust the server's certificate (another CA: the server's own certificate as
  // the only trusted one is no CA) fails its handshake too -- counted, the open client untouched.
  {
    Client untrusting(h.server->port(), certs.serverCertificate());
    EXPECT_FALSE(untrusting.ok());
  }
  ASSERT_TRUE(waitFor([&] { return h.server->tlsHandshakeFailures() == 3; }))
      << h.server->tlsHandshakeFailures();

  // The open client still exchanges frames; a new one still gets its page.
  ASSERT_TRUE(keeper.sendFrame(0x1, "{\"op\":\"ping\"}"));
  ASSERT_TRUE(waitFor([&] { return h.count(h.received) == 1; }));
  h.send(id, false, "still here");
  const Client::Frame f = keeper.readFrame();
  EXPECT_EQ(f.opcode, 0x1);
  EXPECT_EQ(f.payload, "still here");
  Client later(h.server->port(), certs.ca());
  ASSERT_TRUE(later.ok()) << later.error();
  EXPECT_EQ(later.request("GET", "/hello?who=later").rfind("HTTP/1.1 200 OK", 0), 0u);
  EXPECT_EQ(h.server->clientCount(), 1u);
  EXPECT_EQ(h.count(h.closes), 0u);
}

TEST_F(WebServerTls, AConnectionThatNeverStartsItsTlsHandshakeIsDroppedAndCounted) {
  Harness h(Harness::tlsOptions());
  Client idle(h.server->port());  // connects, sends nothing: websocketpp's 5 s TLS handshake limit ends it
  ASSERT_TRUE(idle.ok()) << idle.error();
  idle.readToEnd();
  EXPECT_TRUE(idle.ended());
  ASSERT_TRUE(waitFor([&] { return h.server->tlsHandshakeFailures() == 1; }))
      << h.server->tlsHandshakeFailures();
  Client later(h.server->port(), certs.ca());
  ASSERT_TRUE(later.ok()) << later.error();
  EXPECT_EQ(later.request("GET", "/hello?who=later").rfind("HTTP/1.1 200 OK", 0), 0u);
}

TEST_F(WebServerTls, BadCertificateOrKeyFilesAreConfigErrorsNamingTheFile) {
  struct Case {
    const char* what;
    std::string chain, key, expected;
  };
  const std::string missing = certs.dir + "/no_such.pem";
  const std::vector<Case> cases = {
      {"a missing chain", missing, certs.key(),
       "TLS certificate chain " + missing + ": cannot read: No such file or directory"},
      {"a missing key", certs.chain(), missing,
       "TLS private key " + missing + ": cannot read: No such file or directory"},
      {"a chain that is no PEM", certs.garbage(), certs.key(),
       "TLS certificate chain " + certs.garbage() + ": no PEM certificate in it"},
      {"a key file that is no PEM", certs.chain(), certs.garbage(),
       "TLS private key " + certs.garbage() + ": no PEM private key in it"},
      {"a key given as the chain", certs.key(), certs.key(),
       "TLS certificate chain " + certs.key() + ": no PEM certificate in it"},
      {"a certificate given as the key", certs.chain(), certs.chain(),
       "TLS private key " + certs.chain() + ": no PEM private key in it"},
      {"another certificate's key", certs.chain(), certs.otherKey(),
       "TLS private key " + certs.otherKey() + ": does not match the certificate in " + certs.chain()},
      {"an encrypted key", certs.chain(), certs.encryptedKey(),
       "TLS private key " + certs.encryptedKey() + ": the key is encrypted"},
      {"a directory as the chain", certs.dir, certs.key(),
       "TLS certificate chain " + certs.dir + ": cannot read: it is a directory"},
      {"the CA's own certificate and key as the server's", certs.ca(), certs.caKey(),
       "TLS certificate chain " + certs.ca() + ": its first certificate is a CA certificate"},
      {"a certificate for clients only", certs.clientOnlyCertificate(), certs.key(),
       "TLS certificate chain " + certs.clientOnlyCertificate() + ": its first certificate lacks the serverAuth"},
      {"a certificate without extended key usage", certs.noEkuCertificate(), certs.key(),
       "TLS certificate chain " + certs.noEkuCertificate() + ": its first certificate lacks the serverAuth"},
      {"a device as the key", certs.chain(), "/dev/zero",
       "TLS private key /dev/zero: cannot read: not a regular file (a device, FIFO or socket)"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    WebServerOptions o = Harness::tlsOptions();
    o.tls = TlsFiles{c.chain, c.key};
    WebServer server(o, WebHandlers{});
    try {
      server.listen();
      ADD_FAILURE() << "listened";
    } catch (const ConfigError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(c.expected, 0), 0u) << e.what();
    }
    std::string error;
    WebServer again(o, WebHandlers{});
    EXPECT_FALSE(again.listen(&error));
    EXPECT_EQ(error.rfind(c.expected, 0), 0u) << error;
  }
}

TEST(WebServer, AClientThatStopsAnsweringPingsIsClosedAfterThePongTimeoutWhileOneThatAnswersStays) {
  constexpr long kPingMs = 100, kPongTimeoutMs = 600;
  WebServerOptions o = Harness::plainOptions();
  o.ping_interval_ms = kPingMs;
  o.pong_timeout_ms = kPongTimeoutMs;
  Harness h(o);
  Client answering(h.server->port());
  ASSERT_EQ(answering.handshake("/ws", "vpsc.console.v1", withCookie()).rfind("HTTP/1.1 101", 0), 0u);
  ASSERT_TRUE(waitFor([&] { return h.count(h.opened) == 1; }));
  // A raw client that never reads again: a laptop whose lid closed.
  Client silent(h.server->port());
  ASSERT_EQ(silent.handshake("/ws", "vpsc.console.v1", withCookie()).rfind("HTTP/1.1 101", 0), 0u);
  ASSERT_TRUE(waitFor([&] { return h.count(h.opened) == 2; }));
  const auto silent_opened = std::chrono::steady_clock::now();
  const ClientId silent_id = h.idOf(1);
  // The answering client reads (answering pings) until the silent one is gone.
  const auto until = std::chrono::steady_clock::now() + kPatience;
  while (h.count(h.closes) == 0 && std::chrono::steady_clock::now() < until) {
    const Client::Frame f = answering.readFrame(std::chrono::milliseconds(50), /*answer_pings=*/true);
    ASSERT_TRUE(f.opcode == -1) << "no frame but pings expected, got opcode " << f.opcode;
  }
  const auto waited = std::chrono::steady_clock::now() - silent_opened;
  ASSERT_EQ(h.count(h.closes), 1u) << "the silent client was never closed";
  EXPECT_GE(waited, std::chrono::milliseconds(kPongTimeoutMs)) << "closed before its pong timeout";
  {
    std::lock_guard<std::mutex> lock(h.mutex);
    EXPECT_EQ(h.closes[0].first, silent_id);
    EXPECT_EQ(h.closes[0].second, "no pong within 600 ms: closed by the server");
  }
  EXPECT_EQ(h.server->pongTimeouts(), 1u);
  EXPECT_EQ(h.server->clientCount(), 1u);
  EXPECT_GT(answering.pings_answered, 0);
  // The answering client stays through several more ping intervals (each answered), and is never closed.
  const int answered = answering.pings_answered;
  while (answering.pings_answered < answered + 5) {
    const Client::Frame f = answering.readFrame(std::chrono::milliseconds(50), /*answer_pings=*/true);
    ASSERT_TRUE(f.opcode == -1 && !answering.ended()) << "opcode " << f.opcode;
  }
  EXPECT_EQ(h.count(h.closes), 1u);
  EXPECT_EQ(h.server->pongTimeouts(), 1u);
  // The silent client's connection is ended too (a close frame, then the drop): its socket reads to the end.
  silent.readToEnd();
  EXPECT_TRUE(silent.ended());
}

// Found at the merge: a caller that declines while the socket still holds bytes (the console sends its
// newest camera frame only into a drained socket) was not asked again until its next wake(), so its frame
// waited for the next camera image or status; the server now looks again while the socket drains.
TEST(WebServer, ACallerThatWaitsForADrainedSocketIsAskedAgainWithoutAWake) {
  Harness h(Harness::plainOptions());
  {
    std::lock_guard<std::mutex> lock(h.mutex);
    h.only_into_a_drained_socket = true;
  }
  Client c(h.server->port());
  ASSERT_EQ(c.handshake("/ws", "vpsc.console.v1", withCookie()).rfind("HTTP/1.1 101", 0), 0u);
  ASSERT_TRUE(waitFor([&] { return h.count(h.opened) == 1; }));
  const ClientId id = h.idOf(0);
  // Below socket_buffer_bytes (256 KiB: a full socket was always looked at again), and still in websocketpp's
  // buffer right after it is handed over, on the server thread.
  const std::string big(100000, 'b');
  {
    std::lock_guard<std::mutex> lock(h.mutex);
    h.to_send[id].push_back(OutgoingFrame{true, big});
    h.to_send[id].push_back(OutgoingFrame{false, "{\"op\":\"after the big one\"}"});
  }
  h.server->wake(id);  // the only wake: the second frame must go out once the first has drained
  Client::Frame f = c.readFrame(kPatience);
  EXPECT_EQ(f.opcode, 0x2);
  EXPECT_EQ(f.payload.size(), big.size());
  f = c.readFrame(kPatience);
  EXPECT_EQ(f.opcode, 0x1);
  EXPECT_EQ(f.payload, "{\"op\":\"after the big one\"}");
}

/// True when the client's connection is still open: nothing arrives within a short look, and no end.
bool stillOpen(Client& c) {
  return !c.readSome(std::chrono::milliseconds(100)) && !c.ended();
}

TEST(WebServer, AnAddressPastItsHandshakeCapLosesItsOldestConnectionNeverTheNewOne) {
  WebServerOptions o = Harness::plainOptions();
  o.max_handshaking_per_address = 3;
  o.max_handshaking = 5;  // more than one address's share, fewer than two addresses' at their cap
  Harness h(o);
  // Three connections from 127.0.0.1 that send nothing (a slow loris holding its handshakes open).
  std::vector<std::unique_ptr<Client>> idle;
  for (int i = 0; i < 3; ++i) {
    idle.push_back(std::make_unique<Client>(h.server->port()));
    ASSERT_TRUE(idle.back()->ok()) << idle.back()->error();
  }
  // The server has taken all three (none closed), before the next one comes.
  for (auto& c : idle) EXPECT_TRUE(stillOpen(*c));
  EXPECT_EQ(h.server->handshakeEvictionCount(), 0u);

  // A fourth from the same address closes the oldest (the first), and only it, in order of acceptance.
  idle.push_back(std::make_unique<Client>(h.server->port()));
  ASSERT_TRUE(waitFor([&] { return h.server->handshakeEvictionCount() == 1; }));
  idle[0]->readToEnd();
  EXPECT_TRUE(idle[0]->ended());
  for (size_t i = 1; i < idle.size(); ++i) EXPECT_TRUE(stillOpen(*idle[i])) << "connection " << i;
  idle.push_back(std::make_unique<Client>(h.server->port()));
  ASSERT_TRUE(waitFor([&] { return h.server->handshakeEvictionCount() == 2; }));
  idle[1]->readToEnd();
  EXPECT_TRUE(idle[1]->ended());
  for (size_t i = 2; i < idle.size(); ++i) EXPECT_TRUE(stillOpen(*idle[i])) << "connection " << i;

  // The same address's newest attempt is the one that lives: a request on a new connection is answered
  // while three others of that address are held open.
  Client again(h.server->port());
  EXPECT_NE(again.request("GET", "/?who=again").find("hello again"), std::string::npos);
  // Another address is never pushed out by 127.0.0.1's flood, and is served: the global cap (5) is not full.
  Client other(h.server->port(), Client::From{"127.0.0.2"});
  ASSERT_TRUE(other.ok()) << other.error();
  EXPECT_NE(other.request("GET", "/?who=neighbour").find("hello neighbour"), std::string::npos);
  EXPECT_EQ(h.server->handshakeOverflowCount(), 0u);
  EXPECT_EQ(h.server->handshakeEvictionCount(), 3u);  // `again` pushed out idle[2]
}

TEST_F(WebServerTls, AConnectionThatDoesNotDeliverItsRequestAfterTlsIsDropped) {
  WebServerOptions o = Harness::tlsOptions();
  o.open_handshake_timeout_ms = 300;
  Harness h(o);
  Client slow(h.server->port(), certs.ca());
  ASSERT_TRUE(slow.ok()) << slow.error();
  // The TLS handshake done, a request that never ends (one header line, then silence).
  ASSERT_TRUE(slow.write("GET / HTTP/1.1\r\nHost: 127.0.0.1\r\n"));
  slow.readToEnd();
  EXPECT_TRUE(slow.ended());
  EXPECT_EQ(h.count(h.http_requests), 0u);
  // A client that sends its request at once is served as usual.
  Client quick(h.server->port(), certs.ca());
  ASSERT_TRUE(quick.ok()) << quick.error();
  EXPECT_NE(quick.request("GET", "/?who=quick").find("hello quick"), std::string::npos);
}

TEST(WebServer, WithoutOnHttpAPlainRequestGets426AsWebsocketppAnswers) {
  Harness h(Harness::plainOptions(), /*with_http=*/false);
  EXPECT_FALSE(h.server->tls());
  Client c(h.server->port());
  const std::string response = c.request("GET", "/");
  EXPECT_EQ(response.rfind("HTTP/1.1 426", 0), 0u) << response;
  EXPECT_EQ(h.server->httpRequestsAnswered(), 0u);
}

TEST(WebServer, APlainHttpRequestThroughOnHttpAndAHeaderThatWouldSplitTheResponseGives500) {
  Harness h(Harness::plainOptions());
  Client c(h.server->port());
  const std::string response = c.request("GET", "/hello?who=plain");
  EXPECT_EQ(response.rfind("HTTP/1.1 200 OK\r\n", 0), 0u) << response;
  EXPECT_EQ(response.substr(response.find("\r\n\r\n") + 4), "hello plain\n");
  {
    std::lock_guard<std::mutex> lock(h.mutex);
    ASSERT_EQ(h.http_requests.size(), 1u);
    EXPECT_FALSE(h.http_requests[0].tls);
  }
  Client split(h.server->port());
  const std::string bad = split.request("GET", "/split");
  EXPECT_EQ(bad.rfind("HTTP/1.1 500", 0), 0u) << bad;
  EXPECT_EQ(bad.find("evil"), std::string::npos) << bad;
  EXPECT_NE(bad.find("is not sendable"), std::string::npos) << bad;
}

TEST(WebServer, OptionsOutOfRangeAreConfigErrorsNamingTheField) {
  struct Case {
    const char* expected;
    void (*change)(WebServerOptions&);
  };
  const std::vector<Case> cases = {
      {"web server option max_clients = 0", [](WebServerOptions& o) { o.max_clients = 0; }},
      {"web server option max_handshaking_per_address = 0",
       [](WebServerOptions& o) { o.max_handshaking_per_address = 0; }},
      {"web server option pong_timeout_ms = 0",
       [](WebServerOptions& o) {
         o.ping_interval_ms = 1000;
         o.pong_timeout_ms = 0;
       }},
      {"web server option ping_interval_ms = -1", [](WebServerOptions& o) { o.ping_interval_ms = -1; }},
      {"web server option tls.private_key_file",
       [](WebServerOptions& o) {
         o.tls = TlsFiles{"chain.pem", ""};
       }},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.expected);
    WebServerOptions o = Harness::plainOptions();
    c.change(o);
    try {
      WebServer server(o, WebHandlers{});
      ADD_FAILURE() << "constructed";
    } catch (const ConfigError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(c.expected, 0), 0u) << e.what();
    }
  }
}

}  // namespace
}  // namespace vpsc::web
