// vpsc-input-device: the input PC's native device reader. Reads a SpaceMouse (libspnav, spacenavd) or a gamepad
// (SDL2), integrates its velocities into the operator's two virtual hands (DeviceHands, params-driven) and sends
// one operator-input UDP packet per tick to vpsc-input-bridge (docs/components/input-device.md). No DDS: only
// program.hpp, so that it builds for Windows with MinGW (the gamepad backend; the SpaceMouse's is Linux-only).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <thread>

#include "device_hands.hpp"
#include "device_source.hpp"
#include "gamepad_sdl.hpp"
#include "input_device_params.hpp"
#include "operator_packet.hpp"
#include "program.hpp"
#include "udp.hpp"
#include "vpsc/cli.hpp"
#include "vpsc/errors.hpp"
#include "vpsc/statistics.hpp"
#include "vpsc/yaml_util.hpp"

namespace {

using namespace vpsc;
using Clock = std::chrono::steady_clock;

struct Options {
  std::string device, params_file, to, virtual_gamepad;
  uint32_t start_sequence = 0;
  double duration_s = 0.0;
  bool stats = false;
  bool check = false;
};

cli::Command commandLine(Options& o) {
  return {"vpsc-input-device",
          "",
          "Reads a SpaceMouse or a gamepad and sends operator-input UDP packets to vpsc-input-bridge at HOST:PORT,\n"
          "one per tick at the params' rate_hz (docs/components/input-device.md).",
          {cli::choice("--device", "KIND", &o.device, {"spacemouse", "gamepad"},
                       "the device; the params file's `device` must be the same")
               .required(),
           cli::text("--to", "HOST:PORT", &o.to, "where vpsc-input-bridge listens").required(),
           cli::path("--params", "FILE", &o.params_file,
                     "the mapping (default: params/input-devices/KIND.yaml in the source tree)"),
           cli::path("--virtual-gamepad", "FILE", &o.virtual_gamepad,
                     "gamepad only: an SDL virtual pad played from this CSV instead of a real pad"),
           cli::integer("--start-sequence", "N", &o.start_sequence, 0, 4294967295LL,
                        "the first packet's sequence number"),
           cli::number("--duration", "S", &o.duration_s, 0.0, 1e6, "s", "stop after S seconds (0: until Ctrl-C)"),
           cli::flag("--stats", &o.stats,
                     "at exit, print the device-event-to-send latency (median, p99) and the packets sent"),
           cli::flag("--check", &o.check,
                     "only check the arguments, the params file and the virtual pad's script, then exit (0: "
                     "fine) without opening the device or sending")}};
}

std::unique_ptr<input::DeviceSource> openDevice(const Options& o, const input::InputDeviceParams& p) {
  if (p.device == input::DeviceKind::kGamepad) {
#ifdef VPSC_HAVE_SDL2
    input::GamepadOptions g;
    g.virtual_script = o.virtual_gamepad;
    return input::openGamepad(g);
#else
    (void)o;  // only the gamepad's options come from the command line
    throw std::runtime_error(
        "--device gamepad: this vpsc-input-device was built without SDL2 (apt-get install libsdl2-dev, then "
        "build again)");
#endif
  }
#ifdef VPSC_HAVE_SPNAV
  return input::openSpaceMouse(p.spacemouse);
#else
  throw std::runtime_error(
      "--device spacemouse: this vpsc-input-device was built without libspnav (Linux only: apt-get install "
      "libspnav-dev spacenavd; on Windows the SpaceMouse is 3Dconnexion's driver, which vpsc does not read: "
      "docs/components/input-device.md#spacemouse)");
#endif
}

int64_t wallClockNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

int run(const Options& o) {
  std::string host;
  uint16_t port = 0;
  try {
    input::parseHostPort(o.to, "--to", &host, &port);
  } catch (const std::invalid_argument& e) {
    throw cli::UsageError(e.what());
  }
  if (!o.virtual_gamepad.empty() && o.device != "gamepad") {
    throw cli::UsageError("--virtual-gamepad goes with --device gamepad, not --device " + o.device);
  }
  const std::string params_file =
      o.params_file.empty() ? std::string(VPSC_PARAMS_DIR) + "/input-devices/" + o.device + ".yaml" : o.params_file;
  const YamlMap yaml = YamlMap::loadFile(params_file);
  const input::InputDeviceParams params = input::InputDeviceParams::load(yaml);
  if (o.device != input::deviceKindName(params.device)) {
    throw ConfigError(yaml.where("device") + ": '" + input::deviceKindName(params.device) +
                      "', but --device is '" + o.device + "'; give the params file of that device");
  }
  if (o.check) {
    // What a launch script checks before it starts anything (input-host.sh): a refusal here would otherwise
    // come only once the bridge is up, leaving it running with no operator.
#ifdef VPSC_HAVE_SDL2
    if (!o.virtual_gamepad.empty()) {
      input::loadVirtualPadScript(o.virtual_gamepad, input::deviceButtonNames(input::DeviceKind::kGamepad, 0));
    }
#endif
    program::info("check: " + params_file + " and the arguments are fine; nothing opened, nothing sent");
    return 0;
  }
  input::UdpSocket socket = input::UdpSocket::connectedTo(host, port);
  std::unique_ptr<input::DeviceSource> device = openDevice(o, params);
  // The params name axes and buttons by the names this program documents; the backend's library must agree.
  if (device->axisNames() != input::deviceAxisNames(params.device) ||
      device->buttonNames() != input::deviceButtonNames(params.device, params.spacemouse.max_buttons)) {
    throw std::runtime_error("the " + std::string(input::deviceKindName(params.device)) +
                             " backend names its axes or buttons differently from input_device_params.cpp (" +
                             device->describe() + ")");
  }
  std::ostringstream started;
  started << "reading " << device->describe() << "; sending to " << host << ":" << port << " at " << params.rate_hz
          << " Hz (" << params_file << ")";
  program::info(started.str());

  input::DeviceHands hands(params.hands);
  const auto period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / params.rate_hz));
  const auto start = Clock::now();
  const auto end = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.duration_s));
  auto next = start + period, previous_tick = start;
  uint32_t sequence = o.start_sequence;
  long sent = 0, refused = 0;
  bool was_connected = false, ever_connected = false;
  Clock::time_point last_event_sent{};
  std::vector<double> latency_ms;
  while (!program::shutdownRequested() && (o.duration_s <= 0.0 || Clock::now() < end)) {
    // Poll the device until the tick: press edges of every poll are kept, and a loss in any poll counts
    // (so a pad unplugged and back within one tick still needs a fresh clutch press).
    input::DeviceSnapshot snap;
    uint64_t pressed = 0;
    bool lost = false;
    for (;;) {
      const auto now = Clock::now();
      const int wait_ms =
          now >= next ? 0 : static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(next - now).count());
      snap = device->poll(wait_ms);
      pressed |= snap.pressed_since_last_poll;
      lost = lost || !snap.connected || snap.lost_since_last_poll;
      // Less than a millisecond left: poll(0) again would only spin; the sleep below takes the rest.
      if (next - Clock::now() < std::chrono::milliseconds(1) || program::shutdownRequested()) break;
    }
    // sleep_until the tick proper: poll() waits in whole milliseconds.
    std::this_thread::sleep_until(next);
    const auto tick = Clock::now();
    snap.pressed_since_last_poll = pressed;
    snap.connected = snap.connected && !lost;
    snap.lost_since_last_poll = lost;
    if (snap.connected != was_connected) {
      if (snap.connected) {
        program::info(std::string(ever_connected ? "device back: " : "device found: ") + snap.device_name +
                      " (the clutch needs a fresh press)");
      } else {
        program::warn("device lost: every button released; looking for it again");
      }
      ever_connected = ever_connected || snap.connected;
      was_connected = snap.connected;
    }
    const auto c = hands.step(snap, std::chrono::duration<double>(tick - previous_tick).count());
    previous_tick = tick;
    input::OperatorSample s;
    s.sequence = sequence++;
    s.controllers[0] = c[0];
    s.controllers[1] = c[1];
    s.sender_time_ns = static_cast<uint64_t>(wallClockNs());
    const input::Packet packet = input::encodePacket(s);
    if (socket.send(packet.data(), packet.size())) {
      ++sent;
    } else {
      ++refused;  // nobody listening yet: keep going
    }
    // The device-event-to-send latency of each new event (a tick without a new event measures nothing).
    if (snap.last_event_read != Clock::time_point{} && snap.last_event_read != last_event_sent) {
      latency_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - snap.last_event_read).count());
      last_event_sent = snap.last_event_read;
    }
    next += period;
    // Far behind (the machine stalled): start the ticks again from now instead of sending a burst.
    if (Clock::now() > next + 2 * period) next = Clock::now() + period;
  }
  program::info("sent " + std::to_string(sent) + " packets" +
                (refused ? " (" + std::to_string(refused) + " refused: no bridge listening?)" : std::string()));
  if (o.stats) {
    char line[200];
    std::snprintf(line, sizeof line, "stats: packets %ld, device events sent %zu, event to send median %.3f ms p99 %.3f ms",
                  sent, latency_ms.size(), percentile(latency_ms, 0.5, NAN), percentile(latency_ms, 0.99, NAN));
    program::info(line);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  const cli::Command command = commandLine(options);
  return vpsc::program::runMain("vpsc-input-device", cli::help(command),
                                [&] { return cli::parse(command, argc, argv) ? run(options) : 0; });
}
