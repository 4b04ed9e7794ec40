// The gamepad backend (components/vpsc-input-device/gamepad_sdl.cpp) through SDL's own game-controller calls,
// on an SDL virtual pad played from a script (headless, in-process): SDL's names are the params' names, a
// press and release inside one poll is still a press, a button held when the pad appears is held but not a
// press, and a detached pad is `connected = false` with nothing held.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "device_source.hpp"
#include "gamepad_sdl.hpp"
#include "input_device_params.hpp"
#include "vpsc/errors.hpp"

#define SDL_MAIN_HANDLED  // the test attaches a second virtual pad itself
#include <SDL.h>

namespace vpsc::input {
namespace {

std::string writeScript(const std::string& name, const std::string& rows) {
  const std::string path = ::testing::TempDir() + "vpsc_gamepad_" + std::to_string(::getpid()) + "_" + name + ".csv";
  std::ofstream(path) << kVirtualPadHeader << "\n" << rows;
  return path;
}

uint64_t bit(const std::string& button) {
  const auto names = deviceButtonNames(DeviceKind::kGamepad, 0);
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i] == button) return uint64_t{1} << i;
  }
  ADD_FAILURE() << button;
  return 0;
}

/// Polls until `seconds` after the start have passed (the script's timeline), OR-ing the press edges.
DeviceSnapshot pollUntil(DeviceSource& pad, std::chrono::steady_clock::time_point start, double seconds,
                         uint64_t* pressed) {
  DeviceSnapshot s;
  const auto until = start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                 std::chrono::duration<double>(seconds));
  do {
    s = pad.poll(5);
    *pressed |= s.pressed_since_last_poll;
  } while (std::chrono::steady_clock::now() < until);
  return s;
}

TEST(GamepadSdl, NamesAreTheParamsNames) {
  const std::string path = writeScript("names", "0.0,1,0,0,0,0,0,0,\n");
  GamepadOptions o;
  o.virtual_script = path;
  const auto pad = openGamepad(o);
  EXPECT_EQ(pad->axisNames(), deviceAxisNames(DeviceKind::kGamepad));
  EXPECT_EQ(pad->buttonNames(), deviceButtonNames(DeviceKind::kGamepad, 0));
  std::filesystem::remove(path);
}

TEST(GamepadSdl, VirtualPadPressEdgesHeldButtonsAndLoss) {
  // Held from the start (rightshoulder), a tap of y of 10 ms, the sticks and a trigger, then unplugged, then
  // back with the shoulder held.
  const std::string path = writeScript("play",
                                       "0.0,1,0,0,0,0,0,0,rightshoulder\n"
                                       "1.00,1,0.5,-1,0,0,0,0.25,rightshoulder+y\n"
                                       "1.01,1,0.5,-1,0,0,0,0.25,rightshoulder\n"
                                       "1.60,0,0,0,0,0,0,0,\n"
                                       "2.40,1,0,0,0,0,0,0,rightshoulder\n");
  GamepadOptions o;
  o.virtual_script = path;
  const auto pad = openGamepad(o);
  // The script's clock started inside openGamepad: at `start` or before, so a row at t is due by start + t.
  // The checks sit hundreds of ms from any row, so a loaded machine's delays cannot move a row across one.
  const auto start = std::chrono::steady_clock::now();
  uint64_t pressed = 0;
  DeviceSnapshot s = pollUntil(*pad, start, 0.2, &pressed);
  ASSERT_TRUE(s.connected);
  EXPECT_EQ(s.device_name, "vpsc virtual gamepad");
  EXPECT_EQ(s.buttons, bit("rightshoulder"));
  EXPECT_EQ(pressed, 0u) << "a button held when the pad appears is not a press";
  EXPECT_EQ(s.axes[5], 0.0) << "a released trigger reads 0";

  // Both rows of the tap are due within one poll when the poll waits past them: one press of y counted.
  std::this_thread::sleep_until(start + std::chrono::milliseconds(1300));
  pressed = 0;
  s = pad->poll(0);
  pressed |= s.pressed_since_last_poll;
  EXPECT_EQ(pressed, bit("y")) << "the tap inside one poll was lost";
  EXPECT_EQ(s.buttons, bit("rightshoulder"));
  EXPECT_NEAR(s.axes[0], 0.5, 1e-4);   // leftx
  EXPECT_NEAR(s.axes[1], -1.0, 1e-12);  // lefty
  EXPECT_NEAR(s.axes[5], 0.25, 1e-4);  // righttrigger
  EXPECT_NE(s.last_event_read, std::chrono::steady_clock::time_point{});

  pressed = 0;
  s = pollUntil(*pad, start, 2.0, &pressed);
  EXPECT_FALSE(s.connected);
  EXPECT_EQ(s.buttons, 0u);
  for (double a : s.axes) EXPECT_EQ(a, 0.0);

  pressed = 0;
  s = pollUntil(*pad, start, 2.8, &pressed);
  EXPECT_TRUE(s.connected);
  EXPECT_EQ(s.buttons, bit("rightshoulder"));
  EXPECT_EQ(pressed, 0u) << "a button held when the pad comes back is not a press";
  std::filesystem::remove(path);
}

