// The Foxglove WebSocket protocol (v1: subprotocols "foxglove.sdk.v1" and "foxglove.websocket.v1", the same
// wire format) as far as it needs no socket: the subprotocol choice, the channel table, the server's JSON and
// binary frames, a client's requests parsed and validated, and each client's bounded send queue. The
// websocket server (components/vpsc-foxglove-bridge, websocketpp) only moves frames between sockets and
// ClientSessions, so everything here is tested and fuzzed in-process (tests/unit/test_ws_protocol.cpp,
// tests/fuzz/fuzz_foxglove_protocol.cpp). DDS-free, socket-free, no clock: the caller passes every time.
//
// The bridge is read-only: it declares the capabilities "time", "parameters" and "parametersSubscribe" and no
// "clientPublish"; a client's advertise, unadvertise, setParameters and binary frames are answered with a
// status error. Parameter values are strings (the robots' URDF as "/robot_description") and never change.
//
// C++17 (the websocketpp translation unit includes this header); no nlohmann-json in the interface.
// NOT thread-safe: a ChannelTable and its ClientSessions are used by one thread at a time (the server
// serialises every call, e.g. on its asio thread or under one mutex). A ClientSession keeps a reference to
// its ChannelTable and Parameters, which must outlive it.
//
// Wire format (little-endian), the server's binary frames:
//   message data: 0x01, uint32 subscription id, uint64 timestamp (ns since the epoch), payload (the channel's
//                 encoding, here CDR with its encapsulation header)
//   time:         0x02, uint64 timestamp (ns since the epoch)
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <list>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace vpsc::foxglove::ws {

inline constexpr const char* kSubprotocolSdk = "foxglove.sdk.v1";              ///< current Foxglove clients
inline constexpr const char* kSubprotocolWebsocket = "foxglove.websocket.v1";  ///< older ones, Lichtblick

/// The subprotocol to answer a handshake with: the FIRST entry of `offered` (the client's own order of
/// preference, as the Sec-WebSocket-Protocol header lists it) that is one of the two above, compared exactly
/// (case-sensitive, as RFC 6455 tokens are). Empty: none is spoken here, refuse the handshake (HTTP 400).
std::string selectSubprotocol(const std::vector<std::string>& offered);

/// The capabilities serverInfo declares, in this order: "time", "parameters", "parametersSubscribe".
const std::vector<std::string>& serverCapabilities();

// ---------------------------------------------------------------------------------------------------------
// Channels

struct Channel {
  uint32_t id = 0;               ///< assigned by ChannelTable::add, never reused in one table
  std::string topic;             ///< "vpsc/joint_states", "vpsc/foxglove/transforms", ...
  std::string encoding = "cdr";  ///< the messages' encoding
  std::string schema_name;       ///< "vpsc_msgs::JointStates", "foxglove::FrameTransforms"
  std::string schema;            ///< the schema text (OMG IDL)
  std::string schema_encoding = "omgidl";
  /// The bridge's own flags (not sent to clients). latched: the last message stays valid until replaced and
  /// is sent to each new subscriber at once. bulky: large and frequent (the camera image): a slow client's
  /// queue drops these first.
  bool latched = false;
  bool bulky = false;
};

/// The last message of a latched channel.
struct LatchedMessage {
  uint64_t timestamp_ns = 0;
  std::shared_ptr<const std::string> payload;  ///< shared by every session that sends it
};

/// The channels the server advertises. Channels can be added and removed while clients are connected: the
/// server then calls ClientSession::advertise / unadvertise on every session.
class ChannelTable {
 public:
  /// Adds a channel (its `id` is ignored) and returns its id: 1, 2, ... in the order of adding, never reused
  /// after a removal (a client caches a schema per id). Throws std::invalid_argument naming the field when
  /// the topic, encoding, schema name or schema encoding is empty, or when a channel with that topic exists.
  uint32_t add(Channel channel);
  /// Removes a channel and its latched message; false when there is no such channel.
  bool remove(uint32_t id);
  /// nullptr when there is no such channel. The pointer stays valid until that channel is removed.
  const Channel* find(uint32_t id) const;
  const Channel* findTopic(const std::string& topic) const;
  /// Every channel, by id.
  const std::map<uint32_t, Channel>& channels() const { return channels_; }

  /// Keeps `payload` as the channel's latched message (only for a latched channel; false otherwise, and for
  /// an unknown id). The server calls it with every message of a latched channel, before publishing it.
  bool setLatched(uint32_t id, uint64_t timestamp_ns, std::shared_ptr<const std::string> payload);
  /// The channel's latched message, nullptr when it has none (yet).
  const LatchedMessage* latched(uint32_t id) const;

 private:
  std::map<uint32_t, Channel> channels_;
  std::map<uint32_t, LatchedMessage> latched_;
  uint32_t next_id_ = 1;
};

/// Parameter name -> value (a string: the URDF text). Served to getParameters and subscribeParameterUpdates;
/// values never change while the server runs, so subscribers get the current values once.
using Parameters = std::map<std::string, std::string>;

// ---------------------------------------------------------------------------------------------------------
// The server's frames (exactly the spec's fields; the builders do not validate the channel table)

struct ServerInfo {
  std::string name = "vpsc-foxglove-bridge";
  std::map<std::string, std::string> metadata;  ///< free-form key -> value, sent as the "metadata" object
  std::string session_id;                       ///< identifies this server run (e.g. its start time in ms)
};

enum class StatusLevel : int { kInfo = 0, kWarning = 1, kError = 2 };

/// {"op":"serverInfo","name","capabilities":serverCapabilities(),"supportedEncodings":[],"metadata",
/// "sessionId"}.
std::string serverInfoJson(const ServerInfo& info);
/// {"op":"advertise","channels":[{"id","topic","encoding","schemaName","schema","schemaEncoding"}, ...]}.
std::string advertiseJson(const std::vector<const Channel*>& channels);
/// {"op":"unadvertise","channelIds":[...]}.
std::string unadvertiseJson(const std::vector<uint32_t>& channel_ids);
/// {"op":"status","level","message"} and "id" when `id` is not empty.
std::string statusJson(StatusLevel level, const std::string& message, const std::string& id = "");
/// {"op":"parameterValues","parameters":[{"name","value"}, ...]} in the order given, and "id" when the
/// request had one (`id` not nullopt).
std::string parameterValuesJson(const std::vector<std::pair<std::string, std::string>>& values,
                                const std::optional<std::string>& id);

inline constexpr uint8_t kOpMessageData = 0x01;
inline constexpr uint8_t kOpTime = 0x02;
inline constexpr size_t kMessageDataHeaderSize = 13;  ///< opcode, uint32 subscription id, uint64 timestamp
inline constexpr size_t kTimeFrameSize = 9;

/// One message data frame: header and payload written into one string allocated once (the payload is copied
/// exactly once; the server then moves the string into its websocket message).
std::string messageDataFrame(uint32_t subscription_id, uint64_t timestamp_ns, const uint8_t* payload,
                             size_t size);
std::string timeFrame(uint64_t timestamp_ns);

// ---------------------------------------------------------------------------------------------------------
// The send queue

/// A frame waiting for a client's socket.
struct Frame {
  enum class Kind : uint8_t {
    kControl,  ///< a JSON text frame (serverInfo, advertise, status, parameterValues ...): never dropped
    kMessage,  ///< message data of `channel`
    kTime,     ///< a time frame
  };
  Kind kind = Kind::kControl;
  uint32_t channel = 0;  ///< kMessage: the channel id
  bool bulky = false;    ///< kMessage: the channel's bulky flag
  bool binary = false;   ///< a binary websocket frame (message data, time) or a text one (JSON)
  std::string bytes;     ///< the frame's payload as it goes on the websocket
};

struct DropCount {
  uint64_t frames = 0;
  uint64_t bytes = 0;
};

struct QueueStats {
  size_t queued_bytes = 0;  ///< sum of the queued frames' bytes (never above the cap)
  size_t queued_frames = 0;
  size_t max_queued_bytes = 0;  ///< the most queued_bytes has been
  uint64_t taken_frames = 0;    ///< frames handed to the socket
  uint64_t taken_bytes = 0;
  DropCount dropped;                                 ///< every dropped frame (message data and time)
  std::map<uint32_t, DropCount> dropped_by_channel;  ///< message data frames dropped, per channel id
  DropCount dropped_time;                            ///< time frames dropped
};

/// A client's bounded queue of frames, FIFO. The sum of the queued frames' sizes never exceeds the cap. A
/// push that would exceed it makes room by dropping queued frames, in this order:
///   1. the oldest bulky message data frames (any channel),
///   2. the oldest frames of the pushed frame's own channel (for a time frame: the oldest time frames),
///   3. the oldest message data or time frames of any channel;
/// the pushed (newest) frame itself is dropped only when it cannot fit even then: larger than the cap alone,
/// or the rest of the cap held by control frames. Control frames are never dropped: a control frame that does
/// not fit after step 3 is refused (kNoRoom) and the session asks to close the connection, since a client
/// that leaves the server's own JSON unread is not reading at all. Every dropped frame is counted (per
/// channel, frames and bytes).
class SendQueue {
 public:
  /// Throws std::invalid_argument when cap_bytes is 0.
  explicit SendQueue(size_t cap_bytes);
  // Not copyable: its index holds iterators into its own list. Moving keeps them valid (std::list).
  SendQueue(const SendQueue&) = delete;
  SendQueue& operator=(const SendQueue&) = delete;
  SendQueue(SendQueue&&) = default;
  SendQueue& operator=(SendQueue&&) = default;

  enum class PushResult {
    kQueued,         ///< queued (older frames may have been dropped to make room)
    kDroppedNewest,  ///< a message data or time frame that could not fit: dropped and counted
    kNoRoom,         ///< a control frame that could not fit: not queued (nothing else changed)
  };
  PushResult push(Frame frame);

  bool empty() const { return order_.empty(); }
  /// The oldest frame; the queue must not be empty.
  const Frame& front() const;
  /// Removes and returns the oldest frame (counted as taken); the queue must not be empty.
  Frame pop();
  /// Removes every queued message data frame of `channel` (unsubscribed or unadvertised: the client would
  /// not know its subscription id any more). Not counted as dropped. Returns how many were removed.
  size_t removeChannel(uint32_t channel);
  /// The queued frames, oldest first (valid until the next push, pop or removeChannel).
  std::vector<const Frame*> frames() const;

  size_t capBytes() const { return cap_; }
  const QueueStats& stats() const { return stats_; }

 private:
  // A frame's drop class: frames of one class are dropped oldest first. Control frames have their own class
  // and are never dropped.
  struct Key {
    Frame::Kind kind;
    uint32_t channel;
    bool bulky;
    bool operator<(const Key& o) const;
  };
  struct Entry {
    uint64_t seq;  // push order
    Key key;
    Frame frame;
  };
  using Order = std::list<Entry>;
  void dropOldest(Order::iterator it);
  bool dropOldestWhere(bool (*match)(const Key&, const Key&), const Key& pushed);
  void erase(Order::iterator it, size_t bytes);  // `bytes`: the frame's size (its string may be moved out)

  size_t cap_;
  size_t control_bytes_ = 0;  // the queued control frames' bytes (never dropped)
  uint64_t next_seq_ = 0;
  Order order_;                                        // every queued frame, oldest first
  std::map<Key, std::deque<Order::iterator>> by_key_;  // the same frames per drop class, oldest first
  QueueStats stats_;
};

// ---------------------------------------------------------------------------------------------------------
// A client's session

/// The websocket close code (RFC 6455 §7.4.1) for a session that asked to close: policy violation.
inline constexpr uint16_t kCloseCodePolicyViolation = 1008;

struct SessionLimits {
  size_t max_text_frame_bytes = 65536;  ///< a larger client text frame is refused unparsed (a bad request)
  size_t max_subscriptions = 256;       ///< active subscriptions per client
  /// After this many bad requests in a row (a good request resets the count) the session asks to close.
  int max_consecutive_bad_requests = 10;
  size_t send_queue_bytes = 8u << 20;  ///< the send queue's cap
  /// takeFrame hands out a frame only while the socket's own write buffer holds fewer bytes than this, so
  /// that frames wait (and are dropped) in the bounded queue, not in the socket library's unbounded buffer.
  size_t socket_buffer_threshold_bytes = 256u << 10;
};

/// One connected client: its subscriptions, its parameter subscriptions, its send queue, and what it is
/// answered. Every input is validated; a bad request is answered with a status error (level 2) naming the
/// op, the field, the value and what is valid, and the client stays connected until
/// max_consecutive_bad_requests bad requests in a row, after which closeRequested() is true (with a reason)
/// and every further input is ignored. The server then closes the connection (kCloseCodePolicyViolation,
/// with closeReason(); the frames still queued, the last status error among them, may be written first).
///
/// Client ops: subscribe, unsubscribe, getParameters, subscribeParameterUpdates, unsubscribeParameterUpdates.
/// setParameters, advertise, unadvertise and binary frames: status error (read-only bridge). Any other op:
/// status error naming it. Fields the spec does not define are ignored (a newer client may send more).
/// A request with some invalid entries (e.g. one unknown channel among several subscriptions) applies its
/// valid entries and is answered with one status error listing the others; it counts as bad.
class ClientSession {
 public:
  /// Throws std::invalid_argument on limits of 0 (naming the field).
  ClientSession(const ChannelTable& channels, const Parameters& parameters, SessionLimits limits = {});

  /// Queues serverInfo and an advertise of every channel in the table (also when there is none, as the spec
  /// asks). Call once, when the connection opens.
  void open(const ServerInfo& info);

  /// A text frame / a binary frame from the client.
  void onText(const char* data, size_t size);
  void onText(const std::string& text) { onText(text.data(), text.size()); }
  void onBinary(const uint8_t* data, size_t size);

  /// The server added these channels to the table: queues one advertise of them. Unknown ids are skipped.
  void advertise(const std::vector<uint32_t>& channel_ids);
  /// The server removed (or is about to remove) these channels: queues one unadvertise, ends this client's
  /// subscriptions to them and removes their queued message data.
  void unadvertise(const std::vector<uint32_t>& channel_ids);

  /// A message on `channel_id`: queued as message data when this client is subscribed to it (the payload is
  /// copied once, into the frame); false when it is not subscribed or the session asked to close (nothing
  /// queued). The frame's bulky flag is the channel's.
  bool publish(uint32_t channel_id, uint64_t timestamp_ns, const uint8_t* payload, size_t size);
  /// Queues a time frame.
  void sendTime(uint64_t timestamp_ns);
  /// Queues a status message.
  void sendStatus(StatusLevel level, const std::string& message, const std::string& id = "");

  /// The subscription id of this client for `channel_id`, nullopt when it is not subscribed.
  std::optional<uint32_t> subscriptionId(uint32_t channel_id) const;
  /// channel id -> subscription id, every active subscription.
  const std::map<uint32_t, uint32_t>& subscriptions() const { return by_channel_; }
  /// The parameter names this client has subscribed to updates of.
  const std::set<std::string>& parameterSubscriptions() const { return parameter_subscriptions_; }

  /// The next frame to write when the socket's write buffer holds fewer than
  /// limits.socket_buffer_threshold_bytes bytes (`socket_buffered_bytes`, e.g. websocketpp's
  /// get_buffered_amount()): moves it into *out and returns true; false (nothing taken) when the queue is
  /// empty or the socket is still busy. The server calls it until false after every push and every write.
  bool takeFrame(size_t socket_buffered_bytes, Frame* out);
  bool hasFrames() const { return !queue_.empty(); }
  const SendQueue& queue() const { return queue_; }

  /// True once the session wants the connection closed: too many bad requests in a row, or a control frame
  /// that found no room in the send queue. closeReason() says which (with the last error).
  bool closeRequested() const { return close_requested_; }
  const std::string& closeReason() const { return close_reason_; }

  uint64_t badRequests() const { return bad_requests_; }  ///< since open
  int consecutiveBadRequests() const { return consecutive_bad_; }
  const std::string& lastError() const { return last_error_; }  ///< the last status error's message

 private:
  void handleRequest(const char* data, size_t size);
  void bad(const std::string& message);
  void queueControl(std::string json);
  void endSubscription(uint32_t channel_id);

  const ChannelTable& channels_;
  const Parameters& parameters_;
  SessionLimits limits_;
  SendQueue queue_;
  std::map<uint32_t, uint32_t> by_channel_;       // channel id -> subscription id
  std::map<uint32_t, uint32_t> by_subscription_;  // subscription id -> channel id
  std::set<std::string> parameter_subscriptions_;
  bool close_requested_ = false;
  std::string close_reason_;
  std::string last_error_;
  uint64_t bad_requests_ = 0;
  int consecutive_bad_ = 0;
};

}  // namespace vpsc::foxglove::ws
