#include "foxglove_bridge_node.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>
#include <vector>

#include "dds.hpp"
#include "dds_raw.hpp"
#include "derived_channels.hpp"
#include "derived_frames.hpp"
#include "foxglove_messages.hpp"
#include "known_types.hpp"
#include "node.hpp"
#include "topics.hpp"
#include "vpsc/errors.hpp"
#include "vpsc/robot_pair.hpp"
#include "vpsc/scene.hpp"
#include "web_server.hpp"
#include "ws_protocol.hpp"

namespace vpsc::foxglove_bridge {

namespace {

namespace ws = foxglove::ws;
using web::ClientId;
using web::OutgoingFrame;

// websocketpp holds at most this much unsent per client: beyond it frames wait (and are dropped) in the
// client's bounded queue. Enough for a few JPEG frames in flight on a LAN; small against the queue cap.
constexpr size_t kSocketBufferBytes = 256u << 10;
// A client frame above max_client_frame_bytes is answered with a status error by its session; one this many
// times larger is not even read (websocketpp closes the connection with 1009).
constexpr size_t kHardFrameLimitFactor = 16;
// ... but websocketpp never buffers more than this for one incoming frame (unless max_client_frame_kib asks
// for more itself).
constexpr size_t kHardFrameLimitCapBytes = 16u << 20;
// Graph messages waiting for the derive thread. Beyond it the oldest are dropped (counted): the derived
// channels are a view, never a reason to hold memory. Camera images never wait more than one (the newest).
constexpr size_t kMaxPendingDerive = 512;
constexpr auto kStatusPeriod = std::chrono::seconds(1);
constexpr uint64_t kLoggedRefusals = 10;
// Connections still in their handshake held at once, per client allowed: each holds a file descriptor for up
// to the 5 s handshake timeout, and a flood of them must not take the descriptors the open clients need.
constexpr size_t kHandshakingPerClient = 4;
// Descriptors the process needs besides the clients' (DDS sockets, the files it reads, the log).
constexpr rlim_t kOtherFileDescriptors = 256;

/// Raises the soft limit on open files to the hard one: a soft limit of 1024 (a common default) would make
/// accept() fail for everyone once the connections mid-handshake took the rest. Logs when it stays lower
/// than `needed`.
void raiseOpenFileLimit(rlim_t needed) {
  rlimit l{};
  if (::getrlimit(RLIMIT_NOFILE, &l) != 0) {
    node::warn("cannot read the open file limit (RLIMIT_NOFILE); it may be too low for " +
               std::to_string(needed) + " descriptors");
    return;
  }
  if (l.rlim_cur < l.rlim_max) {
    rlimit raised = l;
    raised.rlim_cur = l.rlim_max;
    if (::setrlimit(RLIMIT_NOFILE, &raised) == 0) l = raised;
  }
  if (l.rlim_cur != RLIM_INFINITY && l.rlim_cur < needed) {
    node::warn("the open file limit (RLIMIT_NOFILE) is " + std::to_string(l.rlim_cur) + ", below the " +
               std::to_string(needed) +
               " descriptors max_clients and the connections mid-handshake may take; raise the hard limit "
               "(ulimit -Hn, or LimitNOFILE= in a systemd unit)");
  }
}

uint64_t wallNowNs() {
  return static_cast<uint64_t>(dds_time());
}

// The send queues' clock (ws::ClientSession's now_ns): a frame's age is measured on it, so it must never go
// back -- the wall clock can (NTP).
uint64_t steadyNowNs() {
  return static_cast<uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(node::SteadyClock::now().time_since_epoch())
          .count());
}

// What a client lost: frames dropped for room (its queue full) and frames expired (too old to send).
struct Lost {
  uint64_t dropped = 0, expired = 0;
  void add(const ws::QueueStats& s) {
    dropped += s.dropped.frames;
    expired += s.expired.frames;
  }
};

std::string joined(const std::vector<std::string>& items) {
  std::string s;
  for (const std::string& i : items) s += (s.empty() ? "" : ", ") + i;
  return s.empty() ? "none" : s;
}

/// One raw reader per graph topic.
struct RawReader {
  const dds::TopicSpec* spec = nullptr;
  uint32_t channel = 0;
  bool derive_input = false;
  bool is_image = false;
  dds::Entity topic, reader, condition;
};

struct Client {
  std::unique_ptr<ws::ClientSession> session;
  std::string remote, subprotocol;
  bool close_sent = false;
};

struct GraphSample {
  const std::string* topic = nullptr;
  uint64_t receive_ns = 0;
  std::string cdr;
  bool is_image = false;
};

}  // namespace

