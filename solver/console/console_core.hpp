// vpsc-console's decisions without any I/O (docs/components/console.md): the HTTP rules (the token, its
// cookie, the page's assets, the security headers), the WebSocket handshake's judgement (path, subprotocol,
// token, Origin, the number of clients) and every message of the protocol "vpsc.console.v1" -- hello,
// control (one holder at a time), ping, the safety-gate reset, the operator-input packets (the input PC's
// 156-byte format, one decoder and one set of rules for both), refusals by kind. The node
// (components/vpsc-console) moves bytes between its HTTPS/WebSocket server and DDS and does what an Outbox
// says; everything that decides is here, unit-tested and fuzzed in-process (tests/unit/test_console_core.cpp,
// tests/fuzz/fuzz_console_input.cpp).
//
// DDS-free, socket-free, no clock read: every call that needs the time is given `now_s` (the node's
// monotonic clock, s, never going back) and, where a time goes into a message, `wall_ns` (ns since the Unix
// epoch, the node's system clock). C++17, no nlohmann-json in the interface.
// NOT thread-safe: one thread at a time (the node serialises the server's callbacks and its DDS readers'
// calls under one mutex).
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "latency.hpp"
#include "operator_packet.hpp"
#include "vpsc/http_message.hpp"

namespace vpsc::console {

/// The only WebSocket subprotocol spoken.
inline constexpr const char* kSubprotocol = "vpsc.console.v1";
/// The WebSocket's path.
inline constexpr const char* kWebSocketPath = "/ws";
/// The cookie that carries the token after the first visit (Path=/; Secure; HttpOnly; SameSite=Strict).
inline constexpr const char* kTokenCookie = "vpsc_console_token";
/// The query parameter that carries the token (the URL vpsc-console prints: https://HOST:PORT/?token=T).
inline constexpr const char* kTokenParam = "token";
/// The Content-Security-Policy of every response.
inline constexpr const char* kContentSecurityPolicy =
    "default-src 'self'; img-src 'self' blob:; connect-src 'self'; style-src 'self'; script-src 'self'; "
    "frame-ancestors 'none'";

/// Refused frames in a row (no accepted frame between them) after which the console closes the connection
/// with code kClosePolicyViolation. Late packets (kind late: the link's delay, not the client's doing) do not
/// count.
inline constexpr int kMaxConsecutiveRefusals = 20;
/// Refusal answers ({"op":"refused",...}) sent to one client per second at most; further refusals within the
/// second are counted (and count toward kMaxConsecutiveRefusals) but not answered.
inline constexpr int kMaxRefusalAnswersPerSecond = 5;
/// Control ops (takeControl, releaseControl) one client may send in any sliding second; more are refused
/// (control_rate): a viewer taking and releasing control in a loop would otherwise send a control message to
/// every client each time.
inline constexpr int kMaxControlOpsPerSecond = 4;
/// Renames (a hello whose name differs from the client's current one) one client may send in any sliding
/// second; more are refused (rename_rate). A hello with the same name is no rename.
inline constexpr int kMaxRenamesPerSecond = 2;
/// Log lines about control changes and renames: at most this many per kChangeLogWindowS (over all clients);
/// the rest are counted and the count logged with the next line logged after the window.
inline constexpr int kMaxChangeLogLinesPerWindow = 10;
inline constexpr double kChangeLogWindowS = 10.0;
/// Late packets (kind late) arriving for at least this long of the console's monotonic clock with none
/// accepted mean the sender's clock changed (a step, not a burst of old packets): the tenure's delay
/// baseline restarts from the next packet, s.
inline constexpr double kLateBaselineRestartS = 1.0;
/// A late packet more than this after the previous late one starts a new run of late packets, s.
inline constexpr double kLateRunMaxGapS = 0.5;
/// The shortest interval between two accepted safety-gate resets, s.
inline constexpr double kMinResetIntervalS = 1.0;
/// The longest operator name (a hello's "name"), in characters (Unicode code points).
inline constexpr size_t kMaxNameChars = 40;
/// SafetyReset.requested_by's capacity in the graph's IDL (string<63>): requested_by is cut to it (at a
/// character boundary).
inline constexpr size_t kMaxRequestedByBytes = 63;
/// A WebSocket close reason's limit (RFC 6455: 125 bytes of payload, 2 of them the code).
inline constexpr size_t kMaxCloseReasonBytes = 123;
/// Close codes the console uses (RFC 6455).
inline constexpr uint16_t kClosePolicyViolation = 1008;
inline constexpr uint16_t kCloseTryAgainLater = 1013;

/// The kinds refusals are counted by (refusalCounts(), the status' "console.refused", the log).
///   handshake: token, origin, subprotocol, max_clients (the console is full: HTTP 503, or a close with 1013
///              when a connection opens past max_clients);
///   text:      oversized_text, json (not JSON, or not an object), unknown_op (no string "op", or one not in
///              the protocol), bad_member (a missing, mistyped, out-of-range or unknown member),
///              control_held (takeControl while another client holds control), control_rate (more than
///              kMaxControlOpsPerSecond control ops in a second), rename_rate (more than
///              kMaxRenamesPerSecond renames in a second);
///   packets:   not_controller (a packet from a client without control), truncated, oversized, magic,
///              version, crc, field (input::decodePacket's), duplicate, order, jump (input::PacketSequence's),
///              rate (above max_packet_rate_hz), late (delivered more than max_packet_delay_ms later than
///              the tenure's least delay: a stale pose, e.g. the packets of a TCP stall arriving at once);
///   reset:     reset_not_controller, reset_unconfirmed ("confirm" false), reset_rate (within
///              kMinResetIntervalS of the last one).
/// Every kind the console can count, in that order.
const std::vector<std::string>& refusalKinds();

/// One file of the page: served at `path` ("/index.html" is also served at "/").
struct WebAsset {
  std::string path;          ///< "/index.html", "/console.js", ...: starts with '/', no query
  std::string content_type;  ///< "text/javascript; charset=utf-8", ...: contentTypeFor(path) by default
  std::string bytes;
};

/// The Content-Type for a path by its extension: .html, .js/.mjs, .css, .svg, .png, .ico, .json, .txt, .map.
/// Throws vpsc::ConfigError naming the path and the known extensions for any other.
std::string contentTypeFor(const std::string& path);
/// {path, contentTypeFor(path), bytes}.
WebAsset webAsset(const std::string& path, std::string bytes);

struct ConsoleOptions {
  /// 32 lowercase hex characters (128 bits): what the page's URL and cookie must carry.
  std::string token;
  /// The server speaks HTTPS: the Origin a page of this console has is "https://" + its Host header
  /// ("http://" when false: only tests serve plain HTTP).
  bool tls = true;
  size_t max_clients = 8;              ///< WebSocket connections at once, [1, 64]
  size_t max_text_frame_bytes = 4096;  ///< a client's text frame's limit, [256, 65536]
  /// The controller's packets per second, [1, 2000]: at most floor(this) well-formed packets in any sliding
  /// second (duplicates and reordered ones count too: replaying fast is no way past it).
  double max_packet_rate_hz = 250.0;
  /// A control tenure's PacketSequence: after this long without an accepted packet any sequence number
  /// starts a new stream, s, (0, 60] (input::PacketSequence).
  double restart_after_s = 1.0;
  /// A packet is refused as late when its delay -- the console's receive time (its monotonic clock) minus
  /// the packet's sender_time_ns -- exceeds the least delay of the packets accepted in this control tenure
  /// by more than this, ms, [20, 2000]. The two clocks need not agree: only the delay's variation counts.
  /// kLateBaselineRestartS of late packets only restarts the baseline (the sender's clock was stepped).
  double max_packet_delay_ms = 100.0;
  std::string console_name;     ///< "vpsc-console@HOST": the hello's "console", non-empty
  std::string pair_name;        ///< the robot pair (params/pairs/NAME.yaml): the hello's "pair", non-empty
  int input_timeout_ms = 250;   ///< the input mapper's input timeout, told to the page, [1, 60000]
};

/// What the node must do after a call, in this order: send `texts` (each to its client, in order), publish
/// `operator_inputs` on vpsc/operator_input and `safety_resets` on vpsc/safety_reset (in order), then close
/// the connections in `closes`; `log` lines go to the node's log. A call appends (the node may pass one
/// Outbox to several calls and empty it after doing what it says).
struct Outbox {
  struct Text {
    uint64_t client = 0;  ///< the connection id given to ConsoleCore::open
    std::string json;     ///< a JSON object, one text frame
    /// A state message (the "control" message): only the newest matters, so a newer latest_wins text to
    /// the same client replaces one still unsent (as the status does); the other texts are answers and go
    /// out in order, every one.
    bool latest_wins = false;
  };
  /// One accepted packet: publish it as one vpsc/operator_input sample, header.stamp = stamp_ns (exactly:
  /// the latency is matched on it), frame_id "tracking", sample_number = sample.sequence.
  struct OperatorInput {
    input::OperatorSample sample;
    int64_t stamp_ns = 0;  ///< the console's receive time: the wall_ns given to binary()
    uint64_t client = 0;   ///< who sent it (the controller)
  };
  /// One accepted reset: publish one vpsc/safety_reset with header.stamp = stamp_ns.
  struct SafetyReset {
    std::string requested_by;  ///< "vpsc-console: <name> from <remote>", at most kMaxRequestedByBytes
    int64_t stamp_ns = 0;      ///< the wall_ns given to text()
  };
  struct Close {
    uint64_t client = 0;
    uint16_t code = kClosePolicyViolation;
    std::string reason;  ///< at most kMaxCloseReasonBytes
  };
  struct Log {
    enum class Level { kInfo, kWarn };
    Level level = Level::kInfo;
    std::string text;
  };
  std::vector<Text> texts;
  std::vector<OperatorInput> operator_inputs;
  std::vector<SafetyReset> safety_resets;
  std::vector<Close> closes;
  std::vector<Log> log;

