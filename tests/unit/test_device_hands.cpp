// The virtual hands a velocity device drives (components/vpsc-input-device/device_hands.hpp) with the shipped
// params files (params/input-devices/*.yaml), and the params loader's checks. Every rule of the hands is pinned
// here: the direction of each axis in both files, dead zones, the speed and turn limits, the clutch after a
// loss and at start, exploration press edges, the nudge's routing and return.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "device_hands.hpp"
#include "input_device_params.hpp"
#include "params_variant.hpp"
#include "vpsc/yaml_util.hpp"

namespace vpsc::input {
namespace {

constexpr double kDt = 0.01;  // s, one tick at 100 Hz

InputDeviceParams shipped(const std::string& name) {
  return InputDeviceParams::load(YamlMap::loadFile(test::paramsPath("input-devices/" + name)));
}

int axisIndex(DeviceKind kind, const std::string& name) {
  const auto& names = deviceAxisNames(kind);
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return static_cast<int>(i);
  }
  ADD_FAILURE() << "no axis " << name;
  return 0;
}
int buttonIndex(DeviceKind kind, const std::string& name) {
  const auto names = deviceButtonNames(kind, 16);
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return static_cast<int>(i);
  }
  ADD_FAILURE() << "no button " << name;
  return 0;
}

/// A connected device at rest, then axes and buttons set by name.
struct Pad {
  DeviceKind kind;
  DeviceSnapshot s;
  explicit Pad(DeviceKind k) : kind(k) {
    s.connected = true;
    s.axes.assign(deviceAxisNames(k).size(), 0.0);
  }
  Pad& axis(const std::string& name, double v) {
    s.axes[static_cast<size_t>(axisIndex(kind, name))] = v;
    return *this;
  }
  Pad& hold(const std::string& name) {
    s.buttons |= uint64_t{1} << buttonIndex(kind, name);
    return *this;
  }
  Pad& release(const std::string& name) {
    s.buttons &= ~(uint64_t{1} << buttonIndex(kind, name));
    return *this;
  }
  /// This snapshot with a press edge of `name` counted in the poll (and the button held or not).
  DeviceSnapshot pressed(const std::string& name) const {
    DeviceSnapshot p = s;
    p.pressed_since_last_poll |= uint64_t{1} << buttonIndex(kind, name);
    return p;
  }
};

Eigen::Vector3d position(const ControllerSample& c) {
  return {c.position[0], c.position[1], c.position[2]};
}
Eigen::Quaterniond orientation(const ControllerSample& c) {
  return Eigen::Quaterniond(c.orientation[3], c.orientation[0], c.orientation[1], c.orientation[2]);
}
/// The rotation vector that turns `from` into `to`, tracking frame.
Eigen::Vector3d turn(const Eigen::Quaterniond& from, const Eigen::Quaterniond& to) {
  const Eigen::AngleAxisd aa(to * from.inverse());
  return aa.axis() * aa.angle();
}

/// The right hand's displacement after `ticks` ticks of `snap`, m.
Eigen::Vector3d rightMotion(const InputDeviceParams& p, const DeviceSnapshot& snap, int ticks) {
  DeviceHands hands(p.hands);
  const Eigen::Vector3d start = hands.rightPosition_m();
  for (int i = 0; i < ticks; ++i) hands.step(snap, kDt);
  return hands.rightPosition_m() - start;
}

// ---- direction of motion, both files ----

TEST(DeviceHands, GamepadAxesMoveTheRightHandAsTheConsoleDoes) {
  const InputDeviceParams p = shipped("gamepad.yaml");
  const auto K = DeviceKind::kGamepad;
  // 1 s at full deflection: 0.25 m in the documented direction, nothing else.
  const struct {
    const char* axis;
    double value;
    Eigen::Vector3d expected_m;
  } cases[] = {{"leftx", 1.0, {0.25, 0, 0}},  {"leftx", -1.0, {-0.25, 0, 0}},
               {"lefty", -1.0, {0, 0, -0.25}},  // stick up (SDL -1): away from the operator
               {"lefty", 1.0, {0, 0, 0.25}},    {"righttrigger", 1.0, {0, 0.25, 0}},
               {"lefttrigger", 1.0, {0, -0.25, 0}}};
  for (const auto& c : cases) {
    const Eigen::Vector3d d = rightMotion(p, Pad(K).axis(c.axis, c.value).s, 100);
    EXPECT_LT((d - c.expected_m).norm(), 1e-9) << c.axis << " = " << c.value << ": moved " << d.transpose();
  }
}