struct FoxgloveBridgeNode::Impl {
  const FoxgloveBridgeNodeParams params;
  const RobotPair& pair;
  const Scene& scene;
  foxglove::DerivedChannels derived;  // the derive thread's once running (not thread-safe)
  ws::ServerInfo info;
  ws::SessionLimits limits;

  // Guarded by `mutex`: the channel table and the sessions (ClientSession is not thread-safe).
  std::mutex mutex;
  ws::ChannelTable table;
  ws::Parameters parameters;
  std::map<ClientId, Client> clients;
  Lost lost_by_gone_clients;                  // frames the clients already gone lost
  std::vector<uint32_t> derived_channel_ids;  // by DerivedChannels::channels() index
  std::vector<std::string> topic_names;  // of dds::topics::kAll, in order: the derive thread's input names
  std::set<uint32_t> derived_channel_set;
  std::set<uint32_t> image_channel_ids;  // the derived channels made from vpsc/camera/image

  std::unique_ptr<web::WebServer> server;
  std::atomic<uint64_t> refused{0};  // connections refused (subprotocol, max_clients)

  // The derive thread's input.
  std::mutex derive_mutex;
  std::condition_variable derive_cv;
  std::deque<GraphSample> derive_queue;
  bool derive_stop = false;
  std::atomic<uint64_t> derive_dropped{0};
  // Whether any client subscribed a derived channel / one made from the camera image: the graph messages
  // nobody would see are not derived (no JPEG for nobody).
  std::atomic<bool> derived_wanted{false};
  std::atomic<bool> image_wanted{false};
  uint64_t derive_errors = 0;   // the derive thread's own: messages whose derivation threw
  uint64_t derive_skipped = 0;  // DerivedChannels::skippedMessages() and derive_errors, under derive_mutex
  std::string derive_skip_reason;
  std::thread derive_thread;

