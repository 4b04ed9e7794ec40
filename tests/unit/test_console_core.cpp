// vpsc-console's decisions without I/O (solver/console/console_core.hpp): the HTTP rules, the WebSocket
// handshake, every op of vpsc.console.v1 valid and invalid, control, the operator-input packets, the reset,
// refusals and their limits, and a seeded random session of 8 clients that must keep the invariants.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "console_core.hpp"
#include "operator_packet.hpp"
#include "vpsc/crc32.hpp"
#include "vpsc/errors.hpp"

using namespace vpsc::console;
using vpsc::http::Request;
using vpsc::http::Response;
using Json = nlohmann::json;

namespace {

const std::string kToken = "0123456789abcdef0123456789abcdef";
const std::string kPage = "<!DOCTYPE html><title>console</title>";
constexpr int64_t kWall0 = 1797219135000000000;  // ns since the epoch: a December 2026 afternoon

ConsoleOptions options() {
  ConsoleOptions o;
  o.token = kToken;
  o.console_name = "vpsc-console@laptop";
  o.pair_name = "ur5_pair";
  return o;
}

std::vector<WebAsset> assets() {
  return {webAsset("/index.html", kPage), webAsset("/console.js", "export const x = 1;\n"),
          webAsset("/console.css", "body { color: black; }\n"), webAsset("/favicon.svg", "<svg/>"),
          webAsset("/overlay.js", "export {};\n")};
}

Request get(const std::string& target, std::vector<std::pair<std::string, std::string>> headers = {},
            const std::string& method = "GET") {
  Request r;
  r.method = method;
  r.target = target;
  r.headers = std::move(headers);
  r.remote = "127.0.0.1:50000";
  r.tls = true;
  return r;
}

std::pair<std::string, std::string> cookie(const std::string& token) {
  return {"cookie", "theme=dark; vpsc_console_token=" + token};
}

// The texts queued for one client, parsed.
std::vector<Json> textsTo(const Outbox& out, uint64_t client) {
  std::vector<Json> v;
  for (const Outbox::Text& t : out.texts) {
    if (t.client == client) v.push_back(Json::parse(t.json));
  }
  return v;
}

std::vector<Json> ofOp(const Outbox& out, uint64_t client, const std::string& op) {
  std::vector<Json> v;
  for (const Json& j : textsTo(out, client)) {
    if (j.at("op") == op) v.push_back(j);
  }
  return v;
}

// The kind of the one refusal queued for `client` ("" when none; fails when several).
std::string refusedKind(const Outbox& out, uint64_t client) {
  const auto r = ofOp(out, client, "refused");
  EXPECT_LE(r.size(), 1u);
  return r.empty() ? "" : r[0].at("kind").get<std::string>();
}

vpsc::input::OperatorSample sample(uint32_t sequence) {
  vpsc::input::OperatorSample s;
  s.sequence = sequence;
  s.sender_time_ns = 1797219135324393934ull;
  s.controllers[0] = {true, 1u, {0.2, 1.0, -0.3}, {0.0, 0.0, 0.0, 1.0}};
  s.controllers[1] = {true, 6u, {-0.2, 0.9, -0.25}, {0.5, 0.5, 0.5, 0.5}};
  return s;
}

std::string packet(uint32_t sequence) {
  const auto p = vpsc::input::encodePacket(sample(sequence));
  return std::string(reinterpret_cast<const char*>(p.data()), p.size());
}

void fixCrc(std::string* p) {
  const uint32_t crc = vpsc::crc32(reinterpret_cast<const uint8_t*>(p->data()), 152);
  for (int i = 0; i < 4; ++i) (*p)[152 + static_cast<size_t>(i)] = static_cast<char>((crc >> (8 * i)) & 0xffu);
}

// A core with clients already open, on a clock the test moves.
struct Session {
  ConsoleCore core;
  double now = 100.0;
  int64_t wall = kWall0;
  Outbox out;

  explicit Session(ConsoleOptions o = options()) : core(std::move(o), assets()) {}
  Outbox& open(uint64_t id) {
    out.clear();
    core.open(id, "127.0.0.1:" + std::to_string(50000 + id), now, wall, &out);
    return out;
  }
  Outbox& text(uint64_t id, const std::string& t) {
    out.clear();
    core.text(id, t, now, wall, &out);
    return out;
  }
  Outbox& binary(uint64_t id, const std::string& b) {
    out.clear();
    core.binary(id, b, now, wall, &out);
    return out;
  }
  Outbox& close(uint64_t id) {
    out.clear();
    core.close(id, now, wall, &out);
    return out;
  }
  void advance(double s) {
    now += s;
    wall += static_cast<int64_t>(s * 1e9);
  }
};

}  // namespace

// ---------------------------------------------------------------------------------------------------------
// Options and assets

TEST(ConsoleOptions, TheTokenMustBe32LowercaseHexCharacters) {
  for (const std::string& bad : {std::string("0123456789abcdef0123456789abcde"),     // 31
                                std::string("0123456789abcdef0123456789abcdef0"),  // 33
                                std::string("0123456789ABCDEF0123456789ABCDEF"),   // uppercase
                                std::string("0123456789abcdef0123456789abcdeg"),   // not hex
                                std::string("")}) {
    ConsoleOptions o = options();
    o.token = bad;
    try {
      ConsoleCore core(o, assets());
      FAIL() << "accepted the token '" << bad << "'";
    } catch (const vpsc::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("token: "), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("lowercase hex"), std::string::npos) << e.what();
      if (!bad.empty() && bad.size() == 32) {
        EXPECT_EQ(std::string(e.what()).find(bad), std::string::npos) << "the error repeats the secret";
      }
    }
  }
  EXPECT_NO_THROW(ConsoleCore(options(), assets()));
}

TEST(ConsoleOptions, LimitsOutOfRangeNameTheOption) {
  const auto refused = [](void (*change)(ConsoleOptions&), const std::string& name) {
    ConsoleOptions o = options();
    change(o);
    try {
      ConsoleCore core(o, assets());
      ADD_FAILURE() << name << " accepted";
    } catch (const vpsc::ConfigError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(name + ":", 0), 0u) << e.what();
    }
  };
  refused([](ConsoleOptions& o) { o.max_clients = 0; }, "max_clients");
  refused([](ConsoleOptions& o) { o.max_clients = 65; }, "max_clients");
  refused([](ConsoleOptions& o) { o.max_text_frame_bytes = 100; }, "max_text_frame_bytes");
  refused([](ConsoleOptions& o) { o.max_packet_rate_hz = 0.0; }, "max_packet_rate_hz");
  refused([](ConsoleOptions& o) { o.max_packet_rate_hz = 0.5; }, "max_packet_rate_hz");
  refused([](ConsoleOptions& o) { o.max_packet_rate_hz = std::nan(""); }, "max_packet_rate_hz");
  refused([](ConsoleOptions& o) { o.restart_after_s = -1.0; }, "restart_after_s");
  refused([](ConsoleOptions& o) { o.input_timeout_ms = 0; }, "input_timeout_ms");
  refused([](ConsoleOptions& o) { o.console_name = ""; }, "console_name");
  refused([](ConsoleOptions& o) { o.pair_name = ""; }, "pair_name");
}

