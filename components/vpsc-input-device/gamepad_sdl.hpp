// The gamepad backend (openGamepad, device_source.hpp) through SDL2's game-controller API, and the script of its
// virtual pad (--virtual-gamepad FILE): an SDL virtual controller (SDL_JoystickAttachVirtualEx) played from a
// CSV on its own timeline and read back through the same game-controller calls as a real pad -- so a test, or
// a demo without a pad, drives the real code path headless (Linux, and Windows under Wine).
#pragma once

#include <string>
#include <vector>

namespace vpsc::input {

/// The virtual pad's CSV header: the time from the start (s), whether the pad is attached (0: detached, as
/// an unplugged pad; 1 again: plugged back in), the six axes by SDL's names (sticks in [-1, 1], +1 right and
/// down as SDL reads them; triggers in [0, 1]), and the buttons held, SDL's names joined by '+' ("" none).
constexpr const char* kVirtualPadHeader = "t_s,connected,leftx,lefty,rightx,righty,lefttrigger,righttrigger,buttons";

/// One row: from t_s on (until the next row), the pad is in this state.
struct VirtualPadRow {
  double t_s = 0.0;
  bool connected = true;
  double axes[6] = {0, 0, 0, 0, 0, 0};  ///< in the header's order
  unsigned long buttons = 0;            ///< bit i: SDL_GameControllerButton i held
};

/// Reads and checks a script: the header, t_s >= 0 and increasing, connected 0/1, axes in range, known button
/// names (`button_names`: SDL's, in SDL_GameControllerButton order). Throws ConfigError "FILE:LINE: column C:
/// what is wrong".
std::vector<VirtualPadRow> loadVirtualPadScript(const std::string& path, const std::vector<std::string>& button_names);

}  // namespace vpsc::input