  Impl(const FoxgloveBridgeNodeParams& p, const RobotPair& rp, const Scene& sc)
      : params(p), pair(rp), scene(sc), derived(rp, sc, bag::projectDefinitions(), p.derived) {
    info.session_id = std::to_string(wallNowNs() / 1000000);
    info.metadata["pair"] = pair.name;
    info.metadata["scene"] = scene.name;
    limits.max_text_frame_bytes = params.max_client_frame_bytes;
    limits.send_queue_bytes = params.client_queue_bytes;
    limits.socket_buffer_threshold_bytes = kSocketBufferBytes;
    limits.max_frame_age_ns = params.client_max_delay_ns;

    // The graph's topics: the DDS bytes unchanged, decoded by a client with the project's IDL.
    for (const dds::TopicSpec* spec : dds::topics::kAll) {
      topic_names.emplace_back(spec->name);
      ws::Channel c;
      c.topic = spec->name;
      c.encoding = "cdr";
      c.schema_name = spec->descriptor->m_typename;
      c.schema = bag::projectIdlText();
      c.schema_encoding = "omgidl";
      // Latched when the topic has one instance (the table keeps one message per channel): vpsc/mode and
      // vpsc/safety_status. vpsc/component_status is keyed per component, and its heartbeat is 1 Hz.
      c.latched = spec->qos == dds::QosProfile::kLatched && spec != &dds::topics::kComponentStatus;
      c.bulky = spec == &dds::topics::kCameraImage;
      table.add(std::move(c));
    }
    // The derived channels, with Foxglove's schemas.
    for (const foxglove::DerivedChannel& d : foxglove::DerivedChannels::channels()) {
      ws::Channel c;
      c.topic = d.topic;
      c.encoding = "cdr";
      c.schema_name = d.schema_name;
      c.schema = foxglove::foxgloveSchemaIdl();
      c.schema_encoding = "omgidl";
      c.latched = d.latched;
      c.bulky = d.bulky;
      const uint32_t id = table.add(std::move(c));
      derived_channel_ids.push_back(id);
      derived_channel_set.insert(id);
      if (d.schema_name == foxglove::kCompressedImageSchema ||
          d.schema_name == foxglove::kCameraCalibrationSchema) {
        image_channel_ids.insert(id);
      }
    }
    parameters["/robot_description"] = derived.robotDescriptionUrdf();
    // What needs no input (the scene, the frustum, the robot description) is ready before the graph sends.
    for (const foxglove::DerivedMessage& m : derived.initialMessages(wallNowNs())) {
      const uint32_t id = derived_channel_ids.at(m.channel);
      table.setLatched(id, m.timestamp_ns, std::make_shared<const std::string>(m.cdr));
    }
    // Each arm alone, with the same "<arm>/" names as its transforms' frames (the files name them base_link).
    parameters["/manipulator/robot_description"] = foxglove::armUrdf(pair, 0);
    parameters["/camera_arm/robot_description"] = foxglove::armUrdf(pair, 1);

    web::WebServerOptions o;
    o.name = "vpsc-foxglove-bridge";
    o.self_in_logs = "the bridge";
    o.address = params.address;
    o.port = params.port;
    o.max_clients = static_cast<size_t>(params.max_clients);
    o.max_handshaking = kHandshakingPerClient * o.max_clients;
    raiseOpenFileLimit(static_cast<rlim_t>(o.max_clients + o.max_handshaking) + kOtherFileDescriptors);
    o.max_incoming_frame_bytes =
        std::max(params.max_client_frame_bytes,
                 std::min(params.max_client_frame_bytes * kHardFrameLimitFactor, kHardFrameLimitCapBytes));
    o.socket_buffer_bytes = kSocketBufferBytes;
    web::WebHandlers h;
    h.judge_handshake = [](const http::Request&, const std::vector<std::string>& offered,
                           std::string* selected, http::Response* refusal) {
      *selected = ws::selectSubprotocol(offered);
      if (!selected->empty()) return true;
      refusal->status = 400;
      refusal->body = std::string("vpsc-foxglove-bridge speaks the WebSocket subprotocols ") +
                      ws::kSubprotocolSdk + " and " + ws::kSubprotocolWebsocket + "; the client offered " +
                      joined(offered) + "\n";
      return false;
    };
    h.on_refused = [this](const std::string& remote, const std::string& why) {
      // The first few in the log, the rest only counted in the status: refusals must not flood the log.
      const uint64_t n = ++refused;
      if (n <= kLoggedRefusals) {
        node::warn("refused client " + remote + ": " + why +
                   (n == kLoggedRefusals ? " (further refusals are counted in the status)" : ""));
      }
    };
    h.on_handshake_overflow = [cap = o.max_handshaking](uint64_t closed, uint64_t total) {
      node::warn("closed " + std::to_string(closed) + (closed == 1 ? " connection" : " connections") +
                 " at once: " + std::to_string(cap) + " were already mid-handshake (4 x max_clients; " +
                 std::to_string(total) + " closed so far)");
    };
    h.on_open = [this](ClientId id, const http::Request& request, const std::string& subprotocol) {
      onOpen(id, request.remote, subprotocol);
    };
    h.on_message = [this](ClientId id, const std::string& payload, bool binary) {
      onMessage(id, payload, binary);
    };
    h.on_close = [this](ClientId id, const std::string& why) { onClose(id, why); };
    h.next_frame = [this](ClientId id, size_t buffered, OutgoingFrame* out) {
      return nextFrame(id, buffered, out);
    };
    server = std::make_unique<web::WebServer>(o, std::move(h));
    server->listen();
  }

  ~Impl() {
    if (server) server->stop();
    stopDerive();
  }

  // ---- the server thread's callbacks ----
  void onOpen(ClientId id, const std::string& remote, const std::string& subprotocol) {
    size_t n = 0;
    {
      std::lock_guard<std::mutex> lock(mutex);
      Client& c = clients[id];
      c.session = std::make_unique<ws::ClientSession>(table, parameters, limits);
      c.remote = remote;
      c.subprotocol = subprotocol;
      c.session->open(info);
      n = clients.size();
    }
    node::info("client " + remote + " connected (" + subprotocol + "); " + std::to_string(n) +
               (n == 1 ? " client" : " clients"));
  }

