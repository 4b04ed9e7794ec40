// The Foxglove WebSocket protocol without a socket (solver/foxglove/ws_protocol.hpp): the subprotocol choice,
// the server's JSON exactly as the spec (foxglove/ws-protocol docs/spec.md, v1) names its fields, the binary
// frames byte by byte, every client op valid and invalid with its error message, the send queue's drop policy
// and the close after consecutive bad requests.
#include "ws_protocol.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using nlohmann::json;
using namespace vpsc::foxglove::ws;

Channel makeChannel(const std::string& topic, bool latched = false, bool bulky = false) {
  Channel c;
  c.topic = topic;
  c.schema_name = "vpsc_msgs::Test";
  c.schema = "module vpsc_msgs { struct Test { long x; }; };";
  c.latched = latched;
  c.bulky = bulky;
  return c;
}

std::set<std::string> keysOf(const json& j) {
  std::set<std::string> keys;
  for (auto it = j.begin(); it != j.end(); ++it) keys.insert(it.key());
  return keys;
}

// Every frame the session has queued, in order (the socket is idle: 0 bytes buffered).
std::vector<Frame> drain(ClientSession& s) {
  std::vector<Frame> frames;
  Frame f;
  while (s.takeFrame(0, &f)) frames.push_back(std::move(f));
  return frames;
}

// The JSON of every text frame queued, in order.
std::vector<json> drainJson(ClientSession& s) {
  std::vector<json> out;
  for (const Frame& f : drain(s)) {
    if (!f.binary) out.push_back(json::parse(f.bytes));
  }
  return out;
}

// The session's answer to one request: exactly one status error, and its message.
std::string errorFor(ClientSession& s, const std::string& request) {
  s.onText(request);
  const std::vector<json> out = drainJson(s);
  EXPECT_EQ(out.size(), 1u) << request;
  if (out.size() != 1) return "";
  EXPECT_EQ(out[0]["op"], "status") << out[0].dump();
  EXPECT_EQ(out[0]["level"], 2) << out[0].dump();
  EXPECT_EQ(keysOf(out[0]), (std::set<std::string>{"op", "level", "message"}));
  return out[0]["message"].get<std::string>();
}

class WsSession : public ::testing::Test {
 protected:
  void SetUp() override {
    joints_ = table_.add(makeChannel("vpsc/joint_states"));
    scene_ = table_.add(makeChannel("vpsc/foxglove/scene", /*latched=*/true));
    image_ = table_.add(makeChannel("vpsc/foxglove/camera_image", false, /*bulky=*/true));
    params_["/robot_description"] = "<robot name=\"pair\"/>";
    params_["/other"] = "x";
  }
  ClientSession opened(SessionLimits limits = {}) {
    ClientSession s(table_, params_, limits);
    s.open(info_);
    drain(s);
    return s;
  }
  ChannelTable table_;
  Parameters params_;
  ServerInfo info_;
  uint32_t joints_ = 0, scene_ = 0, image_ = 0;
};

// ---- subprotocol ----

TEST(WsProtocol, SubprotocolIsTheFirstOfferedThatIsSpokenHere) {
  EXPECT_EQ(selectSubprotocol({"foxglove.sdk.v1"}), "foxglove.sdk.v1");
  EXPECT_EQ(selectSubprotocol({"foxglove.websocket.v1"}), "foxglove.websocket.v1");
  // The client's order decides, not the server's.
  EXPECT_EQ(selectSubprotocol({"foxglove.websocket.v1", "foxglove.sdk.v1"}), "foxglove.websocket.v1");
  EXPECT_EQ(selectSubprotocol({"foxglove.sdk.v1", "foxglove.websocket.v1"}), "foxglove.sdk.v1");
  EXPECT_EQ(selectSubprotocol({"chat", "foxglove.websocket.v1"}), "foxglove.websocket.v1");
}

TEST(WsProtocol, SubprotocolIsRefusedWhenNoneOfferedIsSpoken) {
  EXPECT_EQ(selectSubprotocol({}), "");
  EXPECT_EQ(selectSubprotocol({"chat"}), "");
  EXPECT_EQ(selectSubprotocol({"foxglove.websocket.v2"}), "");
  EXPECT_EQ(selectSubprotocol({"Foxglove.sdk.v1"}), "");  // tokens are case-sensitive
  EXPECT_EQ(selectSubprotocol({" foxglove.sdk.v1"}), "");
}

// ---- the server's JSON ----

TEST(WsProtocol, ServerInfoHasExactlyTheSpecsFields) {
  ServerInfo info;
  info.name = "vpsc-foxglove-bridge";
  info.metadata = {{"pair", "ur5_sawyer"}, {"scene", "box"}};
  info.session_id = "1797346578138";
  const json j = json::parse(serverInfoJson(info));
  EXPECT_EQ(keysOf(j), (std::set<std::string>{"op", "name", "capabilities", "supportedEncodings", "metadata",
                                              "sessionId"}));
  EXPECT_EQ(j["op"], "serverInfo");
  EXPECT_EQ(j["name"], "vpsc-foxglove-bridge");
  // Read-only: no clientPublish, so no encodings a client could publish in.
  EXPECT_EQ(j["capabilities"], json::array({"time", "parameters", "parametersSubscribe"}));
  EXPECT_EQ(j["supportedEncodings"], json::array());
  EXPECT_EQ(j["metadata"], (json{{"pair", "ur5_sawyer"}, {"scene", "box"}}));
  EXPECT_EQ(j["sessionId"], "1797346578138");
  // Empty metadata is an object, not null.
  EXPECT_TRUE(json::parse(serverInfoJson(ServerInfo{}))["metadata"].is_object());
}

