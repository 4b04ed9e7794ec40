// fake_spacenavd: a stand-in for spacenavd 1.1 on a UNIX socket, for tests and benchmarks of the SpaceMouse
// backend. It speaks the daemon's side of the protocol as spacenavd 1.1's src/proto_unix.c does for what
// libspnav 1.0 asks -- the protocol-change echo (protocol 0 -> 1), the 32-byte v1 requests answered with the
// same type and data[6] = status, the strings (SET_NAME in, DEV_NAME / DEV_PATH out) in 24-byte chunks, the
// 8 x int32 events filtered by each client's event mask -- so the real libspnav client library is driven
// through its real socket code. It plays a script of timed events (motion, buttons, device removed/added,
// connections closed, the daemon gone and back) and logs every event with its wall-clock send time.
//
//   fake_spacenavd --socket PATH [--script FILE|-] [--no-device] [--device-name NAME] [--buttons N]
//
// The script (a file, or '-' for stdin read as it comes, so a test can drive it step by step): one command a
// line, '#' comments, each line "+DELAY_S COMMAND ARGS" run DELAY_S seconds after the previous command ran:
//   motion X Y Z RX RY RZ   raw values (integers; spacenavd's frame x right, y up, z into the screen)
//   press N | release N     button N (0-63)
//   remove-device | add-device
//   disconnect              close every client's connection (the listening socket stays)
//   stop-listening          the daemon gone: every connection closed, the socket closed and unlinked
//   listen                  the daemon back on PATH
//   wait-client             hold the script until a client connected now has asked for the device's name
//                           (libspnav's spnav_dev_name: vpsc-input-device's last request when it connects)
//   exit
// At the end of the script the daemon keeps serving until SIGINT/SIGTERM (or `exit`).
//
// Log lines on stdout: "<wall-clock ns since the Unix epoch> <what>", e.g. "1766412345123456789 sent motion
// 175 0 0 0 0 0 to 1 client(s)" -- the send time of each event, for the device-event latency.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <deque>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace {

// spacenavd / libspnav proto.h
constexpr int32_t kReqTag = 0x7faa0000;
constexpr int32_t kReqChangeProto = 0x5500;
constexpr int kMaxProto = 1;
enum : int32_t { kUevMotion = 0, kUevPress = 1, kUevRelease = 2, kUevDev = 3 };
enum : int32_t {
  kReqSetName = 0x1000,
  kReqSetSens,
  kReqGetSens,
  kReqSetEvmask,
  kReqGetEvmask,
  kReqDevName = 0x2000,
  kReqDevPath,
  kReqDevNaxes,
  kReqDevNbuttons,
  kReqDevUsbid,
  kReqDevType,
};
constexpr int32_t kEvmaskMotion = 1, kEvmaskButton = 2, kEvmaskDev = 4;
constexpr int kChunk = 24;             // REQSTR_CHUNK_SIZE
constexpr int32_t kContBit = 0x10000;  // REQSTR_CONT_BIT
constexpr int32_t kDevSpaceNavigator = 0x206;  // DEV_SNAV
constexpr int32_t kUsbVendor = 0x046d, kUsbProduct = 0xc626;

volatile sig_atomic_t g_stop = 0;
void onSignal(int) {
  g_stop = 1;
}

int64_t wallNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

void log(const std::string& what) {
  std::printf("%lld %s\n", static_cast<long long>(wallNs()), what.c_str());
  std::fflush(stdout);
}

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "fake_spacenavd: %s\n", what.c_str());
  std::exit(2);
}

struct Command {
  double delay_s = 0;
  std::string name;
  std::vector<int32_t> args;
  std::string text;  // the line, for the log
};

