#include "console_node.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <fstream>
#include <map>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>
#include <thread>
#include <vector>

#include "camera_frame.hpp"
#include "console_core.hpp"
#include "console_status.hpp"
#include "dds.hpp"
#include "latency.hpp"
#include "node.hpp"
#include "operator_input.hpp"
#include "platform.hpp"
#include "topics.hpp"
#include "vpsc/errors.hpp"
#include "web_assets.hpp"
#include "web_server.hpp"

namespace vpsc::console_node {

namespace {

using console::GraphView;
using node::SteadyClock;

constexpr auto kStatusPeriod = std::chrono::seconds(1);
// websocketpp holds at most this much unsent per client. A camera frame goes out only into an empty socket,
// so this bounds the texts behind one frame: a 1280x720 JPEG is ~150 KiB.
constexpr size_t kSocketBufferBytes = 512u << 10;
// Text frames waiting for one client (the status replaces its unsent predecessor, so only the answers to
// what the client sent itself and the control messages pile up): a client that lets this many wait reads
// nothing and is closed.
constexpr size_t kMaxQueuedTexts = 256;
// A client frame this much bigger than the largest valid one (a text of max_text_frame_bytes, a 156-byte
// packet) is not even read: websocketpp closes the connection (1009). Below it, ConsoleCore refuses and
// counts it (oversized_text, oversized).
constexpr size_t kHardFrameLimitFactor = 4;
constexpr size_t kHardFrameLimitFloorBytes = 64u << 10;
// Connections mid-handshake (TLS and HTTP) per client allowed: each holds a descriptor for up to the 5 s
// handshake timeout.
constexpr size_t kHandshakingPerClient = 4;
// Connections mid-handshake from one IP address (a browser opens a few at once: the page, its modules, the
// socket); past it the address's oldest is closed (WebServerOptions::max_handshaking_per_address).
constexpr size_t kHandshakingPerAddress = 8;
// After TLS, the whole HTTP request within this long (ms), else the connection is dropped (slow loris); a
// browser sends its request at once.
constexpr long kRequestTimeoutMs = 3000;
// The input mapper's input timeout (params/nodes/input-mapper.yaml input_timeout_s), told to the page.
constexpr int kMapperInputTimeoutMs = 250;
constexpr uint64_t kLoggedRefusals = 10;

int64_t wallNowNs() {
  return static_cast<int64_t>(dds_time());
}

bool isLowerHexToken(const std::string& t) {
  if (t.size() != 32) return false;
  return std::all_of(t.begin(), t.end(), [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); });
}

std::string fixedString(const char* s, size_t capacity) {
  return std::string(s, strnlen(s, capacity));
}

template <size_t N>
std::string fixedString(const char (&s)[N]) {
  return fixedString(s, N);
}

/// One camera image waiting for the JPEG thread: the sample's fields, its pixels copied out of DDS's loan.
struct PendingImage {
  int64_t capture_stamp_ns = 0;
  int64_t receive_ns = 0;
  uint32_t width = 0, height = 0, step = 0;
  std::string encoding;
  std::vector<uint8_t> data;
};

struct QueuedText {
  std::string json;
  bool status = false;  // a status message: replaced by the next one while unsent
  bool control = false;  // a control message (Outbox::Text::latest_wins): replaced by the next one while unsent
};

struct ClientState {
  std::deque<QueuedText> texts;
  uint64_t frame_sent = 0;  // the shared frame's sequence number it was last sent (0: none yet)
  bool closing = false;
};

}  // namespace

std::string randomToken() {
  uint8_t bytes[16];
  std::ifstream in("/dev/urandom", std::ios::binary);
  if (!in.read(reinterpret_cast<char*>(bytes), sizeof bytes)) {
    throw std::runtime_error("cannot read 16 random bytes from /dev/urandom for the access token");
  }
  static const char* kHex = "0123456789abcdef";
  std::string token;
  for (const uint8_t b : bytes) {
    token += kHex[b >> 4];
    token += kHex[b & 0xf];
  }
  return token;
}