TEST(WsProtocol, AdvertiseHasExactlyTheSpecsChannelFields) {
  ChannelTable table;
  Channel c = makeChannel("vpsc/joint_states", true, true);
  const uint32_t id = table.add(c);
  const json j = json::parse(advertiseJson({table.find(id)}));
  EXPECT_EQ(keysOf(j), (std::set<std::string>{"op", "channels"}));
  EXPECT_EQ(j["op"], "advertise");
  ASSERT_EQ(j["channels"].size(), 1u);
  const json& ch = j["channels"][0];
  // The bridge's own flags (latched, bulky) are not sent.
  EXPECT_EQ(keysOf(ch),
            (std::set<std::string>{"id", "topic", "encoding", "schemaName", "schema", "schemaEncoding"}));
  EXPECT_EQ(ch["id"], id);
  EXPECT_EQ(ch["topic"], "vpsc/joint_states");
  EXPECT_EQ(ch["encoding"], "cdr");
  EXPECT_EQ(ch["schemaName"], "vpsc_msgs::Test");
  EXPECT_EQ(ch["schema"], c.schema);
  EXPECT_EQ(ch["schemaEncoding"], "omgidl");
  EXPECT_EQ(json::parse(advertiseJson({})), (json{{"op", "advertise"}, {"channels", json::array()}}));
}

TEST(WsProtocol, UnadvertiseStatusAndParameterValuesAsTheSpec) {
  EXPECT_EQ(json::parse(unadvertiseJson({1, 4294967295u})),
            (json{{"op", "unadvertise"}, {"channelIds", {1, 4294967295u}}}));
  EXPECT_EQ(json::parse(statusJson(StatusLevel::kWarning, "slow client")),
            (json{{"op", "status"}, {"level", 1}, {"message", "slow client"}}));
  EXPECT_EQ(json::parse(statusJson(StatusLevel::kInfo, "hi", "queue")),
            (json{{"op", "status"}, {"level", 0}, {"message", "hi"}, {"id", "queue"}}));
  EXPECT_EQ(json::parse(parameterValuesJson({{"/a", "1"}, {"/b", "<robot/>"}}, std::string("req-1"))),
            (json{{"op", "parameterValues"},
                  {"parameters", {{{"name", "/a"}, {"value", "1"}}, {{"name", "/b"}, {"value", "<robot/>"}}}},
                  {"id", "req-1"}}));
  // No id in the request: none in the answer.
  EXPECT_EQ(keysOf(json::parse(parameterValuesJson({}, std::nullopt))),
            (std::set<std::string>{"op", "parameters"}));
}

TEST(WsProtocol, InvalidUtf8InAStringIsReplacedNotThrown) {
  const json j = json::parse(statusJson(StatusLevel::kError, std::string("bad \xff byte")));
  EXPECT_EQ(j["message"], "bad \xEF\xBF\xBD byte");
}

// ---- the channel table ----

TEST(WsProtocol, ChannelIdsCountFromOneAndAreNeverReused) {
  ChannelTable t;
  EXPECT_EQ(t.add(makeChannel("a")), 1u);
  EXPECT_EQ(t.add(makeChannel("b")), 2u);
  EXPECT_TRUE(t.remove(1));
  EXPECT_FALSE(t.remove(1));
  EXPECT_EQ(t.find(1), nullptr);
  EXPECT_EQ(t.add(makeChannel("a")), 3u);
  ASSERT_NE(t.findTopic("a"), nullptr);
  EXPECT_EQ(t.findTopic("a")->id, 3u);
  EXPECT_EQ(t.channels().size(), 2u);
}

TEST(WsProtocol, ChannelTableRefusesEmptyFieldsAndDuplicateTopics) {
  ChannelTable t;
  t.add(makeChannel("a"));
  const auto message = [&](Channel c) {
    try {
      t.add(std::move(c));
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message(makeChannel("a")),
            "Foxglove channel 'a': the topic is already channel 1 (every topic is advertised once)");
  EXPECT_EQ(message(makeChannel("")), "Foxglove channel '': topic is empty (a non-empty string is needed)");
  Channel c = makeChannel("b");
  c.schema_name.clear();
  EXPECT_EQ(message(c), "Foxglove channel 'b': schemaName is empty (a non-empty string is needed)");
  c = makeChannel("b");
  c.encoding.clear();
  EXPECT_EQ(message(c), "Foxglove channel 'b': encoding is empty (a non-empty string is needed)");
  c = makeChannel("b");
  c.schema_encoding.clear();
  EXPECT_EQ(message(c), "Foxglove channel 'b': schemaEncoding is empty (a non-empty string is needed)");
}

TEST(WsProtocol, OnlyLatchedChannelsKeepTheirLastMessage) {
  ChannelTable t;
  const uint32_t plain = t.add(makeChannel("plain"));
  const uint32_t latched = t.add(makeChannel("latched", true));
  const auto payload = std::make_shared<const std::string>("abc");
  EXPECT_FALSE(t.setLatched(plain, 5, payload));
  EXPECT_FALSE(t.setLatched(99, 5, payload));
  EXPECT_EQ(t.latched(plain), nullptr);
  EXPECT_TRUE(t.setLatched(latched, 5, payload));
  ASSERT_NE(t.latched(latched), nullptr);
  EXPECT_EQ(t.latched(latched)->timestamp_ns, 5u);
  EXPECT_EQ(*t.latched(latched)->payload, "abc");
  t.remove(latched);
  EXPECT_EQ(t.latched(latched), nullptr);
}

// ---- binary frames ----

TEST(WsProtocol, MessageDataFrameLayoutByteByByte) {
  const uint8_t payload[] = {0x00, 0x01, 0x00, 0x00, 0xAB};  // a CDR encapsulation header and one byte
  const std::string f = messageDataFrame(0x04030201u, 0x0C0B0A0908070605ull, payload, sizeof payload);
  const std::vector<uint8_t> expected = {0x01,                    // opcode
                                         0x01, 0x02, 0x03, 0x04,  // subscription id LE
                                         0x05, 0x06, 0x07, 0x08, 0x09, 0x0A, 0x0B, 0x0C,  // timestamp ns LE
                                         0x00, 0x01, 0x00, 0x00, 0xAB};                   // payload
  EXPECT_EQ(std::vector<uint8_t>(f.begin(), f.end()), expected);
  EXPECT_EQ(messageDataFrame(7, 8, nullptr, 0).size(), kMessageDataHeaderSize);
}

TEST(WsProtocol, TimeFrameLayoutByteByByte) {
  const std::string f = timeFrame(0xF0DEBC9A78563412ull);
  const std::vector<uint8_t> expected = {0x02, 0x12, 0x34, 0x56, 0x78, 0x9A, 0xBC, 0xDE, 0xF0};
  EXPECT_EQ(std::vector<uint8_t>(f.begin(), f.end()), expected);
  EXPECT_EQ(f.size(), kTimeFrameSize);
}

// ---- a session: opening, subscribing, publishing ----

TEST_F(WsSession, OpenSendsServerInfoThenEveryChannel) {
  ClientSession s(table_, params_);
  s.open(info_);
  const std::vector<json> out = drainJson(s);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0]["op"], "serverInfo");
  EXPECT_EQ(out[1]["op"], "advertise");
  std::vector<uint32_t> ids;
  for (const json& c : out[1]["channels"]) ids.push_back(c["id"].get<uint32_t>());
  EXPECT_EQ(ids, (std::vector<uint32_t>{joints_, scene_, image_}));
}