TEST(DeviceHands, GamepadRightStickTurnsTheRightHand) {
  const InputDeviceParams p = shipped("gamepad.yaml");
  const auto K = DeviceKind::kGamepad;
  const struct {
    const char* axis;
    double value;
    Eigen::Vector3d expected_rad;
  } cases[] = {{"rightx", 1.0, {0, -0.15, 0}},  // stick right: yaw right, about -y
               {"righty", -1.0, {0.15, 0, 0}}};  // stick up: pitch up, about +x
  for (const auto& c : cases) {
    DeviceHands hands(p.hands);
    const Eigen::Quaterniond q0 = hands.rightOrientation();
    for (int i = 0; i < 10; ++i) hands.step(Pad(K).axis(c.axis, c.value).s, kDt);  // 0.1 s at 1.5 rad/s
    EXPECT_LT((turn(q0, hands.rightOrientation()) - c.expected_rad).norm(), 1e-9) << c.axis;
    EXPECT_EQ(hands.rightPosition_m(), Eigen::Vector3d(0.2, 1.0, -0.3));  // turning only
  }
}

TEST(DeviceHands, SpaceMousePushedForwardMovesTheHandAway) {
  const InputDeviceParams p = shipped("spacemouse.yaml");
  const auto K = DeviceKind::kSpaceMouse;
  // spacenavd's +z points into the screen: the hand goes -z, away from the operator.
  EXPECT_LT((rightMotion(p, Pad(K).axis("z", 1.0).s, 100) - Eigen::Vector3d(0, 0, -0.25)).norm(), 1e-9);
  EXPECT_LT((rightMotion(p, Pad(K).axis("x", 1.0).s, 100) - Eigen::Vector3d(0.25, 0, 0)).norm(), 1e-9);
  EXPECT_LT((rightMotion(p, Pad(K).axis("y", 1.0).s, 100) - Eigen::Vector3d(0, 0.25, 0)).norm(), 1e-9);
  DeviceHands hands(p.hands);
  const Eigen::Quaterniond q0 = hands.rightOrientation();
  for (int i = 0; i < 10; ++i) hands.step(Pad(K).axis("rz", 1.0).s, kDt);
  EXPECT_LT((turn(q0, hands.rightOrientation()) - Eigen::Vector3d(0, 0, -0.15)).norm(), 1e-9);
}

// ---- dead zones ----

TEST(DeviceHands, InsideTheDeadZoneNothingMovesJustPastItALittle) {
  const InputDeviceParams p = shipped("gamepad.yaml");  // dead zone 0.15
  const auto K = DeviceKind::kGamepad;
  EXPECT_EQ(rightMotion(p, Pad(K).axis("leftx", 0.149).s, 100).norm(), 0.0);
  EXPECT_EQ(rightMotion(p, Pad(K).axis("lefttrigger", 0.149).s, 100).norm(), 0.0);
  // Rescaled from the zone's edge: 0.16 is (0.16 - 0.15) / 0.85 of full speed, not a step to 16 %.
  const Eigen::Vector3d d = rightMotion(p, Pad(K).axis("leftx", 0.16).s, 100);
  EXPECT_NEAR(d.x(), 0.25 * 0.01 / 0.85, 1e-9);
  // The sticks' zone is radial: 0.12 on both axes (0.17 long) moves, diagonally.
  const Eigen::Vector3d diag = rightMotion(p, Pad(K).axis("leftx", 0.12).axis("lefty", 0.12).s, 100);
  EXPECT_GT(diag.x(), 0.0);
  EXPECT_NEAR(diag.x(), diag.z(), 1e-12);
  const InputDeviceParams sm = shipped("spacemouse.yaml");  // 0.05, per axis
  EXPECT_EQ(rightMotion(sm, Pad(DeviceKind::kSpaceMouse).axis("x", 0.04).axis("z", 0.04).s, 100).norm(), 0.0);
  EXPECT_NEAR(rightMotion(sm, Pad(DeviceKind::kSpaceMouse).axis("x", 0.06).s, 100).x(), 0.25 * 0.01 / 0.95, 1e-9);
}