  bool empty() const;
  void clear();
};

/// The controlling client, as the "control" message and the status show it.
struct ControlHolder {
  uint64_t client = 0;
  std::string name;    ///< the hello's name, or "client N"
  std::string remote;  ///< "ip:port" as the server gave it to open()
  int64_t since_ns = 0;  ///< when it took control, ns since the Unix epoch
};

class ConsoleCore {
 public:
  /// Validates `options` (vpsc::ConfigError naming the option, its value and what is valid: a token that is
  /// not 32 lowercase hex characters, a limit out of range, an empty name) and the assets (ConfigError for
  /// a path not starting with '/' or with '?', an empty content type, a path given twice, no
  /// "/index.html").
  ConsoleCore(ConsoleOptions options, std::vector<WebAsset> assets);

  // ---- HTTP --------------------------------------------------------------------------------------------

  /// The answer to a plain HTTP request (not a WebSocket upgrade), in this order:
  ///   - a method other than GET and HEAD: 405 (Allow: GET, HEAD);
  ///   - a target that is not a path ("*", "http://..."): 400;
  ///   - no valid token (the ?token= parameter or the vpsc_console_token cookie; compared in constant time):
  ///     401 with a short HTML page saying to open the URL vpsc-console printed;
  ///   - "/" or an asset's path: 200 with the asset ("/" = "/index.html"), its Content-Type and, when the
  ///     ?token= parameter was valid, Set-Cookie: vpsc_console_token=T; Path=/; Secure; HttpOnly;
  ///     SameSite=Strict (Secure even over plain HTTP: the console serves HTTPS only);
  ///   - "/ws" without an upgrade: 426 (a WebSocket is expected there);
  ///   - any other path: 404.
  /// Every response carries Cache-Control: no-store, X-Content-Type-Options: nosniff, Referrer-Policy:
  /// no-referrer, the Content-Security-Policy above and a Content-Type. A HEAD gets the GET's response,
  /// body included: the server sends its headers only, with the Content-Length of that body
  /// (web::WebHandlers::on_http).
  http::Response http(const http::Request& request) const;