/// One script line (already without comment and blank); throws a message naming what is wrong.
Command parseLine(const std::string& line) {
  std::istringstream in(line);
  std::string delay;
  Command c;
  in >> delay >> c.name;
  if (delay.size() < 2 || delay[0] != '+') throw std::string("'" + delay + "': the line must start with +DELAY_S");
  try {
    size_t used = 0;
    c.delay_s = std::stod(delay.substr(1), &used);
    if (used != delay.size() - 1 || !(c.delay_s >= 0) || c.delay_s > 3600) throw 0;
  } catch (...) {
    throw std::string("'" + delay + "': DELAY_S must be a number of seconds, 0-3600");
  }
  static const std::map<std::string, int> arity = {
      {"motion", 6}, {"press", 1}, {"release", 1}, {"remove-device", 0}, {"add-device", 0}, {"disconnect", 0},
      {"stop-listening", 0}, {"listen", 0}, {"wait-client", 0}, {"exit", 0}};
  const auto a = arity.find(c.name);
  if (a == arity.end()) {
    throw std::string("unknown command '" + c.name +
                      "' (valid: motion, press, release, remove-device, add-device, disconnect, stop-listening, "
                      "listen, wait-client, exit)");
  }
  std::string word;
  while (in >> word) {
    try {
      size_t used = 0;
      // Any int32 on the wire (spacenavd's events are 8 int32): tests send values far past full scale.
      const long long v = std::stoll(word, &used);
      if (used != word.size() || v < INT32_MIN || v > INT32_MAX) throw 0;
      c.args.push_back(static_cast<int32_t>(v));
    } catch (...) {
      throw std::string("'" + word + "': arguments are integers -2147483648-2147483647 (int32)");
    }
  }
  if (static_cast<int>(c.args.size()) != a->second) {
    throw std::string(c.name + " takes " + std::to_string(a->second) + " argument(s), not " +
                      std::to_string(c.args.size()));
  }
  if ((c.name == "press" || c.name == "release") && (c.args[0] < 0 || c.args[0] > 63)) {
    throw std::string("button " + std::to_string(c.args[0]) + ": 0-63");
  }
  c.text = c.name;
  for (int32_t v : c.args) c.text += " " + std::to_string(v);
  return c;
}

/// Reads a script's lines; `source` names it in errors.
class ScriptReader {
 public:
  ScriptReader(const std::string& source, int fd) : source_(source), fd_(fd) {}
  int fd() const { return fd_; }
  bool open() const { return fd_ >= 0; }
  /// Reads what is there (fd readable); appends whole lines' commands to `out`; false at end of file.
  bool read(std::deque<Command>& out) {
    char buf[4096];
    const ssize_t n = ::read(fd_, buf, sizeof buf);
    if (n < 0 && errno == EINTR) return true;
    if (n <= 0) {
      if (!pending_.empty()) take(pending_, out);
      pending_.clear();
      fd_ = -1;
      return false;
    }
    pending_.append(buf, static_cast<size_t>(n));
    size_t nl;
    while ((nl = pending_.find('\n')) != std::string::npos) {
      take(pending_.substr(0, nl), out);
      pending_.erase(0, nl + 1);
    }
    return true;
  }

 private:
  void take(std::string line, std::deque<Command>& out) {
    ++line_number_;
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    if (line.find_first_not_of(" \t\r") == std::string::npos) return;
    try {
      out.push_back(parseLine(line));
    } catch (const std::string& what) {
      fail(source_ + ":" + std::to_string(line_number_) + ": " + what);
    }
  }
  std::string source_, pending_;
  int fd_;
  int line_number_ = 0;
};

struct Client {
  int fd = -1;
  int id = 0;
  int proto = 0;
  int32_t evmask = kEvmaskMotion | kEvmaskButton;  // spacenavd: a protocol-0 client gets input events only
  std::string in;                                   // bytes not yet a whole message
  std::string name_buf;                             // SET_NAME's string so far
  int name_expect = -1;
  float sensitivity = 1.0f;
  bool asked_dev_name = false;  // wait-client's condition
};

class Daemon {
 public:
  Daemon(std::string path, bool device, std::string device_name, int buttons)
      : path_(std::move(path)), device_(device), device_name_(std::move(device_name)), buttons_(buttons) {}

