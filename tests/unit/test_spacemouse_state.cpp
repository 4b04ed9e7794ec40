// SpaceMouseState (components/vpsc-input-device/spacemouse_spnav.hpp): what spacenavd's events do to the
// SpaceMouse's snapshot -- normalisation and clamping, sparse motion holding, press edges counted per take,
// buttons past max_buttons refused, and a loss (device removed, daemon gone) releasing everything so that a
// button held across it is not held after the return. The socket side: tests/integration/spacemouse_device.py.
#include <gtest/gtest.h>

#include <cstdint>
#include <stdexcept>

#include "spacemouse_spnav.hpp"

namespace {

using vpsc::input::DeviceSnapshot;
using vpsc::input::SpaceMouseOptions;
using vpsc::input::SpaceMouseState;
using Clock = std::chrono::steady_clock;

SpaceMouseState connectedState(SpaceMouseOptions o = {}) {
  SpaceMouseState s(o);
  s.deviceAdded("test mouse", Clock::now());
  return s;
}

TEST(SpaceMouseState, AxesAreRawOverFullScaleClampedAndHoldBetweenEvents) {
  SpaceMouseState s = connectedState();  // full scale 350
  const auto t = Clock::now();
  s.motion({175, -350, 700, -1000, 35, 0}, t);
  DeviceSnapshot a = s.take();
  ASSERT_EQ(a.axes.size(), 6u);
  EXPECT_DOUBLE_EQ(a.axes[0], 0.5);
  EXPECT_DOUBLE_EQ(a.axes[1], -1.0);
  EXPECT_DOUBLE_EQ(a.axes[2], 1.0);   // clamped
  EXPECT_DOUBLE_EQ(a.axes[3], -1.0);  // clamped
  EXPECT_DOUBLE_EQ(a.axes[4], 0.1);
  EXPECT_EQ(a.last_event_read, t);
  EXPECT_EQ(a.device_name, "test mouse");
  // No event since: the same values (spacenavd sends only changes).
  EXPECT_EQ(s.take().axes, a.axes);
}

TEST(SpaceMouseState, PressEdgesAreCountedOncePerTakeAndReleasesKeepThem) {
  SpaceMouseState s = connectedState();
  const auto t = Clock::now();
  ASSERT_TRUE(s.button(1, true, t));
  ASSERT_TRUE(s.button(1, false, t));  // pressed and released inside one poll
  ASSERT_TRUE(s.button(3, true, t));
  ASSERT_TRUE(s.button(3, true, t));  // a repeated press is not a second edge
  DeviceSnapshot a = s.take();
  EXPECT_EQ(a.buttons, uint64_t{1} << 3);
  EXPECT_EQ(a.pressed_since_last_poll, (uint64_t{1} << 1) | (uint64_t{1} << 3));
  DeviceSnapshot b = s.take();
  EXPECT_EQ(b.buttons, uint64_t{1} << 3);
  EXPECT_EQ(b.pressed_since_last_poll, 0u);
}

TEST(SpaceMouseState, ButtonsPastMaxButtonsAreRefused) {
  SpaceMouseOptions o;
  o.max_buttons = 2;
  SpaceMouseState s = connectedState(o);
  EXPECT_FALSE(s.button(2, true, Clock::now()));
  EXPECT_FALSE(s.button(-1, true, Clock::now()));
  EXPECT_TRUE(s.button(1, true, Clock::now()));
  EXPECT_EQ(s.take().buttons, 2u);
}

TEST(SpaceMouseState, LossReleasesEverythingAndAHeldButtonIsNotHeldAfterTheReturn) {
  SpaceMouseState s = connectedState();
  const auto t = Clock::now();
  s.motion({350, 0, 0, 0, 0, 0}, t);
  s.button(0, true, t);
  s.deviceLost(t);
  DeviceSnapshot lost = s.take();
  EXPECT_FALSE(lost.connected);
  EXPECT_EQ(lost.buttons, 0u);
  EXPECT_EQ(lost.pressed_since_last_poll, 0u);  // the press not yet taken is dropped with the loss
  EXPECT_EQ(lost.axes, std::vector<double>(6, 0.0));
  // While lost, events change nothing (a loss is only undone by the device or the daemon coming back).
  s.motion({350, 0, 0, 0, 0, 0}, t);
  s.button(1, true, t);
  EXPECT_EQ(s.take().buttons, 0u);
  // Back: connected, nothing held (the user may still hold button 0: it needs a fresh press).
  s.deviceAdded("test mouse", t);
  DeviceSnapshot back = s.take();
  EXPECT_TRUE(back.connected);
  EXPECT_EQ(back.buttons, 0u);
  EXPECT_EQ(back.axes, std::vector<double>(6, 0.0));
  s.button(0, true, t);
  EXPECT_EQ(s.take().pressed_since_last_poll, 1u);
}

TEST(SpaceMouseState, NotConnectedUntilADeviceIsAdded) {
  SpaceMouseState s{SpaceMouseOptions{}};
  EXPECT_FALSE(s.take().connected);
  EXPECT_EQ(s.take().device_name, "");
}

TEST(SpaceMouseState, ALossAndReturnInsideOnePollIsStillReportedAsALoss) {
  SpaceMouseState s = connectedState();
  const auto t = Clock::now();
  EXPECT_FALSE(s.take().lost_since_last_poll);
  ASSERT_TRUE(s.button(0, true, t));
  s.deviceLost(t);                 // device removed (or the daemon gone) ...
  s.deviceAdded("test mouse", t);  // ... and back before the next poll
  DeviceSnapshot a = s.take();
  EXPECT_TRUE(a.connected);
  EXPECT_TRUE(a.lost_since_last_poll);
  EXPECT_EQ(a.buttons, 0u);
  // Reported once: the next poll without a loss is clean.
  EXPECT_FALSE(s.take().lost_since_last_poll);
}

TEST(SpaceMouseState, Int32ExtremesAreClampedToFullScale) {
  SpaceMouseState s = connectedState();
  s.motion({INT32_MAX, INT32_MIN, INT32_MAX, INT32_MIN, INT32_MAX, INT32_MIN}, Clock::now());
  EXPECT_EQ(s.take().axes, (std::vector<double>{1, -1, 1, -1, 1, -1}));
}

TEST(SpaceMouseState, OptionsOutsideTheirRangeAreRefusedNamingTheField) {
  SpaceMouseOptions o;
  o.full_scale = 0;
  EXPECT_THROW(
      {
        try {
          SpaceMouseState s(o);
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("full_scale"), std::string::npos) << e.what();
          throw;
        }
      },
      std::invalid_argument);
  o = {};
  o.max_buttons = 65;
  EXPECT_THROW(SpaceMouseState{o}, std::invalid_argument);
  o = {};
  o.reconnect_interval_s = -1;
  EXPECT_THROW(SpaceMouseState{o}, std::invalid_argument);
}

TEST(SpaceMouseState, AxisAndButtonNamesAreTheParamsFilesNames) {
  EXPECT_EQ(vpsc::input::spaceMouseAxisNames(), (std::vector<std::string>{"x", "y", "z", "rx", "ry", "rz"}));
  EXPECT_EQ(vpsc::input::spaceMouseButtonNames(3), (std::vector<std::string>{"0", "1", "2"}));
}

}  // namespace