TEST_F(WsSession, OpenWithNoChannelStillAdvertises) {
  ChannelTable empty;
  ClientSession s(empty, params_);
  s.open(info_);
  const std::vector<json> out = drainJson(s);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[1], (json{{"op", "advertise"}, {"channels", json::array()}}));
}

TEST_F(WsSession, SubscribedChannelsAreSentWithTheClientsSubscriptionId) {
  ClientSession s = opened();
  s.onText(R"({"op":"subscribe","subscriptions":[{"id":7,"channelId":)" + std::to_string(joints_) +
           R"(},{"id":4294967295,"channelId":)" + std::to_string(image_) + "}]}");
  EXPECT_TRUE(drain(s).empty());  // a good subscribe is not answered
  EXPECT_EQ(s.consecutiveBadRequests(), 0);
  EXPECT_EQ(s.subscriptionId(joints_), 7u);
  EXPECT_EQ(s.subscriptionId(image_), 4294967295u);
  EXPECT_EQ(s.subscriptionId(scene_), std::nullopt);
  const uint8_t p[] = {1, 2, 3};
  EXPECT_TRUE(s.publish(joints_, 42, p, 3));
  EXPECT_FALSE(s.publish(scene_, 42, p, 3));
  EXPECT_TRUE(s.publish(image_, 43, p, 3));
  const std::vector<Frame> out = drain(s);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_TRUE(out[0].binary);
  EXPECT_EQ(out[0].kind, Frame::Kind::kMessage);
  EXPECT_EQ(out[0].channel, joints_);
  EXPECT_FALSE(out[0].bulky);
  EXPECT_EQ(out[0].bytes, messageDataFrame(7, 42, p, 3));
  EXPECT_TRUE(out[1].bulky);
  EXPECT_EQ(out[1].bytes, messageDataFrame(4294967295u, 43, p, 3));
}

TEST_F(WsSession, UnknownFieldsAreIgnored) {
  ClientSession s = opened();
  s.onText(R"({"op":"subscribe","future":true,"subscriptions":[{"id":1,"channelId":1,"x":[]}]})");
  EXPECT_TRUE(drain(s).empty());
  EXPECT_EQ(s.subscriptionId(1), 1u);
}

TEST_F(WsSession, ALatchedChannelsLastMessageGoesToEachNewSubscriber) {
  ClientSession before = opened();
  before.onText(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":2}]})");
  EXPECT_TRUE(drain(before).empty());  // nothing latched yet
  const auto payload = std::make_shared<const std::string>("scene-bytes");
  ASSERT_TRUE(table_.setLatched(scene_, 99, payload));
  ClientSession after = opened();
  after.onText(R"({"op":"subscribe","subscriptions":[{"id":5,"channelId":2}]})");
  const std::vector<Frame> out = drain(after);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].bytes,
            messageDataFrame(5, 99, reinterpret_cast<const uint8_t*>(payload->data()), payload->size()));
}

TEST_F(WsSession, UnsubscribeEndsTheSubscriptionAndItsQueuedFrames) {
  ClientSession s = opened();
  s.onText(R"({"op":"subscribe","subscriptions":[{"id":3,"channelId":1},{"id":4,"channelId":3}]})");
  const uint8_t p[] = {9};
  s.publish(joints_, 1, p, 1);
  s.publish(image_, 1, p, 1);
  s.onText(R"({"op":"unsubscribe","subscriptionIds":[3]})");
  EXPECT_EQ(s.subscriptionId(joints_), std::nullopt);
  EXPECT_FALSE(s.publish(joints_, 2, p, 1));
  const std::vector<Frame> out = drain(s);
  ASSERT_EQ(out.size(), 1u);  // the joint state queued before the unsubscribe is gone
  EXPECT_EQ(out[0].channel, image_);
  // The id may be used again after unsubscribing.
  s.onText(R"({"op":"subscribe","subscriptions":[{"id":3,"channelId":1}]})");
  EXPECT_TRUE(drain(s).empty());
  EXPECT_EQ(s.subscriptionId(joints_), 3u);
}

TEST_F(WsSession, ChannelsAddedAndRemovedWhileConnected) {
  ClientSession s = opened();
  s.onText(R"({"op":"subscribe","subscriptions":[{"id":3,"channelId":1}]})");
  const uint8_t p[] = {9};
  s.publish(joints_, 1, p, 1);
  const uint32_t added = table_.add(makeChannel("vpsc/new"));
  s.advertise({added, 12345});  // an unknown id is skipped
  s.unadvertise({joints_});
  table_.remove(joints_);
  const std::vector<json> out = drainJson(s);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0]["op"], "advertise");
  ASSERT_EQ(out[0]["channels"].size(), 1u);
  EXPECT_EQ(out[0]["channels"][0]["id"], added);
  EXPECT_EQ(out[1], (json{{"op", "unadvertise"}, {"channelIds", {joints_}}}));
  EXPECT_TRUE(s.subscriptions().empty());
  EXPECT_EQ(errorFor(s, R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1}]})"),
            "subscribe: subscriptions[0].channelId 1 is not an advertised channel");
}