// ---- limits ----

TEST(DeviceHands, NoHandFasterThanTheSpeedLimitNorTurnsFasterThanTheTurnLimit) {
  InputDeviceParams p = shipped("gamepad.yaml");
  p.hands.translation_speed_m_s = Eigen::Vector3d(3.0, 3.0, 3.0);
  p.hands.max_hand_speed_m_s = 0.5;
  p.hands.rotation_rate_rad_s = Eigen::Vector3d(10.0, 10.0, 10.0);
  p.hands.max_turn_rate_rad_s = 2.0;
  const auto K = DeviceKind::kGamepad;
  DeviceHands hands(p.hands);
  const DeviceSnapshot full = Pad(K).axis("leftx", 1.0).axis("righttrigger", 1.0).axis("rightx", 1.0).axis("righty", 1.0).s;
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d x0 = hands.rightPosition_m();
    const Eigen::Quaterniond q0 = hands.rightOrientation();
    hands.step(full, kDt);
    EXPECT_NEAR((hands.rightPosition_m() - x0).norm(), 0.5 * kDt, 1e-12);  // cut to the limit, not past it
    EXPECT_NEAR(turn(q0, hands.rightOrientation()).norm(), 2.0 * kDt, 1e-9);
  }
}

TEST(DeviceHands, AStalledTickIsIntegratedAsTheLongestStep) {
  const InputDeviceParams p = shipped("gamepad.yaml");  // max_step_s 0.1
  DeviceHands hands(p.hands);
  const Eigen::Vector3d x0 = hands.rightPosition_m();
  hands.step(Pad(DeviceKind::kGamepad).axis("leftx", 1.0).s, 5.0);
  EXPECT_NEAR((hands.rightPosition_m() - x0).x(), 0.25 * 0.1, 1e-12);
  hands.step(Pad(DeviceKind::kGamepad).axis("leftx", 1.0).s, std::nan(""));
  EXPECT_NEAR((hands.rightPosition_m() - x0).x(), 0.25 * 0.1, 1e-12);
}

// ---- the clutch ----

TEST(DeviceHands, ClutchWhileHeldAfterAFreshPress) {
  const InputDeviceParams p = shipped("gamepad.yaml");
  DeviceHands hands(p.hands);
  Pad pad(DeviceKind::kGamepad);
  EXPECT_EQ(hands.step(pad.s, kDt)[0].buttons, 0u);
  pad.hold("rightshoulder");
  EXPECT_EQ(hands.step(pad.pressed("rightshoulder"), kDt)[0].buttons, kPacketButtonClutch);
  EXPECT_EQ(hands.step(pad.s, kDt)[0].buttons, kPacketButtonClutch);
  pad.release("rightshoulder");
  EXPECT_EQ(hands.step(pad.s, kDt)[0].buttons, 0u);
}