std::string loadOrMakeToken(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    if (!S_ISREG(st.st_mode)) throw ConfigError("token file " + path + ": not a regular file");
    if ((st.st_mode & (S_IRWXG | S_IRWXO)) != 0) {
      throw ConfigError("token file " + path + ": group or others may read it (mode " +
                        std::to_string((st.st_mode >> 6) & 7) + std::to_string((st.st_mode >> 3) & 7) +
                        std::to_string(st.st_mode & 7) +
                        "); whoever reads it may control the arms: chmod 600 '" + path + "'");
    }
    std::ifstream in(path, std::ios::binary);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (!in.good() && !in.eof()) throw ConfigError("token file " + path + ": cannot read it");
    if (!text.empty() && text.back() == '\n') text.pop_back();
    if (!isLowerHexToken(text)) {
      throw ConfigError("token file " + path + ": expected 32 lowercase hex characters (a token " +
                        "vpsc-console made), got " + std::to_string(text.size()) +
                        " characters; delete the file for a new token");
    }
    return text;
  }
  if (errno != ENOENT) throw ConfigError("token file " + path + ": " + std::strerror(errno));
  const std::string token = randomToken();
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) throw ConfigError("token file " + path + ": cannot create it: " + std::strerror(errno));
  const std::string line = token + "\n";
  const bool written = ::write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size());
  const bool closed = ::close(fd) == 0;
  if (!written || !closed) throw ConfigError("token file " + path + ": cannot write it: " + std::strerror(errno));
  return token;
}

std::string urlHost(const std::string& address) {
  return address == "0.0.0.0" ? platform::hostName() : address;
}

struct ConsoleNode::Impl {
  const ConsoleNodeParams params;
  const std::string token;
  const SteadyClock::time_point t0 = SteadyClock::now();

  // Guarded by `mutex`: the core, the view, the clients' queues, the shared frame and the counters beside it.
  std::mutex mutex;
  console::ConsoleCore core;
  GraphView view;
  console::EventRate camera_rate;
  std::map<web::ClientId, ClientState> clients;
  std::shared_ptr<const std::string> frame;  // the newest encoded camera frame (console::encodeCameraFrame)
  uint64_t frame_seq = 0;                    // its number, from 1
  uint64_t frames_sent = 0, frames_dropped = 0;
  uint64_t texts_replaced = 0;

  // Set once run() has its participant: the server thread writes what ConsoleCore accepts.
  std::unique_ptr<dds::Writer<vpsc_msgs_OperatorInput>> input_writer;
  std::unique_ptr<dds::Writer<vpsc_msgs_SafetyReset>> reset_writer;
  std::atomic<uint64_t> write_failures{0};

  // The JPEG thread's input: the newest image only.
  std::mutex jpeg_mutex;
  std::condition_variable jpeg_cv;
  std::optional<PendingImage> pending_image;
  bool jpeg_stop = false;
  std::atomic<size_t> client_count{0};  // lets the DDS thread skip copying images nobody would see
  uint64_t images_encoded = 0, bad_images = 0;  // under jpeg_mutex
  std::string last_bad_image;
  std::thread jpeg_thread;

  std::atomic<uint64_t> refused_connections{0};  // handshakes refused (the server thread's count)
  std::unique_ptr<web::WebServer> server;

  static std::vector<console::WebAsset> assets() {
    std::vector<console::WebAsset> out;
    for (const console::EmbeddedFile& f : console::embeddedWebFiles()) {
      out.push_back(console::webAsset(f.path, std::string(reinterpret_cast<const char*>(f.data), f.size)));
    }
    return out;
  }

  static console::ConsoleOptions coreOptions(const ConsoleNodeParams& p, const std::string& pair_name,
                                             const std::string& token) {
    console::ConsoleOptions o;
    o.token = token;
    o.tls = true;
    o.max_clients = static_cast<size_t>(p.max_clients);
    o.max_text_frame_bytes = p.max_text_frame_bytes;
    o.max_packet_rate_hz = p.max_packet_rate_hz;
    o.restart_after_s = p.restart_after_s;
    o.max_packet_delay_ms = p.max_packet_delay_ms;
    o.console_name = "vpsc-console@" + platform::hostName();
    o.pair_name = pair_name;
    o.input_timeout_ms = kMapperInputTimeoutMs;
    return o;
  }