TEST_F(WsSession, TimeAndStatusAreQueued) {
  ClientSession s = opened();
  s.sendTime(77);
  s.sendStatus(StatusLevel::kWarning, "dropped 3 images", "drops");
  const std::vector<Frame> out = drain(s);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].kind, Frame::Kind::kTime);
  EXPECT_TRUE(out[0].binary);
  EXPECT_EQ(out[0].bytes, timeFrame(77));
  EXPECT_FALSE(out[1].binary);
  EXPECT_EQ(json::parse(out[1].bytes),
            json::parse(statusJson(StatusLevel::kWarning, "dropped 3 images", "drops")));
}

// ---- parameters ----

TEST_F(WsSession, GetParametersNamedOrAll) {
  ClientSession s = opened();
  s.onText(R"({"op":"getParameters","parameterNames":["/robot_description"],"id":"r1"})");
  std::vector<json> out = drainJson(s);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0],
            (json{{"op", "parameterValues"},
                  {"parameters", {{{"name", "/robot_description"}, {"value", "<robot name=\"pair\"/>"}}}},
                  {"id", "r1"}}));
  s.onText(R"({"op":"getParameters","parameterNames":[]})");
  out = drainJson(s);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(keysOf(out[0]), (std::set<std::string>{"op", "parameters"}));
  ASSERT_EQ(out[0]["parameters"].size(), 2u);
  EXPECT_EQ(out[0]["parameters"][0]["name"], "/other");
  EXPECT_EQ(out[0]["parameters"][1]["name"], "/robot_description");
}

TEST_F(WsSession, AnUnknownParameterIsAWarningAndTheKnownOnesAreAnswered) {
  ClientSession s = opened();
  s.onText(R"({"op":"getParameters","parameterNames":["/nope","/other"],"id":"r2"})");
  const std::vector<json> out = drainJson(s);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0]["parameters"], (json{{{"name", "/other"}, {"value", "x"}}}));
  EXPECT_EQ(out[0]["id"], "r2");
  EXPECT_EQ(out[1], (json{{"op", "status"},
                          {"level", 1},
                          {"message",
                           "getParameters: no parameter \"/nope\" (this server has: /other, "
                           "/robot_description)"}}));
  EXPECT_EQ(s.badRequests(), 0u);
}

TEST_F(WsSession, ParameterSubscriptionsAnswerTheCurrentValuesOnce) {
  ClientSession s = opened();
  s.onText(R"({"op":"subscribeParameterUpdates","parameterNames":["/robot_description"]})");
  std::vector<json> out = drainJson(s);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0],
            (json{{"op", "parameterValues"},
                  {"parameters", {{{"name", "/robot_description"}, {"value", "<robot name=\"pair\"/>"}}}}}));
  // Subscribing again is ignored (the spec); an empty list subscribes to the rest.
  s.onText(R"({"op":"subscribeParameterUpdates","parameterNames":["/robot_description"]})");
  EXPECT_TRUE(drain(s).empty());
  s.onText(R"({"op":"subscribeParameterUpdates","parameterNames":[]})");
  out = drainJson(s);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0]["parameters"], (json{{{"name", "/other"}, {"value", "x"}}}));
  EXPECT_EQ(s.parameterSubscriptions(), (std::set<std::string>{"/other", "/robot_description"}));
  s.onText(R"({"op":"unsubscribeParameterUpdates","parameterNames":["/other"]})");
  EXPECT_TRUE(drain(s).empty());
  EXPECT_EQ(s.parameterSubscriptions(), (std::set<std::string>{"/robot_description"}));
  EXPECT_EQ(errorFor(s, R"({"op":"unsubscribeParameterUpdates","parameterNames":["/other"]})"),
            "unsubscribeParameterUpdates: parameterNames[0] \"/other\" is not subscribed by this client");
  s.onText(R"({"op":"unsubscribeParameterUpdates","parameterNames":[]})");
  EXPECT_TRUE(drain(s).empty());
  EXPECT_TRUE(s.parameterSubscriptions().empty());
}

// ---- every bad request, with its message ----

TEST_F(WsSession, MalformedRequestsAreNamed) {
  ClientSession s = opened();
  const std::string not_json = errorFor(s, "{\"op\":");
  EXPECT_EQ(not_json.rfind("not valid JSON (", 0), 0u) << not_json;
  EXPECT_NE(not_json.find("): a request is a JSON object with an 'op'"), std::string::npos) << not_json;
  EXPECT_EQ(errorFor(s, "[1,2]"), "the request is array, expected a JSON object with an 'op'");
  EXPECT_EQ(errorFor(s, "3.5"), "the request is a non-integer number, expected a JSON object with an 'op'");
  EXPECT_EQ(errorFor(s, "{}"), "the request has no 'op' (e.g. \"subscribe\")");
  EXPECT_EQ(errorFor(s, R"({"op":5})"), "'op' is number 5, expected a string");
  EXPECT_EQ(errorFor(s, R"({"op":"fetchAsset","uri":"x","requestId":1})"),
            "unknown or unsupported op \"fetchAsset\" (this server handles subscribe, unsubscribe, "
            "getParameters, subscribeParameterUpdates, unsubscribeParameterUpdates)");
  // A long value is echoed shortened.
  const std::string long_op = errorFor(s, "{\"op\":\"" + std::string(500, 'a') + "\"}");
  EXPECT_EQ(long_op, "unknown or unsupported op \"" + std::string(59, 'a') +
                         "... (this server handles subscribe, unsubscribe, getParameters, "
                         "subscribeParameterUpdates, unsubscribeParameterUpdates)");
}

TEST_F(WsSession, DeeplyNestedJsonAtTheSizeLimitIsAnError) {
  // 32768 nested arrays: the most a default-sized frame can hold. Parsing and freeing must not recurse per
  // level into a stack overflow.
  ClientSession s = opened();
  const size_t depth = SessionLimits{}.max_text_frame_bytes / 2;
  EXPECT_EQ(errorFor(s, std::string(depth, '[') + std::string(depth, ']')),
            "the request is array, expected a JSON object with an 'op'");
  const std::string nested_op = "{\"op\":" + std::string(depth - 4, '[') + std::string(depth - 4, ']') + "}";
  EXPECT_EQ(errorFor(s, nested_op).rfind("'op' is array [[[[", 0), 0u);
}