TEST(ConsoleOptions, AssetsNeedThePageDistinctPathsAndAType) {
  const auto refusedWith = [](std::vector<WebAsset> a, const std::string& what) {
    try {
      ConsoleCore core(options(), std::move(a));
      ADD_FAILURE() << "accepted: " << what;
    } catch (const vpsc::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  refusedWith({webAsset("/console.js", "")}, "no \"/index.html\"");
  refusedWith({webAsset("/index.html", ""), webAsset("/index.html", "")}, "given twice");
  refusedWith({webAsset("/index.html", ""), WebAsset{"console.js", "text/javascript", ""}}, "starts with '/'");
  refusedWith({webAsset("/index.html", ""), WebAsset{"/a.js?x", "text/javascript", ""}}, "no '?'");
  refusedWith({webAsset("/index.html", ""), WebAsset{"/a.js", "", ""}}, "empty content type");
  refusedWith({webAsset("/index.html", ""), WebAsset{"/ws", "text/plain", ""}}, "reserved");
}

TEST(ConsoleHttp, ContentTypesByExtension) {
  EXPECT_EQ(contentTypeFor("/index.html"), "text/html; charset=utf-8");
  EXPECT_EQ(contentTypeFor("/console.js"), "text/javascript; charset=utf-8");
  EXPECT_EQ(contentTypeFor("/xr.mjs"), "text/javascript; charset=utf-8");
  EXPECT_EQ(contentTypeFor("/console.css"), "text/css; charset=utf-8");
  EXPECT_EQ(contentTypeFor("/favicon.svg"), "image/svg+xml");
  EXPECT_EQ(contentTypeFor("/a.PNG"), "image/png");
  for (const char* bad : {"/a.exe", "/noext", "/dir.js/file"}) {
    EXPECT_THROW(contentTypeFor(bad), vpsc::ConfigError) << bad;
  }
  // Served with the asset's type.
  ConsoleCore core(options(), assets());
  EXPECT_EQ(core.http(get("/console.css", {cookie(kToken)})).header("content-type"), "text/css; charset=utf-8");
  EXPECT_EQ(core.http(get("/console.js", {cookie(kToken)})).header("content-type"),
            "text/javascript; charset=utf-8");
  EXPECT_EQ(core.http(get("/favicon.svg", {cookie(kToken)})).header("content-type"), "image/svg+xml");
  EXPECT_EQ(core.http(get("/", {cookie(kToken)})).header("content-type"), "text/html; charset=utf-8");
}

// ---------------------------------------------------------------------------------------------------------
// HTTP

namespace {

void expectSecurityHeaders(const Response& r) {
  EXPECT_EQ(r.header("cache-control"), "no-store") << r.status;
  EXPECT_EQ(r.header("x-content-type-options"), "nosniff") << r.status;
  EXPECT_EQ(r.header("referrer-policy"), "no-referrer") << r.status;
  EXPECT_EQ(r.header("content-security-policy"),
            "default-src 'self'; img-src 'self' blob:; connect-src 'self'; style-src 'self'; script-src 'self'; "
            "frame-ancestors 'none'")
      << r.status;
  EXPECT_FALSE(r.header("content-type").empty()) << r.status;
}

}  // namespace

TEST(ConsoleHttp, ThePageWithTheRightTokenSetsTheCookie) {
  ConsoleCore core(options(), assets());
  const Response r = core.http(get("/?token=" + kToken));
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(r.body, kPage);
  EXPECT_EQ(r.header("content-type"), "text/html; charset=utf-8");
  EXPECT_EQ(r.header("set-cookie"), "vpsc_console_token=" + kToken + "; Path=/; Secure; HttpOnly; SameSite=Strict");
  expectSecurityHeaders(r);
  // /index.html is the same page; any asset with ?token= sets the cookie too.
  EXPECT_EQ(core.http(get("/index.html?token=" + kToken)).body, kPage);
  EXPECT_FALSE(core.http(get("/console.js?token=" + kToken)).header("set-cookie").empty());
}

TEST(ConsoleHttp, TheCookieAloneServesEveryAssetWithoutSettingItAgain) {
  ConsoleCore core(options(), assets());
  for (const char* path : {"/", "/index.html", "/console.js", "/console.css", "/favicon.svg", "/overlay.js"}) {
    const Response r = core.http(get(path, {cookie(kToken)}));
    EXPECT_EQ(r.status, 200) << path;
    EXPECT_TRUE(r.header("set-cookie").empty()) << path;
    expectSecurityHeaders(r);
  }
  EXPECT_EQ(core.http(get("/console.js", {cookie(kToken)})).body, "export const x = 1;\n");
}

TEST(ConsoleHttp, AWrongShortOrUppercaseTokenIs401WithThePageToOpen) {
  ConsoleCore core(options(), assets());
  std::string upper = kToken;
  for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  const std::string wrong = "fedcba9876543210fedcba9876543210";
  for (const std::string& t : {wrong, kToken.substr(0, 31), upper, kToken + "0", std::string("")}) {
    for (const Request& req : {get("/?token=" + t), get("/", {cookie(t)}), get("/console.js?token=" + t),
                               get("/console.js", {cookie(t)})}) {
      const Response r = core.http(req);
      EXPECT_EQ(r.status, 401) << req.target << " token '" << t << "'";
      EXPECT_NE(r.body.find("https://HOST:PORT/?token="), std::string::npos) << r.body;
      EXPECT_NE(r.body.find("vpsc-console"), std::string::npos);
      EXPECT_EQ(r.header("content-type"), "text/html; charset=utf-8");
      EXPECT_TRUE(r.header("set-cookie").empty());
      EXPECT_EQ(r.body.find(kToken), std::string::npos) << "the 401 page holds the token";
      expectSecurityHeaders(r);
    }
  }
  // No token at all.
  EXPECT_EQ(core.http(get("/")).status, 401);
  EXPECT_EQ(core.http(get("/console.js")).status, 401);
}

TEST(ConsoleHttp, CookieOrQueryEitherWillDoButARepeatedQueryTokenIsNobodys) {
  ConsoleCore core(options(), assets());
  const std::string wrong = "fedcba9876543210fedcba9876543210";
  // A stale bookmark's wrong ?token= with the right cookie: served, no cookie set (the query's is wrong).
  Response r = core.http(get("/?token=" + wrong, {cookie(kToken)}));
  EXPECT_EQ(r.status, 200);
  EXPECT_TRUE(r.header("set-cookie").empty());
  // The right ?token= with a stale cookie: served and the cookie replaced.
  r = core.http(get("/?token=" + kToken, {cookie(wrong)}));
  EXPECT_EQ(r.status, 200);
  EXPECT_FALSE(r.header("set-cookie").empty());
  EXPECT_EQ(core.http(get("/?token=" + kToken + "&token=" + kToken)).status, 401);
  EXPECT_EQ(core.http(get("/?token=" + kToken + "&token=" + wrong)).status, 401);
  // Another cookie of that name's prefix is not it.
  EXPECT_EQ(core.http(get("/", {{"cookie", "vpsc_console_token_old=" + kToken}})).status, 401);
}

TEST(ConsoleHttp, HeadIsTheGetResponseForTheServerToSendWithoutItsBody) {
  ConsoleCore core(options(), assets());
  for (const char* path : {"/", "/console.js", "/nope"}) {
    const Response g = core.http(get(path, {cookie(kToken)}));
    const Response h = core.http(get(path, {cookie(kToken)}, "HEAD"));
    EXPECT_EQ(h.status, g.status) << path;
    EXPECT_EQ(h.headers, g.headers) << path;
    // web::WebHandlers::on_http: the server sends a HEAD's headers only, with Content-Length of this body.
    EXPECT_EQ(h.body, g.body) << path;
  }
  EXPECT_EQ(core.http(get("/", {}, "HEAD")).status, 401);
}

TEST(ConsoleHttp, MethodsOtherThanGetAndHeadAre405) {
  ConsoleCore core(options(), assets());
  for (const char* m : {"POST", "PUT", "DELETE", "OPTIONS", "PATCH", "get", "TRACE", ""}) {
    const Response r = core.http(get("/?token=" + kToken, {cookie(kToken)}, m));
    EXPECT_EQ(r.status, 405) << m;
    EXPECT_EQ(r.header("allow"), "GET, HEAD");
    EXPECT_TRUE(r.header("set-cookie").empty());
    expectSecurityHeaders(r);
  }
  // Without a token too: the method is judged first, and says nothing about the token.
  EXPECT_EQ(core.http(get("/", {}, "POST")).status, 405);
}

TEST(ConsoleHttp, AnUnknownPathIs404OnlyWithAValidToken) {
  ConsoleCore core(options(), assets());
  for (const char* path : {"/nope", "/console.js/", "/console%2Ejs", "/../index.html", "//index.html",
                           "/index.htm", "/CONSOLE.JS"}) {
    const Response r = core.http(get(path, {cookie(kToken)}));
    EXPECT_EQ(r.status, 404) << path;
    expectSecurityHeaders(r);
    EXPECT_EQ(core.http(get(path)).status, 401) << path << ": an unknown path without a token says nothing";
  }
  // Not a path at all.
  for (const char* target : {"*", "http://localhost/index.html", ""}) {
    EXPECT_EQ(core.http(get(target, {cookie(kToken)})).status, 400) << target;
  }
  // /ws without an upgrade.
  const Response ws = core.http(get("/ws", {cookie(kToken)}));
  EXPECT_EQ(ws.status, 426);
  EXPECT_NE(ws.body.find("vpsc.console.v1"), std::string::npos);
  expectSecurityHeaders(ws);
}

// ---------------------------------------------------------------------------------------------------------
// The WebSocket handshake

namespace {

Request upgrade(const std::string& target, std::vector<std::pair<std::string, std::string>> headers) {
  Request r = get(target, std::move(headers));
  r.headers.emplace_back("upgrade", "websocket");
  r.headers.emplace_back("connection", "Upgrade");
  return r;
}

const std::vector<std::string> kOffered = {kSubprotocol};

}  // namespace

TEST(ConsoleHandshake, TheTokenInTheCookieOrTheQuerySelectsTheSubprotocol) {
  ConsoleCore core(options(), assets());
  std::string selected;
  Response refusal;
  EXPECT_TRUE(core.judgeHandshake(upgrade("/ws", {cookie(kToken)}), kOffered, &selected, &refusal));
  EXPECT_EQ(selected, "vpsc.console.v1");
  selected.clear();
  EXPECT_TRUE(core.judgeHandshake(upgrade("/ws?token=" + kToken, {}), kOffered, &selected, &refusal));
  EXPECT_EQ(selected, "vpsc.console.v1");
  // Among others, in any place of the client's list.
  EXPECT_TRUE(core.judgeHandshake(upgrade("/ws", {cookie(kToken)}), {"x.v2", kSubprotocol}, &selected, &refusal));
  EXPECT_TRUE(core.refusalCounts().empty());
}

TEST(ConsoleHandshake, NoTokenIs401CountedAsToken) {
  ConsoleCore core(options(), assets());
  std::string selected;
  Response refusal;
  Outbox out;
  EXPECT_FALSE(core.judgeHandshake(upgrade("/ws", {}), kOffered, &selected, &refusal, &out));
  EXPECT_EQ(refusal.status, 401);
  expectSecurityHeaders(refusal);
  EXPECT_FALSE(core.judgeHandshake(upgrade("/ws?token=" + kToken.substr(1), {}), kOffered, &selected, &refusal,
                                   &out));
  EXPECT_TRUE(selected.empty());
  EXPECT_EQ(core.refusalCounts().at("token"), 2u);
  ASSERT_EQ(out.log.size(), 1u) << "the first of a kind is logged, the rest counted";
  EXPECT_NE(out.log[0].text.find("token"), std::string::npos);
  EXPECT_NE(out.log[0].text.find("127.0.0.1:50000"), std::string::npos);
}

TEST(ConsoleHandshake, AMissingOriginIsAcceptedAWrongOneIs403) {
  ConsoleCore core(options(), assets());
  std::string selected;
  Response refusal;
  const auto judge = [&](std::vector<std::pair<std::string, std::string>> h) {
    h.push_back(cookie(kToken));
    return core.judgeHandshake(upgrade("/ws", std::move(h)), kOffered, &selected, &refusal);
  };
  // No Origin (a non-browser client): nothing to check.
  EXPECT_TRUE(judge({{"host", "localhost:8443"}}));
  EXPECT_TRUE(judge({{"host", "localhost:8443"}, {"origin", "https://localhost:8443"}}));
  EXPECT_TRUE(judge({{"host", "LocalHost:8443"}, {"origin", "https://localhost:8443"}}));
  EXPECT_TRUE(judge({{"host", "192.168.1.20:8443"}, {"origin", "https://192.168.1.20:8443"}}));
  for (const auto& [host, origin] : std::vector<std::pair<std::string, std::string>>{
           {"localhost:8443", "https://evil.example"},
           {"localhost:8443", "http://localhost:8443"},   // the scheme is part of the origin
           {"localhost:8443", "https://localhost:8444"},  // and the port
           {"localhost:8443", "https://localhost"},
           {"localhost:8443", "null"},  // a sandboxed or file: page
           {"localhost:8443", ""},
           {"", "https://"},  // no Host to compare with
       }) {
    EXPECT_FALSE(judge({{"host", host}, {"origin", origin}})) << origin;
    EXPECT_EQ(refusal.status, 403) << origin;
    expectSecurityHeaders(refusal);
  }
  EXPECT_EQ(core.refusalCounts().at("origin"), 7u);
  // A console serving plain HTTP (tests only) expects an http:// origin.
  ConsoleOptions plain = options();
  plain.tls = false;
  ConsoleCore http_core(plain, assets());
  EXPECT_TRUE(http_core.judgeHandshake(
      upgrade("/ws", {cookie(kToken), {"host", "localhost:80"}, {"origin", "http://localhost:80"}}), kOffered,
      &selected, &refusal));
  EXPECT_FALSE(http_core.judgeHandshake(
      upgrade("/ws", {cookie(kToken), {"host", "localhost:80"}, {"origin", "https://localhost:80"}}), kOffered,
      &selected, &refusal));
}

TEST(ConsoleHandshake, AnotherSubprotocolIs400NamingTheOneWanted) {
  ConsoleCore core(options(), assets());
  std::string selected;
  Response refusal;
  for (const std::vector<std::string>& offered :
       {std::vector<std::string>{}, {"foxglove.sdk.v1"}, {"VPSC.CONSOLE.V1"}, {"vpsc.console.v2"}}) {
    EXPECT_FALSE(core.judgeHandshake(upgrade("/ws", {cookie(kToken)}), offered, &selected, &refusal));
    EXPECT_EQ(refusal.status, 400);
    EXPECT_NE(refusal.body.find("'vpsc.console.v1'"), std::string::npos) << refusal.body;
    expectSecurityHeaders(refusal);
  }
  EXPECT_NE(refusal.body.find("'vpsc.console.v2'"), std::string::npos) << "says what was offered";
  EXPECT_EQ(core.refusalCounts().at("subprotocol"), 4u);
}

TEST(ConsoleHandshake, AnotherPathIs404NotCounted) {
  ConsoleCore core(options(), assets());
  std::string selected;
  Response refusal;
  EXPECT_FALSE(core.judgeHandshake(upgrade("/", {cookie(kToken)}), kOffered, &selected, &refusal));
  EXPECT_EQ(refusal.status, 404);
  EXPECT_FALSE(core.judgeHandshake(upgrade("/ws/", {cookie(kToken)}), kOffered, &selected, &refusal));
  EXPECT_TRUE(core.refusalCounts().empty());
}

TEST(ConsoleHandshake, AtMostMaxClientsAtOnce) {
  ConsoleOptions o = options();
  o.max_clients = 2;
  Session s(o);
  std::string selected;
  Response refusal;
  s.open(1);
  s.open(2);
  EXPECT_FALSE(s.core.judgeHandshake(upgrade("/ws", {cookie(kToken)}), kOffered, &selected, &refusal));
  EXPECT_EQ(refusal.status, 503);
  EXPECT_NE(refusal.body.find("at most 2 clients"), std::string::npos);
  // Two handshakes judged before either opened: the one past the limit is closed as it opens.
  Outbox& out = s.open(3);
  ASSERT_EQ(out.closes.size(), 1u);
  EXPECT_EQ(out.closes[0].client, 3u);
  EXPECT_EQ(out.closes[0].code, kCloseTryAgainLater);
  EXPECT_TRUE(out.texts.empty());
  EXPECT_EQ(s.core.clients(), 2u);
  EXPECT_EQ(s.core.refusalCounts().at("max_clients"), 2u);
  s.close(3);  // the server reports it gone: nothing to do
  EXPECT_EQ(s.core.clients(), 2u);
  s.close(1);
  EXPECT_TRUE(s.core.judgeHandshake(upgrade("/ws", {cookie(kToken)}), kOffered, &selected, &refusal));
}

// ---------------------------------------------------------------------------------------------------------
// Opening, hello, ping

TEST(ConsoleProtocol, OpenSendsHelloAndTheControlState) {
  Session s;
  Outbox& out = s.open(3);
  const auto t = textsTo(out, 3);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[0], Json::parse(R"({"op":"hello","protocol":"vpsc.console.v1","clientId":3,
    "console":"vpsc-console@laptop","serverTimeNs":1797219135000000000,"pair":"ur5_pair","inputTimeoutMs":250})"));
  EXPECT_EQ(t[1], Json::parse(R"({"op":"control","holder":null,"you":false})"));
  EXPECT_EQ(s.core.clients(), 1u);
  EXPECT_EQ(s.core.clientIds(), std::vector<uint64_t>{3});
  EXPECT_THROW(s.open(3), std::logic_error);
}

TEST(ConsoleProtocol, PingIsAnsweredWithItsTimeEchoed) {
  Session s;
  s.open(1);
  s.advance(1.5);
  for (const char* time : {"1797219135123.456", "0", "-5", "1e3", "18446744073709551615"}) {
    Outbox& out = s.text(1, std::string(R"({"op":"ping","clientTimeMs":)") + time + "}");
    const auto pong = ofOp(out, 1, "pong");
    ASSERT_EQ(pong.size(), 1u) << time;
    EXPECT_EQ(pong[0].at("clientTimeMs"), Json::parse(time));
    EXPECT_EQ(pong[0].at("serverTimeNs"), s.wall);
    EXPECT_EQ(pong[0].size(), 3u);
  }
}

TEST(ConsoleProtocol, EveryBadFrameIsRefusedByKindNamingTheProblem) {
  Session s;
  s.open(1);
  struct Case {
    std::string frame;
    std::string what;
    std::string kind;
    std::string why_holds;
  };
  const std::vector<Case> cases = {
      {"{", "text", "json", "not valid JSON"},
      {"", "text", "json", "not valid JSON"},
      {"\xff\xfe", "text", "json", "not valid JSON"},
      {R"({"op":"ping","clientTimeMs":1} x)", "text", "json", "not valid JSON"},
      {"[1,2]", "text", "json", "an array"},
      {"42", "text", "json", "an integer"},
      {R"("ping")", "text", "json", "a string"},
      {"{}", "text", "unknown_op", "no 'op'"},
      {R"({"op":7})", "text", "unknown_op", "'op' is an integer 7"},
      {R"({"op":null})", "text", "unknown_op", "'op' is null"},
      {R"({"op":"subscribe"})", "subscribe", "unknown_op", "unknown op \"subscribe\""},
      {R"({"op":"Ping","clientTimeMs":1})", "Ping", "unknown_op", "unknown op"},
      {R"({"op":"ping"})", "ping", "bad_member", "without 'clientTimeMs'"},
      {R"({"op":"ping","clientTimeMs":"1"})", "ping", "bad_member", "'clientTimeMs' is a string"},
      {R"({"op":"ping","clientTimeMs":true})", "ping", "bad_member", "a boolean"},
      {R"({"op":"ping","clientTimeMs":1,"id":2})", "ping", "bad_member", "unknown member \"id\""},
      {R"({"op":"takeControl","force":true})", "takeControl", "bad_member", "none but op"},
      {R"({"op":"hello"})", "hello", "bad_member", "without 'name'"},
      {R"({"op":"hello","name":5})", "hello", "bad_member", "'name' is an integer"},
      {R"({"op":"hello","name":""})", "hello", "bad_member", "empty or blank"},
      {R"({"op":"hello","name":"   "})", "hello", "bad_member", "empty or blank"},
      {R"({"op":"hello","name":"a\u0007b"})", "hello", "bad_member", "control character"},
      {R"({"op":"hello","name":"line\nbreak"})", "hello", "bad_member", "control character"},
      {R"({"op":"hello","name":"tab\t"})", "hello", "bad_member", "control character"},
      {R"({"op":"hello","name":"c1\u009b"})", "hello", "bad_member", "control character"},
      {R"({"op":"hello","name":"del\u007f"})", "hello", "bad_member", "control character"},
      {R"({"op":"hello","name":"\u202eevil"})", "hello", "bad_member", "bidirectional"},
      {R"({"op":"hello","name":"\u2028"})", "hello", "bad_member", "line separator"},
      {R"({"op":"hello","name":")" + std::string(41, 'a') + R"("})", "hello", "bad_member", "41 characters"},
      {std::string(4097, ' '), "text", "oversized_text", "4097 bytes"},
  };
  for (const Case& c : cases) {
    Outbox& out = s.text(1, c.frame);
    const auto r = ofOp(out, 1, "refused");
    ASSERT_EQ(r.size(), 1u) << c.frame;
    EXPECT_EQ(r[0].at("what"), c.what) << c.frame;
    EXPECT_EQ(r[0].at("kind"), c.kind) << c.frame;
    EXPECT_NE(r[0].at("why").get<std::string>().find(c.why_holds), std::string::npos)
        << c.frame << ": " << r[0].at("why");
    EXPECT_EQ(r[0].size(), 4u);
    EXPECT_TRUE(out.operator_inputs.empty() && out.safety_resets.empty());
    s.advance(0.25);  // within the answers' rate
    s.text(1, R"({"op":"ping","clientTimeMs":1})");  // and never 20 in a row
  }
  uint64_t total = 0;
  for (const auto& [kind, n] : s.core.refusalCounts()) {
    EXPECT_NE(std::find(refusalKinds().begin(), refusalKinds().end(), kind), refusalKinds().end()) << kind;
    total += n;
  }
  EXPECT_EQ(total, cases.size());
  EXPECT_EQ(s.core.refusedTotal(), cases.size());
  EXPECT_EQ(s.core.refusalCounts().at("bad_member"), 17u);
}

TEST(ConsoleProtocol, ATextFrameAtTheLimitIsParsed) {
  Session s;
  s.open(1);
  std::string frame = R"({"op":"ping","clientTimeMs":1})";
  frame += std::string(4096 - frame.size(), ' ');  // JSON allows blanks after the value
  EXPECT_EQ(ofOp(s.text(1, frame), 1, "pong").size(), 1u);
  EXPECT_EQ(refusedKind(s.text(1, frame + " "), 1), "oversized_text");
}

TEST(ConsoleProtocol, HelloNamesTheClientUpToFortyCharacters) {
  Session s;
  s.open(1);
  s.open(2);
  // 40 characters, many of them two or three bytes.
  const std::string name = "Zoë Ångström-Nakamura 中村 ✓ operator xxyy";
  ASSERT_EQ(name.size(), 49u);  // 40 characters
  Outbox& hello = s.text(1, Json{{"op", "hello"}, {"name", name}}.dump());
  EXPECT_TRUE(ofOp(hello, 1, "refused").empty());
  s.text(1, R"({"op":"takeControl"})");
  const auto control = ofOp(s.out, 2, "control");
  ASSERT_EQ(control.size(), 1u);
  EXPECT_EQ(control[0].at("holder").at("name"), name);
  // 41 of them are one too many.
  EXPECT_EQ(refusedKind(s.text(2, Json{{"op", "hello"}, {"name", name + "x"}}.dump()), 2), "bad_member");
}

// ---------------------------------------------------------------------------------------------------------
// Control

TEST(ConsoleControl, TakingFreeControlTellsEveryClient) {
  Session s;
  s.open(1);
  s.open(2);
  s.text(1, R"({"op":"hello","name":"Alice"})");
  s.advance(2.0);
  Outbox& out = s.text(1, R"({"op":"takeControl"})");
  for (uint64_t id : {1u, 2u}) {
    const auto c = ofOp(out, id, "control");
    ASSERT_EQ(c.size(), 1u);
    EXPECT_EQ(c[0].at("you"), id == 1);
    EXPECT_EQ(c[0].at("holder").at("clientId"), 1);
    EXPECT_EQ(c[0].at("holder").at("name"), "Alice");
    EXPECT_EQ(c[0].at("holder").at("remote"), "127.0.0.1:50001");
    EXPECT_EQ(c[0].at("holder").at("sinceNs"), s.wall);
  }
  EXPECT_EQ(s.core.controller(), std::optional<uint64_t>(1));
  ASSERT_FALSE(out.log.empty());
  EXPECT_NE(out.log.back().text.find("control: taken by client 1 'Alice'"), std::string::npos);
  // Taking it again changes nothing: the state to it alone.
  Outbox& again = s.text(1, R"({"op":"takeControl"})");
  EXPECT_EQ(ofOp(again, 1, "control").size(), 1u);
  EXPECT_TRUE(textsTo(again, 2).empty());
  EXPECT_EQ(ofOp(again, 1, "control")[0].at("holder").at("sinceNs"), s.wall);
  // A client that opens later hears who holds it.
  const auto late = ofOp(s.open(3), 3, "control");
  ASSERT_EQ(late.size(), 1u);
  EXPECT_EQ(late[0].at("holder").at("clientId"), 1);
  EXPECT_EQ(late[0].at("you"), false);
}

TEST(ConsoleControl, ASecondClientIsRefusedWithTheHolderNamed) {
  Session s;
  s.open(1);
  s.open(2);
  s.text(1, R"({"op":"hello","name":"Alice"})");
  s.text(1, R"({"op":"takeControl"})");
  Outbox& out = s.text(2, R"({"op":"takeControl"})");
  const auto r = ofOp(out, 2, "refused");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].at("what"), "takeControl");
  EXPECT_EQ(r[0].at("kind"), "control_held");
  EXPECT_NE(r[0].at("why").get<std::string>().find("client 1 'Alice' from 127.0.0.1:50001 has control"),
            std::string::npos);
  EXPECT_TRUE(textsTo(out, 1).empty());
  EXPECT_EQ(s.core.controller(), std::optional<uint64_t>(1));
  // Releasing what it does not hold is no error: it is told the state.
  Outbox& rel = s.text(2, R"({"op":"releaseControl"})");
  EXPECT_TRUE(ofOp(rel, 2, "refused").empty());
  EXPECT_EQ(ofOp(rel, 2, "control").size(), 1u);
  EXPECT_EQ(s.core.controller(), std::optional<uint64_t>(1));
}

