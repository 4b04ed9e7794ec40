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
// - A request waits 400 ms for the first byte of the answer, then read()s the rest with no timeout at all: a
//   daemon that sends half an answer would block us for good. We set SO_RCVTIMEO on the socket around the
//   requests, so that read fails with EAGAIN; a request that timed out leaves the stream out of step (the
//   rest may still come), so it is a protocol error: the connection is dropped and tried again.
// - spnav_open() alone can take 300 ms (the protocol echo) and the requests up to 2 x 400 ms + 2 x 500 ms:
//   a connect attempt runs on a thread of its own, and poll() keeps returning (not connected) meanwhile, so
//   the packets keep coming at the tick rate, never a silence. libspnav's globals are touched by one thread
//   at a time: the attempt's while it runs, poll()'s only after it has been joined.
#include "spacemouse_spnav.hpp"

#include <poll.h>
#include <spnav.h>
#include <sys/socket.h>
#include <sys/time.h>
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
#include <functional>
#include <stdexcept>
#include <thread>
#include <utility>

#include "program.hpp"

namespace vpsc::input {

namespace {

using Clock = std::chrono::steady_clock;

// libspnav keeps one connection in globals: one backend per process.
std::atomic<bool> g_in_use{false};

constexpr int kEventBytes = 8 * 4;  // spacenavd's events: 8 int32 (proto.h)
// How long the rest of an event may take once part of it is on the socket: spacenavd writes each event with
// one write(), so a part alone for this long is a daemon out of step or stuck, not a slow kernel.
constexpr auto kPartialEventLimit = std::chrono::milliseconds(100);
// The receive timeout around libspnav's requests (its own wait covers only the first byte of the answer).
constexpr int kRequestReadTimeoutMs = 500;
// libspnav 1.0's request timeout (TIMEOUT in src/spnav.c): a failed request that took about this long got no
// answer at all (its select timed out), rather than a refusal.
constexpr auto kLibspnavRequestTimeout = std::chrono::milliseconds(400);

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

/// A number for a log line: "1", "0.25" (not std::to_string's "1.000000").
std::string number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

class SpnavSource final : public DeviceSource {
 public:
  explicit SpnavSource(const SpaceMouseOptions& options)
      : options_(options), state_(options), button_names_(spaceMouseButtonNames(options.max_buttons)) {
    if (g_in_use.exchange(true)) {
      throw std::runtime_error("openSpaceMouse: libspnav holds one connection per process, and one is open");
    }
    if (const char* env = std::getenv("SPNAV_SOCKET")) requested_path_ = env;
    startAttempt(Clock::now());
  }
  ~SpnavSource() override {
    // An attempt in progress ends within its bounded waits (about 2 s at worst); it owns libspnav until then.
    if (attempt_.joinable()) attempt_.join();
    if (open_) spnav_close();
    g_in_use = false;
  }

  DeviceSnapshot poll(int wait_ms) override {
    wait_ms = std::max(wait_ms, 0);
    if (!open_) {
      const auto deadline = Clock::now() + std::chrono::milliseconds(wait_ms);
      for (;;) {
        if (attempt_.joinable() && attempt_done_.load(std::memory_order_acquire)) {
          attempt_.join();
          finishAttempt();
          if (open_) break;
        }
        const auto now = Clock::now();
        if (!attempt_.joinable() && now >= next_attempt_) startAttempt(now);
        if (now >= deadline) break;
        // Not connected: wait out the poll in short steps, so a finished attempt is taken up promptly.
        std::this_thread::sleep_for(std::min<Clock::duration>(deadline - now, std::chrono::milliseconds(2)));
      }
      if (!open_) return state_.take();
      wait_ms = 0;  // connected inside this poll: read what is already there, the rest at the next poll
    }
    // Part of an event waiting: POLLIN would be ready at once and spin, so wait only for the hang-up (or the
    // partial event's time limit), and look at the socket again after a short step.
    const bool partial = partial_since_ != Clock::time_point{};
    pollfd pfd{spnav_fd(), static_cast<short>(partial ? POLLRDHUP : (POLLIN | POLLRDHUP)), 0};
    const int ready = ::poll(&pfd, 1, partial ? std::min(wait_ms, 2) : wait_ms);
    if (ready > 0 || partial) readPending((pfd.revents & (POLLRDHUP | POLLHUP | POLLERR)) != 0);
    return state_.take();
  }