TEST_F(WsSession, ClientPublishingAndSettingParametersAreRefused) {
  ClientSession s = opened();
  EXPECT_EQ(errorFor(s, R"({"op":"setParameters","parameters":[{"name":"/a","value":1}]})"),
            "setParameters: this is a read-only bridge, parameters cannot be set");
  EXPECT_EQ(errorFor(s, R"({"op":"advertise","channels":[]})"),
            "advertise: this is a read-only bridge, clients cannot publish (no 'clientPublish' capability)");
  EXPECT_EQ(
      errorFor(s, R"({"op":"unadvertise","channelIds":[1]})"),
      "unadvertise: this is a read-only bridge, clients cannot publish (no 'clientPublish' capability)");
  const uint8_t binary[] = {0x01, 1, 0, 0, 0, 42};
  s.onBinary(binary, sizeof binary);
  std::vector<json> out = drainJson(s);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0]["message"],
            "a binary frame (opcode 1, 6 bytes): this is a read-only bridge, clients cannot publish or call "
            "services (no 'clientPublish' or 'services' capability)");
  s.onBinary(nullptr, 0);
  out = drainJson(s);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0]["message"],
            "an empty binary frame: this is a read-only bridge, clients cannot publish or call services (no "
            "'clientPublish' or 'services' capability)");
}

TEST_F(WsSession, AnOversizedTextFrameIsRefusedUnparsed) {
  SessionLimits limits;
  limits.max_text_frame_bytes = 100;
  ClientSession s = opened(limits);
  const std::string big = R"({"op":"subscribe","subscriptions":[)" + std::string(100, ' ') + "]}";
  EXPECT_EQ(errorFor(s, big), "a text frame of " + std::to_string(big.size()) +
                                  " bytes: larger than the limit of 100 bytes (not parsed)");
  const std::string exact = R"({"op":"subscribe","subscriptions":[)" + std::string(100 - 37, ' ') + "]}";
  ASSERT_EQ(exact.size(), 100u);
  s.onText(exact);
  EXPECT_TRUE(drain(s).empty());  // at the limit: parsed and valid
}

TEST_F(WsSession, BadSubscribeRequestsAreNamed) {
  ClientSession s = opened();
  EXPECT_EQ(errorFor(s, R"({"op":"subscribe"})"),
            "subscribe: missing field 'subscriptions' (an array of {id, channelId})");
  EXPECT_EQ(errorFor(s, R"({"op":"subscribe","subscriptions":{"id":1}})"),
            "subscribe: 'subscriptions' is object {\"id\":1}, expected an array of {id, channelId}");
  EXPECT_EQ(errorFor(s, R"({"op":"subscribe","subscriptions":[7]})"),
            "subscribe: subscriptions[0] is number 7, expected an object {id, channelId}");
  EXPECT_EQ(errorFor(s, R"({"op":"subscribe","subscriptions":[{"channelId":1}]})"),
            "subscribe: subscriptions[0]: missing field 'id' (an integer in [0, 4294967295])");
  EXPECT_EQ(errorFor(s, R"({"op":"subscribe","subscriptions":[{"id":1}]})"),
            "subscribe: subscriptions[0]: missing field 'channelId' (an integer in [0, 4294967295])");
  EXPECT_EQ(errorFor(s, R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":1}]})"),
            "subscribe: subscriptions[0].id is -1, expected an integer in [0, 4294967295]");
  EXPECT_EQ(errorFor(s, R"({"op":"subscribe","subscriptions":[{"id":4294967296,"channelId":1}]})"),
            "subscribe: subscriptions[0].id is 4294967296, expected an integer in [0, 4294967295]");
  EXPECT_EQ(errorFor(s, R"({"op":"subscribe","subscriptions":[{"id":1.5,"channelId":1}]})"),
            "subscribe: subscriptions[0].id is 1.5, expected an integer in [0, 4294967295]");
  EXPECT_EQ(errorFor(s, R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":"1"}]})"),
            "subscribe: subscriptions[0].channelId is \"1\", expected an integer in [0, 4294967295]");
  EXPECT_EQ(errorFor(s, R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":99}]})"),
            "subscribe: subscriptions[0].channelId 99 is not an advertised channel");
  EXPECT_TRUE(s.subscriptions().empty());
}

TEST_F(WsSession, DuplicateSubscriptionsAreRefusedAndTheValidOnesApplied) {
  ClientSession s = opened();
  s.onText(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1}]})");
  ASSERT_TRUE(drain(s).empty());
  EXPECT_EQ(
      errorFor(s, R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":2},{"id":2,"channelId":3},)"
                  R"({"id":3,"channelId":1},{"id":2,"channelId":2}]})"),
      "subscribe: subscriptions[0].id 1 is already the subscription of channel 1 (unsubscribe it first, "
      "or use another id); subscribe: subscriptions[2]: channel 1 ('vpsc/joint_states') is already "
      "subscribed as subscription 1 (one subscription per channel); subscribe: subscriptions[3].id 2 is "
      "already the subscription of channel 3 (unsubscribe it first, or use another id)");
  EXPECT_EQ(s.subscriptions(), (std::map<uint32_t, uint32_t>{{1, 1}, {3, 2}}));
}

TEST_F(WsSession, TooManySubscriptionsAreRefused) {
  SessionLimits limits;
  limits.max_subscriptions = 2;
  ClientSession s = opened(limits);
  EXPECT_EQ(errorFor(s, R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1},{"id":2,"channelId":2},)"
                        R"({"id":3,"channelId":3}]})"),
            "subscribe: subscriptions[2]: this client already has 2 subscriptions, the limit");
  EXPECT_EQ(s.subscriptions().size(), 2u);
  s.onText(R"({"op":"unsubscribe","subscriptionIds":[1]})");
  s.onText(R"({"op":"subscribe","subscriptions":[{"id":3,"channelId":3}]})");
  EXPECT_TRUE(drain(s).empty());
  EXPECT_EQ(s.subscriptions().size(), 2u);
}