TEST(ConsoleControl, ReleaseFreesItForTheNext) {
  Session s;
  s.open(1);
  s.open(2);
  s.text(1, R"({"op":"takeControl"})");
  Outbox& out = s.text(1, R"({"op":"releaseControl"})");
  for (uint64_t id : {1u, 2u}) {
    const auto c = ofOp(out, id, "control");
    ASSERT_EQ(c.size(), 1u);
    EXPECT_TRUE(c[0].at("holder").is_null());
    EXPECT_EQ(c[0].at("you"), false);
  }
  EXPECT_FALSE(s.core.controller().has_value());
  EXPECT_EQ(refusedKind(s.text(2, R"({"op":"takeControl"})"), 2), "");
  EXPECT_EQ(s.core.controller(), std::optional<uint64_t>(2));
}

TEST(ConsoleControl, TheHolderClosingFreesIt) {
  Session s;
  s.open(1);
  s.open(2);
  s.text(1, R"({"op":"takeControl"})");
  Outbox& out = s.close(1);
  const auto c = ofOp(out, 2, "control");
  ASSERT_EQ(c.size(), 1u);
  EXPECT_TRUE(c[0].at("holder").is_null());
  EXPECT_TRUE(textsTo(out, 1).empty()) << "nothing to a closed client";
  EXPECT_FALSE(s.core.controller().has_value());
  EXPECT_EQ(s.core.clients(), 1u);
  // Its packets (late, from the server's queue) reach nothing.
  s.binary(1, packet(1));
  EXPECT_TRUE(s.out.operator_inputs.empty() && s.out.texts.empty());
  EXPECT_EQ(refusedKind(s.text(2, R"({"op":"takeControl"})"), 2), "");
}