  Impl(const ConsoleNodeParams& p, const std::string& pair_name, const std::string& tok)
      : params(p), token(tok), core(coreOptions(p, pair_name, tok), assets()) {
    if (params.tls_certificate.empty() || params.tls_private_key.empty()) {
      throw ConfigError(
          std::string("no TLS ") + (params.tls_certificate.empty() ? "certificate" : "private key") +
          ": give --tls-cert FILE and --tls-key FILE (or tls_certificate / tls_private_key in the params "
          "file); the console serves HTTPS only. Make them with: launch-scripts/security.sh tls --dir DIR "
          "--hosts 127.0.0.1,localhost (DIR/tls/console.pem, DIR/tls/console.key.pem)");
    }
    web::WebServerOptions o;
    o.address = params.address;
    o.port = params.port;
    o.tls = web::TlsFiles{params.tls_certificate, params.tls_private_key};
    o.name = "vpsc-console";
    o.self_in_logs = "vpsc-console";
    o.max_clients = static_cast<size_t>(params.max_clients);
    o.max_handshaking = kHandshakingPerClient * o.max_clients + 16;  // the page's own GETs beside the sockets
    // Slow loris: one address holds at most this many mid-handshake (its oldest goes for a new one), and a
    // connection whose TLS is done must deliver its request within this long.
    o.max_handshaking_per_address = kHandshakingPerAddress;
    o.open_handshake_timeout_ms = kRequestTimeoutMs;
    o.max_incoming_frame_bytes = std::max(params.max_text_frame_bytes * kHardFrameLimitFactor,
                                          kHardFrameLimitFloorBytes);
    o.socket_buffer_bytes = kSocketBufferBytes;
    o.ping_interval_ms = static_cast<long>(params.ping_interval_s * 1000.0);
    o.pong_timeout_ms = static_cast<long>(params.pong_timeout_s * 1000.0);
    web::WebHandlers h;
    h.judge_handshake = [this](const http::Request& r, const std::vector<std::string>& offered,
                               std::string* selected, http::Response* refusal) {
      std::lock_guard<std::mutex> lock(mutex);
      return core.judgeHandshake(r, offered, selected, refusal);
    };
    h.on_http = [this](const http::Request& r) {
      std::lock_guard<std::mutex> lock(mutex);
      return core.http(r);
    };
    h.on_refused = [this](const std::string& remote, const std::string& why) {
      // The first few in the log, the rest only counted (ConsoleCore, by kind, in the status): refusals must
      // not flood the log.
      const uint64_t n = ++refused_connections;
      if (n <= kLoggedRefusals) {
        node::warn("refused client " + remote + ": " + why +
                   (n == kLoggedRefusals ? " (further refusals are counted in the status)" : ""));
      }
    };
    h.on_handshake_overflow = [cap = o.max_handshaking](uint64_t closed, uint64_t total) {
      node::warn("closed " + std::to_string(closed) + (closed == 1 ? " connection" : " connections") +
                 " at once: " + std::to_string(cap) + " were already mid-handshake (" +
                 std::to_string(total) + " closed so far)");
    };
    h.on_handshake_eviction = [cap = o.max_handshaking_per_address](uint64_t closed, uint64_t total,
                                                                      const std::string& address) {
      node::warn("closed the oldest of " + std::to_string(cap) + " connections mid-handshake from " + address +
                 " for a newer one (" + std::to_string(closed) + " now, " + std::to_string(total) +
                 " so far): a client holding handshakes open (max_handshaking_per_address)");
    };
    h.on_open = [this](web::ClientId id, const http::Request& r, const std::string&) { onOpen(id, r); };
    h.on_message = [this](web::ClientId id, const std::string& payload, bool binary) {
      onMessage(id, payload, binary);
    };
    h.on_close = [this](web::ClientId id, const std::string& why) { onClose(id, why); };
    h.next_frame = [this](web::ClientId id, size_t buffered, web::OutgoingFrame* out) {
      return nextFrame(id, buffered, out);
    };
    server = std::make_unique<web::WebServer>(o, std::move(h));
    server->listen();
  }

  ~Impl() {
    if (server) server->stop();
    stopJpeg();
  }