  void listenNow() {
    if (listen_fd_ >= 0) return;
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    if (path_.size() >= sizeof addr.sun_path) fail("--socket " + path_ + ": longer than a UNIX socket path may be");
    std::memcpy(addr.sun_path, path_.c_str(), path_.size());
    const int s = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    ::unlink(path_.c_str());  // as spacenavd: a stale socket of a killed daemon
    if (s < 0 || ::bind(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(s, 8) != 0) {
      fail("cannot listen on " + path_ + ": " + std::strerror(errno));
    }
    listen_fd_ = s;
    log("listening " + path_);
  }
  void stopListening() {
    disconnectAll();
    if (listen_fd_ >= 0) {
      ::close(listen_fd_);
      ::unlink(path_.c_str());
      listen_fd_ = -1;
    }
    log("stopped listening");
  }
  void disconnectAll() {
    for (auto& c : clients_) {
      ::close(c->fd);
      log("client " + std::to_string(c->id) + " closed by the daemon");
    }
    clients_.clear();
  }

  void fds(std::vector<pollfd>& out) const {
    if (listen_fd_ >= 0) out.push_back({listen_fd_, POLLIN, 0});
    for (const auto& c : clients_) out.push_back({c->fd, POLLIN, 0});
  }
  void serve(const std::vector<pollfd>& ready) {
    for (const pollfd& p : ready) {
      if (!(p.revents & (POLLIN | POLLHUP | POLLERR))) continue;
      if (p.fd == listen_fd_) {
        accept();
        continue;
      }
      for (size_t i = 0; i < clients_.size(); ++i) {
        if (clients_[i]->fd != p.fd) continue;
        if (!readFrom(*clients_[i])) {
          ::close(clients_[i]->fd);
          log("client " + std::to_string(clients_[i]->id) + " closed the connection");
          clients_.erase(clients_.begin() + static_cast<long>(i));
        }
        break;
      }
    }
  }

  /// Whether a client connected now has asked for the device's name.
  bool clientReady() const {
    return std::any_of(clients_.begin(), clients_.end(), [](const auto& c) { return c->asked_dev_name; });
  }

  void run(const Command& c) {
    if (c.name == "motion") {
      const int64_t now = wallNs();
      const int32_t period_ms = last_motion_ns_ ? static_cast<int32_t>((now - last_motion_ns_) / 1000000) : 0;
      last_motion_ns_ = now;
      broadcast({kUevMotion, c.args[0], c.args[1], c.args[2], c.args[3], c.args[4], c.args[5], period_ms},
                kEvmaskMotion, c.text);
    } else if (c.name == "press" || c.name == "release") {
      const bool press = c.name == "press";
      broadcast({press ? kUevPress : kUevRelease, c.args[0], press ? 1 : 0, 0, 0, 0, 0, 0}, kEvmaskButton, c.text);
    } else if (c.name == "remove-device" || c.name == "add-device") {
      const bool add = c.name == "add-device";
      device_ = add;
      broadcast({kUevDev, add ? 0 : 1, 0, kDevSpaceNavigator, kUsbVendor, kUsbProduct, 0, 0}, kEvmaskDev, c.text);
    } else if (c.name == "disconnect") {
      disconnectAll();
    } else if (c.name == "stop-listening") {
      stopListening();
    } else if (c.name == "listen") {
      listenNow();
    }
  }

 private:
  void accept() {
    const int s = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
    if (s < 0) return;
    auto c = std::make_unique<Client>();
    c->fd = s;
    c->id = ++client_count_;
    log("client " + std::to_string(c->id) + " connected");
    clients_.push_back(std::move(c));
  }

  bool send(Client& c, const void* data, size_t size) {
    // Non-blocking: a client that stops reading loses events (spacenavd's sockets are non-blocking too).
    const ssize_t n = ::send(c.fd, data, size, MSG_NOSIGNAL | MSG_DONTWAIT);
    return n == static_cast<ssize_t>(size);
  }

  void broadcast(const std::array<int32_t, 8>& ev, int32_t mask, const std::string& text) {
    int sent = 0;
    for (auto& c : clients_) {
      if (!(c->evmask & mask)) continue;
      std::array<int32_t, 8> data = ev;
      if (ev[0] == kUevMotion && c->sensitivity != 1.0f) {
        for (int i = 1; i <= 6; ++i) data[i] = static_cast<int32_t>(static_cast<float>(data[i]) * c->sensitivity);
      }
      if (send(*c, data.data(), sizeof data)) ++sent;
    }
    log("sent " + text + " to " + std::to_string(sent) + " client(s)");
  }

  void respond(Client& c, std::array<int32_t, 8> rr, int32_t status) {
    rr[7] = status;  // data[6]: the reqresp is {type, data[7]}
    send(c, rr.data(), sizeof rr);
  }

  void sendString(Client& c, int32_t type, const std::string& s) {
    int32_t remaining = static_cast<int32_t>(s.size());
    size_t at = 0;
    bool first = true;
    do {
      std::array<int32_t, 8> rr{};
      rr[0] = type;
      const size_t n = std::min<size_t>(kChunk, s.size() - at);
      std::memcpy(&rr[1], s.data() + at, n);
      rr[7] = first ? remaining : (remaining | kContBit);
      send(c, rr.data(), sizeof rr);
      at += n;
      remaining -= kChunk;
      first = false;
    } while (remaining > 0);
  }

  /// Reads what the client sent; false when it closed (or broke the protocol, as spacenavd drops it).
  bool readFrom(Client& c) {
    char buf[1024];
    const ssize_t n = ::recv(c.fd, buf, sizeof buf, MSG_DONTWAIT);
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) return true;
    if (n <= 0) return false;
    c.in.append(buf, static_cast<size_t>(n));
    for (;;) {
      if (c.proto == 0) {
        if (c.in.size() < 4) return true;
        int32_t msg;
        std::memcpy(&msg, c.in.data(), 4);
        c.in.erase(0, 4);
        if ((msg & static_cast<int32_t>(0xffffff00)) == (kReqTag | kReqChangeProto)) {
          c.proto = std::min(msg & 0xff, kMaxProto);
          const int32_t echo = kReqTag | kReqChangeProto | c.proto;
          send(c, &echo, sizeof echo);
          if (c.proto > 0) c.evmask = kEvmaskMotion | kEvmaskButton | kEvmaskDev;
          log("client " + std::to_string(c.id) + " protocol " + std::to_string(c.proto));
          continue;
        }
        float sens;
        std::memcpy(&sens, &msg, 4);
        if (std::isfinite(sens)) c.sensitivity = sens;
        log("client " + std::to_string(c.id) + " sensitivity " + std::to_string(sens));
        continue;
      }
      if (c.in.size() < 32) return true;
      std::array<int32_t, 8> rr;
      std::memcpy(rr.data(), c.in.data(), 32);
      c.in.erase(0, 32);
      request(c, rr);
    }
  }