TEST(DeviceHands, AClutchHeldAtStartDoesNotEngageUntilPressedAgain) {
  const InputDeviceParams p = shipped("gamepad.yaml");
  DeviceHands hands(p.hands);
  Pad pad(DeviceKind::kGamepad);
  pad.hold("rightshoulder");  // held when the device is first seen: no press edge
  for (int i = 0; i < 5; ++i) EXPECT_EQ(hands.step(pad.s, kDt)[0].buttons, 0u) << i;
  pad.release("rightshoulder");
  EXPECT_EQ(hands.step(pad.s, kDt)[0].buttons, 0u);
  pad.hold("rightshoulder");
  EXPECT_EQ(hands.step(pad.s, kDt)[0].buttons, kPacketButtonClutch);
  // A release and press again inside one poll (the backend counted the press) also re-arms it.
  DeviceHands again(p.hands);
  EXPECT_EQ(again.step(pad.s, kDt)[0].buttons, 0u);
  EXPECT_EQ(again.step(pad.pressed("rightshoulder"), kDt)[0].buttons, kPacketButtonClutch);
}

TEST(DeviceHands, LosingTheDeviceReleasesEverythingAndTheClutchNeedsAFreshPress) {
  const InputDeviceParams p = shipped("gamepad.yaml");
  DeviceHands hands(p.hands);
  Pad pad(DeviceKind::kGamepad);
  hands.step(pad.s, kDt);
  pad.hold("rightshoulder").hold("leftshoulder").axis("leftx", 1.0);
  auto c = hands.step(pad.pressed("rightshoulder"), kDt);
  EXPECT_EQ(c[0].buttons, kPacketButtonClutch);
  EXPECT_EQ(c[1].buttons, kPacketButtonNudge);
  // Lost: this very tick has no button and no motion.
  DeviceSnapshot lost;
  const Eigen::Vector3d x = hands.rightPosition_m(), offset = hands.nudgeOffset_m();
  c = hands.step(lost, kDt);
  EXPECT_EQ(c[0].buttons, 0u);
  EXPECT_EQ(c[1].buttons, 0u);
  EXPECT_EQ(hands.rightPosition_m(), x);
  EXPECT_LE(hands.nudgeOffset_m().norm(), offset.norm());  // the nudge returns, never pushed on
  // Back with the clutch still held (no press edge): not engaged, however long; the arm must not move.
  pad.release("leftshoulder").axis("leftx", 0.0);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(hands.step(pad.s, kDt)[0].buttons, 0u) << i;
  EXPECT_FALSE(hands.clutchArmed());
  pad.release("rightshoulder");
  EXPECT_EQ(hands.step(pad.s, kDt)[0].buttons, 0u);
  pad.hold("rightshoulder");
  EXPECT_EQ(hands.step(pad.pressed("rightshoulder"), kDt)[0].buttons, kPacketButtonClutch);
}

TEST(DeviceHands, LostAndBackInsideOnePollIsALossEvenThoughConnected) {
  // The backend saw the pad unplugged and plugged back inside one poll: connected again, the clutch held
  // through the re-plug, lost_since_last_poll set. The clutch is released in that very packet and stays
  // released until a fresh press, as after any loss.
  const InputDeviceParams p = shipped("gamepad.yaml");
  DeviceHands hands(p.hands);
  Pad pad(DeviceKind::kGamepad);
  hands.step(pad.s, kDt);
  pad.hold("rightshoulder").axis("leftx", 1.0);
  ASSERT_EQ(hands.step(pad.pressed("rightshoulder"), kDt)[0].buttons, kPacketButtonClutch);
  DeviceSnapshot blip = pad.s;
  blip.lost_since_last_poll = true;
  const Eigen::Vector3d x = hands.rightPosition_m();
  auto c = hands.step(blip, kDt);
  EXPECT_EQ(c[0].buttons, 0u) << "the clutch stayed engaged through an unplug and re-plug inside one poll";
  EXPECT_EQ(hands.rightPosition_m(), x) << "the lost tick moved the hand";
  EXPECT_FALSE(hands.clutchArmed());
  for (int i = 0; i < 20; ++i) EXPECT_EQ(hands.step(pad.s, kDt)[0].buttons, 0u) << i;
  // Even a press counted in the lossy poll is not trusted: it may be the old pad's (the backend drops those).
  blip = pad.pressed("rightshoulder");
  blip.lost_since_last_poll = true;
  EXPECT_EQ(hands.step(blip, kDt)[0].buttons, 0u);
  pad.release("rightshoulder");
  hands.step(pad.s, kDt);
  pad.hold("rightshoulder");
  EXPECT_EQ(hands.step(pad.pressed("rightshoulder"), kDt)[0].buttons, kPacketButtonClutch);
}