TEST(GamepadSdl, BadScriptNamesLineAndColumn) {
  const struct {
    const char* rows;
    const char* message;
  } cases[] = {{"0.0,1,0,0,0,0,0,0,\n0.0,1,0,0,0,0,0,0,\n", ":3: column t_s: must increase"},
               {"0.0,2,0,0,0,0,0,0,\n", ":2: column connected: expected 0 or 1, got '2'"},
               {"0.0,1,1.5,0,0,0,0,0,\n", ":2: column leftx: expected a number in [-1, 1], got '1.5'"},
               {"0.0,1,0,0,0,0,0,0,a+q\n", ":2: column buttons: unknown button 'q'"},
               {"0.0,0,0,0,0,0,0,0,a\n", ":2: a detached pad (connected 0) has no axes or buttons"},
               {"0.0,1,0,0,0,0,0,0\n", ":2: 8 columns, expected 9"},
               // Plain decimal numbers only (strtod alone takes these):
               {"0.0,1,0x1,0,0,0,0,0,\n", ":2: column leftx: expected a number in [-1, 1], got '0x1'"},
               {"0.0,1,0, 0.5,0,0,0,0,\n", ":2: column lefty: expected a number in [-1, 1], got ' 0.5'"},
               {"0.0,1,0,0,nan,0,0,0,\n", ":2: column rightx: expected a number in [-1, 1], got 'nan'"}};
  const auto names = deviceButtonNames(DeviceKind::kGamepad, 0);
  for (const auto& c : cases) {
    const std::string path = writeScript("bad", c.rows);
    try {
      loadVirtualPadScript(path, names);
      ADD_FAILURE() << "accepted: " << c.rows;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(path + c.message), std::string::npos) << e.what();
    }
    std::filesystem::remove(path);
  }
}

// A script saved on Windows (CRLF line ends, a UTF-8 BOM) reads as the same script (before the fix its header
// was refused at line 1); a directory is "not a file".
TEST(GamepadSdl, ScriptWithCrlfAndBomLoadsADirectoryIsNotAFile) {
  const std::string path = ::testing::TempDir() + "vpsc_gamepad_" + std::to_string(::getpid()) + "_crlf.csv";
  std::ofstream(path, std::ios::binary) << "\xEF\xBB\xBF" << kVirtualPadHeader << "\r\n"
                                        << "0.0,1,0,0,0,0,0,0,\r\n"
                                        << "0.5,1,-0.5,0,0,0,0,1,rightshoulder+a\r\n";
  const auto names = deviceButtonNames(DeviceKind::kGamepad, 0);
  const std::vector<VirtualPadRow> rows = loadVirtualPadScript(path, names);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1].t_s, 0.5);
  EXPECT_EQ(rows[1].axes[0], -0.5);
  EXPECT_EQ(rows[1].axes[5], 1.0);
  EXPECT_EQ(rows[1].buttons, bit("rightshoulder") | bit("a"));
  std::filesystem::remove(path);

  const std::string dir = ::testing::TempDir() + "vpsc_gamepad_" + std::to_string(::getpid()) + "_dir";
  std::filesystem::create_directories(dir);
  try {
    loadVirtualPadScript(dir, names);
    ADD_FAILURE() << "a directory was accepted as a script";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(dir + ": not a file"), std::string::npos) << e.what();
  }
  std::filesystem::remove(dir);
}

