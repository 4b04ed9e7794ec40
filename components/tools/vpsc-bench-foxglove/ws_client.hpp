// A Foxglove WebSocket client for vpsc-bench-foxglove: connects to a bridge, subscribes to the advertised
// channels it is told to, and per topic counts the messages and bytes it receives and how late each message
// arrives (this host's wall clock at receipt minus the message's timestamp -- the DDS source timestamp of a
// graph topic, the source's header stamp of a derived channel; both ns since the epoch, same host). Each
// client runs its own thread (its own asio loop), as each viewer would be its own process.
//
// The interface has no websocketpp in it: ws_client.cpp is the only translation unit that includes
// websocketpp (C++17, standalone asio, error_code overloads only).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace vpsc::bench {

struct TopicReceipts {
  uint64_t messages = 0;
  uint64_t bytes = 0;            ///< payload bytes (the frame's 13-byte header not counted)
  std::vector<double> delay_ms;  ///< one per message (timed topics only)
};

class FoxgloveClient {
 public:
  struct Options {
    std::string url;  ///< ws://HOST:PORT
    std::string subprotocol = "foxglove.websocket.v1";
    /// Which advertised channels to subscribe to, from their topic and schema name.
    std::function<bool(const std::string& topic, const std::string& schema_name)> subscribe;
    std::set<std::string> timed_topics;  ///< topics whose delays are kept
  };

  /// Starts connecting at once (its own thread). Throws std::runtime_error on a malformed URL.
  explicit FoxgloveClient(Options options);
  ~FoxgloveClient();  ///< closes the connection and joins the thread
  FoxgloveClient(const FoxgloveClient&) = delete;
  FoxgloveClient& operator=(const FoxgloveClient&) = delete;

  /// Every topic received since the last call (counts and delays), and resets them.
  std::map<std::string, TopicReceipts> takeReceipts();
  /// Messages received on `topic` since the connection opened (not reset by takeReceipts()).
  uint64_t receivedTotal(const std::string& topic) const;
  bool open() const;  ///< the handshake succeeded and the connection is not closed
  size_t subscribedChannels() const;
  std::string failure() const;  ///< why the connection failed or closed; empty while fine
  std::string serverName() const;
  std::string lastStatus() const;  ///< the last status message from the server, "" if none

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The topics a Foxglove layout file names (params/foxglove/vpsc.json): every 3D/Image panel's topic keys,
/// image and calibration topics, a log panel's topic and the topic of every plot or state-transition path.
/// Throws std::runtime_error naming the file when it cannot be read or is not a layout (no configById).
std::set<std::string> layoutTopics(const std::string& layout_file);

}  // namespace vpsc::bench