// ---- exploration ----

TEST(DeviceHands, EveryExplorationPressIsOnePressEdgeNeverLost) {
  const InputDeviceParams p = shipped("gamepad.yaml");
  DeviceHands hands(p.hands);
  Pad pad(DeviceKind::kGamepad);
  hands.step(pad.s, kDt);
  // Five presses, each pressed and released inside one poll, on five ticks in a row: five edges, each in a
  // packet after one without the bit.
  int edges = 0;
  bool last = false;
  for (int i = 0; i < 5; ++i) {
    const bool bit = (hands.step(pad.pressed("y"), kDt)[1].buttons & kPacketButtonExploration) != 0;
    edges += bit && !last;
    last = bit;
  }
  for (int i = 0; i < 10; ++i) {
    const bool bit = (hands.step(pad.s, kDt)[1].buttons & kPacketButtonExploration) != 0;
    edges += bit && !last;
    last = bit;
  }
  EXPECT_EQ(edges, 5);
  EXPECT_EQ(hands.explorationPending(), 0);
  // A held button is one press, from the state alone too (a backend that saw the edge between polls).
  pad.hold("y");
  EXPECT_NE(hands.step(pad.s, kDt)[1].buttons & kPacketButtonExploration, 0u);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(hands.step(pad.s, kDt)[1].buttons & kPacketButtonExploration, 0u);
  // Held when the device is (re)found: not a press.
  DeviceHands fresh(p.hands);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(fresh.step(pad.s, kDt)[1].buttons & kPacketButtonExploration, 0u);
}

// ---- the nudge and the look-around ----

TEST(DeviceHands, NudgeRoutesTheAxesToTheLeftHandAndReturnsWhenReleased) {
  const InputDeviceParams p = shipped("gamepad.yaml");
  DeviceHands hands(p.hands);
  Pad pad(DeviceKind::kGamepad);
  hands.step(pad.s, kDt);
  const Eigen::Vector3d right0 = hands.rightPosition_m();
  const Eigen::Quaterniond q0 = hands.rightOrientation();
  pad.hold("leftshoulder").axis("leftx", 1.0).axis("rightx", 1.0);
  std::array<ControllerSample, 2> c;
  for (int i = 0; i < 100; ++i) c = hands.step(pad.s, kDt);  // 1 s: 0.25 m, cut to the 0.15 m limit
  EXPECT_EQ(hands.rightPosition_m(), right0);
  EXPECT_EQ(hands.rightOrientation().coeffs(), q0.coeffs());
  EXPECT_NEAR(position(c[1]).x() - kLeftHandStart_m[0], 0.15, 1e-12);
  EXPECT_EQ(c[1].buttons, kPacketButtonNudge);
  // The right stick turned the left hand (look-around), within its limit.
  EXPECT_NEAR(hands.look_rad().y(), -0.6, 1e-12);
  EXPECT_NEAR(turn(Eigen::Quaterniond::Identity(), orientation(c[1])).y(), -0.6, 1e-9);
  // Released: the offset returns at 0.5 m/s (0.15 m: 0.3 s), the look-around stays.
  pad.release("leftshoulder").axis("leftx", 0.0).axis("rightx", 0.0);
  c = hands.step(pad.s, kDt);
  EXPECT_NEAR(hands.nudgeOffset_m().x(), 0.15 - 0.5 * kDt, 1e-12);
  for (int i = 0; i < 30; ++i) c = hands.step(pad.s, kDt);
  EXPECT_EQ(hands.nudgeOffset_m().norm(), 0.0);
  EXPECT_NEAR(position(c[1]).x(), kLeftHandStart_m[0], 1e-12);
  EXPECT_EQ(c[1].buttons, 0u);
}