  void onMessage(ClientId id, const std::string& payload, bool binary) {
    std::string close_reason;
    {
      std::lock_guard<std::mutex> lock(mutex);
      const auto it = clients.find(id);
      if (it == clients.end()) return;
      ws::ClientSession& s = *it->second.session;
      if (binary) {
        s.onBinary(reinterpret_cast<const uint8_t*>(payload.data()), payload.size());
      } else {
        s.onText(payload);
      }
      if (s.closeRequested() && !it->second.close_sent) {
        it->second.close_sent = true;
        close_reason = s.closeReason();
      }
      updateWanted();
    }
    server->wake(id);  // its answers; before the close below, which the server runs after them
    if (!close_reason.empty()) closeClient(id, close_reason);
  }

  void onClose(ClientId id, const std::string& why) {
    std::string remote, subprotocol;
    Lost lost;
    size_t n = 0;
    {
      std::lock_guard<std::mutex> lock(mutex);
      const auto it = clients.find(id);
      if (it == clients.end()) return;
      remote = it->second.remote;
      subprotocol = it->second.subprotocol;
      lost.add(it->second.session->queue().stats());
      lost_by_gone_clients.dropped += lost.dropped;
      lost_by_gone_clients.expired += lost.expired;
      clients.erase(it);
      n = clients.size();
      updateWanted();
    }
    node::info("client " + remote + " (" + subprotocol + ") disconnected: " + why + "; it lost " +
               std::to_string(lost.dropped) + " frames for room and " + std::to_string(lost.expired) +
               " too old to send; " + std::to_string(n) + (n == 1 ? " client" : " clients"));
  }

  bool nextFrame(ClientId id, size_t buffered, OutgoingFrame* out) {
    std::lock_guard<std::mutex> lock(mutex);
    const auto it = clients.find(id);
    if (it == clients.end()) return false;
    ws::Frame f;
    if (!it->second.session->takeFrame(buffered, steadyNowNs(), &f)) return false;
    out->binary = f.binary;
    out->bytes = std::move(f.bytes);
    return true;
  }

  void closeClient(ClientId id, const std::string& reason) {
    node::warn("closing client " + std::to_string(id) + ": " + reason);
    server->close(id, ws::kCloseCodePolicyViolation, reason);
  }

  /// Under `mutex`: whether any client subscribed a derived channel, and one made from the camera image.
  void updateWanted() {
    bool derived_any = false, image = false;
    for (const auto& [id, c] : clients) {
      for (const auto& [channel, subscription] : c.session->subscriptions()) {
        derived_any = derived_any || derived_channel_set.count(channel) > 0;
        image = image || image_channel_ids.count(channel) > 0;
      }
    }
    derived_wanted = derived_any;
    image_wanted = image;
  }

  // ---- publishing (any thread but the server's) ----
  /// A message on a channel: kept when the channel is latched, queued for every subscribed client, and the
  /// server woken for those.
  void publish(uint32_t channel, uint64_t timestamp_ns, const uint8_t* data, size_t size) {
    std::vector<ClientId> woken;
    {
      std::lock_guard<std::mutex> lock(mutex);
      const ws::Channel* c = table.find(channel);
      if (c && c->latched) {
        table.setLatched(channel, timestamp_ns,
                         std::make_shared<const std::string>(reinterpret_cast<const char*>(data), size));
      }
      // Read under the lock: the DDS and derive threads both publish, and each queue sees its times in order.
      const uint64_t now = steadyNowNs();
      for (auto& [id, client] : clients) {
        if (client.session->publish(channel, timestamp_ns, data, size, now)) woken.push_back(id);
      }
    }
    for (const ClientId id : woken) server->wake(id);
  }

