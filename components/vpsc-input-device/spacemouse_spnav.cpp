// openSpaceMouse: the SpaceMouse through libspnav 1.0 (Debian 12's libspnav-dev) and spacenavd's UNIX socket.
// What libspnav does and does not do, from its source (src/spnav.c, v1.0), shapes this file:
// - spnav_open() connects to $SPNAV_SOCKET, else /etc/spnavrc's `socket =`, else /var/run/spnav.sock, and asks
//   for protocol 1 (waits 300 ms for the echo; a daemon that does not answer is protocol 0). A failed open
//   leaks the small event-queue head it allocated first, so we try it only after our own connect to one of
//   those paths succeeded (one retry a reconnect_interval_s while the daemon is away would otherwise leak
//   forever).
// - spnav_poll_event() returns 0 both for "no event" and for a socket the daemon closed, and reads 32 bytes
//   with one read() however many are there: we look at the socket ourselves (recv MSG_PEEK) and call it only
//   when a whole event is waiting, and take a peeked end of file for the daemon gone.
// - Every v1 request (spnav_evmask, spnav_dev_name) first throws away whatever is waiting on the socket,
//   events included: the requests are made only right after the connection opens, never between events (a
//   device added later is named from the name known before, or its USB ids).
#include "spacemouse_spnav.hpp"

#include <poll.h>
#include <spnav.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <thread>

#include "program.hpp"