TEST(DeviceHands, DpadTurnsTheLookAroundWhichRestartsAtAnExplorationPress) {
  const InputDeviceParams p = shipped("gamepad.yaml");
  DeviceHands hands(p.hands);
  Pad pad(DeviceKind::kGamepad);
  hands.step(pad.s, kDt);
  pad.hold("dpright");
  for (int i = 0; i < 10; ++i) hands.step(pad.s, kDt);  // 0.1 s at 1 rad/s, yaw right
  EXPECT_NEAR(hands.look_rad().y(), -0.1, 1e-12);
  pad.release("dpright").hold("dpup");
  for (int i = 0; i < 10; ++i) hands.step(pad.s, kDt);
  EXPECT_NEAR(hands.look_rad().x(), 0.1, 1e-12);
  pad.release("dpup");
  hands.step(pad.pressed("y"), kDt);
  EXPECT_EQ(hands.look_rad().norm(), 0.0);
}

// ---- the params loader ----

InputDeviceParams loadPath(const std::string& path) {
  return InputDeviceParams::load(YamlMap::loadFile(path));
}

TEST(InputDeviceParams, ShippedFilesLoad) {
  const InputDeviceParams g = shipped("gamepad.yaml");
  EXPECT_EQ(g.device, DeviceKind::kGamepad);
  EXPECT_EQ(g.rate_hz, 90.0);
  EXPECT_EQ(g.hands.clutch_button, buttonIndex(DeviceKind::kGamepad, "rightshoulder"));
  EXPECT_EQ(g.hands.radial_pairs.size(), 2u);
  const InputDeviceParams s = shipped("spacemouse.yaml");
  EXPECT_EQ(s.device, DeviceKind::kSpaceMouse);
  EXPECT_EQ(s.hands.exploration_button, -1);
  EXPECT_EQ(s.spacemouse.full_scale, 350.0);
  // Within the mapper's 5 m/s (above it the mapper disengages, taking the motion for a tracking glitch).
  EXPECT_LE(g.hands.max_hand_speed_m_s, 5.0);
  EXPECT_LE(s.hands.max_hand_speed_m_s, 5.0);
}

TEST(InputDeviceParams, GamepadDefaultsAreTheConsolesGamepad) {
  // components/vpsc-console/web/hand.js: GAMEPAD_SPEED_M_S 0.25, GAMEPAD_RATE_RAD_S 1.5, GAMEPAD_DEADZONE
  // 0.15, NUDGE_LIMIT_M 0.15, NUDGE_RETURN_SPEED_M_S 0.5, LOOK_LIMIT_RAD 0.6, LOOK_RATE_RAD_S 1.0,
  // MAX_HAND_SPEED_M_S 1.0, MAX_STEP_S 0.1; RB clutch, LB nudge, Y exploration.
  const std::string js = test::readFile(std::string(VPSC_PARAMS_DIR) + "/../components/vpsc-console/web/hand.js");
  const auto constant = [&](const std::string& name) {
    const size_t at = js.find("export const " + name + " = ");
    EXPECT_NE(at, std::string::npos) << name;
    return std::stod(js.substr(at + name.size() + 16));
  };
  const HandsParams h = shipped("gamepad.yaml").hands;
  EXPECT_EQ(h.translation_speed_m_s, Eigen::Vector3d::Constant(constant("GAMEPAD_SPEED_M_S")));
  EXPECT_EQ(h.rotation_rate_rad_s, Eigen::Vector3d::Constant(constant("GAMEPAD_RATE_RAD_S")));
  EXPECT_EQ(h.dead_zone, constant("GAMEPAD_DEADZONE"));
  EXPECT_EQ(h.nudge_limit_m, constant("NUDGE_LIMIT_M"));
  EXPECT_EQ(h.nudge_return_speed_m_s, constant("NUDGE_RETURN_SPEED_M_S"));
  EXPECT_EQ(h.look_limit_rad, constant("LOOK_LIMIT_RAD"));
  EXPECT_EQ(h.look_rate_rad_s, constant("LOOK_RATE_RAD_S"));
  EXPECT_EQ(h.max_hand_speed_m_s, constant("MAX_HAND_SPEED_M_S"));
  EXPECT_EQ(h.max_step_s, constant("MAX_STEP_S"));
  EXPECT_EQ(h.nudge_button, buttonIndex(DeviceKind::kGamepad, "leftshoulder"));
  EXPECT_EQ(h.exploration_button, buttonIndex(DeviceKind::kGamepad, "y"));
}

