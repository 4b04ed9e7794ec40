// The Foxglove WebSocket protocol without a socket (ws_protocol.hpp). Requests are parsed with nlohmann-json
// and validated field by field; errors name the op, the field (with its index), the value and what is valid,
// since they are shown to an engineer in Foxglove's problems panel.
#include "ws_protocol.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace vpsc::foxglove::ws {

namespace {

using Json = nlohmann::json;

// JSON text of a value built here. Strings may come from a client (echoed in errors) or from files (URDFs);
// replacing invalid UTF-8 instead of throwing keeps a bad byte from turning into an exception.
std::string dump(const Json& j) {
  return j.dump(-1, ' ', false, Json::error_handler_t::replace);
}

// A client's value echoed in an error: short, so that a 64 KiB field does not come back as a 64 KiB status.
std::string echo(const Json& value) {
  constexpr size_t kMax = 60;
  std::string text = dump(value);
  if (text.size() > kMax) text = text.substr(0, kMax) + "...";
  return text;
}

const char* typeName(const Json& v) {
  // nlohmann's type_name() says "number" for every number; an engineer wants to know which.
  if (v.is_number_float()) return "a non-integer number";
  return v.type_name();
}

void putU32(char* out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out[i] = static_cast<char>((v >> (8 * i)) & 0xffu);
}
void putU64(char* out, uint64_t v) {
  for (int i = 0; i < 8; ++i) out[i] = static_cast<char>((v >> (8 * i)) & 0xffu);
}

// A JSON number that is a uint32 id. nlohmann reads 3.0 as a float: refused, ids are integers.
std::optional<uint32_t> asUint32(const Json& v) {
  if (v.is_number_unsigned()) {
    const auto u = v.get<uint64_t>();
    if (u <= std::numeric_limits<uint32_t>::max()) return static_cast<uint32_t>(u);
    return std::nullopt;
  }
  if (v.is_number_integer()) {
    const auto i = v.get<int64_t>();
    if (i >= 0 && i <= static_cast<int64_t>(std::numeric_limits<uint32_t>::max()))
      return static_cast<uint32_t>(i);
  }
  return std::nullopt;
}

constexpr const char* kUint32Range = "an integer in [0, 4294967295]";

std::string joinErrors(const std::vector<std::string>& errors) {
  std::string out;
  for (const std::string& e : errors) {
    if (!out.empty()) out += "; ";
    out += e;
  }
  return out;
}

// The string array `field` of `request` (op `op`): parameterNames. Empty means "all" where the spec says so.
// Returns false with *error set when it is missing or not an array of strings.
bool stringArray(const Json& request, const char* op, const char* field, std::vector<std::string>* out,
                 std::string* error) {
  const auto it = request.find(field);
  if (it == request.end()) {
    *error = std::string(op) + ": missing field '" + field + "' (an array of strings)";
    return false;
  }
  if (!it->is_array()) {
    *error = std::string(op) + ": '" + field + "' is " + typeName(*it) + " " + echo(*it) +
             ", expected an array of strings";
    return false;
  }
  for (size_t i = 0; i < it->size(); ++i) {
    const Json& v = (*it)[i];
    if (!v.is_string()) {
      *error = std::string(op) + ": " + field + "[" + std::to_string(i) + "] is " + typeName(v) + " " +
               echo(v) + ", expected a string";
      return false;
    }
    out->push_back(v.get<std::string>());
  }
  return true;
}

// Checks every limit (before the queue is built from one of them) and returns the queue's cap.
size_t validQueueCap(const SessionLimits& limits) {
  const auto positive = [](size_t v, const char* field) {
    if (v == 0) {
      throw std::invalid_argument(std::string("Foxglove session limits: ") + field + " is 0 (at least 1)");
    }
  };
  positive(limits.max_text_frame_bytes, "max_text_frame_bytes");
  positive(limits.max_subscriptions, "max_subscriptions");
  positive(limits.send_queue_bytes, "send_queue_bytes");
  positive(limits.socket_buffer_threshold_bytes, "socket_buffer_threshold_bytes");
  if (limits.max_consecutive_bad_requests <= 0) {
    throw std::invalid_argument("Foxglove session limits: max_consecutive_bad_requests is " +
                                std::to_string(limits.max_consecutive_bad_requests) + " (at least 1)");
  }
  return limits.send_queue_bytes;
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------

std::string selectSubprotocol(const std::vector<std::string>& offered) {
  for (const std::string& p : offered) {
    if (p == kSubprotocolSdk || p == kSubprotocolWebsocket) return p;
  }
  return "";
}

const std::vector<std::string>& serverCapabilities() {
  static const std::vector<std::string> capabilities = {"time", "parameters", "parametersSubscribe"};
  return capabilities;
}

// ---------------------------------------------------------------------------------------------------------

uint32_t ChannelTable::add(Channel channel) {
  const auto require = [&](const std::string& value, const char* field) {
    if (value.empty()) {
      throw std::invalid_argument("Foxglove channel '" + channel.topic + "': " + field +
                                  " is empty (a non-empty string is needed)");
    }
  };
  require(channel.topic, "topic");
  require(channel.encoding, "encoding");
  require(channel.schema_name, "schemaName");
  require(channel.schema_encoding, "schemaEncoding");
  if (const Channel* existing = findTopic(channel.topic)) {
    throw std::invalid_argument("Foxglove channel '" + channel.topic + "': the topic is already channel " +
                                std::to_string(existing->id) + " (every topic is advertised once)");
  }
  if (next_id_ == 0) {
    // 2^32 - 1 channels were added: ids are never reused, so there is none left.
    throw std::invalid_argument("Foxglove channel '" + channel.topic + "': no channel id left");
  }
  channel.id = next_id_++;
  const uint32_t id = channel.id;
  channels_.emplace(id, std::move(channel));
  return id;
}

bool ChannelTable::remove(uint32_t id) {
  latched_.erase(id);
  return channels_.erase(id) > 0;
}

const Channel* ChannelTable::find(uint32_t id) const {
  const auto it = channels_.find(id);
  return it == channels_.end() ? nullptr : &it->second;
}

const Channel* ChannelTable::findTopic(const std::string& topic) const {
  for (const auto& [id, c] : channels_) {
    if (c.topic == topic) return &c;
  }
  return nullptr;
}

bool ChannelTable::setLatched(uint32_t id, uint64_t timestamp_ns,
                              std::shared_ptr<const std::string> payload) {
  const Channel* c = find(id);
  if (c == nullptr || !c->latched || payload == nullptr) return false;
  latched_[id] = LatchedMessage{timestamp_ns, std::move(payload)};
  return true;
}

const LatchedMessage* ChannelTable::latched(uint32_t id) const {
  const auto it = latched_.find(id);
  return it == latched_.end() ? nullptr : &it->second;
}

// ---------------------------------------------------------------------------------------------------------

std::string serverInfoJson(const ServerInfo& info) {
  Json metadata = Json::object();
  for (const auto& [k, v] : info.metadata) metadata[k] = v;
  Json j = {{"op", "serverInfo"},
            {"name", info.name},
            {"capabilities", serverCapabilities()},
            {"supportedEncodings", Json::array()},
            {"metadata", metadata},
            {"sessionId", info.session_id}};
  return dump(j);
}

std::string advertiseJson(const std::vector<const Channel*>& channels) {
  Json list = Json::array();
  for (const Channel* c : channels) {
    list.push_back({{"id", c->id},
                    {"topic", c->topic},
                    {"encoding", c->encoding},
                    {"schemaName", c->schema_name},
                    {"schema", c->schema},
                    {"schemaEncoding", c->schema_encoding}});
  }
  return dump(Json{{"op", "advertise"}, {"channels", list}});
}

std::string unadvertiseJson(const std::vector<uint32_t>& channel_ids) {
  return dump(Json{{"op", "unadvertise"}, {"channelIds", channel_ids}});
}

std::string statusJson(StatusLevel level, const std::string& message, const std::string& id) {
  Json j = {{"op", "status"}, {"level", static_cast<int>(level)}, {"message", message}};
  if (!id.empty()) j["id"] = id;
  return dump(j);
}

std::string parameterValuesJson(const std::vector<std::pair<std::string, std::string>>& values,
                                const std::optional<std::string>& id) {
  Json list = Json::array();
  for (const auto& [name, value] : values) list.push_back({{"name", name}, {"value", value}});
  Json j = {{"op", "parameterValues"}, {"parameters", list}};
  if (id) j["id"] = *id;
  return dump(j);
}

std::string messageDataFrame(uint32_t subscription_id, uint64_t timestamp_ns, const uint8_t* payload,
                             size_t size) {
  std::string frame(kMessageDataHeaderSize + size, '\0');
  frame[0] = static_cast<char>(kOpMessageData);
  putU32(&frame[1], subscription_id);
  putU64(&frame[5], timestamp_ns);
  if (size > 0)
    std::copy(payload, payload + size, reinterpret_cast<uint8_t*>(&frame[kMessageDataHeaderSize]));
  return frame;
}

std::string timeFrame(uint64_t timestamp_ns) {
  std::string frame(kTimeFrameSize, '\0');
  frame[0] = static_cast<char>(kOpTime);
  putU64(&frame[1], timestamp_ns);
  return frame;
}

// ---------------------------------------------------------------------------------------------------------

bool SendQueue::Key::operator<(const Key& o) const {
  if (kind != o.kind) return kind < o.kind;
  if (channel != o.channel) return channel < o.channel;
  return bulky < o.bulky;
}

SendQueue::SendQueue(size_t cap_bytes) : cap_(cap_bytes) {
  if (cap_bytes == 0) throw std::invalid_argument("send queue: cap_bytes is 0 (at least 1 byte is needed)");
}

const Frame& SendQueue::front() const {
  return order_.front().frame;
}

void SendQueue::erase(Order::iterator it, size_t bytes) {
  const auto k = by_key_.find(it->key);
  // Within a drop class frames are pushed at the back and removed oldest first (or all at once), so the
  // frame to remove is the front of its class.
  k->second.pop_front();
  if (k->second.empty()) by_key_.erase(k);
  stats_.queued_bytes -= bytes;
  if (it->key.kind == Frame::Kind::kControl) control_bytes_ -= bytes;
  --stats_.queued_frames;
  order_.erase(it);
}

void SendQueue::dropOldest(Order::iterator it) {
  const size_t bytes = it->frame.bytes.size();
  ++stats_.dropped.frames;
  stats_.dropped.bytes += bytes;
  if (it->key.kind == Frame::Kind::kMessage) {
    DropCount& c = stats_.dropped_by_channel[it->key.channel];
    ++c.frames;
    c.bytes += bytes;
  } else {
    ++stats_.dropped_time.frames;
    stats_.dropped_time.bytes += bytes;
  }
  erase(it, bytes);
}

// Drops the oldest queued frame whose class matches (never a control frame); false when none does.
bool SendQueue::dropOldestWhere(bool (*match)(const Key&, const Key&), const Key& pushed) {
  const std::deque<Order::iterator>* oldest = nullptr;
  for (const auto& [key, frames] : by_key_) {
    if (key.kind == Frame::Kind::kControl || !match(key, pushed)) continue;
    if (oldest == nullptr || frames.front()->seq < oldest->front()->seq) oldest = &frames;
  }
  if (oldest == nullptr) return false;
  dropOldest(oldest->front());
  return true;
}

SendQueue::PushResult SendQueue::push(Frame frame) {
  const Key key{frame.kind, frame.kind == Frame::Kind::kMessage ? frame.channel : 0,
                frame.kind == Frame::Kind::kMessage && frame.bulky};
  const size_t size = frame.bytes.size();
  const auto fits = [&] { return stats_.queued_bytes + size <= cap_; };
  if (!fits()) {
    // Would it fit with every droppable frame gone? If not, drop nothing and refuse the newcomer.
    if (control_bytes_ + size > cap_) {
      if (frame.kind == Frame::Kind::kControl) return PushResult::kNoRoom;
      ++stats_.dropped.frames;
      stats_.dropped.bytes += size;
      DropCount& c = frame.kind == Frame::Kind::kMessage ? stats_.dropped_by_channel[frame.channel]
                                                         : stats_.dropped_time;
      ++c.frames;
      c.bytes += size;
      return PushResult::kDroppedNewest;
    }
    const auto bulky = [](const Key& k, const Key&) { return k.bulky; };
    const auto same_channel = [](const Key& k, const Key& p) {
      return k.kind == p.kind && k.channel == p.channel;
    };
    const auto any = [](const Key&, const Key&) { return true; };
    while (!fits() && dropOldestWhere(bulky, key)) {
    }
    while (!fits() && dropOldestWhere(same_channel, key)) {
    }
    while (!fits() && dropOldestWhere(any, key)) {
    }
  }
  order_.push_back(Entry{next_seq_++, key, std::move(frame)});
  by_key_[key].push_back(std::prev(order_.end()));
  stats_.queued_bytes += size;
  if (key.kind == Frame::Kind::kControl) control_bytes_ += size;
  ++stats_.queued_frames;
  stats_.max_queued_bytes = std::max(stats_.max_queued_bytes, stats_.queued_bytes);
  return PushResult::kQueued;
}

Frame SendQueue::pop() {
  const auto it = order_.begin();
  const size_t size = it->frame.bytes.size();
  Frame frame = std::move(it->frame);
  erase(it, size);
  ++stats_.taken_frames;
  stats_.taken_bytes += size;
  return frame;
}

std::vector<const Frame*> SendQueue::frames() const {
  std::vector<const Frame*> out;
  out.reserve(order_.size());
  for (const Entry& e : order_) out.push_back(&e.frame);
  return out;
}

size_t SendQueue::removeChannel(uint32_t channel) {
  size_t removed = 0;
  for (const bool bulky : {false, true}) {
    const Key key{Frame::Kind::kMessage, channel, bulky};
    for (auto k = by_key_.find(key); k != by_key_.end(); k = by_key_.find(key)) {
      erase(k->second.front(), k->second.front()->frame.bytes.size());
      ++removed;
    }
  }
  return removed;
}

// ---------------------------------------------------------------------------------------------------------

ClientSession::ClientSession(const ChannelTable& channels, const Parameters& parameters, SessionLimits limits)
    : channels_(channels), parameters_(parameters), limits_(limits), queue_(validQueueCap(limits)) {}

void ClientSession::open(const ServerInfo& info) {
  queueControl(serverInfoJson(info));
  std::vector<const Channel*> all;
  for (const auto& [id, c] : channels_.channels()) all.push_back(&c);
  queueControl(advertiseJson(all));
}

void ClientSession::queueControl(std::string json) {
  if (close_requested_) return;
  Frame f;
  f.kind = Frame::Kind::kControl;
  f.bytes = std::move(json);
  if (queue_.push(std::move(f)) == SendQueue::PushResult::kNoRoom) {
    close_requested_ = true;
    close_reason_ = "the client does not read: the send queue (" + std::to_string(queue_.capBytes()) +
                    " bytes) has no room for the server's own messages";
  }
}

void ClientSession::bad(const std::string& message) {
  ++bad_requests_;
  ++consecutive_bad_;
  last_error_ = message;
  queueControl(statusJson(StatusLevel::kError, message));
  if (!close_requested_ && consecutive_bad_ >= limits_.max_consecutive_bad_requests) {
    close_requested_ = true;
    close_reason_ = std::to_string(consecutive_bad_) + " bad requests in a row (the last: " + message + ")";
  }
}

void ClientSession::onBinary(const uint8_t* data, size_t size) {
  if (close_requested_) return;
  std::string what = size == 0 ? std::string("an empty binary frame")
                               : "a binary frame (opcode " + std::to_string(data[0]) + ", " +
                                     std::to_string(size) + " bytes)";
  bad(what +
      ": this is a read-only bridge, clients cannot publish or call services (no 'clientPublish' or "
      "'services' capability)");
}

void ClientSession::onText(const char* data, size_t size) {
  if (close_requested_) return;
  if (size > limits_.max_text_frame_bytes) {
    bad("a text frame of " + std::to_string(size) + " bytes: larger than the limit of " +
        std::to_string(limits_.max_text_frame_bytes) + " bytes (not parsed)");
    return;
  }
  handleRequest(data, size);
}

void ClientSession::handleRequest(const char* data, size_t size) {
  Json request;
  try {
    request = Json::parse(data, data + size);
  } catch (const Json::exception& e) {
    // nlohmann's message names the byte and what it expected there.
    bad(std::string("not valid JSON (") + e.what() + "): a request is a JSON object with an 'op'");
    return;
  }
  if (!request.is_object()) {
    bad(std::string("the request is ") + typeName(request) + ", expected a JSON object with an 'op'");
    return;
  }
  const auto op_it = request.find("op");
  if (op_it == request.end()) {
    bad("the request has no 'op' (e.g. \"subscribe\")");
    return;
  }
  if (!op_it->is_string()) {
    bad(std::string("'op' is ") + typeName(*op_it) + " " + echo(*op_it) + ", expected a string");
    return;
  }
  const std::string op = op_it->get<std::string>();
  std::vector<std::string> errors;

  if (op == "subscribe") {
    const auto subs = request.find("subscriptions");
    if (subs == request.end()) {
      bad("subscribe: missing field 'subscriptions' (an array of {id, channelId})");
      return;
    }
    if (!subs->is_array()) {
      bad("subscribe: 'subscriptions' is " + std::string(typeName(*subs)) + " " + echo(*subs) +
          ", expected an array of {id, channelId}");
      return;
    }
    for (size_t i = 0; i < subs->size(); ++i) {
      const Json& s = (*subs)[i];
      const std::string where = "subscribe: subscriptions[" + std::to_string(i) + "]";
      if (!s.is_object()) {
        errors.push_back(where + " is " + typeName(s) + " " + echo(s) +
                         ", expected an object {id, channelId}");
        continue;
      }
      std::optional<uint32_t> ids[2];
      const char* fields[2] = {"id", "channelId"};
      bool ok = true;
      for (int f = 0; f < 2; ++f) {
        const auto it = s.find(fields[f]);
        if (it == s.end()) {
          errors.push_back(where + ": missing field '" + fields[f] + "' (" + kUint32Range + ")");
          ok = false;
          break;
        }
        ids[f] = asUint32(*it);
        if (!ids[f]) {
          errors.push_back(where + "." + fields[f] + " is " + echo(*it) + ", expected " + kUint32Range);
          ok = false;
          break;
        }
      }
      if (!ok) continue;
      const uint32_t sub_id = *ids[0];
      const uint32_t channel_id = *ids[1];
      const Channel* channel = channels_.find(channel_id);
      if (channel == nullptr) {
        errors.push_back(where + ".channelId " + std::to_string(channel_id) +
                         " is not an advertised channel");
        continue;
      }
      if (const auto taken = by_subscription_.find(sub_id); taken != by_subscription_.end()) {
        errors.push_back(where + ".id " + std::to_string(sub_id) +
                         " is already the subscription of channel " + std::to_string(taken->second) +
                         " (unsubscribe it first, or use another id)");
        continue;
      }
      if (const auto existing = by_channel_.find(channel_id); existing != by_channel_.end()) {
        errors.push_back(where + ": channel " + std::to_string(channel_id) + " ('" + channel->topic +
                         "') is already subscribed as subscription " + std::to_string(existing->second) +
                         " (one subscription per channel)");
        continue;
      }
      if (by_channel_.size() >= limits_.max_subscriptions) {
        errors.push_back(where + ": this client already has " + std::to_string(by_channel_.size()) +
                         " subscriptions, the limit");
        continue;
      }
      by_channel_[channel_id] = sub_id;
      by_subscription_[sub_id] = channel_id;
      if (channel->latched) {
        if (const LatchedMessage* last = channels_.latched(channel_id); last != nullptr) {
          publish(channel_id, last->timestamp_ns, reinterpret_cast<const uint8_t*>(last->payload->data()),
                  last->payload->size());
        }
      }
    }
  } else if (op == "unsubscribe") {
    const auto ids = request.find("subscriptionIds");
    if (ids == request.end()) {
      bad("unsubscribe: missing field 'subscriptionIds' (an array of subscription ids)");
      return;
    }
    if (!ids->is_array()) {
      bad("unsubscribe: 'subscriptionIds' is " + std::string(typeName(*ids)) + " " + echo(*ids) +
          ", expected an array of subscription ids");
      return;
    }
    for (size_t i = 0; i < ids->size(); ++i) {
      const std::string where = "unsubscribe: subscriptionIds[" + std::to_string(i) + "]";
      const std::optional<uint32_t> id = asUint32((*ids)[i]);
      if (!id) {
        errors.push_back(where + " is " + echo((*ids)[i]) + ", expected " + kUint32Range);
        continue;
      }
      const auto it = by_subscription_.find(*id);
      if (it == by_subscription_.end()) {
        errors.push_back(where + " " + std::to_string(*id) + " is not an active subscription of this client");
        continue;
      }
      endSubscription(it->second);
    }
  } else if (op == "getParameters" || op == "subscribeParameterUpdates" ||
             op == "unsubscribeParameterUpdates") {
    std::vector<std::string> names;
    std::string error;
    if (!stringArray(request, op.c_str(), "parameterNames", &names, &error)) {
      bad(error);
      return;
    }
    std::optional<std::string> id;
    if (op == "getParameters") {
      if (const auto it = request.find("id"); it != request.end()) {
        if (!it->is_string()) {
          bad("getParameters: 'id' is " + std::string(typeName(*it)) + " " + echo(*it) +
              ", expected a string (or no 'id')");
          return;
        }
        id = it->get<std::string>();
      }
    }
    if (op == "unsubscribeParameterUpdates") {
      if (names.empty()) {
        parameter_subscriptions_.clear();
      } else {
        for (size_t i = 0; i < names.size(); ++i) {
          if (parameter_subscriptions_.erase(names[i]) == 0) {
            errors.push_back("unsubscribeParameterUpdates: parameterNames[" + std::to_string(i) + "] " +
                             echo(names[i]) + " is not subscribed by this client");
          }
        }
      }
    } else {
      // An empty list means every parameter (the spec's "leave empty to retrieve all").
      if (names.empty()) {
        for (const auto& [name, value] : parameters_) names.push_back(name);
      }
      std::vector<std::pair<std::string, std::string>> values;
      std::vector<std::string> unknown;
      for (const std::string& name : names) {
        const auto it = parameters_.find(name);
        if (it == parameters_.end()) {
          unknown.push_back(echo(name));
          continue;
        }
        if (op == "subscribeParameterUpdates") {
          // Subscribing twice is allowed and ignored (the spec); values never change, so the current ones
          // are the only update there will be.
          if (!parameter_subscriptions_.insert(name).second) continue;
        }
        values.emplace_back(it->first, it->second);
      }
      if (!values.empty() || op == "getParameters") queueControl(parameterValuesJson(values, id));
      if (!unknown.empty()) {
        std::string known;
        for (const auto& [name, value] : parameters_) known += (known.empty() ? "" : ", ") + name;
        // Asking for a parameter that does not exist is not a malformed request: a warning, not counted.
        queueControl(statusJson(StatusLevel::kWarning,
                                op + ": no parameter " + joinErrors(unknown) +
                                    " (this server has: " + (known.empty() ? "none" : known) + ")"));
      }
    }
  } else if (op == "setParameters") {
    bad("setParameters: this is a read-only bridge, parameters cannot be set");
    return;
  } else if (op == "advertise" || op == "unadvertise") {
    bad(op + ": this is a read-only bridge, clients cannot publish (no 'clientPublish' capability)");
    return;
  } else {
    bad("unknown or unsupported op " + echo(op) +
        " (this server handles subscribe, unsubscribe, getParameters, subscribeParameterUpdates, "
        "unsubscribeParameterUpdates)");
    return;
  }
  if (!errors.empty()) {
    bad(joinErrors(errors));
    return;
  }
  consecutive_bad_ = 0;
}

void ClientSession::endSubscription(uint32_t channel_id) {
  const auto it = by_channel_.find(channel_id);
  if (it == by_channel_.end()) return;
  by_subscription_.erase(it->second);
  by_channel_.erase(it);
  queue_.removeChannel(channel_id);
}

void ClientSession::advertise(const std::vector<uint32_t>& channel_ids) {
  std::vector<const Channel*> list;
  for (const uint32_t id : channel_ids) {
    if (const Channel* c = channels_.find(id)) list.push_back(c);
  }
  if (!list.empty()) queueControl(advertiseJson(list));
}

void ClientSession::unadvertise(const std::vector<uint32_t>& channel_ids) {
  if (channel_ids.empty()) return;
  for (const uint32_t id : channel_ids) endSubscription(id);
  queueControl(unadvertiseJson(channel_ids));
}

bool ClientSession::publish(uint32_t channel_id, uint64_t timestamp_ns, const uint8_t* payload, size_t size) {
  const auto it = by_channel_.find(channel_id);
  if (it == by_channel_.end() || close_requested_) return false;
  const Channel* c = channels_.find(channel_id);
  Frame f;
  f.kind = Frame::Kind::kMessage;
  f.channel = channel_id;
  f.bulky = c != nullptr && c->bulky;
  f.binary = true;
  f.bytes = messageDataFrame(it->second, timestamp_ns, payload, size);
  queue_.push(std::move(f));
  return true;
}

void ClientSession::sendTime(uint64_t timestamp_ns) {
  if (close_requested_) return;
  Frame f;
  f.kind = Frame::Kind::kTime;
  f.binary = true;
  f.bytes = timeFrame(timestamp_ns);
  queue_.push(std::move(f));
}

void ClientSession::sendStatus(StatusLevel level, const std::string& message, const std::string& id) {
  queueControl(statusJson(level, message, id));
}

std::optional<uint32_t> ClientSession::subscriptionId(uint32_t channel_id) const {
  const auto it = by_channel_.find(channel_id);
  if (it == by_channel_.end()) return std::nullopt;
  return it->second;
}

bool ClientSession::takeFrame(size_t socket_buffered_bytes, Frame* out) {
  if (queue_.empty() || socket_buffered_bytes >= limits_.socket_buffer_threshold_bytes) return false;
  *out = queue_.pop();
  return true;
}

}  // namespace vpsc::foxglove::ws
