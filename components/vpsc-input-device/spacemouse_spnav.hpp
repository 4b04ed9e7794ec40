// The SpaceMouse backend (openSpaceMouse, device_source.hpp) through libspnav 1.0 and spacenavd's UNIX socket.
// SpaceMouseState is the part without the library: what spacenavd's events (motion, button press/release,
// device added/removed, the daemon gone) do to the snapshot, so that the rules are one piece of code the
// backend feeds. Linux only (libspnav's socket protocol; on Windows the SpaceMouse is 3Dconnexion's driver,
// which this backend does not read).
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "device_source.hpp"

namespace vpsc::input {

/// The axis names of the SpaceMouse, in spacenavd's order and frame (x right, y up, z into the screen; rx, ry,
/// rz about them): no remapping here, the params file maps them.
const std::vector<std::string>& spaceMouseAxisNames();
/// "0" .. "max_buttons-1".
std::vector<std::string> spaceMouseButtonNames(int max_buttons);

class SpaceMouseState {
 public:
  explicit SpaceMouseState(const SpaceMouseOptions& options);

  /// A motion event: the six raw values (spacenavd keeps sending while the cap is deflected, and one all-zero
  /// event on release; between events the last values hold). Ignored while not connected.
  void motion(const std::array<int, 6>& raw, std::chrono::steady_clock::time_point read_at);
  /// A button event. Returns false when `bnum` is outside 0 .. max_buttons-1 (ignored; the caller logs it).
  bool button(int bnum, bool press, std::chrono::steady_clock::time_point read_at);
  /// The daemon connected with a device (or a device-added event): connected, nothing held, axes at rest --
  /// a button held across the loss needs a fresh press, as DeviceSnapshot says.
  void deviceAdded(const std::string& name, std::chrono::steady_clock::time_point read_at);
  /// A device-removed event, or the daemon gone: not connected, nothing held, axes 0; presses not yet taken
  /// by a poll are dropped (the hands release everything on a loss). Sets lost_since_last_poll, which stays
  /// set until the next take() even if the device is added again before it.
  void deviceLost(std::chrono::steady_clock::time_point read_at);

  /// The snapshot now, and clears the presses and the loss counted since the previous call.
  DeviceSnapshot take();
  bool connected() const { return snapshot_.connected; }

 private:
  SpaceMouseOptions options_;
  DeviceSnapshot snapshot_;
};

}  // namespace vpsc::input