TEST(ConsoleControl, AHolderRenamedIsToldToEveryone) {
  Session s;
  s.open(1);
  s.open(2);
  s.text(1, R"({"op":"takeControl"})");
  Outbox& out = s.text(1, R"({"op":"hello","name":"Bob"})");
  ASSERT_EQ(ofOp(out, 2, "control").size(), 1u);
  EXPECT_EQ(ofOp(out, 2, "control")[0].at("holder").at("name"), "Bob");
  EXPECT_EQ(s.core.holder()->name, "Bob");
}

TEST(ConsoleControl, ANewTenureAcceptsARestartedSequence) {
  Session s;
  s.open(1);
  s.open(2);
  s.text(1, R"({"op":"takeControl"})");
  for (uint32_t n = 1000; n < 1010; ++n) {
    s.advance(0.01);
    EXPECT_EQ(s.binary(1, packet(n)).operator_inputs.size(), 1u);
  }
  // Within the same tenure a restarted page's number is refused (within restart_after_s) ...
  s.advance(0.01);
  EXPECT_EQ(refusedKind(s.binary(1, packet(5)), 1), "jump");
  // ... but a new holder's page starts its own stream, judged afresh at once.
  s.text(1, R"({"op":"releaseControl"})");
  s.text(2, R"({"op":"takeControl"})");
  s.advance(0.01);
  Outbox& out = s.binary(2, packet(5));
  ASSERT_EQ(out.operator_inputs.size(), 1u);
  EXPECT_EQ(out.operator_inputs[0].client, 2u);
  // And the first holder again: a new tenure too.
  s.text(2, R"({"op":"releaseControl"})");
  s.text(1, R"({"op":"takeControl"})");
  s.advance(0.01);
  EXPECT_EQ(s.binary(1, packet(3)).operator_inputs.size(), 1u);
}

