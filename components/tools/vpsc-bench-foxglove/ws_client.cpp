// The only translation unit of vpsc-bench-foxglove with websocketpp in it (C++17; standalone asio). Every
// websocketpp call uses its error_code overload: a throwing one would end the client thread's run() with
// std::terminate.
#include "ws_client.hpp"

#include <chrono>
#include <cstring>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <websocketpp/client.hpp>
#include <websocketpp/config/asio_no_tls_client.hpp>

#include "ws_protocol.hpp"

namespace vpsc::bench {

namespace {

using WsClient = websocketpp::client<websocketpp::config::asio_client>;
using json = nlohmann::json;
namespace ws = vpsc::foxglove::ws;

uint32_t readU32(const uint8_t* p) {
  uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
uint64_t readU64(const uint8_t* p) {
  uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
uint64_t wallNowNs() {
  return static_cast<uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                   std::chrono::system_clock::now().time_since_epoch())
                                   .count());
}

}  // namespace

struct FoxgloveClient::Impl {
  Options options;
  WsClient client;
  websocketpp::connection_hdl hdl;
  std::thread thread;

  mutable std::mutex mutex;  // everything below; the client thread writes, the caller reads
  bool is_open = false;
  std::string failure, server_name, last_status;
  std::map<uint32_t, std::string> subscription_topic;  // subscription id -> topic
  std::map<std::string, TopicReceipts> receipts;
  std::map<std::string, uint64_t> totals;
  uint32_t next_subscription = 1;

  void onText(const std::string& text) {
    json j = json::parse(text, nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded() || !j.is_object() || !j.contains("op") || !j["op"].is_string()) return;
    const std::string op = j["op"];
    if (op == "serverInfo") {
      std::lock_guard<std::mutex> lock(mutex);
      server_name = j.value("name", "");
    } else if (op == "status") {
      std::lock_guard<std::mutex> lock(mutex);
      last_status = j.value("message", "");
    } else if (op == "advertise" && j.contains("channels") && j["channels"].is_array()) {
      json subscriptions = json::array();
      {
        std::lock_guard<std::mutex> lock(mutex);
        for (const json& c : j["channels"]) {
          if (!c.is_object() || !c.contains("id") || !c["id"].is_number_unsigned()) continue;
          const std::string topic = c.value("topic", ""), schema_name = c.value("schemaName", "");
          if (!options.subscribe(topic, schema_name)) continue;
          const uint32_t id = next_subscription++;
          subscription_topic[id] = topic;
          subscriptions.push_back({{"id", id}, {"channelId", c["id"].get<uint32_t>()}});
        }
      }
      if (!subscriptions.empty()) {
        const json request = {{"op", "subscribe"}, {"subscriptions", subscriptions}};
        websocketpp::lib::error_code ec;
        client.send(hdl, request.dump(), websocketpp::frame::opcode::text, ec);
        if (ec) {
          std::lock_guard<std::mutex> lock(mutex);
          failure = "subscribe: " + ec.message();
        }
      }
    }
  }

  void onBinary(const std::string& payload) {
    const uint64_t now_ns = wallNowNs();  // first: the time of receipt, before any work of ours
    const auto* p = reinterpret_cast<const uint8_t*>(payload.data());
    if (payload.size() < ws::kMessageDataHeaderSize || p[0] != ws::kOpMessageData) return;  // time frames
    const uint32_t subscription = readU32(p + 1);
    const uint64_t stamp_ns = readU64(p + 5);
    std::lock_guard<std::mutex> lock(mutex);
    auto it = subscription_topic.find(subscription);
    if (it == subscription_topic.end()) return;
    TopicReceipts& r = receipts[it->second];
    ++r.messages;
    r.bytes += payload.size() - ws::kMessageDataHeaderSize;
    ++totals[it->second];
    if (options.timed_topics.count(it->second) != 0)
      r.delay_ms.push_back(1e-6 * (static_cast<double>(now_ns) - static_cast<double>(stamp_ns)));
  }
};

FoxgloveClient::FoxgloveClient(Options options) : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.options = std::move(options);
  d.client.clear_access_channels(websocketpp::log::alevel::all);
  d.client.clear_error_channels(websocketpp::log::elevel::all);  // failures are kept in `failure`
  websocketpp::lib::error_code ec;
  d.client.init_asio(ec);
  if (ec) throw std::runtime_error("websocket client: " + ec.message());
  d.client.set_open_handler([&d](websocketpp::connection_hdl) {
    std::lock_guard<std::mutex> lock(d.mutex);
    d.is_open = true;
  });
  d.client.set_fail_handler([&d](websocketpp::connection_hdl h) {
    websocketpp::lib::error_code e;
    WsClient::connection_ptr con = d.client.get_con_from_hdl(h, e);
    std::lock_guard<std::mutex> lock(d.mutex);
    d.failure = "cannot connect to " + d.options.url + ": " +
                (con ? con->get_ec().message() + " (HTTP " + std::to_string(con->get_response_code()) + ")"
                     : e.message());
  });
  d.client.set_close_handler([&d](websocketpp::connection_hdl h) {
    websocketpp::lib::error_code e;
    WsClient::connection_ptr con = d.client.get_con_from_hdl(h, e);
    std::lock_guard<std::mutex> lock(d.mutex);
    d.is_open = false;
    if (d.failure.empty())
      d.failure = "closed by the server" + (con ? " (" + std::to_string(con->get_remote_close_code()) + " " +
                                                      con->get_remote_close_reason() + ")"
                                                : std::string());
  });
  d.client.set_message_handler([&d](websocketpp::connection_hdl, WsClient::message_ptr msg) {
    if (msg->get_opcode() == websocketpp::frame::opcode::text) {
      d.onText(msg->get_payload());
    } else {
      d.onBinary(msg->get_payload());
    }
  });
  WsClient::connection_ptr con = d.client.get_connection(d.options.url, ec);
  if (ec) throw std::runtime_error("--url '" + d.options.url + "': " + ec.message());
  con->add_subprotocol(d.options.subprotocol, ec);
  if (ec) throw std::runtime_error("subprotocol '" + d.options.subprotocol + "': " + ec.message());
  d.hdl = con->get_handle();
  d.client.connect(con);
  d.thread = std::thread([&d] { d.client.run(); });  // ends when the connection is closed
}

