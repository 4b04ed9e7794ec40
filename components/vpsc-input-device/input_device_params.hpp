// vpsc-input-device's params (params/input-devices/gamepad.yaml, spacemouse.yaml; docs/components/input-device.md
// lists every key): which device, the packet rate, and how the device's axes and buttons drive the virtual
// hands (DeviceHands). DDS-free and portable (the Windows build compiles it). Strict like every params file:
// every key required, unknown keys refused, every error names the file, the key, the value and what is valid.
#pragma once

#include <string>
#include <vector>

#include "device_hands.hpp"
#include "device_source.hpp"
#include "vpsc/yaml_util.hpp"

namespace vpsc::input {

enum class DeviceKind { kSpaceMouse, kGamepad };
/// "spacemouse" or "gamepad": the names of --device and of the files' `device` key.
const char* deviceKindName(DeviceKind kind);
/// The axis names of a device kind, in the order of its backend's DeviceSource::axisNames(): the SpaceMouse's
/// "x" .. "rz" (spacenavd's), the gamepad's "leftx" .. "righttrigger" (SDL's game-controller names).
const std::vector<std::string>& deviceAxisNames(DeviceKind kind);
/// The button names: the gamepad's SDL names ("a", "b", ..., "leftshoulder", ...); the SpaceMouse's "0" ..
/// "max_buttons-1".
std::vector<std::string> deviceButtonNames(DeviceKind kind, int spacemouse_max_buttons);

/// The highest translation_speed_m_s (each axis) and max_hand_speed_m_s a params file may give, m/s: well
/// under vpsc-input-mapper's jump limit (its max_hand_speed_m_s, 5 by default), because the mapper divides a
/// hand's motion by the gap between two packets' *receive* times (1 ms floor): jitter bunches packets, and the
/// speed it sees was measured up to ~2x the sent one (1 m/s sent, 1.93 m/s seen beside two busy processes).
constexpr double kMaxHandSpeedCap_m_s = 2.0;
constexpr const char* kHandSpeedCapWhy =
    " (capped at 2 m/s: vpsc-input-mapper takes a hand faster than its max_hand_speed_m_s, 5 m/s, between two "
    "received packets for a tracking glitch and disengages, and network jitter can double the speed it sees)";

struct InputDeviceParams {
  DeviceKind device = DeviceKind::kGamepad;
  /// Packets sent per second (one per tick; the mapper's input is sampled at this rate), Hz, 10-1000.
  double rate_hz = 90.0;
  HandsParams hands;
  /// The SpaceMouse's section (`spacemouse:`; only in a spacemouse file).
  SpaceMouseOptions spacemouse;

  /// Reads every key of the file's map, checking axis and button names against `device`'s names.
  static InputDeviceParams load(const YamlMap& m);
};

}  // namespace vpsc::input