// ---------------------------------------------------------------------------------------------------------
// Packets

TEST(ConsolePackets, APacketFromTheEncoderIsPublishedAsItsSample) {
  Session s;
  s.open(1);
  s.text(1, R"({"op":"takeControl"})");
  s.advance(0.5);
  Outbox& out = s.binary(1, packet(77));
  ASSERT_EQ(out.operator_inputs.size(), 1u);
  const Outbox::OperatorInput& in = out.operator_inputs[0];
  const auto expected = sample(77);
  EXPECT_EQ(in.stamp_ns, s.wall);
  EXPECT_EQ(in.client, 1u);
  EXPECT_EQ(in.sample.sequence, 77u);
  EXPECT_EQ(in.sample.sender_time_ns, expected.sender_time_ns);
  for (int c = 0; c < 2; ++c) {
    EXPECT_EQ(in.sample.controllers[c].tracking_valid, expected.controllers[c].tracking_valid);
    EXPECT_EQ(in.sample.controllers[c].buttons, expected.controllers[c].buttons);
    EXPECT_EQ(std::memcmp(in.sample.controllers[c].position, expected.controllers[c].position, 24), 0);
    EXPECT_EQ(std::memcmp(in.sample.controllers[c].orientation, expected.controllers[c].orientation, 32), 0);
  }
  EXPECT_TRUE(out.texts.empty()) << "an accepted packet is not answered";
  EXPECT_EQ(s.core.accepted(), 1u);
}

TEST(ConsolePackets, EachDecodeErrorIsRefusedByItsKind) {
  Session s;
  s.open(1);
  s.text(1, R"({"op":"takeControl"})");
  const std::string good = packet(1);
  std::string magic = good;
  magic[0] = 'X';
  fixCrc(&magic);
  std::string version = good;
  version[4] = 2;
  fixCrc(&version);
  std::string crc = good;
  crc[100] = static_cast<char>(crc[100] ^ 1);
  std::string flags = good;
  flags[6] = 1;
  fixCrc(&flags);
  std::string buttons = good;
  buttons[24 + 4] = 8;  // bit 3: reserved
  fixCrc(&buttons);
  std::string tracking = good;
  tracking[24] = 2;
  fixCrc(&tracking);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {good.substr(0, 155), "truncated"}, {good + "x", "oversized"}, {"", "truncated"}, {magic, "magic"},
      {version, "version"},              {crc, "crc"},              {flags, "field"},  {buttons, "field"},
      {tracking, "field"},
  };
  for (const auto& [bytes, kind] : cases) {
    s.advance(0.3);
    Outbox& out = s.binary(1, bytes);
    const auto r = ofOp(out, 1, "refused");
    ASSERT_EQ(r.size(), 1u) << kind;
    EXPECT_EQ(r[0].at("what"), "packet");
    EXPECT_EQ(r[0].at("kind"), kind);
    EXPECT_FALSE(r[0].at("why").get<std::string>().empty());
    EXPECT_TRUE(out.operator_inputs.empty()) << kind;
  }
  EXPECT_EQ(s.core.refusalCounts().at("field"), 3u);
  EXPECT_EQ(s.core.refusalCounts().at("truncated"), 2u);
  EXPECT_EQ(s.core.accepted(), 0u);
  // The stream is untouched by them: the good packet goes through.
  EXPECT_EQ(s.binary(1, good).operator_inputs.size(), 1u);
}

TEST(ConsolePackets, DuplicatesReorderedAndJumpsAreRefused) {
  Session s;
  s.open(1);
  s.text(1, R"({"op":"takeControl"})");
  for (uint32_t n : {10u, 11u, 12u}) {
    s.advance(0.01);
    ASSERT_EQ(s.binary(1, packet(n)).operator_inputs.size(), 1u);
  }
  s.advance(0.01);
  EXPECT_EQ(refusedKind(s.binary(1, packet(12)), 1), "duplicate");
  s.advance(0.01);
  EXPECT_EQ(refusedKind(s.binary(1, packet(11)), 1), "order");
  s.advance(0.01);
  EXPECT_EQ(refusedKind(s.binary(1, packet(5000)), 1), "jump");
  s.advance(0.01);
  EXPECT_EQ(s.binary(1, packet(14)).operator_inputs.size(), 1u) << "a gap of one is a lost packet";
  EXPECT_EQ(s.core.accepted(), 4u);
}

TEST(ConsolePackets, AViewersPacketIsRefusedAndPublishesNothing) {
  Session s;
  s.open(1);
  s.open(2);
  EXPECT_EQ(refusedKind(s.binary(2, packet(1)), 2), "not_controller") << "nobody holds control";
  EXPECT_NE(ofOp(s.out, 2, "refused")[0].at("why").get<std::string>().find("take control first"),
            std::string::npos);
  s.text(1, R"({"op":"takeControl"})");
  s.advance(0.1);
  Outbox& out = s.binary(2, packet(2));
  EXPECT_EQ(refusedKind(out, 2), "not_controller");
  EXPECT_TRUE(out.operator_inputs.empty());
  // Garbage from a viewer is the same refusal: it is not theirs to send anything.
  EXPECT_EQ(refusedKind(s.binary(2, "garbage"), 2), "not_controller");
  EXPECT_EQ(s.core.accepted(), 0u);
}

TEST(ConsolePackets, AtMostMaxPacketRateAsecond) {
  Session s;  // the default: 250 Hz
  s.open(1);
  s.text(1, R"({"op":"takeControl"})");
  uint32_t n = 1;
  // Sent as they arrive (the sender's clock advancing with the console's: none is late).
  const auto sent = [&](uint32_t sequence) {
    auto p = sample(sequence);
    p.sender_time_ns = static_cast<uint64_t>(std::llround(s.now * 1e9));
    const auto bytes = vpsc::input::encodePacket(p);
    return std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  };
  // 250 within half a second pass; the 251st is one too many in that second.
  for (int i = 0; i < 250; ++i) {
    s.advance(0.002);
    ASSERT_EQ(s.binary(1, sent(n++)).operator_inputs.size(), 1u) << i;
  }
  s.advance(0.002);
  EXPECT_EQ(refusedKind(s.binary(1, sent(n++)), 1), "rate");
  // Once the first of them is a second old, one more passes (the next number: the refused one is a gap).
  s.now = 100.0 + 0.002 + 1.0 + 1e-9;
  Outbox& out = s.binary(1, sent(n++));
  EXPECT_EQ(out.operator_inputs.size(), 1u) << refusedKind(out, 1);
  EXPECT_EQ(s.core.accepted(), 251u);
  EXPECT_EQ(s.core.refusalCounts().at("rate"), 1u);
}

TEST(ConsolePackets, TheRateLimitCountsDuplicatesToo) {
  ConsoleOptions o = options();
  o.max_packet_rate_hz = 10;
  Session s(o);
  s.open(1);
  s.text(1, R"({"op":"takeControl"})");
  ASSERT_EQ(s.binary(1, packet(1)).operator_inputs.size(), 1u);
  for (int i = 0; i < 9; ++i) {
    s.advance(0.01);
    EXPECT_EQ(refusedKind(s.binary(1, packet(1)), 1), i < 5 ? "duplicate" : "");  // answers: 5 a second
  }
  s.advance(0.01);
  s.binary(1, packet(2));
  EXPECT_TRUE(s.out.operator_inputs.empty());
  EXPECT_EQ(s.core.refusalCounts().at("rate"), 1u);
  EXPECT_EQ(s.core.refusalCounts().at("duplicate"), 9u);
}

// ---------------------------------------------------------------------------------------------------------
// The safety-gate reset