  double nowS() const { return std::chrono::duration<double>(SteadyClock::now() - t0).count(); }

  // ---- the server thread's callbacks ----
  void onOpen(web::ClientId id, const http::Request& r) {
    console::Outbox out;
    {
      std::lock_guard<std::mutex> lock(mutex);
      clients[id];
      core.open(id, r.remote, nowS(), wallNowNs(), &out);
      client_count = core.clients();
    }
    carryOut(out);  // ConsoleCore's log says who connected
  }

  void onMessage(web::ClientId id, const std::string& payload, bool binary) {
    console::Outbox out;
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (binary) {
        core.binary(id, payload, nowS(), wallNowNs(), &out);
      } else {
        core.text(id, payload, nowS(), wallNowNs(), &out);
      }
    }
    carryOut(out);
  }

  void onClose(web::ClientId id, const std::string& why) {
    console::Outbox out;
    {
      std::lock_guard<std::mutex> lock(mutex);
      core.close(id, nowS(), wallNowNs(), &out);
      clients.erase(id);
      client_count = core.clients();
    }
    node::info("client " + std::to_string(id) + "'s connection ended: " + why);  // ConsoleCore's log: who
    carryOut(out);
  }

  bool nextFrame(web::ClientId id, size_t buffered, web::OutgoingFrame* out) {
    std::lock_guard<std::mutex> lock(mutex);
    const auto it = clients.find(id);
    if (it == clients.end()) return false;
    ClientState& c = it->second;
    // The newest frame, only into an empty socket: the previous one must be gone entirely first (the server
    // asks again while the socket drains). Before the texts, so that a status just handed over does not
    // hold a frame back; texts go out behind a frame regardless of what the socket holds.
    if (buffered == 0 && frame && c.frame_sent < frame_seq) {
      out->binary = true;
      out->bytes = *frame;
      console::setCameraFrameSendTime(&out->bytes, wallNowNs());
      if (c.frame_sent > 0) frames_dropped += frame_seq - c.frame_sent - 1;
      c.frame_sent = frame_seq;
      ++frames_sent;
      return true;
    }
    if (!c.texts.empty()) {
      out->binary = false;
      out->bytes = std::move(c.texts.front().json);
      c.texts.pop_front();
      return true;
    }
    return false;
  }

  /// Does what an Outbox says, in its order: texts into the clients' queues, the accepted samples to DDS, the
  /// closes; then wakes the clients that got texts. Not under `mutex`.
  void carryOut(console::Outbox& out) {
    std::vector<web::ClientId> woken, overflowed;
    if (!out.texts.empty()) {
      std::lock_guard<std::mutex> lock(mutex);
      for (console::Outbox::Text& t : out.texts) {
        const auto it = clients.find(t.client);
        if (it == clients.end() || it->second.closing) continue;
        if (it->second.texts.size() >= kMaxQueuedTexts &&
            !(t.latest_wins && std::any_of(it->second.texts.begin(), it->second.texts.end(),
                                           [](const QueuedText& x) { return x.control; }))) {
          it->second.closing = true;
          overflowed.push_back(t.client);
          continue;
        }
        if (t.latest_wins) {
          // A state message (control): a newer one replaces its unsent predecessor, as the status does, so
          // that control churn cannot fill a bystander's queue.
          auto& q = it->second.texts;
          const auto old = std::find_if(q.begin(), q.end(), [](const QueuedText& x) { return x.control; });
          if (old != q.end()) {
            q.erase(old);
            ++texts_replaced;
          }
        }
        it->second.texts.push_back(QueuedText{std::move(t.json), false, t.latest_wins});
        woken.push_back(t.client);
      }
    }
    for (const console::Outbox::OperatorInput& i : out.operator_inputs) {
      const vpsc_msgs_OperatorInput msg = input::toOperatorInputMsg(i.sample, node::fromNanoseconds(i.stamp_ns));
      if (!input_writer || !input_writer->write(msg)) write_failures++;
    }
    for (const console::Outbox::SafetyReset& r : out.safety_resets) {
      vpsc_msgs_SafetyReset msg{};
      node::fillHeader(msg.header, "", node::fromNanoseconds(r.stamp_ns));
      node::copyString(msg.requested_by, r.requested_by);
      if (!reset_writer || !reset_writer->write(msg)) {
        write_failures++;
        node::warn("the safety-gate reset requested by " + r.requested_by + " could not be published");
      } else {
        node::info("published a safety-gate reset requested by " + r.requested_by);
      }
    }
    for (const console::Outbox::Log& l : out.log) {
      if (l.level == console::Outbox::Log::Level::kWarn) {
        node::warn(l.text);
      } else {
        node::info(l.text);
      }
    }
    std::sort(woken.begin(), woken.end());
    woken.erase(std::unique(woken.begin(), woken.end()), woken.end());
    for (const web::ClientId id : woken) server->wake(id);
    for (const console::Outbox::Close& c : out.closes) server->close(c.client, c.code, c.reason);
    for (const web::ClientId id : overflowed) {
      node::warn("closing client " + std::to_string(id) + ": " + std::to_string(kMaxQueuedTexts) +
                 " messages wait for it unread");
      server->close(id, console::kClosePolicyViolation, "the client reads none of its messages");
    }
  }

  // ---- the DDS thread ----
  /// The status to every client: an unsent older one is replaced (newest wins).
  void sendStatus() {
    std::vector<web::ClientId> woken;
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (clients.empty()) return;
      const std::string json = console::statusJson(view, core, nowS(), wallNowNs());
      for (auto& [id, c] : clients) {
        if (c.closing) continue;
        auto old = std::find_if(c.texts.begin(), c.texts.end(), [](const QueuedText& t) { return t.status; });
        if (old != c.texts.end()) {
          c.texts.erase(old);
          ++texts_replaced;
        }
        c.texts.push_back(QueuedText{json, true});
        woken.push_back(id);
      }
    }
    for (const web::ClientId id : woken) server->wake(id);
  }

  void queueImage(const vpsc_msgs_Image& image, int64_t receive_ns) {
    PendingImage p;
    p.capture_stamp_ns = node::toNanoseconds(image.header.stamp);
    p.receive_ns = receive_ns;
    p.width = image.width;
    p.height = image.height;
    p.step = image.step;
    p.encoding = fixedString(image.encoding);
    p.data.assign(image.data._buffer, image.data._buffer + image.data._length);
    {
      std::lock_guard<std::mutex> lock(jpeg_mutex);
      pending_image = std::move(p);  // newest wins: one still waiting is replaced
    }
    jpeg_cv.notify_one();
  }

  // ---- the JPEG thread ----
  /// The image as an 8-bit BGR or grey cv::Mat over its own bytes; "" or why it cannot be one.
  static std::string asMat(PendingImage& p, cv::Mat* out) {
    int channels = 0;
    if (p.encoding == "bgr8" || p.encoding == "rgb8") {
      channels = 3;
    } else if (p.encoding == "mono8") {
      channels = 1;
    } else {
      return "encoding '" + p.encoding + "' (expected bgr8, rgb8 or mono8)";
    }
    if (p.width == 0 || p.height == 0 || p.width > 16384 || p.height > 16384) {
      return "size " + std::to_string(p.width) + "x" + std::to_string(p.height) + " (each side 1-16384 px)";
    }
    if (static_cast<uint64_t>(p.step) < static_cast<uint64_t>(p.width) * channels) {
      return "step " + std::to_string(p.step) + " below width x channels (" +
             std::to_string(static_cast<uint64_t>(p.width) * channels) + ")";
    }
    if (p.data.size() < static_cast<uint64_t>(p.step) * p.height) {
      return std::to_string(p.data.size()) + " bytes of data, expected step x height = " +
             std::to_string(static_cast<uint64_t>(p.step) * p.height);
    }
    const cv::Mat m(static_cast<int>(p.height), static_cast<int>(p.width), channels == 3 ? CV_8UC3 : CV_8UC1,
                    p.data.data(), p.step);
    if (p.encoding == "rgb8") {
      cv::cvtColor(m, *out, cv::COLOR_RGB2BGR);
    } else {
      *out = m;
    }
    return "";
  }

  void jpegLoop() {
    const std::vector<int> encode_params = {cv::IMWRITE_JPEG_QUALITY, params.jpeg_quality};
    const auto min_period = params.max_frame_rate_hz > 0.0
                                ? std::chrono::duration_cast<SteadyClock::duration>(
                                      std::chrono::duration<double>(1.0 / params.max_frame_rate_hz))
                                : SteadyClock::duration::zero();
    auto next_allowed = SteadyClock::now();
    std::vector<uint8_t> jpeg;
    for (;;) {
      PendingImage p;
      {
        std::unique_lock<std::mutex> lock(jpeg_mutex);
        jpeg_cv.wait(lock, [this] { return jpeg_stop || pending_image.has_value(); });
        if (jpeg_stop) return;
        // At most max_frame_rate_hz: wait out the period (a newer image meanwhile replaces this one).
        if (SteadyClock::now() < next_allowed) {
          jpeg_cv.wait_until(lock, next_allowed, [this] { return jpeg_stop; });
          if (jpeg_stop) return;
          if (!pending_image) continue;
        }
        p = std::move(*pending_image);
        pending_image.reset();
      }
      if (client_count == 0) continue;  // everyone left while it waited
      next_allowed = SteadyClock::now() + min_period;
      std::string why;
      try {
        cv::Mat m;
        why = asMat(p, &m);
        if (why.empty()) {
          jpeg.clear();
          if (!cv::imencode(".jpg", m, jpeg, encode_params)) why = "the JPEG encoder refused it";
        }
      } catch (const std::exception& e) {
        why = std::string("encoding failed: ") + e.what();
      }
      if (!why.empty()) {
        std::lock_guard<std::mutex> lock(jpeg_mutex);
        if (bad_images++ == 0)
          node::warn("skipped a camera image: " + why + " (further ones are counted in the status)");
        last_bad_image = why;
        continue;
      }
      console::CameraFrameHeader header;
      header.capture_stamp_ns = p.capture_stamp_ns;
      header.receive_ns = p.receive_ns;
      header.width = p.width;
      header.height = p.height;
      auto encoded = std::make_shared<const std::string>(console::encodeCameraFrame(header, jpeg.data(), jpeg.size()));
      {
        std::lock_guard<std::mutex> lock(mutex);
        frame = std::move(encoded);
        ++frame_seq;
      }
      {
        std::lock_guard<std::mutex> lock(jpeg_mutex);
        ++images_encoded;
      }
      server->wakeAll();
    }
  }

  void stopJpeg() {
    {
      std::lock_guard<std::mutex> lock(jpeg_mutex);
      jpeg_stop = true;
    }
    jpeg_cv.notify_all();
    if (jpeg_thread.joinable()) jpeg_thread.join();
  }

  // ---- status ----
  /// The component status line; *bad_now: the camera images skipped so far.
  std::string statusText(uint64_t* bad_now) {
    std::ostringstream os;
    {
      std::lock_guard<std::mutex> lock(mutex);
      const size_t n = core.clients();
      os << n << (n == 1 ? " client" : " clients") << " on https://" << urlHost(params.address) << ":"
         << server->port() << ", controller ";
      if (const auto& h = core.holder()) {
        os << h->client << " (" << h->name << " from " << h->remote << ")";
      } else {
        os << "none";
      }
      os << ", accepted " << core.accepted() << " packets, " << core.resetsSent() << " resets";
      if (!core.refusalCounts().empty()) {
        os << ", refused:";
        for (const auto& [kind, count] : core.refusalCounts()) os << " " << kind << " " << count;
      }
      os << "; frames sent " << frames_sent << " / dropped " << frames_dropped;
    }
    {
      std::lock_guard<std::mutex> lock(jpeg_mutex);
      *bad_now = bad_images;
      if (bad_images > 0) os << ", " << bad_images << " camera images skipped (last: " << last_bad_image << ")";
    }
    if (const uint64_t f = server->tlsHandshakeFailures(); f > 0) os << "; " << f << " TLS handshakes failed";
    if (const uint64_t f = server->pongTimeouts(); f > 0) os << "; " << f << " clients gone silent";
    if (const uint64_t f = write_failures; f > 0) os << "; " << f << " DDS writes failed";
    return os.str();
  }
};

