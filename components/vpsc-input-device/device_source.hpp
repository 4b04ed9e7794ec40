// A native input device as vpsc-input-device reads it: one backend per device kind (the SpaceMouse through
// libspnav and spacenavd, the gamepad through SDL2's game-controller API), each giving the device's state in
// its own normalised terms. The mapping from those axes and buttons to the operator's virtual hands (dead
// zones, gains, speed limits, which button is the clutch) is the params file's, not the backend's.
// DDS-free, and portable where its library is (SDL2 is on Windows too; libspnav is not).
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace vpsc::input {

/// The device's state after every event read so far.
struct DeviceSnapshot {
  /// False until the device is found, and from the moment it is lost (unplugged, its daemon gone) until it
  /// is back: the hands' clutch is released and a fresh press is needed after it returns.
  bool connected = false;
  /// Indexed as DeviceSource::axisNames(); each normalised to [-1, 1] (a trigger to [0, 1]) by the backend,
  /// no dead zone applied; 0 while not connected.
  std::vector<double> axes;
  /// Bit i: button i of DeviceSource::buttonNames() held now; 0 while not connected.
  uint64_t buttons = 0;
  /// Presses (down edges) of each button since the previous poll, bit i as `buttons`: a press and release
  /// both inside one poll still counts once.
  uint64_t pressed_since_last_poll = 0;
  /// True when the device was lost at any moment since the previous poll, even if it is back (connected)
  /// now: an unplug and re-plug between two polls is still a loss (the clutch needs a fresh press after it).
  bool lost_since_last_poll = false;
  /// Steady-clock time the newest event in this snapshot was read from the device's library (the device-
  /// event end of the device-to-command latency); the epoch when none yet.
  std::chrono::steady_clock::time_point last_event_read{};
  /// The device's name as its library reports it (for the log and the status), "" while none.
  std::string device_name;
};

class DeviceSource {
 public:
  virtual ~DeviceSource() = default;
  /// Reads every event pending, waiting at most `wait_ms` for the first one (0: do not wait), and returns
  /// the state after them. Never throws for a lost device (that is `connected = false`, and the backend keeps
  /// looking for it); throws std::runtime_error only for what cannot go on (the library failing to start).
  virtual DeviceSnapshot poll(int wait_ms) = 0;
  /// The axis names of this device kind, e.g. "x" .. "rz" (SpaceMouse), "leftx" .. "righttrigger" (gamepad,
  /// SDL's names); the params file refers to axes by these names.
  virtual const std::vector<std::string>& axisNames() const = 0;
  /// The button names, e.g. "0", "1", ... (SpaceMouse), "a", "b", "leftshoulder", ... (gamepad, SDL's names).
  virtual const std::vector<std::string>& buttonNames() const = 0;
  /// One line for the log: which device, which library, where it is looked for.
  virtual std::string describe() const = 0;
};

/// The SpaceMouse through libspnav and spacenavd's UNIX socket (libspnav honours SPNAV_SOCKET; default
/// /var/run/spnav.sock). Axes "x", "y", "z", "rx", "ry", "rz" in spacenavd's frame (x right, y up, z into the
/// screen), each raw value / full_scale clamped to [-1, 1]; buttons "0", "1", ... up to max_buttons. Losing the
/// daemon (socket closed) or a device-removed event -> connected = false; it reconnects every
/// reconnect_interval_s. Implemented in spacemouse_spnav.cpp (Linux, when libspnav is found: VPSC_HAVE_SPNAV).
struct SpaceMouseOptions {
  double full_scale = 350.0;         ///< raw spacenavd units that count as a full deflection
  int max_buttons = 16;              ///< buttons named "0" .. "max_buttons-1"; higher numbers are ignored
  double reconnect_interval_s = 1.0;
};
std::unique_ptr<DeviceSource> openSpaceMouse(const SpaceMouseOptions& options);

/// A gamepad through SDL2's game-controller API (SDL's axis and button names: "leftx", "lefty", "rightx",
/// "righty", "lefttrigger", "righttrigger"; "a", "b", "x", "y", "back", "guide", "start", "leftstick",
/// "rightstick", "leftshoulder", "rightshoulder", "dpup", "dpdown", "dpleft", "dpright", ...). The first game
/// controller found (or the one at `index`); unplugged -> connected = false until one is back. With
/// `virtual_script` set, an SDL virtual controller (SDL_JoystickAttachVirtualEx) is attached and played from
/// that file, and read back through the same game-controller calls as a real one (tests, demos without a pad).
/// Implemented in gamepad_sdl.cpp (when SDL2 is found: VPSC_HAVE_SDL2; Linux and Windows).
struct GamepadOptions {
  int index = -1;              ///< -1: the first game controller SDL finds
  std::string virtual_script;  ///< "" : a real pad
};
std::unique_ptr<DeviceSource> openGamepad(const GamepadOptions& options);

}  // namespace vpsc::input