  const std::vector<std::string>& axisNames() const override { return spaceMouseAxisNames(); }
  const std::vector<std::string>& buttonNames() const override { return button_names_; }
  std::string describe() const override {
    return "a SpaceMouse through libspnav and spacenavd at " +
           (requested_path_.empty() ? std::string("/etc/spnavrc's socket, else /var/run/spnav.sock")
                                    : "SPNAV_SOCKET=" + requested_path_) +
           " (full scale " + number(options_.full_scale) + ", buttons 0-" +
           std::to_string(options_.max_buttons - 1) + ")";
  }

 private:
  /// What one connect attempt found; filled by the attempt's thread, taken up by poll() after the join.
  struct Attempt {
    std::vector<std::pair<bool, std::string>> log;  // (warning?, line), in order
    bool opened = false, device = false;
    std::string name;
  };

  void startAttempt(Clock::time_point now) {
    next_attempt_ = now + std::chrono::duration_cast<Clock::duration>(
                              std::chrono::duration<double>(options_.reconnect_interval_s));
    attempt_done_.store(false, std::memory_order_relaxed);
    attempt_result_ = Attempt{};
    attempt_ = std::thread([this] {
      attempt_result_ = connectOnce();
      attempt_done_.store(true, std::memory_order_release);
    });
  }

  void finishAttempt() {
    Attempt a = std::move(attempt_result_);
    for (const auto& [warning, line] : a.log) (warning ? program::warn : program::info)(line);
    if (!a.opened) return;
    open_ = true;
    partial_since_ = {};
    if (!a.name.empty() && a.device) known_name_ = a.name;
    if (a.device) state_.deviceAdded(a.name, Clock::now());
  }