// A pad unplugged and plugged back between two polls (both SDL events drained by one poll) is still a loss:
// lost_since_last_poll, and the next poll clears it again. (Before the fix the poll came back connected with
// the clutch held and no loss seen, so the clutch stayed engaged through the re-plug.)
TEST(GamepadSdl, UnpluggedAndBackInsideOnePollIsStillALoss) {
  const std::string path = writeScript("blip",
                                       "0.0,1,0,0,0,0,0,0,\n"
                                       "0.1,1,0,0,0,0,0,0,rightshoulder\n"
                                       "0.3,0,0,0,0,0,0,0,\n"
                                       "0.300001,1,0,0,0,0,0,0,rightshoulder\n");
  GamepadOptions o;
  o.virtual_script = path;
  const auto pad = openGamepad(o);
  const auto start = std::chrono::steady_clock::now();
  uint64_t pressed = 0;
  DeviceSnapshot s = pollUntil(*pad, start, 0.2, &pressed);
  ASSERT_TRUE(s.connected);
  ASSERT_TRUE(s.buttons & bit("rightshoulder"));
  EXPECT_FALSE(s.lost_since_last_poll);
  // Past both the unplug and the re-plug, then one poll: what vpsc-input-device's loop would see.
  std::this_thread::sleep_until(start + std::chrono::milliseconds(350));
  s = pad->poll(0);
  EXPECT_TRUE(s.lost_since_last_poll)
      << "the unplug at 0.3 s and re-plug at 0.300001 s came back as one connected snapshot with no loss seen";
  EXPECT_TRUE(s.connected) << "the pad is back";
  EXPECT_EQ(s.pressed_since_last_poll, 0u) << "a button held when the pad comes back is not a press";
  s = pad->poll(0);
  EXPECT_FALSE(s.lost_since_last_poll) << "the loss is reported once, by the poll that saw it";
  std::filesystem::remove(path);
}

// Two pads: the one in use unplugged while another is still connected -> the other takes over (before the fix
// the second pad was ignored for good), as a loss (lost_since_last_poll: the clutch needs a fresh press).
TEST(GamepadSdl, ASecondPadTakesOverWhenTheFirstIsUnplugged) {
  const std::string path = writeScript("first",
                                       "0.0,1,0,0,0,0,0,0,\n"
                                       "0.5,0,0,0,0,0,0,0,\n");
  GamepadOptions o;
  o.virtual_script = path;
  const auto pad = openGamepad(o);  // SDL is initialised from here on (and quit when `pad` goes)
  const auto start = std::chrono::steady_clock::now();
  uint64_t pressed = 0;
  DeviceSnapshot s = pollUntil(*pad, start, 0.2, &pressed);
  ASSERT_TRUE(s.connected);
  const std::string first_name = s.device_name;

  // A second virtual pad, attached by the test itself, with its right shoulder held.
  SDL_VirtualJoystickDesc desc;
  SDL_zero(desc);
  desc.version = SDL_VIRTUAL_JOYSTICK_DESC_VERSION;
  desc.type = SDL_JOYSTICK_TYPE_GAMECONTROLLER;
  desc.naxes = SDL_CONTROLLER_AXIS_MAX;
  desc.nbuttons = SDL_CONTROLLER_BUTTON_MAX;
  desc.name = "vpsc test second pad";
  const int index = SDL_JoystickAttachVirtualEx(&desc);
  ASSERT_GE(index, 0) << SDL_GetError();
  SDL_Joystick* second = SDL_JoystickOpen(index);
  ASSERT_NE(second, nullptr) << SDL_GetError();
  const SDL_JoystickID second_id = SDL_JoystickInstanceID(second);
  for (int a = 4; a < 6; ++a) SDL_JoystickSetVirtualAxis(second, a, -32768);  // triggers released
  SDL_JoystickSetVirtualButton(second, SDL_CONTROLLER_BUTTON_RIGHTSHOULDER, SDL_PRESSED);

  s = pollUntil(*pad, start, 0.4, &pressed);
  EXPECT_TRUE(s.connected);
  EXPECT_EQ(s.device_name, first_name) << "the pad in use changed while it was still plugged in";
  EXPECT_FALSE(s.lost_since_last_poll);

  // The first pad unplugged at 0.5 s: the second is the pad from then on.
  bool lost_seen = false;
  pressed = 0;
  const auto until = start + std::chrono::milliseconds(900);
  do {
    s = pad->poll(5);
    lost_seen = lost_seen || s.lost_since_last_poll;
    pressed |= s.pressed_since_last_poll;
  } while (std::chrono::steady_clock::now() < until);
  EXPECT_TRUE(lost_seen) << "switching pads is a loss (the clutch needs a fresh press)";
  EXPECT_TRUE(s.connected) << "the second pad, still plugged in, did not take over";
  EXPECT_EQ(s.device_name, "vpsc test second pad");
  EXPECT_EQ(s.buttons, bit("rightshoulder")) << "the second pad's held shoulder";
  EXPECT_EQ(pressed, 0u) << "a button held when the pad takes over is not a press";

  // And it is read: its shoulder released.
  SDL_JoystickSetVirtualButton(second, SDL_CONTROLLER_BUTTON_RIGHTSHOULDER, SDL_RELEASED);
  s = pollUntil(*pad, start, 1.1, &pressed);
  EXPECT_EQ(s.buttons, 0u);

  SDL_JoystickClose(second);
  for (int i = 0; i < SDL_NumJoysticks(); ++i) {
    if (SDL_JoystickGetDeviceInstanceID(i) == second_id) SDL_JoystickDetachVirtual(i);
  }
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace vpsc::input