TEST_F(WsSession, BadUnsubscribeRequestsAreNamed) {
  ClientSession s = opened();
  s.onText(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1}]})");
  ASSERT_TRUE(drain(s).empty());
  EXPECT_EQ(errorFor(s, R"({"op":"unsubscribe"})"),
            "unsubscribe: missing field 'subscriptionIds' (an array of subscription ids)");
  EXPECT_EQ(errorFor(s, R"({"op":"unsubscribe","subscriptionIds":1})"),
            "unsubscribe: 'subscriptionIds' is number 1, expected an array of subscription ids");
  EXPECT_EQ(errorFor(s, R"({"op":"unsubscribe","subscriptionIds":[null,8,1]})"),
            "unsubscribe: subscriptionIds[0] is null, expected an integer in [0, 4294967295]; unsubscribe: "
            "subscriptionIds[1] 8 is not an active subscription of this client");
  EXPECT_TRUE(s.subscriptions().empty());  // the valid entry was applied
}

TEST_F(WsSession, BadParameterRequestsAreNamed) {
  ClientSession s = opened();
  EXPECT_EQ(errorFor(s, R"({"op":"getParameters"})"),
            "getParameters: missing field 'parameterNames' (an array of strings)");
  EXPECT_EQ(errorFor(s, R"({"op":"getParameters","parameterNames":"/a"})"),
            "getParameters: 'parameterNames' is string \"/a\", expected an array of strings");
  EXPECT_EQ(errorFor(s, R"({"op":"subscribeParameterUpdates","parameterNames":["/a",2]})"),
            "subscribeParameterUpdates: parameterNames[1] is number 2, expected a string");
  EXPECT_EQ(errorFor(s, R"({"op":"unsubscribeParameterUpdates","parameterNames":[{}]})"),
            "unsubscribeParameterUpdates: parameterNames[0] is object {}, expected a string");
  EXPECT_EQ(errorFor(s, R"({"op":"getParameters","parameterNames":[],"id":3})"),
            "getParameters: 'id' is number 3, expected a string (or no 'id')");
}

// ---- the close after consecutive bad requests ----

TEST_F(WsSession, ConsecutiveBadRequestsCloseTheSessionAndAGoodOneResetsTheCount) {
  SessionLimits limits;
  limits.max_consecutive_bad_requests = 3;
  ClientSession s = opened(limits);
  s.onText("x");
  s.onText("y");
  EXPECT_EQ(s.consecutiveBadRequests(), 2);
  s.onText(R"({"op":"getParameters","parameterNames":[]})");  // a good one
  EXPECT_EQ(s.consecutiveBadRequests(), 0);
  s.onText("x");
  s.onText("y");
  EXPECT_FALSE(s.closeRequested());
  s.onText(R"({"op":"nope"})");
  EXPECT_TRUE(s.closeRequested());
  EXPECT_EQ(s.badRequests(), 5u);
  EXPECT_EQ(
      s.closeReason(),
      "3 bad requests in a row (the last: unknown or unsupported op \"nope\" (this server handles "
      "subscribe, unsubscribe, getParameters, subscribeParameterUpdates, unsubscribeParameterUpdates))");
  // Every error, the last included, was answered; after the close nothing more is taken in or queued.
  const size_t answered = drainJson(s).size();
  EXPECT_EQ(answered, 6u);  // 5 errors and 1 parameterValues
  s.onText(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1}]})");
  s.onBinary(reinterpret_cast<const uint8_t*>("\x01"), 1);
  s.sendTime(1);
  EXPECT_TRUE(s.subscriptions().empty());
  EXPECT_FALSE(s.hasFrames());
}

