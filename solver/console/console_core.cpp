// vpsc-console's decisions (console_core.hpp). Messages are parsed with nlohmann-json and validated member by
// member; a refusal names the op, the member, the value and what is valid, since the page's author (and the
// operator, in the page's log) reads it.
#include "console_core.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "vpsc/errors.hpp"

namespace vpsc::console {

namespace {

using Json = nlohmann::ordered_json;

// JSON text of a value built here. Strings may come from a client (its name, an unknown op echoed back);
// replacing invalid UTF-8 instead of throwing keeps a bad byte from turning into an exception.
std::string dump(const Json& j) { return j.dump(-1, ' ', false, Json::error_handler_t::replace); }

// A client's value echoed in a refusal or a log line: short, so that a 4 KiB member does not come back whole.
std::string echo(const Json& value) {
  constexpr size_t kMax = 60;
  std::string text = dump(value);
  if (text.size() > kMax) text = text.substr(0, kMax) + "...";
  return text;
}

const char* typeName(const Json& v);

// "an integer 7", "a string \"x\"", "null": what a client sent, for a refusal's why.
std::string describe(const Json& v) {
  if (v.is_null()) return "null";
  return std::string(typeName(v)) + " " + echo(v);
}

const char* typeName(const Json& v) {
  // nlohmann's type_name() says "number" for every number; the page's author wants to know which.
  if (v.is_number_float()) return "a non-integer number";
  if (v.is_number()) return "an integer";
  if (v.is_boolean()) return "a boolean";
  if (v.is_string()) return "a string";
  if (v.is_object()) return "an object";
  if (v.is_array()) return "an array";
  return "null";
}

// The code points of valid UTF-8 `text`; nullopt for ill-formed UTF-8 (overlong, surrogates, > U+10FFFF,
// cut short).
std::optional<std::vector<uint32_t>> codePoints(const std::string& text) {
  std::vector<uint32_t> out;
  size_t i = 0;
  while (i < text.size()) {
    const auto b = static_cast<uint8_t>(text[i]);
    int n = 0;
    uint32_t cp = 0, min = 0;
    if (b < 0x80) {
      n = 0, cp = b;
    } else if ((b & 0xe0) == 0xc0) {
      n = 1, cp = b & 0x1fu, min = 0x80;
    } else if ((b & 0xf0) == 0xe0) {
      n = 2, cp = b & 0x0fu, min = 0x800;
    } else if ((b & 0xf8) == 0xf0) {
      n = 3, cp = b & 0x07u, min = 0x10000;
    } else {
      return std::nullopt;
    }
    if (static_cast<size_t>(n) > text.size() - i - 1) return std::nullopt;  // cut short
    for (int k = 1; k <= n; ++k) {
      const auto c = static_cast<uint8_t>(text[i + static_cast<size_t>(k)]);
      if ((c & 0xc0) != 0x80) return std::nullopt;
      cp = (cp << 6) | (c & 0x3fu);
    }
    if (cp < min || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) return std::nullopt;
    out.push_back(cp);
    i += static_cast<size_t>(n) + 1;
  }
  return out;
}

// A character a name must not hold, since a name must be visibly what it is (two names that look alike are
// two operators the others cannot tell apart): C0 and C1 controls, DEL, the line and paragraph separators,
// every Unicode format character (category Cf: the soft hyphen, zero-width spaces and joiners, the
// bidirectional marks, overrides and isolates, the invisible operators, the BOM, the tags, ...), every space
// but the ASCII one (category Zs: no-break, en/em, thin, ideographic, ...) and the Hangul fillers (letters
// that draw nothing).
bool forbiddenInName(uint32_t cp) {
  struct Range {
    uint32_t first, last;
  };
  static constexpr Range kForbidden[] = {
      {0x0000, 0x001f}, {0x007f, 0x009f},    // controls (Cc)
      {0x00a0, 0x00a0}, {0x00ad, 0x00ad},    // no-break space (Zs), soft hyphen (Cf)
      {0x0600, 0x0605}, {0x061c, 0x061c},    // Arabic number signs, letter mark (Cf)
      {0x06dd, 0x06dd}, {0x070f, 0x070f},    // (Cf)
      {0x0890, 0x0891}, {0x08e2, 0x08e2},    // (Cf)
      {0x115f, 0x1160}, {0x1680, 0x1680},    // Hangul fillers, Ogham space mark (Zs)
      {0x180e, 0x180e},                      // Mongolian vowel separator (Cf)
      {0x2000, 0x200f},                      // en quad .. hair space (Zs), zero-width space .. RLM (Cf)
      {0x2028, 0x202f},                      // line/paragraph separators, bidi embeddings and overrides, NNBSP
      {0x205f, 0x2064}, {0x2066, 0x206f},    // medium math space, word joiner, invisible ops, isolates, ...
      {0x3000, 0x3000}, {0x3164, 0x3164},    // ideographic space, Hangul filler
      {0xfeff, 0xfeff}, {0xffa0, 0xffa0},    // BOM / zero-width no-break space, halfwidth Hangul filler
      {0xfff9, 0xfffb},                      // interlinear annotation (Cf)
      {0x110bd, 0x110bd}, {0x110cd, 0x110cd}, {0x13430, 0x1343f}, {0x1bca0, 0x1bca3},
      {0x1d173, 0x1d17a}, {0xe0001, 0xe0001}, {0xe0020, 0xe007f},  // (Cf), the tags
  };
  for (const Range& r : kForbidden) {
    if (cp >= r.first && cp <= r.last) return true;
  }
  return false;
}

// `text` cut to at most `max` bytes, at a UTF-8 character boundary (never splits a multi-byte character).
std::string cutUtf8(const std::string& text, size_t max) {
  if (text.size() <= max) return text;
  size_t end = max;
  while (end > 0 && (static_cast<uint8_t>(text[end]) & 0xc0) == 0x80) --end;
  return text.substr(0, end);
}

bool equalsConstantTime(const std::string& a, const std::string& b) {
  // The token's length is public (32); its characters are compared without an early exit.
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

bool equalsIgnoringAsciiCase(const std::string& a, const std::string& b) {
  return a.size() == b.size() && http::asciiLower(a) == http::asciiLower(b);
}

void addSecurityHeaders(http::Response* r) {
  r->headers.emplace_back("Cache-Control", "no-store");
  r->headers.emplace_back("X-Content-Type-Options", "nosniff");
  r->headers.emplace_back("Referrer-Policy", "no-referrer");
  r->headers.emplace_back("Content-Security-Policy", kContentSecurityPolicy);
}

http::Response plainText(int status, const std::string& text) {
  http::Response r;
  r.status = status;
  r.body = text + "\n";
  r.headers.emplace_back("Content-Type", "text/plain; charset=utf-8");
  addSecurityHeaders(&r);
  return r;
}

constexpr const char* kUnauthorisedPage =
    "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>vpsc-console: token needed</title>"
    "</head>\n<body><h1>This console needs its token</h1>\n<p>Open the URL that <code>vpsc-console</code> "
    "printed when it started: <code>https://HOST:PORT/?token=...</code> (the token is also in its "
    "<code>--token-file</code>). The page then keeps the token in a cookie for this browser.</p></body></html>\n";

std::string clientLabel(uint64_t id, const std::string& name, const std::string& remote) {
  return "client " + std::to_string(id) + " '" + name + "' from " + remote;
}

}  // namespace

const std::vector<std::string>& refusalKinds() {
  static const std::vector<std::string> kinds = {
      "token",     "origin",    "subprotocol", "max_clients", "oversized_text",       "json",
      "unknown_op", "bad_member", "control_held", "not_controller", "truncated",        "oversized",
      "magic",     "version",   "crc",         "field",       "duplicate",            "order",
      "jump",      "rate",      "late",        "control_rate", "rename_rate",
      "reset_not_controller", "reset_unconfirmed", "reset_rate"};
  return kinds;
}

std::string contentTypeFor(const std::string& path) {
  static const std::vector<std::pair<std::string, std::string>> types = {
      {".html", "text/html; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".svg", "image/svg+xml"},
      {".png", "image/png"},
      {".ico", "image/x-icon"},
      {".json", "application/json"},
      {".txt", "text/plain; charset=utf-8"},
      {".map", "application/json"},
  };
  const size_t slash = path.rfind('/');
  const size_t dot = path.rfind('.');
  if (dot != std::string::npos && (slash == std::string::npos || dot > slash)) {
    const std::string ext = http::asciiLower(path.substr(dot));
    for (const auto& [e, type] : types) {
      if (e == ext) return type;
    }
  }
  std::string known;
  for (const auto& [e, type] : types) known += (known.empty() ? "" : ", ") + e;
  throw ConfigError("web asset '" + path + "': no content type for its extension (known: " + known + ")");
}

WebAsset webAsset(const std::string& path, std::string bytes) {
  return WebAsset{path, contentTypeFor(path), std::move(bytes)};
}

bool Outbox::empty() const {
  return texts.empty() && operator_inputs.empty() && safety_resets.empty() && closes.empty() && log.empty();
}

void Outbox::clear() {
  texts.clear();
  operator_inputs.clear();
  safety_resets.clear();
  closes.clear();
  log.clear();
}

// ---------------------------------------------------------------------------------------------------------
// Construction

namespace {

ConsoleOptions validated(ConsoleOptions o) {
  if (o.token.size() != 32) {
    throw ConfigError("token: expected 32 lowercase hex characters (128 random bits), got " +
                      std::to_string(o.token.size()) + " characters");
  }
  for (size_t i = 0; i < o.token.size(); ++i) {
    const char c = o.token[i];
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) {
      throw ConfigError("token: character " + std::to_string(i + 1) +
                        " is not a lowercase hex digit (expected 32 of 0-9, a-f)");
    }
  }
  const auto range = [](const char* name, double v, double lo, double hi, bool lo_open, const char* unit) {
    if (!std::isfinite(v) || (lo_open ? v <= lo : v < lo) || v > hi) {
      throw ConfigError(std::string(name) + ": " + std::to_string(v) + unit + " is out of range: expected " +
                        (lo_open ? "(" : "[") + std::to_string(lo) + ", " + std::to_string(hi) + "]" + unit);
    }
  };
  range("max_clients", static_cast<double>(o.max_clients), 1, 64, false, "");
  range("max_text_frame_bytes", static_cast<double>(o.max_text_frame_bytes), 256, 65536, false, " bytes");
  range("max_packet_rate_hz", o.max_packet_rate_hz, 0, 2000, true, " Hz");
  range("restart_after_s", o.restart_after_s, 0, 60, true, " s");
  range("max_packet_delay_ms", o.max_packet_delay_ms, 20, 2000, false, " ms");
  range("input_timeout_ms", o.input_timeout_ms, 1, 60000, false, " ms");
  if (o.max_packet_rate_hz < 1.0) {
    throw ConfigError("max_packet_rate_hz: " + std::to_string(o.max_packet_rate_hz) +
                      " Hz: at least 1 packet a second (a sliding second's count)");
  }
  if (o.console_name.empty()) throw ConfigError("console_name: empty (expected e.g. \"vpsc-console@HOST\")");
  if (o.pair_name.empty()) throw ConfigError("pair_name: empty (expected the robot pair's name)");
  return o;
}

}  // namespace

ConsoleCore::ConsoleCore(ConsoleOptions options, std::vector<WebAsset> assets)
    : options_(validated(std::move(options))),
      sequence_(options_.restart_after_s),
      max_packets_per_s_(static_cast<size_t>(std::floor(options_.max_packet_rate_hz))) {
  for (WebAsset& a : assets) {
    if (a.path.empty() || a.path[0] != '/' || a.path.find_first_of("?#") != std::string::npos) {
      throw ConfigError("web asset '" + a.path + "': a path starts with '/' and has no '?' or '#'");
    }
    if (a.path == kWebSocketPath || a.path == "/") {
      throw ConfigError("web asset '" + a.path + "': reserved (the WebSocket's path, or the page's as \"/\")");
    }
    if (a.content_type.empty()) throw ConfigError("web asset '" + a.path + "': empty content type");
    const std::string path = a.path;
    if (!assets_.emplace(path, std::move(a)).second) {
      throw ConfigError("web asset '" + path + "': given twice");
    }
  }
  if (assets_.count("/index.html") == 0) {
    throw ConfigError("web assets: no \"/index.html\" (the page served at \"/\")");
  }
}

// ---------------------------------------------------------------------------------------------------------
// HTTP

bool ConsoleCore::tokenValid(const http::Request& request, bool* from_query) const {
  // A repeated ?token= is nobody's token: which one a proxy or a log would see is not defined.
  const bool query_ok = http::queryParamCount(request.target, kTokenParam) == 1 &&
                        equalsConstantTime(request.queryParam(kTokenParam), options_.token);
  const bool cookie_ok = equalsConstantTime(request.cookie(kTokenCookie), options_.token);
  if (from_query != nullptr) *from_query = query_ok;
  return query_ok || cookie_ok;
}

http::Response ConsoleCore::http(const http::Request& request) const {
  if (request.method != "GET" && request.method != "HEAD") {
    http::Response r = plainText(405, "405 method not allowed: '" + cutUtf8(request.method, 20) +
                                          "' (this console serves GET and HEAD only)");
    r.headers.emplace_back("Allow", "GET, HEAD");
    return r;
  }
  if (request.target.empty() || request.target[0] != '/') {
    return plainText(400, "400 bad request: the target is not a path (origin form, \"/...\")");
  }
  bool from_query = false;
  if (!tokenValid(request, &from_query)) {
    http::Response r;
    r.status = 401;
    r.body = kUnauthorisedPage;
    r.headers.emplace_back("Content-Type", "text/html; charset=utf-8");
    addSecurityHeaders(&r);
    return r;
  }
  std::string path = request.path();
  if (path == "/") path = "/index.html";
  const auto it = assets_.find(path);
  if (it != assets_.end()) {
    http::Response r;
    r.status = 200;
    r.body = it->second.bytes;
    r.headers.emplace_back("Content-Type", it->second.content_type);
    addSecurityHeaders(&r);
    if (from_query) {
      r.headers.emplace_back("Set-Cookie", std::string(kTokenCookie) + "=" + options_.token +
                                               "; Path=/; Secure; HttpOnly; SameSite=Strict");
    }
    return r;
  }
  if (path == kWebSocketPath) {
    http::Response r = plainText(426, "426 upgrade required: /ws is the console's WebSocket (subprotocol " +
                                          std::string(kSubprotocol) + ")");
    r.headers.emplace_back("Upgrade", "websocket");
    return r;
  }
  return plainText(404, "404 not found: " + cutUtf8(path, 80));
}

bool ConsoleCore::judgeHandshake(const http::Request& request, const std::vector<std::string>& offered,
                                 std::string* selected, http::Response* refusal, Outbox* out) {
  const std::string from = request.remote.empty() ? std::string("an unknown peer") : request.remote;
  const auto refuse = [&](int status, const char* kind, const std::string& why) {
    *refusal = plainText(status, std::to_string(status) + ": " + why);
    if (kind != nullptr) count(kind, why, "a WebSocket handshake from " + from, out);
    return false;
  };
  if (request.path() != kWebSocketPath) {
    return refuse(404, nullptr, "no WebSocket at '" + cutUtf8(request.path(), 80) + "' (the console's is " +
                                    kWebSocketPath + ")");
  }
  if (!tokenValid(request, nullptr)) {
    return refuse(401, "token",
                  "no valid token (the vpsc_console_token cookie or ?token=): open the URL vpsc-console printed");
  }
  if (request.hasHeader("origin")) {
    const std::string origin = request.header("origin");
    const std::string host = request.header("host");
    const std::string expected = std::string(options_.tls ? "https://" : "http://") + host;
    if (host.empty() || !equalsIgnoringAsciiCase(origin, expected)) {
      return refuse(403, "origin",
                    "Origin '" + cutUtf8(origin, 80) + "' is not this console's ('" + cutUtf8(expected, 80) +
                        "'): a page of another site cannot open the console's WebSocket");
    }
  }
  if (std::find(offered.begin(), offered.end(), kSubprotocol) == offered.end()) {
    std::string list;
    for (const std::string& p : offered) list += (list.empty() ? "'" : ", '") + cutUtf8(p, 40) + "'";
    return refuse(400, "subprotocol",
                  std::string("the console speaks the WebSocket subprotocol '") + kSubprotocol +
                      "' only; offered: " + (list.empty() ? std::string("none") : list));
  }
  if (clients_.size() >= options_.max_clients) {
    return refuse(503, "max_clients",
                  "at most " + std::to_string(options_.max_clients) + " clients at once (max_clients)");
  }
  *selected = kSubprotocol;
  return true;
}

// ---------------------------------------------------------------------------------------------------------
// Connections

void ConsoleCore::open(uint64_t client, const std::string& remote, double now_s, int64_t wall_ns, Outbox* out) {
  (void)now_s;
  if (clients_.count(client) != 0) {
    throw std::logic_error("ConsoleCore::open: client " + std::to_string(client) + " is open already");
  }
  if (clients_.size() >= options_.max_clients) {
    const std::string why = "at most " + std::to_string(options_.max_clients) + " clients at once (max_clients)";
    count("max_clients", why, "client " + std::to_string(client) + " from " + remote, out);
    out->closes.push_back({client, kCloseTryAgainLater, "vpsc-console: " + why});
    return;
  }
  Client& c = clients_[client];
  c.remote = remote;
  c.name = "client " + std::to_string(client);
  Json hello = {{"op", "hello"},
                {"protocol", kSubprotocol},
                {"clientId", client},
                {"console", options_.console_name},
                {"serverTimeNs", wall_ns},
                {"pair", options_.pair_name},
                {"inputTimeoutMs", options_.input_timeout_ms}};
  out->texts.push_back({client, dump(hello)});
  sendControlTo(client, out);
  out->log.push_back({Outbox::Log::Level::kInfo, "client " + std::to_string(client) + " connected from " +
                                                     remote + " (" + std::to_string(clients_.size()) +
                                                     " connected)"});
}

void ConsoleCore::close(uint64_t client, double now_s, int64_t wall_ns, Outbox* out) {
  (void)wall_ns;
  const auto it = clients_.find(client);
  if (it == clients_.end()) return;
  const std::string label = clientLabel(client, it->second.name, it->second.remote);
  clients_.erase(it);
  out->log.push_back({Outbox::Log::Level::kInfo, label + " disconnected (" + std::to_string(clients_.size()) +
                                                     " connected)"});
  if (holder_ && holder_->client == client) release(label + " disconnected", now_s, out);
}

void ConsoleCore::release(const std::string& why, double now_s, Outbox* out) {
  holder_.reset();
  startTenure();
  changeLog("control: free (" + why + ")", now_s, out);
  sendControl(out);
}

void ConsoleCore::startTenure() {
  // A new controller is a new stream: its packets are judged afresh, not against the last holder's.
  sequence_ = input::PacketSequence(options_.restart_after_s);
  packet_times_s_.clear();
  least_delay_ns_.reset();
  late_since_s_.reset();
}

void ConsoleCore::changeLog(const std::string& text, double now_s, Outbox* out) {
  LogBudget& b = change_log_;
  if (now_s - b.window_start_s >= kChangeLogWindowS) {
    if (b.suppressed > 0) {
      out->log.push_back({Outbox::Log::Level::kWarn,
                          std::to_string(b.suppressed) + " more control changes and renames were not logged "
                          "(at most " + std::to_string(kMaxChangeLogLinesPerWindow) + " lines in " +
                          std::to_string(static_cast<int>(kChangeLogWindowS)) + " s)"});
    }
    b.window_start_s = now_s;
    b.logged = 0;
    b.suppressed = 0;
  }
  if (b.logged < kMaxChangeLogLinesPerWindow) {
    ++b.logged;
    out->log.push_back({Outbox::Log::Level::kInfo, text});
  } else {
    ++b.suppressed;
  }
}

std::string ConsoleCore::controlJson(uint64_t to) const {
  Json holder = nullptr;
  if (holder_) {
    holder = {{"clientId", holder_->client},
              {"name", holder_->name},
              {"remote", holder_->remote},
              {"sinceNs", holder_->since_ns}};
  }
  const Json j = {{"op", "control"}, {"holder", holder}, {"you", holder_ && holder_->client == to}};
  return dump(j);
}

void ConsoleCore::sendControlTo(uint64_t client, Outbox* out) const {
  out->texts.push_back({client, controlJson(client), true});
}

void ConsoleCore::sendControl(Outbox* out) const {
  for (const auto& [id, c] : clients_) {
    if (!c.closing) sendControlTo(id, out);
  }
}

// ---------------------------------------------------------------------------------------------------------
// Refusals

void ConsoleCore::count(const std::string& kind, const std::string& why, const std::string& from, Outbox* out) {
  // The first of each kind in the log, with what was wrong (the page's author needs that); the rest only
  // counted, so that a flood of them cannot flood the log.
  if (refusals_[kind]++ == 0 && out != nullptr) {
    out->log.push_back({Outbox::Log::Level::kWarn, "refused " + from + ": " + kind + " (" + why +
                                                       "); further ones are counted in the status"});
  }
}

void ConsoleCore::refuse(uint64_t client, Client& c, const Refusal& r, double now_s, Outbox* out) {
  count(r.kind, r.why, r.what + " from " + clientLabel(client, c.name, c.remote), out);
  // A late packet is the link's doing, not the client's (a stall of 0.4 s delivers 24 of them): counted and
  // answered, but never a reason to close the connection -- it reaches nothing anyway.
  if (r.kind != "late") ++c.consecutive_refusals;
  while (!c.answer_times_s.empty() && c.answer_times_s.front() <= now_s - 1.0) {
    c.answer_times_s.erase(c.answer_times_s.begin());
  }
  if (c.answer_times_s.size() < static_cast<size_t>(kMaxRefusalAnswersPerSecond)) {
    c.answer_times_s.push_back(now_s);
    const Json j = {{"op", "refused"}, {"what", r.what}, {"kind", r.kind}, {"why", r.why}};
    out->texts.push_back({client, dump(j)});
  }
  if (c.consecutive_refusals >= kMaxConsecutiveRefusals) {
    c.closing = true;
    const std::string reason =
        cutUtf8(std::to_string(c.consecutive_refusals) + " refused frames in a row (the last: " + r.kind + ")",
                kMaxCloseReasonBytes);
    out->closes.push_back({client, kClosePolicyViolation, reason});
    out->log.push_back({Outbox::Log::Level::kWarn,
                        "closing " + clientLabel(client, c.name, c.remote) + ": " + reason + ": " + r.why});
    if (holder_ && holder_->client == client) {
      release(clientLabel(client, c.name, c.remote) + " closed for refused frames", now_s, out);
    }
  }
}

// ---------------------------------------------------------------------------------------------------------
// Text frames

void ConsoleCore::text(uint64_t client, const char* data, size_t size, double now_s, int64_t wall_ns,
                       Outbox* out) {
  const auto it = clients_.find(client);
  if (it == clients_.end() || it->second.closing) return;
  Client& c = it->second;
  if (size > options_.max_text_frame_bytes) {
    refuse(client, c,
           {"text", "oversized_text",
            "a text frame of " + std::to_string(size) + " bytes: larger than the limit of " +
                std::to_string(options_.max_text_frame_bytes) + " bytes (not parsed)"},
           now_s, out);
    return;
  }
  Json message;
  try {
    message = Json::parse(data, data + size);
  } catch (const Json::exception& e) {
    // nlohmann's message names the byte and what it expected there.
    refuse(client, c,
           {"text", "json", std::string("not valid JSON (") + e.what() + "): a message is a JSON object with an 'op'"},
           now_s, out);
    return;
  }
  if (!message.is_object()) {
    refuse(client, c,
           {"text", "json", std::string("the message is ") + typeName(message) +
                                ", expected a JSON object with an 'op'"},
           now_s, out);
    return;
  }
  const auto op_it = message.find("op");
  if (op_it == message.end() || !op_it->is_string()) {
    refuse(client, c,
           {"text", "unknown_op",
            op_it == message.end() ? std::string("the message has no 'op' (e.g. \"ping\")")
                                   : std::string("'op' is ") + describe(*op_it) +
                                         ", expected a string"},
           now_s, out);
    return;
  }
  const std::string op = op_it->get<std::string>();
  static const std::map<std::string, std::set<std::string>> kMembers = {
      {"hello", {"op", "name"}},           {"takeControl", {"op"}}, {"releaseControl", {"op"}},
      {"ping", {"op", "clientTimeMs"}},   {"resetSafetyGate", {"op", "confirm"}},
  };
  const auto members = kMembers.find(op);
  if (members == kMembers.end()) {
    refuse(client, c,
           {cutUtf8(op, 40), "unknown_op",
            "unknown op " + echo(*op_it) +
                " (the ops: hello, takeControl, releaseControl, ping, resetSafetyGate)"},
           now_s, out);
    return;
  }
  for (const auto& [key, value] : message.items()) {
    if (members->second.count(key) == 0) {
      std::string known;
      for (const std::string& m : members->second) {
        if (m != "op") known += (known.empty() ? "" : ", ") + m;
      }
      refuse(client, c,
             {op, "bad_member",
              "unknown member " + echo(Json(key)) + " in " + op + " (its members: " +
                  (known.empty() ? std::string("none but op") : known) + ")"},
             now_s, out);
      return;
    }
  }

  if (op == "hello") {
    const auto name = message.find("name");
    if (name == message.end() || !name->is_string()) {
      refuse(client, c,
             {op, "bad_member",
              name == message.end() ? std::string("hello without 'name' (a string of 1 to 40 printable characters)")
                                    : std::string("'name' is ") + describe(*name) +
                                          ", expected a string of 1 to 40 printable characters"},
             now_s, out);
      return;
    }
    const std::string text = name->get<std::string>();
    const auto cps = codePoints(text);
    std::string problem;
    if (!cps) {
      problem = "is not valid UTF-8";
    } else if (cps->size() > kMaxNameChars) {
      problem = "has " + std::to_string(cps->size()) + " characters, more than " + std::to_string(kMaxNameChars);
    } else if (std::any_of(cps->begin(), cps->end(), forbiddenInName)) {
      problem = "holds a control character, a line separator, a format character (zero-width, bidirectional, "
                "soft hyphen, BOM, ...) or a space other than the ASCII one: a name must show as what it is";
    } else if (std::all_of(cps->begin(), cps->end(), [](uint32_t cp) { return cp == ' '; })) {
      problem = "is empty or blank";
    }
    if (!problem.empty()) {
      refuse(client, c, {op, "bad_member", "'name' " + echo(*name) + " " + problem}, now_s, out);
      return;
    }
    if (c.name == text) {  // the same name again (the page's hello on each connection): no change
      acceptedFrame(c);
      return;
    }
    while (!c.rename_times_s.empty() && c.rename_times_s.front() <= now_s - 1.0) c.rename_times_s.pop_front();
    if (c.rename_times_s.size() >= static_cast<size_t>(kMaxRenamesPerSecond)) {
      refuse(client, c,
             {op, "rename_rate",
              "more than " + std::to_string(kMaxRenamesPerSecond) + " renames in a second; the name stays '" +
                  cutUtf8(c.name, 60) + "'"},
             now_s, out);
      return;
    }
    c.rename_times_s.push_back(now_s);
    acceptedFrame(c);
    changeLog("client " + std::to_string(client) + " from " + c.remote + " is '" + text + "'", now_s, out);
    c.name = text;
    if (holder_ && holder_->client == client && holder_->name != text) {
      holder_->name = text;
      sendControl(out);
    }
    return;
  }

  if (op == "takeControl" || op == "releaseControl") {
    while (!c.control_op_times_s.empty() && c.control_op_times_s.front() <= now_s - 1.0) {
      c.control_op_times_s.pop_front();
    }
    if (c.control_op_times_s.size() >= static_cast<size_t>(kMaxControlOpsPerSecond)) {
      refuse(client, c,
             {op, "control_rate",
              "more than " + std::to_string(kMaxControlOpsPerSecond) + " control ops (takeControl, "
              "releaseControl) in a second; control is unchanged"},
             now_s, out);
      return;
    }
    c.control_op_times_s.push_back(now_s);
  }

  if (op == "takeControl") {
    if (holder_ && holder_->client != client) {
      refuse(client, c,
             {op, "control_held",
              clientLabel(holder_->client, holder_->name, holder_->remote) +
                  " has control; it must release it (or disconnect) first"},
             now_s, out);
      return;
    }
    acceptedFrame(c);
    if (holder_) {  // already the holder: nothing changes, the state again
      sendControlTo(client, out);
      return;
    }
    holder_ = ControlHolder{client, c.name, c.remote, wall_ns};
    startTenure();
    changeLog("control: taken by " + clientLabel(client, c.name, c.remote), now_s, out);
    sendControl(out);
    return;
  }

  if (op == "releaseControl") {
    acceptedFrame(c);
    if (holder_ && holder_->client == client) {
      release("released by " + clientLabel(client, c.name, c.remote), now_s, out);
    } else {
      sendControlTo(client, out);  // not the holder: nothing to release, the state again
    }
    return;
  }

  if (op == "ping") {
    const auto t = message.find("clientTimeMs");
    if (t == message.end() || !t->is_number() || !std::isfinite(t->get<double>())) {
      refuse(client, c,
             {op, "bad_member",
              t == message.end() ? std::string("ping without 'clientTimeMs' (a number, ms)")
                                 : std::string("'clientTimeMs' is ") + describe(*t) +
                                       ", expected a finite number (ms)"},
             now_s, out);
      return;
    }
    acceptedFrame(c);
    const Json pong = {{"op", "pong"}, {"clientTimeMs", *t}, {"serverTimeNs", wall_ns}};
    out->texts.push_back({client, dump(pong)});
    return;
  }

  // resetSafetyGate
  if (!holder_ || holder_->client != client) {
    refuse(client, c,
           {op, "reset_not_controller",
            "only the client holding control may reset the safety gate" +
                (holder_ ? " (" + clientLabel(holder_->client, holder_->name, holder_->remote) + " has it)"
                         : std::string(" (nobody has it: take control first)"))},
           now_s, out);
    return;
  }
  const auto confirm = message.find("confirm");
  if (confirm == message.end() || !confirm->is_boolean()) {
    refuse(client, c,
           {op, "bad_member",
            confirm == message.end() ? std::string("resetSafetyGate without 'confirm' (true, once the operator "
                                                   "confirmed)")
                                     : std::string("'confirm' is ") + describe(*confirm) +
                                           ", expected true"},
           now_s, out);
    return;
  }
  if (!confirm->get<bool>()) {
    refuse(client, c, {op, "reset_unconfirmed", "'confirm' is false: the reset is sent only once confirmed"},
           now_s, out);
    return;
  }
  if (last_reset_s_ && now_s - *last_reset_s_ < kMinResetIntervalS) {
    refuse(client, c,
           {op, "reset_rate",
            "a reset was sent " + std::to_string(static_cast<int>((now_s - *last_reset_s_) * 1000)) +
                " ms ago: at most one a second"},
           now_s, out);
    return;
  }
  acceptedFrame(c);
  last_reset_s_ = now_s;
  ++resets_sent_;
  const std::string by = cutUtf8("vpsc-console: " + c.name + " from " + c.remote, kMaxRequestedByBytes);
  out->safety_resets.push_back({by, wall_ns});
  out->texts.push_back({client, dump(Json{{"op", "resetSent"}, {"by", by}})});
  out->log.push_back({Outbox::Log::Level::kWarn, "safety gate reset requested by " + by});
}

// ---------------------------------------------------------------------------------------------------------
// Binary frames: operator-input packets

void ConsoleCore::binary(uint64_t client, const uint8_t* data, size_t size, double now_s, int64_t wall_ns,
                         Outbox* out) {
  const auto it = clients_.find(client);
  if (it == clients_.end() || it->second.closing) return;
  Client& c = it->second;
  if (!holder_ || holder_->client != client) {
    refuse(client, c,
           {"packet", "not_controller",
            "only the client holding control sends operator input" +
                (holder_ ? " (" + clientLabel(holder_->client, holder_->name, holder_->remote) + " has it)"
                         : std::string(" (nobody has it: take control first)"))},
           now_s, out);
    return;
  }
  input::OperatorSample sample;
  std::string detail;
  const input::PacketError e = input::decodePacket(data, size, &sample, &detail);
  if (e != input::PacketError::kNone) {
    std::string why;
    switch (e) {
      case input::PacketError::kTruncated:
      case input::PacketError::kOversized:
        why = std::to_string(size) + " bytes: a packet is exactly " + std::to_string(input::kPacketSize);
        break;
      case input::PacketError::kBadMagic: why = "not an operator-input packet (magic is not \"VPIN\")"; break;
      case input::PacketError::kUnsupportedVersion:
        why = "format version " + std::to_string(data[4] | (data[5] << 8)) + ": this console speaks " +
              std::to_string(input::kPacketVersion);
        break;
      case input::PacketError::kBadCrc: why = "CRC-32 of bytes 0..151 does not match bytes 152..155"; break;
      default: why = detail.empty() ? std::string("a field out of range") : detail; break;
    }
    refuse(client, c, {"packet", input::packetErrorName(e), why}, now_s, out);
    return;
  }
  // The rate limit counts every well-formed packet of the controller in the last second, accepted or judged
  // a duplicate: replaying packets fast is no way past it.
  while (!packet_times_s_.empty() && packet_times_s_.front() <= now_s - 1.0) packet_times_s_.pop_front();
  if (packet_times_s_.size() >= max_packets_per_s_) {
    refuse(client, c,
           {"packet", "rate",
            "more than " + std::to_string(max_packets_per_s_) + " packets in the last second (max_packet_rate_hz)"},
           now_s, out);
    return;
  }
  packet_times_s_.push_back(now_s);
  // The delay against the tenure's least: the sender's and the console's clocks need not agree, but the
  // difference of the two is steady while the link is, so a packet much later than the least was held up
  // on the way (a TCP stall delivering its packets at once) and carries a pose that is no longer the
  // operator's. A run of late packets lasting kLateBaselineRestartS is a step of the sender's clock (a burst
  // of old packets arrives within milliseconds): the baseline then restarts from this packet.
  // (Both terms in [0, INT64_MAX]: no overflow, here or in least + max_delay below.)
  constexpr uint64_t kMaxSenderNs = static_cast<uint64_t>(std::numeric_limits<int64_t>::max());
  const int64_t sender_ns = static_cast<int64_t>(std::min(sample.sender_time_ns, kMaxSenderNs));
  const int64_t delay_ns = std::max<int64_t>(0, std::llround(now_s * 1e9)) - sender_ns;
  const int64_t max_delay_ns = std::llround(options_.max_packet_delay_ms * 1e6);
  if (least_delay_ns_ && delay_ns > *least_delay_ns_ + max_delay_ns) {
    // A run of late packets: one more than kLateRunMaxGapS after the last late one starts a new run (a
    // steady stream keeps one going; a replay after a silence is a new run, refused).
    if (!late_since_s_ || now_s - last_late_s_ > kLateRunMaxGapS) late_since_s_ = now_s;
    last_late_s_ = now_s;
    if (now_s - *late_since_s_ < kLateBaselineRestartS) {
      const double late_ms =
          (static_cast<double>(delay_ns) - static_cast<double>(*least_delay_ns_)) / 1e6;
      refuse(client, c,
             {"packet", "late",
              "sequence " + std::to_string(sample.sequence) + " arrived " +
                  std::to_string(static_cast<long long>(late_ms)) +
                  " ms later than the stream's quickest packet (limit max_packet_delay_ms " +
                  std::to_string(static_cast<int>(options_.max_packet_delay_ms)) + " ms): a stale pose"},
             now_s, out);
      return;
    }
    least_delay_ns_.reset();  // the sender's clock changed: judge from this packet on
  }
  const auto verdict = sequence_.check(sample.sequence, now_s);
  if (verdict != input::PacketSequence::Verdict::kAccept) {
    const bool dup = verdict == input::PacketSequence::Verdict::kDuplicate;
    const bool order = verdict == input::PacketSequence::Verdict::kOutOfOrder;
    const char* kind = dup ? "duplicate" : order ? "order" : "jump";
    const std::string why =
        dup     ? "sequence " + std::to_string(sample.sequence) + " again (a replayed packet)"
        : order ? "sequence " + std::to_string(sample.sequence) + " is behind the stream's (out of order)"
                : "sequence " + std::to_string(sample.sequence) + ", more than " +
                      std::to_string(input::PacketSequence::kLargestPlausibleGap) +
                      " from the stream in progress: a new stream only once " +
                      std::to_string(input::PacketSequence::kPacketsConfirmingNewStream) +
                      " consecutive numbers arrive";
    refuse(client, c, {"packet", kind, why}, now_s, out);
    return;
  }
  acceptedFrame(c);
  least_delay_ns_ = least_delay_ns_ ? std::min(*least_delay_ns_, delay_ns) : delay_ns;
  late_since_s_.reset();
  if (accepted_ == 0) {
    out->log.push_back({Outbox::Log::Level::kInfo,
                        "first operator-input packet, from " + clientLabel(client, c.name, c.remote)});
  }
  ++accepted_;
  stamps_.record(wall_ns, now_s);
  out->operator_inputs.push_back({sample, wall_ns, client});
}

// ---------------------------------------------------------------------------------------------------------
// The graph's side and accessors

bool ConsoleCore::safeJointCommand(int64_t source_stamp_ns, double now_s) {
  const auto latency_s = stamps_.match(source_stamp_ns, now_s);
  if (!latency_s) return false;
  return latency_.add(*latency_s, now_s);
}

std::optional<uint64_t> ConsoleCore::controller() const {
  if (!holder_) return std::nullopt;
  return holder_->client;
}

std::vector<uint64_t> ConsoleCore::clientIds() const {
  std::vector<uint64_t> ids;
  for (const auto& [id, c] : clients_) ids.push_back(id);
  return ids;
}

uint64_t ConsoleCore::refusedTotal() const {
  uint64_t n = 0;
  for (const auto& [kind, count] : refusals_) n += count;
  return n;
}

}  // namespace vpsc::console