  void sendTime(uint64_t now_ns) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (clients.empty()) return;
      const uint64_t now = steadyNowNs();
      for (auto& [id, client] : clients) client.session->sendTime(now_ns, now);
    }
    server->wakeAll();
  }

  // ---- the derive thread ----
  void queueForDerive(const std::string* topic, uint64_t receive_ns, std::string&& cdr, bool is_image) {
    {
      std::lock_guard<std::mutex> lock(derive_mutex);
      if (is_image) {
        // The newest image replaces one still waiting: JPEG only of what is current.
        for (GraphSample& s : derive_queue) {
          if (s.is_image) {
            s.receive_ns = receive_ns;
            s.cdr = std::move(cdr);
            derive_dropped++;
            return;
          }
        }
      }
      if (derive_queue.size() >= kMaxPendingDerive) {
        derive_queue.pop_front();
        derive_dropped++;
      }
      derive_queue.push_back(GraphSample{topic, receive_ns, std::move(cdr), is_image});
    }
    derive_cv.notify_one();
  }

  void deriveLoop() {
    std::vector<foxglove::DerivedMessage> out;
    for (;;) {
      GraphSample s;
      {
        std::unique_lock<std::mutex> lock(derive_mutex);
        derive_cv.wait(lock, [this] { return derive_stop || !derive_queue.empty(); });
        if (derive_stop) return;
        s = std::move(derive_queue.front());
        derive_queue.pop_front();
      }
      if (s.is_image && !image_wanted) continue;  // unsubscribed while it waited
      out.clear();
      // DerivedChannels skips and counts what does not fit instead of throwing; anything that still escapes
      // (an allocation, an encoder) costs this one message, never the thread -- which would end the process.
      try {
        derived.onGraphMessage(*s.topic, s.receive_ns, reinterpret_cast<const uint8_t*>(s.cdr.data()),
                               s.cdr.size(), &out);
        for (const foxglove::DerivedMessage& m : out) {
          if (m.channel >= derived_channel_ids.size()) continue;
          publish(derived_channel_ids[m.channel], m.timestamp_ns,
                  reinterpret_cast<const uint8_t*>(m.cdr.data()), m.cdr.size());
        }
      } catch (const std::exception& e) {
        if (derive_errors++ == 0)
          node::warn(std::string("deriving from ") + *s.topic + " failed: " + e.what() +
                     " (further failures are counted in the status)");
      }
      {
        std::lock_guard<std::mutex> lock(derive_mutex);
        derive_skipped = derived.skippedMessages() + derive_errors;
        if (derived.skippedMessages() > 0) derive_skip_reason = derived.lastSkipReason();
      }
    }
  }

  void stopDerive() {
    {
      std::lock_guard<std::mutex> lock(derive_mutex);
      derive_stop = true;
    }
    derive_cv.notify_all();
    if (derive_thread.joinable()) derive_thread.join();
  }

  // ---- status ----
  /// The status line; *lost_total: every frame any client lost so far (dropped and expired).
  std::string statusText(uint64_t* lost_total) {
    size_t n = 0, queued = 0;
    Lost lost;
    {
      std::lock_guard<std::mutex> lock(mutex);
      n = clients.size();
      lost = lost_by_gone_clients;
      const uint64_t now = steadyNowNs();
      for (auto& [id, c] : clients) {
        // A client that reads nothing never calls takeFrame: its stale frames go here, once a second.
        c.session->expire(now);
        queued += c.session->queue().stats().queued_bytes;
        lost.add(c.session->queue().stats());
        if (c.session->closeRequested() && !c.close_sent) {
          // A control frame found no room (the client reads nothing): the session asked to close.
          c.close_sent = true;
          closeClient(id, c.session->closeReason());
        }
      }
    }
    *lost_total = lost.dropped + lost.expired;
    std::ostringstream os;
    os << n << (n == 1 ? " client" : " clients") << " on ws://" << params.address << ":" << server->port()
       << ", " << queued << " bytes queued (" << server->bufferedBytes() << " in sockets), " << lost.dropped
       << " frames dropped, " << lost.expired << " expired (older than "
       << params.client_max_delay_ns / 1000000 << " ms)";
    if (refused > 0) os << ", " << refused << " connections refused";
    if (const uint64_t overflow = server->handshakeOverflowCount(); overflow > 0)
      os << ", " << overflow << " closed mid-handshake (too many at once)";
    {
      std::lock_guard<std::mutex> lock(derive_mutex);
      if (derive_skipped > 0)
        os << "; derived: " << derive_skipped << " graph messages skipped (last: " << derive_skip_reason
           << ")";
    }
    const uint64_t derive_dropped_now = derive_dropped;
    if (derive_dropped_now > 0) os << "; " << derive_dropped_now << " graph messages not derived (behind)";
    return os.str();
  }
};

FoxgloveBridgeNode::FoxgloveBridgeNode(const FoxgloveBridgeNodeParams& params, const RobotPair& pair,
                                       const Scene& scene)
    : impl_(std::make_unique<Impl>(params, pair, scene)) {}

FoxgloveBridgeNode::~FoxgloveBridgeNode() = default;

