// UDP datagrams for the input side: the one platform-specific file of the input executables (POSIX sockets
// on Linux/macOS, Winsock on Windows). IPv4.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace vpsc::input {

class UdpSocket {
 public:
  /// A socket bound to address:port for receiving ("0.0.0.0" for every interface); throws
  /// std::runtime_error naming the address on failure.
  static UdpSocket bound(const std::string& address, uint16_t port);
  /// A socket that sends to host:port (an IPv4 address or a name); throws on failure.
  static UdpSocket connectedTo(const std::string& host, uint16_t port);
  UdpSocket(UdpSocket&& o) noexcept;
  UdpSocket& operator=(UdpSocket&& o) noexcept;
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;
  ~UdpSocket();

  /// Waits up to timeout_ms for a datagram; returns its size, at most `capacity` (a longer datagram is cut
  /// there: pass one byte more than the largest valid datagram to tell an oversized one), or -1 on a
  /// timeout. `from` gets "address:port" of the sender.
  long receive(uint8_t* buffer, size_t capacity, int timeout_ms, std::string* from);
  /// Sends one datagram; false on failure (e.g. nobody listening: ICMP unreachable).
  bool send(const uint8_t* data, size_t size);
  /// The port actually bound (useful with port 0).
  uint16_t localPort() const;

 private:
  UdpSocket() = default;
  intptr_t fd_ = -1;
};

/// "host:port" -> (host, port); throws std::invalid_argument with a message naming `what`.
void parseHostPort(const std::string& text, const std::string& what, std::string* host, uint16_t* port);

}  // namespace vpsc::input