  /// One connect attempt (on the attempt's thread: touches libspnav and told_absent_, nothing poll() reads).
  Attempt connectOnce() {
    Attempt a;
    auto warn = [&a](const std::string& m) { a.log.emplace_back(true, m); };
    const std::vector<std::string> paths = candidatePaths();
    if (std::none_of(paths.begin(), paths.end(), accepts)) {
      if (!told_absent_) {
        warn("no spacenavd accepts a connection (tried " + join(paths) + "); trying again every " +
             number(options_.reconnect_interval_s) + " s");
        told_absent_ = true;
      }
      return a;
    }
    if (spnav_open() == -1) return a;  // gone between our probe and libspnav's connect: the next attempt
    told_absent_ = false;
    const std::string path = peerPath(spnav_fd());
    const std::string where = path.empty() ? std::string("?") : path;
    if (!requested_path_.empty() && !path.empty() && path != requested_path_) {
      warn("SPNAV_SOCKET=" + requested_path_ + " accepts no connection; libspnav connected to " + path +
           " instead (its fallback)");
    }
    const int protocol = spnav_protocol();
    std::string name;
    bool device = true;
    if (protocol >= 1) {
      const int fd = spnav_fd();
      timeval saved{};
      socklen_t saved_len = sizeof saved;
      const bool have_saved = ::getsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &saved, &saved_len) == 0;
      timeval bounded{kRequestReadTimeoutMs / 1000, (kRequestReadTimeoutMs % 1000) * 1000};
      if (::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &bounded, sizeof bounded) != 0) {
        warn(std::string("spacenavd at ") + where + ": cannot bound the requests' reads (SO_RCVTIMEO: " +
             std::strerror(errno) + "); dropping the connection");
        spnav_close();
        return a;
      }
      // -1 from a request: refused (the answer's status), or no answer in time (then the stream is out of
      // step). errno tells the second apart only for a half answer; the elapsed time for none at all.
      std::string broken;
      auto request = [&broken](const char* what, const std::function<int()>& call) {
        errno = 0;
        const auto t0 = Clock::now();
        const int r = call();
        const int e = errno;
        if (r == -1 && broken.empty()) {
          if (e == EAGAIN || e == EWOULDBLOCK) {
            broken = std::string("half an answer to ") + what + ", the rest not within " +
                     std::to_string(kRequestReadTimeoutMs) + " ms";
          } else if (Clock::now() - t0 >= kLibspnavRequestTimeout - std::chrono::milliseconds(50)) {
            broken = std::string("no answer to ") + what + " within libspnav's 400 ms";
          }
        }
        return r;
      };
      spnav_client_name("vpsc-input-device");
      const int mask = request("the event mask request", [] {
        return spnav_evmask(SPNAV_EVMASK_MOTION | SPNAV_EVMASK_BUTTON | SPNAV_EVMASK_DEV);
      });
      char buffer[256] = {};
      int named = -1;
      if (broken.empty()) {
        // spacenavd answers failure when it has no device: then we wait for its device-added event.
        named = request("the device name request", [&buffer] { return spnav_dev_name(buffer, sizeof buffer); });
      }
      if (have_saved) ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &saved, sizeof saved);
      if (!broken.empty()) {
        warn("spacenavd at " + where + ": protocol error (" + broken + "); dropping the connection, trying " +
             "again in " + number(options_.reconnect_interval_s) + " s");
        spnav_close();
        return a;
      }
      if (mask == -1) {
        warn("spacenavd did not accept the event mask (motion, buttons, devices); going on with its default");
      }
      device = named >= 0;
      name = buffer;
    } else {
      name = "a SpaceMouse (spacenavd protocol 0 names no device)";
      warn("spacenavd at " + where + " did not answer the protocol request within libspnav's 300 ms: taken as "
           "a protocol-0 daemon, which sends no device events (a SpaceMouse unplugged there keeps its last "
           "state; a loss is seen only as the daemon closing the connection)");
    }
    a.opened = true;
    a.device = device;
    a.name = name;
    a.log.emplace_back(false, "connected to spacenavd at " + where + " (protocol " + std::to_string(protocol) +
                                  "): " +
                                  (protocol < 1 ? std::string("a protocol-0 daemon, taken as one device")
                                                : device ? "device '" + name + "'" : "no device yet"));
    return a;
  }

  void lose(const std::string& why) {
    program::warn(why + "; looking for spacenavd again every " + number(options_.reconnect_interval_s) +
                  " s");
    spnav_close();
    open_ = false;
    partial_since_ = {};
    state_.deviceLost(Clock::now());
    next_attempt_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                       std::chrono::duration<double>(options_.reconnect_interval_s));
  }

  /// Every whole event waiting on the socket; the daemon gone when the socket says end of file, or hung up
  /// (`hung_up`: poll's POLLRDHUP/POLLHUP) with only part of an event left, or that part alone for longer
  /// than kPartialEventLimit.
  void readPending(bool hung_up) {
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
      if (got < kEventBytes) {
        const auto now = Clock::now();
        if (!hung_up) {  // the poll before the events were read may be stale: look again
          pollfd pfd{spnav_fd(), POLLRDHUP, 0};
          hung_up = ::poll(&pfd, 1, 0) > 0 && (pfd.revents & (POLLRDHUP | POLLHUP | POLLERR));
        }
        if (hung_up) {
          return lose("spacenavd closed the connection in the middle of an event (" + std::to_string(got) +
                      " of " + std::to_string(kEventBytes) + " bytes)");
        }
        if (partial_since_ == Clock::time_point{}) partial_since_ = now;
        if (now - partial_since_ > kPartialEventLimit) {
          return lose("protocol error: " + std::to_string(got) + " of an event's " + std::to_string(kEventBytes) +
                      " bytes from spacenavd, and no more for " +
                      std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(kPartialEventLimit).count()) +
                      " ms; dropping the connection");
        }
        return;  // the rest of this event is still on its way
      }
      partial_since_ = {};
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
  Clock::time_point partial_since_{};  // when part of an event was first seen waiting alone; epoch: none
  std::thread attempt_;                // a connect attempt in progress (joinable) or none
  std::atomic<bool> attempt_done_{false};
  Attempt attempt_result_;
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
  snapshot_.lost_since_last_poll = true;
  snapshot_.buttons = 0;
  snapshot_.pressed_since_last_poll = 0;
  std::fill(snapshot_.axes.begin(), snapshot_.axes.end(), 0.0);
  snapshot_.last_event_read = read_at;
}

DeviceSnapshot SpaceMouseState::take() {
  DeviceSnapshot s = snapshot_;
  snapshot_.pressed_since_last_poll = 0;
  snapshot_.lost_since_last_poll = false;
  return s;
}

std::unique_ptr<DeviceSource> openSpaceMouse(const SpaceMouseOptions& options) {
  return std::make_unique<SpnavSource>(options);
}

}  // namespace vpsc::input