TEST_F(WsSession, ALimitOfZeroIsRefused) {
  const auto message = [&](SessionLimits l) {
    try {
      ClientSession s(table_, params_, l);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  SessionLimits l;
  l.send_queue_bytes = 0;
  EXPECT_EQ(message(l), "Foxglove session limits: send_queue_bytes is 0 (at least 1)");
  l = {};
  l.max_text_frame_bytes = 0;
  EXPECT_EQ(message(l), "Foxglove session limits: max_text_frame_bytes is 0 (at least 1)");
  l = {};
  l.max_subscriptions = 0;
  EXPECT_EQ(message(l), "Foxglove session limits: max_subscriptions is 0 (at least 1)");
  l = {};
  l.socket_buffer_threshold_bytes = 0;
  EXPECT_EQ(message(l), "Foxglove session limits: socket_buffer_threshold_bytes is 0 (at least 1)");
  l = {};
  l.max_consecutive_bad_requests = 0;
  EXPECT_EQ(message(l), "Foxglove session limits: max_consecutive_bad_requests is 0 (at least 1)");
  EXPECT_THROW(SendQueue(0), std::invalid_argument);
}

// ---- the send queue ----

Frame dataFrame(uint32_t channel, bool bulky, size_t size, char fill = 'x') {
  Frame f;
  f.kind = Frame::Kind::kMessage;
  f.channel = channel;
  f.bulky = bulky;
  f.binary = true;
  f.bytes.assign(size, fill);
  return f;
}

Frame controlFrame(size_t size) {
  Frame f;
  f.bytes.assign(size, '{');
  return f;
}

// The queue's frames, oldest first, as "channel:fill" ("control" for a control frame, "time" for a time
// frame).
std::vector<std::string> contents(const SendQueue& q) {
  std::vector<std::string> out;
  for (const Frame* f : q.frames()) {
    out.push_back(f->kind == Frame::Kind::kControl ? std::string("control")
                  : f->kind == Frame::Kind::kTime  ? std::string("time")
                                                  : std::to_string(f->channel) + ":" + f->bytes.substr(0, 1));
  }
  return out;
}

TEST(WsSendQueue, BulkyFramesAreDroppedFirstOldestFirst) {
  SendQueue q(100);
  q.push(dataFrame(1, false, 20, 'a'));
  q.push(dataFrame(9, true, 30, 'b'));
  q.push(dataFrame(2, false, 20, 'c'));
  q.push(dataFrame(9, true, 30, 'd'));  // 100 bytes: full
  EXPECT_EQ(q.push(dataFrame(3, false, 20, 'e')), SendQueue::PushResult::kQueued);
  EXPECT_EQ(contents(q), (std::vector<std::string>{"1:a", "2:c", "9:d", "3:e"}));
  EXPECT_EQ(q.stats().dropped.frames, 1u);
  EXPECT_EQ(q.stats().dropped.bytes, 30u);
  EXPECT_EQ(q.stats().dropped_by_channel.at(9).frames, 1u);
  EXPECT_EQ(q.stats().dropped_by_channel.count(1), 0u);
}

TEST(WsSendQueue, WithoutBulkyFramesTheOldestOfTheSameChannelGo) {
  SendQueue q(60);
  q.push(dataFrame(1, false, 20, 'a'));
  q.push(dataFrame(2, false, 20, 'b'));
  q.push(dataFrame(2, false, 20, 'c'));
  EXPECT_EQ(q.push(dataFrame(2, false, 20, 'd')), SendQueue::PushResult::kQueued);
  EXPECT_EQ(contents(q), (std::vector<std::string>{"1:a", "2:c", "2:d"}));
  EXPECT_EQ(q.stats().dropped_by_channel.at(2).frames, 1u);
  EXPECT_EQ(q.stats().dropped_by_channel.at(2).bytes, 20u);
}

TEST(WsSendQueue, ThenTheOldestOfAnyChannelTheNewestIsKept) {
  SendQueue q(60);
  q.push(dataFrame(1, false, 20, 'a'));
  q.push(dataFrame(2, false, 20, 'b'));
  q.push(dataFrame(1, false, 20, 'c'));
  // A bigger frame of a new channel: two of the others must go, the oldest first.
  EXPECT_EQ(q.push(dataFrame(3, false, 35, 'd')), SendQueue::PushResult::kQueued);
  EXPECT_EQ(contents(q), (std::vector<std::string>{"1:c", "3:d"}));
  EXPECT_EQ(q.stats().dropped.frames, 2u);
  EXPECT_EQ(q.stats().dropped_by_channel.at(1).frames, 1u);
  EXPECT_EQ(q.stats().dropped_by_channel.at(2).frames, 1u);
}

TEST(WsSendQueue, ABulkyNewcomerDropsOlderBulkyFramesFirst) {
  SendQueue q(100);
  q.push(dataFrame(9, true, 40, 'a'));
  q.push(dataFrame(1, false, 20, 'b'));
  q.push(dataFrame(9, true, 40, 'c'));
  EXPECT_EQ(q.push(dataFrame(9, true, 40, 'd')), SendQueue::PushResult::kQueued);
  EXPECT_EQ(contents(q), (std::vector<std::string>{"1:b", "9:c", "9:d"}));
}

TEST(WsSendQueue, AFrameLargerThanTheCapIsDroppedAndNothingElse) {
  SendQueue q(50);
  q.push(dataFrame(1, false, 20, 'a'));
  EXPECT_EQ(q.push(dataFrame(9, true, 51, 'b')), SendQueue::PushResult::kDroppedNewest);
  EXPECT_EQ(contents(q), (std::vector<std::string>{"1:a"}));
  EXPECT_EQ(q.stats().dropped_by_channel.at(9).bytes, 51u);
  EXPECT_EQ(q.push(dataFrame(9, true, 50, 'c')), SendQueue::PushResult::kQueued);  // exactly the cap fits
  EXPECT_EQ(contents(q), (std::vector<std::string>{"9:c"}));
}

TEST(WsSendQueue, ControlFramesAreNeverDroppedAndRefusedWhenTheyCannotFit) {
  SendQueue q(100);
  q.push(controlFrame(40));
  q.push(dataFrame(1, false, 30, 'a'));
  q.push(controlFrame(30));
  // Data makes room for control frames.
  EXPECT_EQ(q.push(controlFrame(30)), SendQueue::PushResult::kQueued);
  EXPECT_EQ(contents(q), (std::vector<std::string>{"control", "control", "control"}));
  EXPECT_EQ(q.stats().dropped_by_channel.at(1).frames, 1u);
  // Full of control frames: a control frame is refused, a data frame dropped, nothing queued is touched.
  EXPECT_EQ(q.push(controlFrame(1)), SendQueue::PushResult::kNoRoom);
  EXPECT_EQ(q.push(dataFrame(2, false, 1)), SendQueue::PushResult::kDroppedNewest);
  Frame time;
  time.kind = Frame::Kind::kTime;
  time.bytes = timeFrame(1);
  EXPECT_EQ(q.push(time), SendQueue::PushResult::kDroppedNewest);
  EXPECT_EQ(q.stats().dropped_time.frames, 1u);
  EXPECT_EQ(q.stats().queued_bytes, 100u);
  EXPECT_EQ(q.stats().queued_frames, 3u);
}

TEST(WsSendQueue, TimeFramesAreTheirOwnChannel) {
  SendQueue q(2 * kTimeFrameSize + 5);
  q.push(dataFrame(1, false, 5, 'a'));
  for (uint64_t t = 1; t <= 3; ++t) {
    Frame f;
    f.kind = Frame::Kind::kTime;
    f.binary = true;
    f.bytes = timeFrame(t);
    q.push(std::move(f));
  }
  // The oldest time frame made room for the newest; the data frame stayed.
  EXPECT_EQ(q.front().channel, 1u);
  q.pop();
  EXPECT_EQ(q.pop().bytes, timeFrame(2));
  EXPECT_EQ(q.pop().bytes, timeFrame(3));
  EXPECT_EQ(q.stats().dropped_time.frames, 1u);
  EXPECT_EQ(q.stats().dropped_by_channel.count(0), 0u);
}

TEST(WsSendQueue, RemovingAChannelIsNotADrop) {
  SendQueue q(1000);
  q.push(dataFrame(1, false, 10, 'a'));
  q.push(dataFrame(2, true, 10, 'b'));
  q.push(dataFrame(1, false, 10, 'c'));
  EXPECT_EQ(q.removeChannel(1), 2u);
  EXPECT_EQ(q.removeChannel(7), 0u);
  EXPECT_EQ(q.stats().queued_bytes, 10u);
  EXPECT_EQ(q.stats().dropped.frames, 0u);
  EXPECT_EQ(contents(q), (std::vector<std::string>{"2:b"}));
}

// Seeded random pushes and pops: the cap is never exceeded, the byte accounting adds up, the newest frame is
// always queued when it fits the cap and the control frames, and bulky frames go before any other.
TEST(WsSendQueue, RandomTrafficNeverExceedsTheCapAndAccountsForEveryByte) {
  std::mt19937 rng(20261222);
  const size_t cap = 5000;
  SendQueue q(cap);
  uint64_t pushed_bytes = 0, control_queued = 0;
  for (int i = 0; i < 20000; ++i) {
    const int what = std::uniform_int_distribution<int>(0, 99)(rng);
    if (what < 25 && !q.empty()) {
      const Frame f = q.pop();
      if (f.kind == Frame::Kind::kControl) control_queued -= f.bytes.size();
      continue;
    }
    Frame f;
    if (what < 28) {
      f = controlFrame(std::uniform_int_distribution<size_t>(1, 200)(rng));
    } else if (what < 35) {
      f.kind = Frame::Kind::kTime;
      f.bytes = timeFrame(static_cast<uint64_t>(i));
    } else {
      const uint32_t channel = std::uniform_int_distribution<uint32_t>(1, 6)(rng);
      const bool bulky = channel == 6;  // one channel is the camera
      f = dataFrame(channel, bulky,
                    std::uniform_int_distribution<size_t>(bulky ? 500 : 1, bulky ? 3000 : 300)(rng));
    }
    const size_t size = f.bytes.size();
    const bool control = f.kind == Frame::Kind::kControl;
    const QueueStats before = q.stats();
    const SendQueue::PushResult r = q.push(std::move(f));
    pushed_bytes += size;
    ASSERT_LE(q.stats().queued_bytes, cap);
    ASSERT_LE(q.stats().max_queued_bytes, cap);
    if (control_queued + size <= cap) {
      ASSERT_EQ(r, SendQueue::PushResult::kQueued) << "a frame that fits was not queued, push " << i;
      if (control) control_queued += size;
    } else {
      ASSERT_EQ(r, control ? SendQueue::PushResult::kNoRoom : SendQueue::PushResult::kDroppedNewest);
      pushed_bytes -= control ? size : 0;  // a refused control frame is neither queued nor dropped
    }
    // Non-bulky frames are dropped only once no bulky frame is left.
    const uint64_t bulky_dropped =
        q.stats().dropped_by_channel.count(6) ? q.stats().dropped_by_channel.at(6).frames : 0;
    const uint64_t bulky_before =
        before.dropped_by_channel.count(6) ? before.dropped_by_channel.at(6).frames : 0;
    const uint64_t other_dropped = q.stats().dropped.frames - bulky_dropped;
    const uint64_t other_before = before.dropped.frames - bulky_before;
    if (other_dropped > other_before && r == SendQueue::PushResult::kQueued) {
      // Others had to go: no bulky frame is left, except the newest (the one pushed) itself.
      const std::vector<const Frame*> queued = q.frames();
      for (size_t k = 0; k + 1 < queued.size(); ++k) {
        ASSERT_FALSE(queued[k]->bulky)
            << "a non-bulky frame was dropped while a bulky one stayed, push " << i;
      }
    }
  }
  const QueueStats& s = q.stats();
  EXPECT_EQ(pushed_bytes, s.taken_bytes + s.dropped.bytes + s.queued_bytes);
  uint64_t per_channel = s.dropped_time.bytes;
  for (const auto& [channel, count] : s.dropped_by_channel) per_channel += count.bytes;
  EXPECT_EQ(per_channel, s.dropped.bytes);
  EXPECT_GT(s.dropped_by_channel.at(6).frames, 0u);  // the traffic did overflow the queue
}

TEST_F(WsSession, FramesWaitWhileTheSocketIsBusy) {
  SessionLimits limits;
  limits.socket_buffer_threshold_bytes = 1000;
  ClientSession s = opened(limits);
  s.sendTime(1);
  Frame f;
  EXPECT_FALSE(s.takeFrame(1000, &f));
  EXPECT_TRUE(s.hasFrames());
  EXPECT_TRUE(s.takeFrame(999, &f));
  EXPECT_EQ(f.bytes, timeFrame(1));
  EXPECT_FALSE(s.takeFrame(0, &f));  // empty
}

TEST_F(WsSession, AClientThatNeverReadsIsBoundedThenClosed) {
  SessionLimits limits;
  limits.send_queue_bytes = 4096;
  ClientSession s(table_, params_, limits);
  s.open(info_);
  s.onText(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1},{"id":3,"channelId":3}]})");
  const std::string payload(700, 'p');
  for (int i = 0; i < 200; ++i) {
    s.publish(image_, static_cast<uint64_t>(i), reinterpret_cast<const uint8_t*>(payload.data()), 700);
    s.publish(joints_, static_cast<uint64_t>(i), reinterpret_cast<const uint8_t*>(payload.data()), 50);
    ASSERT_LE(s.queue().stats().queued_bytes, 4096u);
  }
  EXPECT_GT(s.queue().stats().dropped_by_channel.at(image_).frames, 0u);
  EXPECT_FALSE(s.closeRequested());
  // The server's own JSON piling up unread (getParameters answered with the URDF, over and over) fills the
  // queue with what cannot be dropped: the session asks to close.
  for (int i = 0; i < 200 && !s.closeRequested(); ++i)
    s.onText(R"({"op":"getParameters","parameterNames":[]})");
  EXPECT_TRUE(s.closeRequested());
  EXPECT_EQ(
      s.closeReason(),
      "the client does not read: the send queue (4096 bytes) has no room for the server's own messages");
  EXPECT_LE(s.queue().stats().queued_bytes, 4096u);
}

}  // namespace