  void request(Client& c, std::array<int32_t, 8> rr) {
    const std::string who = "client " + std::to_string(c.id) + " request ";
    switch (rr[0] & 0xffff) {
      case kReqSetName: {  // no answer (spacenavd sends none)
        const int32_t len = rr[7] & 0xffff;
        if (!(rr[7] & kContBit)) {
          c.name_buf.clear();
          c.name_expect = len;
        }
        if (c.name_expect != len) {
          log(who + "SET_NAME: a chunk out of order (ignored)");
          c.name_expect = -1;
          return;
        }
        c.name_buf.append(reinterpret_cast<const char*>(&rr[1]), static_cast<size_t>(std::min(len, kChunk)));
        c.name_expect -= kChunk;
        if (c.name_expect <= 0) log(who + "SET_NAME \"" + c.name_buf + "\"");
        return;
      }
      case kReqSetSens: {
        float sens;
        std::memcpy(&sens, &rr[1], 4);
        if (std::isfinite(sens)) c.sensitivity = sens;
        log(who + "SET_SENS " + std::to_string(sens));
        return respond(c, rr, std::isfinite(sens) ? 0 : -1);
      }
      case kReqGetSens:
        std::memcpy(&rr[1], &c.sensitivity, 4);
        return respond(c, rr, 0);
      case kReqSetEvmask:
        c.evmask = rr[1];
        log(who + "SET_EVMASK " + std::to_string(rr[1]));
        return respond(c, rr, 0);
      case kReqGetEvmask:
        rr[1] = c.evmask;
        return respond(c, rr, 0);
      case kReqDevName:
      case kReqDevPath: {
        const bool name = (rr[0] & 0xffff) == kReqDevName;
        if (name) c.asked_dev_name = true;
        log(who + (name ? "DEV_NAME" : "DEV_PATH") + (device_ ? "" : ": no device"));
        if (!device_) return respond(c, rr, -1);
        return sendString(c, rr[0], name ? device_name_ : std::string("/dev/input/event-fake-spacenavd"));
      }
      case kReqDevNaxes:
      case kReqDevNbuttons:
      case kReqDevUsbid:
      case kReqDevType:
        if (!device_) return respond(c, rr, -1);
        if ((rr[0] & 0xffff) == kReqDevNaxes) rr[1] = 6;
        if ((rr[0] & 0xffff) == kReqDevNbuttons) rr[1] = buttons_;
        if ((rr[0] & 0xffff) == kReqDevUsbid) rr[1] = kUsbVendor, rr[2] = kUsbProduct;
        if ((rr[0] & 0xffff) == kReqDevType) rr[1] = kDevSpaceNavigator;
        return respond(c, rr, 0);
      default: {
        char hex[16];
        std::snprintf(hex, sizeof hex, "0x%04x", rr[0] & 0xffff);
        log(who + hex + ": not served by this fake (answered as failed)");
        return respond(c, rr, -1);
      }
    }
  }