namespace vpsc::input {

namespace {

using Clock = std::chrono::steady_clock;

// libspnav keeps one connection in globals: one backend per process.
std::atomic<bool> g_in_use{false};

constexpr int kEventBytes = 8 * 4;  // spacenavd's events: 8 int32 (proto.h)

/// The socket paths libspnav 1.0 tries, in its order (spnav_open): $SPNAV_SOCKET, /etc/spnavrc's
/// `socket = PATH`, /var/run/spnav.sock.
std::vector<std::string> candidatePaths() {
  std::vector<std::string> paths;
  if (const char* env = std::getenv("SPNAV_SOCKET")) paths.emplace_back(env);
  std::ifstream rc("/etc/spnavrc");
  std::string line;
  while (std::getline(rc, line)) {
    size_t i = 0;
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    if (i == line.size() || line[i] == '#') continue;
    if (line.compare(i, 6, "socket") != 0) continue;
    const size_t eq = line.find('=', i);
    if (eq == std::string::npos) continue;
    size_t b = eq + 1, e = line.size();
    while (b < e && std::isspace(static_cast<unsigned char>(line[b]))) ++b;
    while (e > b && std::isspace(static_cast<unsigned char>(line[e - 1]))) --e;
    if (b == e) continue;
    paths.push_back(line.substr(b, e - b));
    break;
  }
  paths.emplace_back("/var/run/spnav.sock");
  return paths;
}

/// Whether a daemon accepts a connection at `path` now (the connection is closed again at once; spacenavd
/// drops a client that closes without a word).
bool accepts(const std::string& path) {
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (path.size() >= sizeof addr.sun_path) return false;
  std::memcpy(addr.sun_path, path.c_str(), path.size());
  const int s = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (s < 0) return false;
  const bool ok = ::connect(s, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0;
  ::close(s);
  return ok;
}

/// The path of the socket `fd` is connected to (the daemon's bound name), "" if the OS does not say.
std::string peerPath(int fd) {
  sockaddr_un addr{};
  socklen_t len = sizeof addr;
  if (::getpeername(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0 || len <= sizeof(sa_family_t)) return "";
  return std::string(addr.sun_path, strnlen(addr.sun_path, sizeof addr.sun_path));
}

class SpnavSource final : public DeviceSource {
 public:
  explicit SpnavSource(const SpaceMouseOptions& options)
      : options_(options), state_(options), button_names_(spaceMouseButtonNames(options.max_buttons)) {
    if (g_in_use.exchange(true)) {
      throw std::runtime_error("openSpaceMouse: libspnav holds one connection per process, and one is open");
    }
    if (const char* env = std::getenv("SPNAV_SOCKET")) requested_path_ = env;
    tryOpen(Clock::now());
  }
  ~SpnavSource() override {
    if (open_) spnav_close();
    g_in_use = false;
  }

  DeviceSnapshot poll(int wait_ms) override {
    wait_ms = std::max(wait_ms, 0);
    if (!open_) {
      const auto now = Clock::now();
      if (now >= next_attempt_) {
        tryOpen(now);
      } else {
        std::this_thread::sleep_for(
            std::min<Clock::duration>(next_attempt_ - now, std::chrono::milliseconds(wait_ms)));
        if (Clock::now() >= next_attempt_) tryOpen(Clock::now());
      }
      if (!open_) return state_.take();
    }
    pollfd pfd{spnav_fd(), POLLIN, 0};
    if (::poll(&pfd, 1, wait_ms) > 0) readPending();
    return state_.take();
  }

  const std::vector<std::string>& axisNames() const override { return spaceMouseAxisNames(); }
  const std::vector<std::string>& buttonNames() const override { return button_names_; }
  std::string describe() const override {
    return "a SpaceMouse through libspnav and spacenavd at " +
           (requested_path_.empty() ? std::string("/etc/spnavrc's socket, else /var/run/spnav.sock")
                                    : "SPNAV_SOCKET=" + requested_path_) +
           " (full scale " + std::to_string(static_cast<int>(options_.full_scale)) + ", buttons 0-" +
           std::to_string(options_.max_buttons - 1) + ")";
  }

 private:
  void tryOpen(Clock::time_point now) {
    next_attempt_ = now + std::chrono::duration_cast<Clock::duration>(
                              std::chrono::duration<double>(options_.reconnect_interval_s));
    const std::vector<std::string> paths = candidatePaths();
    if (std::none_of(paths.begin(), paths.end(), accepts)) {
      if (!told_absent_) {
        program::warn("no spacenavd accepts a connection (tried " + join(paths) + "); trying again every " +
                      std::to_string(options_.reconnect_interval_s) + " s");
        told_absent_ = true;
      }
      return;
    }
    if (spnav_open() == -1) return;  // gone between our probe and libspnav's connect: the next attempt
    open_ = true;
    told_absent_ = false;
    const std::string path = peerPath(spnav_fd());
    if (!requested_path_.empty() && !path.empty() && path != requested_path_) {
      program::warn("SPNAV_SOCKET=" + requested_path_ + " accepts no connection; libspnav connected to " + path +
                    " instead (its fallback)");
    }
    const int protocol = spnav_protocol();
    std::string name;
    bool device = true;
    if (protocol >= 1) {
      spnav_client_name("vpsc-input-device");
      if (spnav_evmask(SPNAV_EVMASK_MOTION | SPNAV_EVMASK_BUTTON | SPNAV_EVMASK_DEV) == -1) {
        program::warn("spacenavd did not accept the event mask (motion, buttons, devices); going on with its "
                      "default");
      }
      char buffer[256] = {};
      // spacenavd answers failure when it has no device: then we wait for its device-added event.
      device = spnav_dev_name(buffer, sizeof buffer) >= 0;
      name = buffer;
      if (!name.empty()) known_name_ = name;
    } else {
      name = "a SpaceMouse (spacenavd protocol 0 names no device)";
      program::warn("spacenavd at " + path + " speaks protocol 0: it does not report a device removed, so a "
                    "SpaceMouse unplugged there keeps its last state until spacenavd closes the connection");
    }
    program::info("connected to spacenavd at " + (path.empty() ? std::string("?") : path) + " (protocol " +
                  std::to_string(protocol) + "): " + (device ? "device '" + name + "'" : "no device yet"));
    if (device) state_.deviceAdded(name, Clock::now());
  }

  void lose(const std::string& why) {
    program::warn(why + "; looking for spacenavd again every " + std::to_string(options_.reconnect_interval_s) +
                  " s");
    spnav_close();
    open_ = false;
    state_.deviceLost(Clock::now());
    next_attempt_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                       std::chrono::duration<double>(options_.reconnect_interval_s));
  }

  /// Every whole event waiting on the socket; the daemon gone when the socket says end of file.
  void readPending() {
    // A bound: a daemon flooding us must not hold the tick (the rest is read at the next poll).
    for (int n = 0; n < 4096; ++n) {
      char peek[kEventBytes];
      const ssize_t got = ::recv(spnav_fd(), peek, sizeof peek, MSG_PEEK | MSG_DONTWAIT);
      if (got == 0) return lose("spacenavd closed the connection");
      if (got < 0) {
        if (errno == EINTR) continue;
        if (errno == EAGAIN || errno == EWOULDBLOCK) return;
        return lose(std::string("reading from spacenavd failed: ") + std::strerror(errno));
      }
      if (got < kEventBytes) return;  // the rest of this event is still on its way
      spnav_event ev{};
      const int type = spnav_poll_event(&ev);
      const auto now = Clock::now();
      if (type == SPNAV_EVENT_MOTION) {
        state_.motion({ev.motion.x, ev.motion.y, ev.motion.z, ev.motion.rx, ev.motion.ry, ev.motion.rz}, now);
      } else if (type == SPNAV_EVENT_BUTTON) {
        if (!state_.button(ev.button.bnum, ev.button.press != 0, now) && !told_button_) {
          program::warn("SpaceMouse button " + std::to_string(ev.button.bnum) + " ignored: max_buttons is " +
                        std::to_string(options_.max_buttons) + " (buttons 0-" +
                        std::to_string(options_.max_buttons - 1) + "; said once)");
          told_button_ = true;
        }
      } else if (type == SPNAV_EVENT_DEV) {
        if (ev.dev.op == SPNAV_DEV_RM) {
          program::warn("spacenavd: device removed");
          state_.deviceLost(now);
        } else if (ev.dev.op == SPNAV_DEV_ADD) {
          char usb[40];
          std::snprintf(usb, sizeof usb, "USB %04x:%04x", static_cast<unsigned>(ev.dev.usbid[0]) & 0xffffu,
                        static_cast<unsigned>(ev.dev.usbid[1]) & 0xffffu);
          const std::string name = known_name_.empty() ? std::string(usb) : known_name_;
          program::info("spacenavd: device added (" + std::string(usb) + ")");
          state_.deviceAdded(name, now);
        }
      }
      // Other types (configuration changes, raw axes) are not asked for; libspnav has consumed them.
    }
  }

  static std::string join(const std::vector<std::string>& v) {
    std::string s;
    for (const auto& p : v) s += (s.empty() ? "" : ", ") + p;
    return s;
  }

  SpaceMouseOptions options_;
  SpaceMouseState state_;
  std::vector<std::string> button_names_;
  std::string requested_path_, known_name_;
  bool open_ = false, told_absent_ = false, told_button_ = false;
  Clock::time_point next_attempt_{};
};

}  // namespace

const std::vector<std::string>& spaceMouseAxisNames() {
  static const std::vector<std::string> names = {"x", "y", "z", "rx", "ry", "rz"};
  return names;
}

std::vector<std::string> spaceMouseButtonNames(int max_buttons) {
  std::vector<std::string> names;
  for (int i = 0; i < max_buttons; ++i) names.push_back(std::to_string(i));
  return names;
}

SpaceMouseState::SpaceMouseState(const SpaceMouseOptions& options) : options_(options) {
  // The options come from a checked params file; these are the bounds this code relies on.
  if (!(options.full_scale > 0.0) || !std::isfinite(options.full_scale)) {
    throw std::invalid_argument("SpaceMouse full_scale " + std::to_string(options.full_scale) +
                                ": must be a positive number of raw units");
  }
  if (options.max_buttons < 1 || options.max_buttons > 64) {
    throw std::invalid_argument("SpaceMouse max_buttons " + std::to_string(options.max_buttons) +
                                ": must be 1-64 (the snapshot's buttons are 64 bits)");
  }
  if (!(options.reconnect_interval_s > 0.0) || !std::isfinite(options.reconnect_interval_s)) {
    throw std::invalid_argument("SpaceMouse reconnect_interval_s " + std::to_string(options.reconnect_interval_s) +
                                ": must be a positive number of seconds");
  }
  snapshot_.axes.assign(6, 0.0);
}

void SpaceMouseState::motion(const std::array<int, 6>& raw, Clock::time_point read_at) {
  if (!snapshot_.connected) return;
  for (int i = 0; i < 6; ++i) snapshot_.axes[i] = std::clamp(raw[i] / options_.full_scale, -1.0, 1.0);
  snapshot_.last_event_read = read_at;
}

bool SpaceMouseState::button(int bnum, bool press, Clock::time_point read_at) {
  if (bnum < 0 || bnum >= options_.max_buttons) return false;
  if (!snapshot_.connected) return true;
  const uint64_t bit = uint64_t{1} << bnum;
  if (press) {
    if (!(snapshot_.buttons & bit)) snapshot_.pressed_since_last_poll |= bit;
    snapshot_.buttons |= bit;
  } else {
    snapshot_.buttons &= ~bit;
  }
  snapshot_.last_event_read = read_at;
  return true;
}

void SpaceMouseState::deviceAdded(const std::string& name, Clock::time_point read_at) {
  snapshot_.connected = true;
  snapshot_.device_name = name;
  snapshot_.buttons = 0;
  snapshot_.pressed_since_last_poll = 0;
  std::fill(snapshot_.axes.begin(), snapshot_.axes.end(), 0.0);
  snapshot_.last_event_read = read_at;
}

void SpaceMouseState::deviceLost(Clock::time_point read_at) {
  snapshot_.connected = false;
  snapshot_.buttons = 0;
  snapshot_.pressed_since_last_poll = 0;
  std::fill(snapshot_.axes.begin(), snapshot_.axes.end(), 0.0);
  snapshot_.last_event_read = read_at;
}

DeviceSnapshot SpaceMouseState::take() {
  DeviceSnapshot s = snapshot_;
  snapshot_.pressed_since_last_poll = 0;
  return s;
}

std::unique_ptr<DeviceSource> openSpaceMouse(const SpaceMouseOptions& options) {
  return std::make_unique<SpnavSource>(options);
}

}  // namespace vpsc::input