  /// Judges a WebSocket upgrade request: the path is /ws (else 404), a valid token (401), an Origin header,
  /// when present, equal to "https://" + the Host header (ASCII case-insensitive; "http://" when
  /// options.tls is false; else 403), "vpsc.console.v1" among `offered` (the Sec-WebSocket-Protocol values in
  /// the client's order; else 400 saying which is wanted), fewer than max_clients connections open (503).
  /// True: accept with *selected = kSubprotocol. False: *refusal is the HTTP response to answer with (the
  /// security headers, a short text/plain body saying why) and the refusal is counted by kind (token,
  /// origin, subprotocol, max_clients; a wrong path is not counted), its first of each kind with a log line
  /// in `*out` (if given).
  bool judgeHandshake(const http::Request& request, const std::vector<std::string>& offered,
                      std::string* selected, http::Response* refusal, Outbox* out = nullptr);

  // ---- WebSocket connections ----------------------------------------------------------------------------

  /// A connection accepted by judgeHandshake is open. `client`: the server's connection id, unique among
  /// open connections (also the protocol's clientId, so keep it small: 1, 2, ...; std::logic_error if it is
  /// open already); `remote`: "ip:port". Queues the hello to it and the control state to it. Past
  /// max_clients (two handshakes judged at once) the connection is closed at once with 1013 instead (counted
  /// as max_clients).
  void open(uint64_t client, const std::string& remote, double now_s, int64_t wall_ns, Outbox* out);
  /// The connection is gone (whoever closed it). If it held control, control is free: every client is told.
  /// Unknown ids are ignored (a connection refused by open()).
  void close(uint64_t client, double now_s, int64_t wall_ns, Outbox* out);
  /// A text frame of `size` bytes from `client` (bytes, not necessarily UTF-8). Ignored for an unknown
  /// client or one the console is closing.
  void text(uint64_t client, const char* data, size_t size, double now_s, int64_t wall_ns, Outbox* out);
  /// A binary frame: one operator-input packet, judged in this order: from the controller (else
  /// not_controller, whatever the bytes), input::decodePacket (its kinds), the rate limit (rate), its delay
  /// against the tenure's least delay (late; options.max_packet_delay_ms), the tenure's
  /// input::PacketSequence at `now_s` (duplicate, order, jump). An accepted one is one
  /// Outbox::OperatorInput stamped `wall_ns` (and its stamp recorded for the latency, at `now_s`).
  void binary(uint64_t client, const uint8_t* data, size_t size, double now_s, int64_t wall_ns, Outbox* out);
  /// The same, for a payload as the web server hands it over (web::WebHandlers::on_message).
  void text(uint64_t client, const std::string& payload, double now_s, int64_t wall_ns, Outbox* out) {
    text(client, payload.data(), payload.size(), now_s, wall_ns, out);
  }
  void binary(uint64_t client, const std::string& payload, double now_s, int64_t wall_ns, Outbox* out) {
    binary(client, reinterpret_cast<const uint8_t*>(payload.data()), payload.size(), now_s, wall_ns, out);
  }