  std::string path_;
  bool device_;
  std::string device_name_;
  int buttons_;
  int listen_fd_ = -1;
  int client_count_ = 0;
  int64_t last_motion_ns_ = 0;
  std::vector<std::unique_ptr<Client>> clients_;
};

}  // namespace

int main(int argc, char** argv) {
  std::string path, script = "-", device_name = "3Dconnexion SpaceNavigator (fake_spacenavd)";
  bool device = true;
  int buttons = 2;
  const std::string usage =
      "usage: fake_spacenavd --socket PATH [--script FILE|-] [--no-device] [--device-name NAME] [--buttons N]";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) fail(a + " needs a value; " + usage);
      return argv[++i];
    };
    if (a == "--socket") {
      path = value();
    } else if (a == "--script") {
      script = value();
    } else if (a == "--no-device") {
      device = false;
    } else if (a == "--device-name") {
      device_name = value();
    } else if (a == "--buttons") {
      const std::string v = value();
      try {
        size_t used = 0;
        buttons = std::stoi(v, &used);
        if (used != v.size() || buttons < 1 || buttons > 64) throw 0;
      } catch (...) {
        fail("--buttons '" + v + "': an integer 1-64");
      }
    } else if (a == "--help" || a == "-h") {
      std::puts(usage.c_str());
      return 0;
    } else {
      fail("unknown option '" + a + "'; " + usage);
    }
  }
  if (path.empty()) fail("--socket PATH is required; " + usage);

  std::deque<Command> queue;
  int script_fd = 0;
  if (script != "-") {
    script_fd = ::open(script.c_str(), O_RDONLY | O_CLOEXEC);
    if (script_fd < 0) fail("--script " + script + ": " + std::strerror(errno));
  }
  ScriptReader reader(script == "-" ? std::string("stdin") : script, script_fd);
  if (script != "-") {
    // A file is checked whole before anything is served.
    while (reader.read(queue)) {
    }
  }

  struct sigaction sa {};
  sa.sa_handler = onSignal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);

  Daemon daemon(path, device, device_name, buttons);
  daemon.listenNow();
  using Clock = std::chrono::steady_clock;
  Clock::time_point last_run = Clock::now();
  bool waiting_for_client = false;
  while (!g_stop) {
    // Run every command that is due.
    int timeout_ms = -1;
    while (!queue.empty()) {
      const Command& c = queue.front();
      if (waiting_for_client) {
        if (!daemon.clientReady()) {
          timeout_ms = 100;
          break;
        }
        log("client ready");
        waiting_for_client = false;
        last_run = Clock::now();
        queue.pop_front();
        continue;
      }
      const auto due = last_run + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(c.delay_s));
      const auto now = Clock::now();
      if (now < due) {
        timeout_ms = static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(due - now).count()) + 1;
        break;
      }
      last_run = now;
      if (c.name == "exit") {
        log("exit");
        daemon.stopListening();
        return 0;
      }
      if (c.name == "wait-client") {
        waiting_for_client = true;
        continue;  // the front stays until a client is ready
      }
      daemon.run(c);
      queue.pop_front();
    }
    std::vector<pollfd> fds;
    if (reader.open()) fds.push_back({reader.fd(), POLLIN, 0});
    daemon.fds(fds);
    const int r = ::poll(fds.data(), fds.size(), timeout_ms);
    if (r < 0 && errno != EINTR) fail(std::string("poll: ") + std::strerror(errno));
    if (r <= 0) continue;
    if (reader.open() && fds[0].revents) reader.read(queue);
    daemon.serve(fds);
  }
  log("stopping (signal)");
  daemon.stopListening();
  return 0;
}
