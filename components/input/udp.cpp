#include "udp.hpp"

#include <cstring>
#include <stdexcept>
#include <utility>

#ifdef _WIN32
#include <winsock2.h>
#include <ws2tcpip.h>
using socklen_t = int;
#else
#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>
#endif

namespace vpsc::input {

namespace {

#ifdef _WIN32
struct WinsockInit {
  WinsockInit() {
    WSADATA d;
    if (WSAStartup(MAKEWORD(2, 2), &d) != 0) throw std::runtime_error("WSAStartup failed");
  }
  ~WinsockInit() { WSACleanup(); }
};
void ensureInit() {
  static WinsockInit init;
}
std::string lastError() {
  return "error " + std::to_string(WSAGetLastError());
}
void closeSocket(intptr_t fd) {
  closesocket(static_cast<SOCKET>(fd));
}
#else
void ensureInit() {}
std::string lastError() {
  return std::strerror(errno);
}
void closeSocket(intptr_t fd) {
  ::close(static_cast<int>(fd));
}
#endif

sockaddr_in resolve(const std::string& host, uint16_t port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  if (inet_pton(AF_INET, host.c_str(), &a.sin_addr) == 1) return a;
  addrinfo hints{}, *res = nullptr;
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  if (getaddrinfo(host.c_str(), nullptr, &hints, &res) != 0 || res == nullptr) {
    throw std::runtime_error("cannot resolve host '" + host + "'");
  }
  a.sin_addr = reinterpret_cast<sockaddr_in*>(res->ai_addr)->sin_addr;
  freeaddrinfo(res);
  return a;
}

}  // namespace

void parseHostPort(const std::string& text, const std::string& what, std::string* host, uint16_t* port) {
  const size_t colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size()) {
    throw std::invalid_argument(what + ": expected HOST:PORT, got '" + text + "'");
  }
  const std::string p = text.substr(colon + 1);
  char* end = nullptr;
  const long v = std::strtol(p.c_str(), &end, 10);
  if (*end != '\0' || v < 1 || v > 65535) {
    throw std::invalid_argument(what + ": port must be 1-65535, got '" + p + "'");
  }
  *host = text.substr(0, colon);
  *port = static_cast<uint16_t>(v);
}

UdpSocket UdpSocket::bound(const std::string& address, uint16_t port) {
  ensureInit();
  UdpSocket s;
  s.fd_ = static_cast<intptr_t>(::socket(AF_INET, SOCK_DGRAM, 0));
  if (s.fd_ < 0) throw std::runtime_error("cannot create a UDP socket: " + lastError());
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  if (inet_pton(AF_INET, address.c_str(), &a.sin_addr) != 1) {
    throw std::runtime_error("listen address '" + address + "' is not an IPv4 address");
  }
  if (::bind(static_cast<int>(s.fd_), reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    throw std::runtime_error("cannot bind UDP " + address + ":" + std::to_string(port) + ": " + lastError());
  }
  return s;
}

UdpSocket UdpSocket::connectedTo(const std::string& host, uint16_t port) {
  ensureInit();
  UdpSocket s;
  s.fd_ = static_cast<intptr_t>(::socket(AF_INET, SOCK_DGRAM, 0));
  if (s.fd_ < 0) throw std::runtime_error("cannot create a UDP socket: " + lastError());
  const sockaddr_in a = resolve(host, port);
  if (::connect(static_cast<int>(s.fd_), reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    throw std::runtime_error("cannot address UDP " + host + ":" + std::to_string(port) + ": " + lastError());
  }
  return s;
}

UdpSocket::UdpSocket(UdpSocket&& o) noexcept : fd_(std::exchange(o.fd_, -1)) {}
UdpSocket& UdpSocket::operator=(UdpSocket&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) closeSocket(fd_);
    fd_ = std::exchange(o.fd_, -1);
  }
  return *this;
}
UdpSocket::~UdpSocket() {
  if (fd_ >= 0) closeSocket(fd_);
}

long UdpSocket::receive(uint8_t* buffer, size_t capacity, int timeout_ms, std::string* from) {
#ifdef _WIN32
  WSAPOLLFD p{static_cast<SOCKET>(fd_), POLLRDNORM, 0};
  if (WSAPoll(&p, 1, timeout_ms) <= 0) return -1;
#else
  pollfd p{static_cast<int>(fd_), POLLIN, 0};
  if (::poll(&p, 1, timeout_ms) <= 0) return -1;
#endif
  sockaddr_in a{};
  socklen_t len = sizeof a;
  const auto n = ::recvfrom(static_cast<int>(fd_), reinterpret_cast<char*>(buffer),
                            static_cast<int>(capacity), 0, reinterpret_cast<sockaddr*>(&a), &len);
  if (n < 0) return -1;
  if (from) {
    char text[INET_ADDRSTRLEN] = "";
    inet_ntop(AF_INET, &a.sin_addr, text, sizeof text);
    *from = std::string(text) + ":" + std::to_string(ntohs(a.sin_port));
  }
  return static_cast<long>(n);
}

bool UdpSocket::send(const uint8_t* data, size_t size) {
  return ::send(static_cast<int>(fd_), reinterpret_cast<const char*>(data), static_cast<int>(size), 0) ==
         static_cast<long>(size);
}

uint16_t UdpSocket::localPort() const {
  sockaddr_in a{};
  socklen_t len = sizeof a;
  if (::getsockname(static_cast<int>(fd_), reinterpret_cast<sockaddr*>(&a), &len) != 0) return 0;
  return ntohs(a.sin_port);
}

}  // namespace vpsc::input