  // ---- The graph's side ---------------------------------------------------------------------------------

  /// A vpsc/safe_joint_commands sample seen at `now_s` carrying `source_stamp_ns` (its source_stamp, ns since
  /// the Unix epoch): one latency sample if that is the stamp of an input the console published within the
  /// last 5 s and not matched yet (SourceStampTracker). Returns whether it was one.
  bool safeJointCommand(int64_t source_stamp_ns, double now_s);

  // ---- For the status and the node's component status -----------------------------------------------------

  std::optional<uint64_t> controller() const;
  const std::optional<ControlHolder>& holder() const { return holder_; }
  size_t clients() const { return clients_.size(); }
  /// Every open client's id, ascending (e.g. to send each the status).
  std::vector<uint64_t> clientIds() const;
  uint64_t accepted() const { return accepted_; }  ///< packets accepted (published) since start
  uint64_t resetsSent() const { return resets_sent_; }
  /// Refusals by kind (only kinds counted at least once), since start.
  const std::map<std::string, uint64_t>& refusalCounts() const { return refusals_; }
  uint64_t refusedTotal() const;
  /// The end-to-end latency of the last 5 s (LatencySeries); nullopt without samples.
  std::optional<LatencySeries::Summary> latency(double now_s) const { return latency_.summary(now_s); }
  const ConsoleOptions& options() const { return options_; }

 private:
  struct Client {
    std::string remote;
    std::string name;
    bool closing = false;        // a close was asked for: everything from it is ignored
    int consecutive_refusals = 0;
    std::vector<double> answer_times_s;  // the refusal answers of the last second (at most 5)
    std::deque<double> control_op_times_s;  // its accepted control ops of the last second
    std::deque<double> rename_times_s;      // its accepted renames of the last second
  };
  // Log lines that a client can cause at will (control changes, renames): the first ones of each window
  // logged, the rest counted.
  struct LogBudget {
    double window_start_s = -1e300;
    int logged = 0;
    uint64_t suppressed = 0;
  };
  struct Refusal {
    std::string what;  // the op, or "packet", or "text" when no op could be read
    std::string kind;
    std::string why;
  };

  bool tokenValid(const http::Request& request, bool* from_query) const;
  http::Response page(int status, const std::string& content_type, std::string body) const;
  void refuse(uint64_t client, Client& c, const Refusal& r, double now_s, Outbox* out);
  void acceptedFrame(Client& c) { c.consecutive_refusals = 0; }
  void count(const std::string& kind, const std::string& why, const std::string& from, Outbox* out);
  std::string controlJson(uint64_t to) const;
  void sendControl(Outbox* out) const;  // to every client not being closed
  void sendControlTo(uint64_t client, Outbox* out) const;
  void release(const std::string& why, double now_s, Outbox* out);
  void startTenure();
  void changeLog(const std::string& text, double now_s, Outbox* out);

  ConsoleOptions options_;
  std::map<std::string, WebAsset> assets_;
  std::map<uint64_t, Client> clients_;
  std::optional<ControlHolder> holder_;
  input::PacketSequence sequence_;  // the current tenure's
  size_t max_packets_per_s_;        // floor(max_packet_rate_hz)
  std::deque<double> packet_times_s_;  // the controller's packets that passed the rate limit, last 1 s
  // The tenure's least delay (monotonic receive time, ns, minus sender_time_ns) among accepted packets
  // (nullopt: no packet accepted yet, or the baseline restarted), and when the current run of late packets
  // began (nullopt: the last packet judged was not late).
  std::optional<int64_t> least_delay_ns_;
  std::optional<double> late_since_s_;
  double last_late_s_ = 0.0;  // the last late packet's now_s (meaningful while late_since_s_ holds one)
  LogBudget change_log_;
  std::optional<double> last_reset_s_;
  uint64_t accepted_ = 0;
  uint64_t resets_sent_ = 0;
  std::map<std::string, uint64_t> refusals_;
  SourceStampTracker stamps_;
  LatencySeries latency_;
};

}  // namespace vpsc::console