TEST(InputDeviceParams, BadValuesNameTheKeyAndWhatIsValid) {
  const struct {
    const char *file, *from, *to;
    std::vector<std::string> fragments;
  } cases[] = {
      {"gamepad.yaml", "device: gamepad", "device: joystick", {"device", "'joystick'", "valid: spacemouse, gamepad"}},
      {"gamepad.yaml", "rate_hz: 90", "rate_hz: 5", {"rate_hz", "valid: [10, 1000]"}},
      {"gamepad.yaml", "x: \"+leftx\"", "x: \"+leftz\"", {"translation.x", "unknown axis 'leftz'", "leftx, lefty"}},
      {"gamepad.yaml", "x: \"+leftx\"", "x: \"leftx\"", {"translation.x", "'leftx'", "has no sign"}},
      {"gamepad.yaml", "z: none", "z: \"\"", {"rotation.z", "empty"}},
      {"gamepad.yaml", "clutch: rightshoulder", "clutch: none", {"buttons.clutch", "unknown button 'none'"}},
      {"gamepad.yaml", "clutch: rightshoulder", "clutch: rb", {"buttons.clutch", "'rb'", "rightshoulder"}},
      {"gamepad.yaml", "exploration: y", "exploration: leftshoulder", {"buttons.exploration", "already nudge"}},
      // Capped well below the mapper's jump limit (5 m/s between receive times), saying why: before the fix
      // 5 m/s was accepted and disengaged the mapper constantly.
      {"gamepad.yaml", "max_hand_speed_m_s: 1.0", "max_hand_speed_m_s: 5",
       {"max_hand_speed_m_s", "valid: [0.01, 2]", "capped at 2 m/s", "tracking glitch", "jitter"}},
      {"gamepad.yaml", "max_hand_speed_m_s: 1.0", "max_hand_speed_m_s: 2.5",
       {"max_hand_speed_m_s", "valid: [0.01, 2]"}},
      {"spacemouse.yaml", "max_hand_speed_m_s: 1.0", "max_hand_speed_m_s: 5", {"max_hand_speed_m_s", "capped at 2"}},
      {"gamepad.yaml", "translation_speed_m_s: [0.25, 0.25, 0.25]", "translation_speed_m_s: [0.25, 5, 0.25]",
       {"translation_speed_m_s", "element 1 (tracking y)", "valid: [0, 2]", "capped at 2 m/s"}},
      {"gamepad.yaml", "\"rightx righty\"", "\"rightx leftx\"", {"radial_pairs", "one pair only"}},
      {"gamepad.yaml", "\"rightx righty\"", "\"rightx\"", {"radial_pairs", "'rightx'", "two different axis names"}},
      {"gamepad.yaml", "look_rate_rad_s: 1.0", "look_rate_rad_s: 1.0\nfull_scale: 3", {"full_scale", "unknown key"}},
      {"spacemouse.yaml", "clutch: \"0\"", "clutch: \"16\"", {"buttons.clutch", "'16'", "valid: 0, 1"}},
      {"spacemouse.yaml", "full_scale: 350", "full_scale: 0", {"spacemouse.full_scale", "valid: [1, 100000]"}},
      {"spacemouse.yaml", "z: \"-z\"", "z: \"-z -z\"", {"translation.z", "given twice"}},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(std::string(c.file) + ": " + c.to);
    test::expectError("input-devices/" + std::string(c.file), c.from, c.to, loadPath, c.fragments);
  }
}

}  // namespace
}  // namespace vpsc::input