TEST(ConsoleReset, OnlyTheControllerResetsOnceConfirmedAtMostOnceASecond) {
  Session s;
  s.open(1);
  s.open(2);
  s.text(1, R"({"op":"hello","name":"Alice"})");
  EXPECT_EQ(refusedKind(s.text(1, R"({"op":"resetSafetyGate","confirm":true})"), 1), "reset_not_controller");
  s.text(1, R"({"op":"takeControl"})");
  EXPECT_EQ(refusedKind(s.text(2, R"({"op":"resetSafetyGate","confirm":true})"), 2), "reset_not_controller");
  EXPECT_NE(ofOp(s.out, 2, "refused")[0].at("why").get<std::string>().find("'Alice'"), std::string::npos);
  EXPECT_EQ(refusedKind(s.text(1, R"({"op":"resetSafetyGate","confirm":false})"), 1), "reset_unconfirmed");
  EXPECT_EQ(refusedKind(s.text(1, R"({"op":"resetSafetyGate"})"), 1), "bad_member");
  s.advance(1.0);  // past the answers' limit
  EXPECT_EQ(refusedKind(s.text(1, R"({"op":"resetSafetyGate","confirm":"yes"})"), 1), "bad_member");
  EXPECT_EQ(refusedKind(s.text(1, R"({"op":"resetSafetyGate","confirm":1})"), 1), "bad_member");
  EXPECT_EQ(s.core.resetsSent(), 0u);

  Outbox& out = s.text(1, R"({"op":"resetSafetyGate","confirm":true})");
  ASSERT_EQ(out.safety_resets.size(), 1u);
  EXPECT_EQ(out.safety_resets[0].requested_by, "vpsc-console: Alice from 127.0.0.1:50001");
  EXPECT_EQ(out.safety_resets[0].stamp_ns, s.wall);
  const auto sent = ofOp(out, 1, "resetSent");
  ASSERT_EQ(sent.size(), 1u);
  EXPECT_EQ(sent[0].at("by"), "vpsc-console: Alice from 127.0.0.1:50001");
  EXPECT_TRUE(textsTo(out, 2).empty());
  s.advance(0.5);
  EXPECT_EQ(refusedKind(s.text(1, R"({"op":"resetSafetyGate","confirm":true})"), 1), "reset_rate");
  EXPECT_TRUE(s.out.safety_resets.empty());
  s.advance(0.5);
  EXPECT_EQ(s.text(1, R"({"op":"resetSafetyGate","confirm":true})").safety_resets.size(), 1u);
  EXPECT_EQ(s.core.resetsSent(), 2u);
  EXPECT_EQ(s.core.refusalCounts().at("reset_not_controller"), 2u);
}