FoxgloveClient::~FoxgloveClient() {
  Impl& d = *impl_;
  // Closed from the client's own thread (websocketpp's connection is not thread-safe), then the loop ends.
  asio::post(d.client.get_io_service(), [&d] {
    websocketpp::lib::error_code ec;
    d.client.close(d.hdl, websocketpp::close::status::going_away, "benchmark done", ec);
  });
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  while (!d.client.stopped() && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  d.client.stop();
  if (d.thread.joinable()) d.thread.join();
}

std::map<std::string, TopicReceipts> FoxgloveClient::takeReceipts() {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  std::map<std::string, TopicReceipts> out;
  out.swap(impl_->receipts);
  return out;
}

uint64_t FoxgloveClient::receivedTotal(const std::string& topic) const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  auto it = impl_->totals.find(topic);
  return it == impl_->totals.end() ? 0 : it->second;
}

bool FoxgloveClient::open() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->is_open;
}

size_t FoxgloveClient::subscribedChannels() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->subscription_topic.size();
}

std::string FoxgloveClient::failure() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->failure;
}

std::string FoxgloveClient::serverName() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->server_name;
}

std::string FoxgloveClient::lastStatus() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->last_status;
}

std::set<std::string> layoutTopics(const std::string& layout_file) {
  std::ifstream in(layout_file);
  if (!in) throw std::runtime_error("--layout: cannot read '" + layout_file + "'");
  std::stringstream text;
  text << in.rdbuf();
  const json layout = json::parse(text.str(), nullptr, /*allow_exceptions=*/false);
  if (layout.is_discarded() || !layout.is_object() || !layout.contains("configById") ||
      !layout["configById"].is_object()) {
    throw std::runtime_error("--layout: '" + layout_file +
                             "' is not a Foxglove layout (expected a JSON object with \"configById\")");
  }
  std::set<std::string> topics;
  // A message path's topic: everything before the first '.' (vpsc/solver_status.objectives[:]...).
  auto pathTopic = [](const std::string& path) { return path.substr(0, path.find('.')); };
  for (const auto& [panel_id, config] : layout["configById"].items()) {
    (void)panel_id;
    if (!config.is_object()) continue;
    if (config.contains("topics") && config["topics"].is_object()) {
      for (const auto& [topic, settings] : config["topics"].items()) {
        if (settings.is_object() && settings.value("visible", false)) topics.insert(topic);
      }
    }
    if (config.contains("imageMode") && config["imageMode"].is_object()) {
      for (const char* key : {"imageTopic", "calibrationTopic"}) {
        if (config["imageMode"].contains(key) && config["imageMode"][key].is_string())
          topics.insert(config["imageMode"][key].get<std::string>());
      }
    }
    if (config.contains("topicToRender") && config["topicToRender"].is_string())
      topics.insert(config["topicToRender"].get<std::string>());
    if (config.contains("paths") && config["paths"].is_array()) {
      for (const json& p : config["paths"]) {
        if (p.is_object() && p.contains("value") && p["value"].is_string())
          topics.insert(pathTopic(p["value"].get<std::string>()));
      }
    }
  }
  return topics;
}

}  // namespace vpsc::bench