uint16_t FoxgloveBridgeNode::port() const {
  return impl_->server->port();
}

int FoxgloveBridgeNode::run() {
  Impl& s = *impl_;
  dds::Participant participant;
  node::StatusReporter status(participant);
  dds::WaitSet waitset(participant);
  std::vector<RawReader> readers;
  readers.reserve(std::size(dds::topics::kAll));
  const std::vector<std::string>& inputs = foxglove::DerivedChannels::inputTopics();
  for (const dds::TopicSpec* spec : dds::topics::kAll) {
    RawReader r;
    r.spec = spec;
    r.channel = s.table.findTopic(spec->name)->id;
    r.derive_input = std::find(inputs.begin(), inputs.end(), spec->name) != inputs.end();
    r.is_image = spec == &dds::topics::kCameraImage;
    r.topic = dds::Entity(
        dds::check(dds_create_topic(participant.get(), spec->descriptor, spec->name, nullptr, nullptr),
                   std::string("create topic ") + spec->name));
    dds::Qos qos(spec->qos);
    r.reader = dds::Entity(dds::check(dds_create_reader(participant.get(), r.topic.get(), qos.get(), nullptr),
                                      std::string("create reader on ") + spec->name));
    r.condition = dds::Entity(dds::check(dds_create_readcondition(r.reader.get(), DDS_ANY_STATE),
                                         std::string("create read condition on ") + spec->name));
    waitset.attach(r.condition.get());
    readers.push_back(std::move(r));
  }

  s.derive_thread = std::thread([&s] { s.deriveLoop(); });
  s.server->start();
  node::info("serving the Foxglove WebSocket protocol on ws://" + s.params.address + ":" +
             std::to_string(s.server->port()) + " (" + std::to_string(s.table.channels().size()) +
             " channels: " + std::to_string(readers.size()) + " graph topics, " +
             std::to_string(s.derived_channel_ids.size()) + " derived) for " + s.pair.name + " in scene '" +
             s.scene.name + "', DDS domain " + std::to_string(participant.domain()));
  status.set(vpsc_msgs_STATUS_OK,
             "serving on ws://" + s.params.address + ":" + std::to_string(s.server->port()));

  const auto time_period = std::chrono::duration_cast<node::SteadyClock::duration>(
      std::chrono::duration<double>(1.0 / s.params.time_rate_hz));
  auto next_time = node::SteadyClock::now();
  auto next_status = node::SteadyClock::now() + kStatusPeriod;
  std::string cdr;
  uint64_t lost_reported = 0;
  while (waitset.waitUntil(std::min(next_time, next_status))) {
    for (size_t i = 0; i < readers.size(); ++i) {
      RawReader& r = readers[i];
      dds_sample_info_t sample_info;
      while (bag::takeRaw(r.reader.get(), &cdr, &sample_info)) {
        if (!sample_info.valid_data) continue;
        const uint64_t receive_ns = wallNowNs();
        const uint64_t stamp = sample_info.source_timestamp > 0
                                   ? static_cast<uint64_t>(sample_info.source_timestamp)
                                   : receive_ns;
        s.publish(r.channel, stamp, reinterpret_cast<const uint8_t*>(cdr.data()), cdr.size());
        if (r.derive_input && (r.is_image ? s.image_wanted : s.derived_wanted)) {
          s.queueForDerive(&s.topic_names[i], receive_ns, std::move(cdr), r.is_image);
          cdr = std::string();
        }
        status.countCycle();
      }
    }
    const auto now = node::SteadyClock::now();
    if (now >= next_time) {
      s.sendTime(wallNowNs());
      next_time = std::max(next_time + time_period, now);
    }
    if (now >= next_status) {
      uint64_t lost = 0;
      const std::string text = s.statusText(&lost);
      // WARN while clients lose frames (slow or stalled): the graph is unaffected, the view is not.
      status.update(lost > lost_reported ? vpsc_msgs_STATUS_WARN : vpsc_msgs_STATUS_OK, text);
      lost_reported = lost;
      next_status = now + kStatusPeriod;
    }
    status.tick();
  }
  node::info("stopping: closing " + std::to_string(s.server->clientCount()) + " client connections");
  s.server->stop();
  s.stopDerive();
  return 0;
}

}  // namespace vpsc::foxglove_bridge