TEST(ConsoleReset, RequestedByFitsTheIdlStringAtACharacterBoundary) {
  Session s;
  ConsoleCore& core = s.core;
  Outbox out;
  core.open(1, "[2001:db8:85a3:8d3:1319:8a2e:370:7348]:65535", s.now, s.wall, &out);
  const std::string name = "ééééééééééééééééééééééééééééééééééééééé";  // 39 two-byte characters
  core.text(1, Json{{"op", "hello"}, {"name", name}}.dump(), s.now, s.wall, &out);
  core.text(1, R"({"op":"takeControl"})", s.now, s.wall, &out);
  out.clear();
  core.text(1, R"({"op":"resetSafetyGate","confirm":true})", s.now, s.wall, &out);
  ASSERT_EQ(out.safety_resets.size(), 1u);
  const std::string& by = out.safety_resets[0].requested_by;
  EXPECT_LE(by.size(), kMaxRequestedByBytes);
  EXPECT_GE(by.size(), kMaxRequestedByBytes - 1);
  EXPECT_EQ(by.rfind("vpsc-console: éé", 0), 0u);
  // Still valid UTF-8: nlohmann's strict dump throws on anything else.
  std::string dumped;
  EXPECT_NO_THROW(dumped = Json(by).dump());
  EXPECT_EQ(dumped.find("\\ufffd"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------------------
// Refusals: answers limited, 20 in a row close

TEST(ConsoleRefusals, AnswersAreLimitedPerClientEveryOneIsCounted) {
  Session s;
  s.open(1);
  s.open(2);
  size_t answers = 0;
  for (int i = 0; i < 10; ++i) answers += ofOp(s.text(1, "nope"), 1, "refused").size();
  EXPECT_EQ(answers, static_cast<size_t>(kMaxRefusalAnswersPerSecond));
  EXPECT_EQ(s.core.refusalCounts().at("json"), 10u);
  // Another client's answers are its own.
  EXPECT_EQ(ofOp(s.text(2, "nope"), 2, "refused").size(), 1u);
  // A second later, answered again.
  s.advance(1.0);
  EXPECT_EQ(ofOp(s.text(1, "nope"), 1, "refused").size(), 1u);
}

TEST(ConsoleRefusals, TheFirstOfEachKindIsLogged) {
  Session s;
  s.open(1);
  Outbox all;
  for (const char* frame : {"x", "y", R"({"op":"what"})", "z"}) {
    s.text(1, frame);
    for (const auto& l : s.out.log) all.log.push_back(l);
    s.advance(0.3);
  }
  ASSERT_EQ(all.log.size(), 2u);
  EXPECT_EQ(all.log[0].level, Outbox::Log::Level::kWarn);
  EXPECT_NE(all.log[0].text.find("json"), std::string::npos);
  EXPECT_NE(all.log[0].text.find("client 1"), std::string::npos);
  EXPECT_NE(all.log[0].text.find("not valid JSON"), std::string::npos);
  EXPECT_NE(all.log[1].text.find("unknown_op"), std::string::npos);
}

TEST(ConsoleRefusals, TwentyInARowCloseTheConnectionWith1008) {
  Session s;
  s.open(1);
  s.open(2);
  s.text(1, R"({"op":"takeControl"})");
  // 19, one accepted frame, 19 more: still open (not in a row).
  for (int i = 0; i < 19; ++i) EXPECT_TRUE(s.binary(1, "junk").closes.empty());
  s.text(1, R"({"op":"ping","clientTimeMs":1})");
  for (int i = 0; i < 19; ++i) EXPECT_TRUE(s.text(1, "junk").closes.empty());
  Outbox& out = s.binary(1, "junk");
  ASSERT_EQ(out.closes.size(), 1u);
  EXPECT_EQ(out.closes[0].client, 1u);
  EXPECT_EQ(out.closes[0].code, 1008);
  EXPECT_NE(out.closes[0].reason.find("20 refused frames in a row"), std::string::npos);
  EXPECT_LE(out.closes[0].reason.size(), kMaxCloseReasonBytes);
  // Its control is gone at once, and everyone else is told.
  EXPECT_FALSE(s.core.controller().has_value());
  ASSERT_EQ(ofOp(out, 2, "control").size(), 1u);
  EXPECT_TRUE(ofOp(out, 2, "control")[0].at("holder").is_null());
  // Until the server reports it closed, whatever it still sends is ignored.
  EXPECT_TRUE(s.binary(1, packet(1)).empty());
  EXPECT_TRUE(s.text(1, R"({"op":"takeControl"})").empty());
  EXPECT_FALSE(s.core.controller().has_value());
  EXPECT_EQ(s.core.clients(), 2u);
  s.close(1);
  EXPECT_EQ(s.core.clients(), 1u);
}

// ---------------------------------------------------------------------------------------------------------
// A seeded random session of 8 clients

TEST(ConsoleRandom, EightClientsNeverBreakTheInvariants) {
  ConsoleOptions o = options();
  o.max_clients = 6;  // so that the limit is hit too
  ConsoleCore core(o, assets());
  std::mt19937 rng(21);
  std::set<uint64_t> open;       // as the server sees them (opened and not closed)
  std::set<uint64_t> closing;    // asked to close by the core, not yet closed
  std::map<uint64_t, uint32_t> next_seq;
  double now = 10.0;
  int64_t wall = kWall0;
  uint64_t published = 0, refused_total_before = 0;
  const std::vector<std::string> texts = {
      R"({"op":"takeControl"})",     R"({"op":"releaseControl"})", R"({"op":"ping","clientTimeMs":5})",
      R"({"op":"hello","name":"A"})", R"({"op":"resetSafetyGate","confirm":true})",
      R"({"op":"resetSafetyGate","confirm":false})", "{", R"({"op":"x"})", std::string(5000, 'x'),
      R"({"op":"hello","name":"\u0001"})"};
  for (int step = 0; step < 30000; ++step) {
    Outbox out;
    const uint64_t id = 1 + rng() % 8;
    const int what = static_cast<int>(rng() % 100);
    now += static_cast<double>(rng() % 20) * 0.001;
    wall += 1000000 + static_cast<int64_t>(rng() % 1000);
    const std::optional<uint64_t> controller_before = core.controller();
    if (what < 4) {
      if (open.count(id) == 0) {
        core.open(id, "10.0.0." + std::to_string(id) + ":4000", now, wall, &out);
        open.insert(id);
      }
    } else if (what < 7) {
      if (open.count(id) != 0) {
        core.close(id, now, wall, &out);
        open.erase(id);
        closing.erase(id);
      }
    } else if (open.count(id) == 0) {
      continue;
    } else if (what < 45) {
      core.text(id, texts[rng() % texts.size()], now, wall, &out);
    } else {
      std::string b;
      switch (rng() % 6) {
        case 0: b = "garbage"; break;
        case 1: b = packet(next_seq[id]); break;  // a duplicate of the last
        default: b = packet(++next_seq[id]); break;
      }
      core.binary(id, b, now, wall, &out);
    }
    // At most one controller, and it is an open client that is not being closed.
    const auto controller = core.controller();
    if (controller) {
      ASSERT_TRUE(open.count(*controller) != 0) << step;
      ASSERT_TRUE(closing.count(*controller) == 0) << step;
    }
    ASSERT_LE(core.clients(), o.max_clients);
    // Only the controller's packets are published, and it held control before and after.
    for (const Outbox::OperatorInput& in : out.operator_inputs) {
      ASSERT_EQ(in.client, id) << step;
      ASSERT_EQ(controller_before, std::optional<uint64_t>(id)) << step;
      ASSERT_EQ(controller, std::optional<uint64_t>(id)) << step;
      ASSERT_EQ(in.stamp_ns, wall);
      ++published;
    }
    for (const Outbox::SafetyReset& r : out.safety_resets) {
      ASSERT_EQ(controller_before, std::optional<uint64_t>(id)) << step;
      ASSERT_LE(r.requested_by.size(), kMaxRequestedByBytes);
    }
    // Texts go to open clients only, are JSON objects with an op, and "you" is true for the holder alone.
    for (const Outbox::Text& t : out.texts) {
      ASSERT_TRUE(open.count(t.client) != 0) << step;
      const Json j = Json::parse(t.json);
      ASSERT_TRUE(j.at("op").is_string());
      if (j["op"] == "control") {
        ASSERT_EQ(j.at("you").get<bool>(), controller == t.client) << step;
        if (controller) {
          ASSERT_EQ(j.at("holder").at("clientId"), *controller);
        } else {
          ASSERT_TRUE(j.at("holder").is_null());
        }
      }
      if (j["op"] == "refused") {
        const std::string kind = j.at("kind");
        ASSERT_NE(std::find(refusalKinds().begin(), refusalKinds().end(), kind), refusalKinds().end()) << kind;
      }
    }
    for (const Outbox::Close& c : out.closes) {
      ASSERT_TRUE(c.code == kClosePolicyViolation || c.code == kCloseTryAgainLater);
      ASSERT_LE(c.reason.size(), kMaxCloseReasonBytes);
      if (c.code == kCloseTryAgainLater) {
        open.erase(c.client);  // refused at open: the core never had it
      } else {
        closing.insert(c.client);
      }
    }
    ASSERT_GE(core.refusedTotal(), refused_total_before);
    refused_total_before = core.refusedTotal();
  }
  EXPECT_EQ(core.accepted(), published);
  EXPECT_GT(published, 100u) << "the session must have published something to test";
  EXPECT_GT(core.refusalCounts().count("not_controller"), 0u);
  EXPECT_GT(core.refusalCounts().count("control_held"), 0u);
  EXPECT_GT(core.refusalCounts().count("max_clients"), 0u);
}

// ---------------------------------------------------------------------------------------------------------
// Outside review (issue 21): these fail today and name what the reviewer asks for.

namespace {
std::string packetSentAt(uint32_t sequence, uint64_t sender_time_ns) {
  auto s = sample(sequence);
  s.sender_time_ns = sender_time_ns;
  const auto p = vpsc::input::encodePacket(s);
  return std::string(reinterpret_cast<const char*>(p.data()), p.size());
}
}  // namespace

// A viewer (any token holder) that takes and releases free control in a loop makes a control message for
// every client and two log lines per cycle: 1000 cycles in a second queue 2000 messages to a bystander (whose
// queue of 256 then closes it) and write 2000 log lines. Control changes must be rate limited (or the
// control message coalesced like the status) and their log lines bounded.
TEST(ConsoleReview, ControlChurnFromOneViewerIsBounded) {
  Session s;
  s.open(1);
  s.open(2);
  size_t to_bystander = 0, log_lines = 0;
  for (int i = 0; i < 1000; ++i) {
    s.advance(0.001);
    for (const char* t : {R"({"op":"takeControl"})", R"({"op":"releaseControl"})"}) {
      Outbox& out = s.text(1, t);
      to_bystander += ofOp(out, 2, "control").size();
      log_lines += out.log.size();
    }
  }
  EXPECT_LE(to_bystander, 50u) << "control messages queued to a bystander in one second";
  EXPECT_LE(log_lines, 50u) << "log lines from one client's control churn in one second";
}

// A viewer alternating its name writes a log line per hello (about 53000 lines a second over loopback TLS).
TEST(ConsoleReview, RenamesDoNotFloodTheLog) {
  Session s;
  s.open(1);
  size_t log_lines = 0;
  for (int i = 0; i < 1000; ++i) {
    s.advance(0.001);
    log_lines += s.text(1, i % 2 ? R"({"op":"hello","name":"a"})" : R"({"op":"hello","name":"b"})").log.size();
  }
  EXPECT_LE(log_lines, 20u);
}

// The page sends at 60 Hz; a TCP stall of 0.2 s (below the mapper's 0.25 s timeout) then delivers the
// packets sent during it in one burst. Each is stamped with the console's receive time, so the mapper sees
// 12 fresh samples 3.3 mm apart (below its 5 mm-per-ms jump limit) and replays 0.2 s of hand motion at
// once. The packets carry their sender time: one that arrives much later than the stream's best
// (receive - sender) offset is a stale pose and should be refused (kind "late", say > 100 ms).
TEST(ConsoleReview, PacketsDeliveredLateInABurstAreRefused) {
  Session s;
  s.open(1);
  s.text(1, R"({"op":"takeControl"})");
  uint64_t sender = 1797219135000000000ull;
  uint32_t seq = 100;
  for (int i = 0; i < 30; ++i) {  // a steady stream: offset constant
    s.advance(1.0 / 60);
    sender += 16666667;
    ASSERT_EQ(s.binary(1, packetSentAt(seq++, sender)).operator_inputs.size(), 1u);
  }
  std::vector<std::string> stalled;
  for (int i = 0; i < 12; ++i) {  // sent during a 0.2 s stall, delivered after it
    sender += 16666667;
    stalled.push_back(packetSentAt(seq++, sender));
  }
  s.advance(0.2);
  size_t accepted_late = 0;
  for (size_t i = 0; i < stalled.size(); ++i) {
    s.advance(0.0001);
    accepted_late += s.binary(1, stalled[i]).operator_inputs.size();
  }
  EXPECT_LE(accepted_late, 6u) << "packets more than 100 ms late accepted as fresh samples";
}

// ---------------------------------------------------------------------------------------------------------
// Late packets (kind late), control churn (control_rate), renames (rename_rate), names visibly themselves

namespace {
// A steady 60 Hz stream from the controller (client 1, control taken): `n` packets from `*seq` on, the
// sender's clock advancing with the console's (a constant delay). Returns how many were accepted.
size_t steadyStream(Session& s, uint32_t* seq, uint64_t* sender, int n) {
  size_t accepted = 0;
  for (int i = 0; i < n; ++i) {
    s.advance(1.0 / 60);
    *sender += 16666667;
    accepted += s.binary(1, packetSentAt((*seq)++, *sender)).operator_inputs.size();
  }
  return accepted;
}
}  // namespace

TEST(ConsoleLate, JitterBelowTheLimitIsAcceptedAndAStallAboveItRefused) {
  Session s;
  s.open(1);
  s.text(1, R"({"op":"takeControl"})");
  uint32_t seq = 1;
  uint64_t sender = 5'000'000'000ull;  // the page's clock: any origin, only the delay's variation counts
  ASSERT_EQ(steadyStream(s, &seq, &sender, 30), 30u);
  // 80 ms of stall (below max_packet_delay_ms = 100): the held-up packets are still accepted.
  std::vector<std::string> held;
  for (int i = 0; i < 4; ++i) held.push_back(packetSentAt(seq++, sender += 16666667));
  s.advance(0.08);
  for (const std::string& p : held) {
    s.advance(0.0005);
    EXPECT_EQ(s.binary(1, p).operator_inputs.size(), 1u);
  }
  // 300 ms of stall: the packets sent in its first ~200 ms are refused as late, the newer ones accepted.
  held.clear();
  for (int i = 0; i < 18; ++i) held.push_back(packetSentAt(seq++, sender += 16666667));
  s.advance(0.3);
  std::vector<std::string> kinds;
  for (const std::string& p : held) {
    s.advance(0.0005);
    Outbox& out = s.binary(1, p);
    kinds.push_back(out.operator_inputs.empty() ? refusedKind(out, 1) : "accepted");
  }
  EXPECT_EQ(kinds.front(), "late");
  EXPECT_EQ(kinds.back(), "accepted");
  EXPECT_GE(s.core.refusalCounts().at("late"), 5u);
  EXPECT_NE(std::find(refusalKinds().begin(), refusalKinds().end(), "late"), refusalKinds().end());
}

TEST(ConsoleLate, AReplayAfterRestartAfterSilenceIsRefusedAsLate) {
  Session s;
  s.open(1);
  s.text(1, R"({"op":"takeControl"})");
  uint32_t seq = 1;
  uint64_t sender = 7'000'000'000ull;
  std::vector<std::string> recorded;
  for (int i = 0; i < 50; ++i) {
    s.advance(1.0 / 60);
    recorded.push_back(packetSentAt(seq++, sender += 16666667));
    ASSERT_EQ(s.binary(1, recorded.back()).operator_inputs.size(), 1u);
  }
  s.advance(1.2);  // past restart_after_s: the sequence numbers alone would take the replay as a new stream
  size_t accepted = 0;
  for (const std::string& p : recorded) {
    s.advance(0.001);
    accepted += s.binary(1, p).operator_inputs.size();
  }
  EXPECT_EQ(accepted, 0u);
  EXPECT_EQ(s.core.refusalCounts().at("late"), recorded.size());
  EXPECT_EQ(s.core.refusalCounts().count("duplicate"), 0u);
  // Late packets are the link's doing: no reason to close the controller's connection.
  EXPECT_EQ(s.core.controller(), std::optional<uint64_t>(1));
  EXPECT_TRUE(s.out.closes.empty());
}

TEST(ConsoleLate, ASenderClockStepBackRestartsTheBaselineAfterASecond) {
  Session s;
  s.open(1);
  s.text(1, R"({"op":"takeControl"})");
  uint32_t seq = 1;
  uint64_t sender = 9'000'000'000ull;
  ASSERT_EQ(steadyStream(s, &seq, &sender, 30), 30u);
  sender -= 3'000'000'000ull;  // the sender's clock goes back 3 s: every packet now looks 3 s late
  // Refused for kLateBaselineRestartS (pings between keep the connection open: not 20 refusals in a row),
  // then taken up again.
  double first_accepted_after_s = -1;
  const double step_at = s.now;
  for (int i = 0; i < 120 && first_accepted_after_s < 0; ++i) {
    s.advance(1.0 / 60);
    sender += 16666667;
    if (!s.binary(1, packetSentAt(seq++, sender)).operator_inputs.empty()) first_accepted_after_s = s.now - step_at;
    s.text(1, R"({"op":"ping","clientTimeMs":1})");
  }
  EXPECT_GE(first_accepted_after_s, kLateBaselineRestartS);
  EXPECT_LE(first_accepted_after_s, kLateBaselineRestartS + 0.05);
  EXPECT_EQ(steadyStream(s, &seq, &sender, 30), 30u);  // the new baseline holds
  // A step forward (packets look early) is simply the new least delay: accepted at once.
  sender += 2'000'000'000ull;
  EXPECT_EQ(steadyStream(s, &seq, &sender, 30), 30u);
}

TEST(ConsoleLate, LatePacketsWithGapsDoNotRestartTheBaseline) {
  // Late packets more than kLateRunMaxGapS apart are separate runs: they never add up to the second that
  // restarts the baseline (a replayed packet now and then stays refused).
  Session s;
  s.open(1);
  s.text(1, R"({"op":"takeControl"})");
  uint32_t seq = 1;
  uint64_t sender = 9'000'000'000ull;
  ASSERT_EQ(steadyStream(s, &seq, &sender, 10), 10u);
  const uint64_t stale = sender - 1'000'000'000ull;
  for (int i = 0; i < 8; ++i) {
    s.advance(kLateRunMaxGapS + 0.1);
    s.text(1, R"({"op":"ping","clientTimeMs":1})");
    EXPECT_EQ(refusedKind(s.binary(1, packetSentAt(seq++, stale + i)), 1), "late") << i;
  }
}

TEST(ConsoleLate, ANewTenureStartsANewBaseline) {
  Session s;
  s.open(1);
  s.open(2);
  s.text(1, R"({"op":"takeControl"})");
  uint32_t seq = 1;
  uint64_t sender = 9'000'000'000ull;
  ASSERT_EQ(steadyStream(s, &seq, &sender, 10), 10u);
  s.text(1, R"({"op":"releaseControl"})");
  s.text(2, R"({"op":"takeControl"})");
  s.advance(0.02);
  // Client 2's clock is 100 s behind client 1's: its stream is judged on its own.
  EXPECT_EQ(s.binary(2, packetSentAt(1, sender - 100'000'000'000ull)).operator_inputs.size(), 1u);
}

TEST(ConsoleLate, TheDelayLimitIsValidated) {
  for (const double bad : {19.0, 2001.0, std::nan("")}) {
    ConsoleOptions o = options();
    o.max_packet_delay_ms = bad;
    try {
      ConsoleCore core(o, assets());
      FAIL() << "accepted max_packet_delay_ms " << bad;
    } catch (const vpsc::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("max_packet_delay_ms"), std::string::npos) << e.what();
    }
  }
}

TEST(ConsoleLate, ExtremeSenderTimesAreJudgedWithoutOverflow) {
  Session s;
  s.open(1);
  s.text(1, R"({"op":"takeControl"})");
  s.advance(0.01);
  EXPECT_EQ(s.binary(1, packetSentAt(1, 0)).operator_inputs.size(), 1u);
  s.advance(0.01);
  // 2^64 - 1 ns: far in the future, a smaller delay than any: accepted, and the next (sane) one is late.
  EXPECT_EQ(s.binary(1, packetSentAt(2, ~0ull)).operator_inputs.size(), 1u);
  s.advance(0.01);
  EXPECT_EQ(refusedKind(s.binary(1, packetSentAt(3, 20'000'000ull)), 1), "late");
}

TEST(ConsoleChurn, ControlOpsAreLimitedPerClientAndSecond) {
  Session s;
  s.open(1);
  s.open(2);
  for (int i = 0; i < kMaxControlOpsPerSecond; ++i) {
    s.advance(0.01);
    EXPECT_EQ(refusedKind(s.text(1, i % 2 ? R"({"op":"releaseControl"})" : R"({"op":"takeControl"})"), 1), "");
  }
  s.advance(0.01);
  Outbox& out = s.text(1, R"({"op":"takeControl"})");
  EXPECT_EQ(refusedKind(out, 1), "control_rate");
  EXPECT_TRUE(ofOp(out, 2, "control").empty());
  EXPECT_FALSE(s.core.controller().has_value());
  // Another client has its own allowance.
  EXPECT_EQ(refusedKind(s.text(2, R"({"op":"takeControl"})"), 2), "");
  EXPECT_EQ(s.core.controller(), std::optional<uint64_t>(2));
  // A second later client 1 may again.
  s.advance(1.0);
  EXPECT_EQ(refusedKind(s.text(1, R"({"op":"releaseControl"})"), 1), "");
}

TEST(ConsoleChurn, ControlMessagesAreMarkedLatestWins) {
  Session s;
  s.open(1);
  Outbox& opened = s.open(2);
  for (const Outbox::Text& t : opened.texts) {
    EXPECT_EQ(t.latest_wins, Json::parse(t.json).at("op") == "control") << t.json;
  }
  Outbox& taken = s.text(1, R"({"op":"takeControl"})");
  ASSERT_EQ(taken.texts.size(), 2u);
  for (const Outbox::Text& t : taken.texts) EXPECT_TRUE(t.latest_wins) << t.json;
  Outbox& pong = s.text(1, R"({"op":"ping","clientTimeMs":1})");
  ASSERT_EQ(pong.texts.size(), 1u);
  EXPECT_FALSE(pong.texts[0].latest_wins);
}

TEST(ConsoleChurn, RenamesAreLimitedAndTheSameNameIsNoRename) {
  Session s;
  s.open(1);
  EXPECT_EQ(s.text(1, R"({"op":"hello","name":"Ada"})").log.size(), 1u);
  for (int i = 0; i < 10; ++i) {  // the same name again: no change, no log line, no refusal
    Outbox& out = s.text(1, R"({"op":"hello","name":"Ada"})");
    EXPECT_TRUE(out.log.empty());
    EXPECT_EQ(refusedKind(out, 1), "");
  }
  s.advance(0.1);
  EXPECT_EQ(refusedKind(s.text(1, R"({"op":"hello","name":"Bea"})"), 1), "");
  s.advance(0.1);
  Outbox& third = s.text(1, R"({"op":"hello","name":"Cid"})");
  EXPECT_EQ(refusedKind(third, 1), "rename_rate");
  EXPECT_NE(ofOp(third, 1, "refused")[0].at("why").get<std::string>().find("'Bea'"), std::string::npos);
  s.advance(1.0);
  EXPECT_EQ(refusedKind(s.text(1, R"({"op":"hello","name":"Cid"})"), 1), "");
}

TEST(ConsoleChurn, ChangeLogLinesAreBoundedThenCounted) {
  Session s;
  s.open(1);
  // Within the rate (one control op every 0.3 s) for 10 s: 34 changes, kMaxChangeLogLinesPerWindow logged.
  size_t lines = 0;
  for (int i = 0; i < 34; ++i) {
    s.advance(0.3);
    lines += s.text(1, i % 2 ? R"({"op":"releaseControl"})" : R"({"op":"takeControl"})").log.size();
  }
  EXPECT_EQ(lines, static_cast<size_t>(kMaxChangeLogLinesPerWindow));
  s.advance(kChangeLogWindowS);
  Outbox& next = s.text(1, R"({"op":"takeControl"})");
  ASSERT_EQ(next.log.size(), 2u);
  EXPECT_NE(next.log[0].text.find("more control changes and renames were not logged"), std::string::npos)
      << next.log[0].text;
  EXPECT_EQ(next.log[0].text.find(std::to_string(34 - kMaxChangeLogLinesPerWindow) + " more"), 0u)
      << next.log[0].text;
  EXPECT_NE(next.log[1].text.find("control: taken by"), std::string::npos);
}

TEST(ConsoleProtocol, NamesWithInvisibleOrLookAlikeCharactersAreRefused) {
  Session s;
  s.open(1);
  for (const char* bad : {
           "ab\u200b", "\xef\xbb\xbf" "bom", "nb\u00a0sp", "soft\u00adhyphen", "word\u2060joiner",
           "zw\u200djoiner", "lrm\u200e", "ideo\u3000space", "nnb\u202fsp", "math\u205fsp", "em\u2003sp",
           "tag\U000E0041", "\u3164", "ogham\u1680", "mongol\u180e", "arabic\u061c"}) {
    s.advance(0.3);
    Outbox& out = s.text(1, Json{{"op", "hello"}, {"name", bad}}.dump());
    ASSERT_EQ(refusedKind(out, 1), "bad_member") << bad;
    EXPECT_NE(ofOp(out, 1, "refused")[0].at("why").get<std::string>().find("format character"),
              std::string::npos);
    s.text(1, R"({"op":"ping","clientTimeMs":1})");  // never 20 refusals in a row
  }
  s.advance(1.0);
  EXPECT_EQ(refusedKind(s.text(1, Json{{"op", "hello"}, {"name", "Zoë Ångström 中村"}}.dump()), 1), "");
}