ConsoleNode::ConsoleNode(const ConsoleNodeParams& params, const std::string& pair_name, const std::string& token)
    : impl_(std::make_unique<Impl>(params, pair_name, token)) {}

ConsoleNode::~ConsoleNode() = default;

uint16_t ConsoleNode::port() const {
  return impl_->server->port();
}

std::string ConsoleNode::url() const {
  return "https://" + urlHost(impl_->params.address) + ":" + std::to_string(port()) + "/?token=" + impl_->token;
}

int ConsoleNode::run() {
  Impl& s = *impl_;
  dds::Participant participant;
  node::StatusReporter status(participant);
  s.input_writer = std::make_unique<dds::Writer<vpsc_msgs_OperatorInput>>(participant, dds::topics::kOperatorInput);
  s.reset_writer = std::make_unique<dds::Writer<vpsc_msgs_SafetyReset>>(participant, dds::topics::kSafetyReset);
  dds::Reader<vpsc_msgs_ModeState> mode_reader(participant, dds::topics::kMode);
  dds::Reader<vpsc_msgs_Visibility> visibility_reader(participant, dds::topics::kVisibility);
  dds::Reader<vpsc_msgs_SafetyStatus> safety_reader(participant, dds::topics::kSafetyStatus);
  dds::Reader<vpsc_msgs_SolverStatus> solver_reader(participant, dds::topics::kSolverStatus);
  dds::Reader<vpsc_msgs_EndEffectorGoal> goal_reader(participant, dds::topics::kEeGoal);
  dds::Reader<vpsc_msgs_ComponentStatus> component_reader(participant, dds::topics::kComponentStatus);
  dds::Reader<vpsc_msgs_JointCommand> safe_reader(participant, dds::topics::kSafeJointCommands);
  // The camera: only the newest image matters (the JPEG thread takes the newest and drops the rest).
  dds::Reader<vpsc_msgs_Image> image_reader(participant, dds::topics::kCameraImage, nullptr, 1);
  dds::WaitSet waitset(participant);
  for (const dds_entity_t c : {mode_reader.condition(), visibility_reader.condition(), safety_reader.condition(),
                               solver_reader.condition(), goal_reader.condition(), component_reader.condition(),
                               safe_reader.condition(), image_reader.condition()}) {
    waitset.attach(c);
  }

  s.jpeg_thread = std::thread([&s] { s.jpegLoop(); });
  s.server->start();
  const std::string page = url();
  // stdout: the one line a script or a person reads to open the page; the log says the same.
  std::printf("vpsc-console: open %s\n", page.c_str());
  std::fflush(stdout);
  node::info("open " + page + " (HTTPS, " + std::to_string(s.params.max_clients) + " clients at most) for " +
             s.core.options().pair_name + ", DDS domain " + std::to_string(participant.domain()));
  status.set(vpsc_msgs_STATUS_OK, "serving on https://" + urlHost(s.params.address) + ":" + std::to_string(port()));

  const auto status_period = std::chrono::duration_cast<SteadyClock::duration>(
      std::chrono::duration<double>(1.0 / s.params.status_rate_hz));
  auto next_status_message = SteadyClock::now();
  auto next_component_status = SteadyClock::now() + kStatusPeriod;
  uint64_t bad_reported = 0;
  int input_readers = -1;  // unknown yet: the first look logs it
  while (waitset.waitUntil(std::min(next_status_message, next_component_status))) {
    const double now_s = s.nowS();
    {
      std::lock_guard<std::mutex> lock(s.mutex);
      mode_reader.take([&](const vpsc_msgs_ModeState& m, const dds_sample_info_t&) {
        GraphView::ModeState v;
        v.mode = static_cast<GraphView::Mode>(m.mode);
        v.recovering = m.recovering;
        v.returning = m.returning;
        v.received_s = now_s;
        s.view.mode = v;
      });
      visibility_reader.take([&](const vpsc_msgs_Visibility& m, const dds_sample_info_t&) {
        GraphView::Visibility v;
        v.visible = m.visible;
        v.target_in_view = m.target_in_view;
        v.clear_fraction = m.clear_fraction;
        v.blocker = fixedString(m.blocker);
        v.source = fixedString(m.source);
        v.received_s = now_s;
        s.view.visibility = v;
      });
      safety_reader.take([&](const vpsc_msgs_SafetyStatus& m, const dds_sample_info_t&) {
        GraphView::Gate v;
        v.state = static_cast<GraphView::GateState>(m.state);
        v.latched = m.latched;
        v.sending = m.sending;
        v.initialized = m.initialized;
        v.holding_manipulator = m.holding_manipulator;
        v.holding_camera = m.holding_camera_arm;
        v.last_violation = fixedString(m.last_violation);
        v.last_reason = fixedString(m.last_reason);
        v.forwarded = m.forwarded;
        v.refused = m.refused;
        v.received_s = now_s;
        s.view.gate = v;
      });
      solver_reader.take([&](const vpsc_msgs_SolverStatus& m, const dds_sample_info_t&) {
        GraphView::Solver v;
        v.state = static_cast<GraphView::SolverState>(m.state);
        v.message = fixedString(m.message);
        v.solve_ms = m.solve_time_ms;
        v.ee_error_m = m.ee_position_error_m;
        v.ee_error_rad = m.ee_orientation_error_rad;
        v.min_clearance_m = m.min_clearance_m;
        v.received_s = now_s;
        s.view.solver = v;
      });
      goal_reader.take([&](const vpsc_msgs_EndEffectorGoal& m, const dds_sample_info_t&) {
        GraphView::EeGoal v;
        v.engaged = m.engaged;
        v.stamp_ns = node::toNanoseconds(m.header.stamp);
        v.source_stamp_ns = node::toNanoseconds(m.source_stamp);
        v.received_s = now_s;
        s.view.setEeGoal(v);
      });
      component_reader.take([&](const vpsc_msgs_ComponentStatus& m, const dds_sample_info_t&) {
        GraphView::Component v;
        v.name = fixedString(m.component_name);
        v.level = static_cast<GraphView::Level>(m.level);
        v.message = fixedString(m.message);
        v.received_s = now_s;
        s.view.setComponent(std::move(v));
      });
      safe_reader.take([&](const vpsc_msgs_JointCommand& m, const dds_sample_info_t&) {
        s.core.safeJointCommand(node::toNanoseconds(m.source_stamp), now_s);
      });
    }
    image_reader.take([&](const vpsc_msgs_Image& m, const dds_sample_info_t&) {
      {
        std::lock_guard<std::mutex> lock(s.mutex);
        s.camera_rate.add(now_s);
        GraphView::Camera v;
        v.width = m.width;
        v.height = m.height;
        v.rate_hz = s.camera_rate.rateHz(now_s);
        v.received_s = now_s;
        s.view.camera = v;
      }
      if (s.client_count > 0) s.queueImage(m, wallNowNs());
      status.countCycle();
    });
    const auto now = SteadyClock::now();
    if (now >= next_status_message) {
      s.sendStatus();
      next_status_message = std::max(next_status_message + status_period, now);
    }
    if (now >= next_component_status) {
      // Who reads the operator input (the input mapper): said when it changes, since an operator driving a
      // console nobody listens to would see the arms stand still and not know why.
      const int readers = s.input_writer->matchedReaders();
      if (readers != input_readers) {
        node::info("vpsc/operator_input: " + std::to_string(readers) + (readers == 1 ? " reader" : " readers") +
                   (readers == 0 ? " (the input mapper does not run on this DDS domain?)" : ""));
        input_readers = readers;
      }
      uint64_t bad = 0;
      const std::string text = s.statusText(&bad) + "; operator input to " + std::to_string(readers) +
                               (readers == 1 ? " reader" : " readers");
      // WARN while camera images are being skipped (the view has gaps); the counts ride in the heartbeat.
      status.update(bad > bad_reported ? vpsc_msgs_STATUS_WARN : vpsc_msgs_STATUS_OK, text);
      bad_reported = bad;
      next_component_status = now + kStatusPeriod;
    }
    status.tick();
  }
  node::info("stopping: closing " + std::to_string(s.server->clientCount()) + " client connections");
  s.server->stop();
  s.stopJpeg();
  s.input_writer.reset();
  s.reset_writer.reset();
  return 0;
}

}  // namespace vpsc::console_node
