#include "input_device_params.hpp"

#include <sstream>

#include "vpsc/errors.hpp"

namespace vpsc::input {

namespace {

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

int indexOf(const std::vector<std::string>& names, const std::string& name) {
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return static_cast<int>(i);
  }
  return -1;
}

/// "+righttrigger -lefttrigger" -> the terms; "none" -> no terms.
std::vector<AxisTerm> axisTerms(const YamlMap& m, const std::string& key, const std::vector<std::string>& axes) {
  const std::string text = m.string(key);
  const std::string valid = "valid: 'none' or signed axis names separated by spaces, e.g. '+" + axes.front() +
                            " -" + axes.back() + "'; axes: " + joined(axes);
  std::vector<AxisTerm> terms;
  if (text == "none") return terms;
  std::stringstream ss(text);
  std::string token;
  while (ss >> token) {
    if (token.size() < 2 || (token[0] != '+' && token[0] != '-')) {
      throw ConfigError(m.where(key) + ": '" + token + "' in '" + text + "' has no sign; " + valid);
    }
    const int axis = indexOf(axes, token.substr(1));
    if (axis < 0) throw ConfigError(m.where(key) + ": unknown axis '" + token.substr(1) + "'; " + valid);
    for (const AxisTerm& t : terms) {
      if (t.axis == axis) throw ConfigError(m.where(key) + ": axis '" + token.substr(1) + "' given twice in '" + text + "'");
    }
    terms.push_back({axis, token[0] == '+' ? 1.0 : -1.0});
  }
  if (terms.empty()) throw ConfigError(m.where(key) + ": empty; " + valid);
  return terms;
}

std::array<std::vector<AxisTerm>, 3> axisMap(const YamlMap& parent, const std::string& key,
                                             const std::vector<std::string>& axes) {
  const YamlMap m = parent.map(key);
  m.allowOnly({"x", "y", "z"});
  return {axisTerms(m, "x", axes), axisTerms(m, "y", axes), axisTerms(m, "z", axes)};
}

Eigen::Vector3d perAxis(const YamlMap& m, const std::string& key, double lo, double hi, const char* unit) {
  const Eigen::Vector3d v = m.vector3(key);
  for (int i = 0; i < 3; ++i) {
    if (!(v[i] >= lo && v[i] <= hi)) {
      std::ostringstream os;
      os << m.where(key) << ": element " << i << " (tracking " << "xyz"[i] << ") is " << v[i] << " " << unit
         << "; valid: [" << lo << ", " << hi << "]";
      throw ConfigError(os.str());
    }
  }
  return v;
}

int button(const YamlMap& m, const std::string& key, const std::vector<std::string>& names, bool none_allowed) {
  const std::string name = m.string(key);
  if (none_allowed && name == "none") return -1;
  const int i = indexOf(names, name);
  if (i < 0) {
    throw ConfigError(m.where(key) + ": unknown button '" + name + "'; valid: " +
                      (none_allowed ? "none, " : "") + joined(names));
  }
  return i;
}

}  // namespace

const char* deviceKindName(DeviceKind kind) {
  return kind == DeviceKind::kSpaceMouse ? "spacemouse" : "gamepad";
}

const std::vector<std::string>& deviceAxisNames(DeviceKind kind) {
  static const std::vector<std::string> spacemouse = {"x", "y", "z", "rx", "ry", "rz"};
  // SDL_GameControllerAxis in order (SDL_GameControllerGetStringForAxis; gamepad_sdl.cpp checks they agree).
  static const std::vector<std::string> gamepad = {"leftx", "lefty", "rightx", "righty", "lefttrigger", "righttrigger"};
  return kind == DeviceKind::kSpaceMouse ? spacemouse : gamepad;
}

std::vector<std::string> deviceButtonNames(DeviceKind kind, int spacemouse_max_buttons) {
  if (kind == DeviceKind::kGamepad) {
    // SDL_GameControllerButton in order (SDL 2.26's SDL_GameControllerGetStringForButton).
    return {"a",          "b",          "x",    "y",      "back",   "guide",   "start",
            "leftstick",  "rightstick", "leftshoulder", "rightshoulder", "dpup", "dpdown", "dpleft",
            "dpright",    "misc1",      "paddle1", "paddle2", "paddle3", "paddle4", "touchpad"};
  }
  std::vector<std::string> names;
  for (int i = 0; i < spacemouse_max_buttons; ++i) names.push_back(std::to_string(i));
  return names;
}

InputDeviceParams InputDeviceParams::load(const YamlMap& m) {
  InputDeviceParams p;
  const std::string device = m.string("device");
  if (device == "spacemouse") {
    p.device = DeviceKind::kSpaceMouse;
  } else if (device == "gamepad") {
    p.device = DeviceKind::kGamepad;
  } else {
    throw ConfigError(m.where("device") + ": unknown device '" + device + "'; valid: spacemouse, gamepad");
  }
  const bool spacemouse = p.device == DeviceKind::kSpaceMouse;
  std::vector<std::string> keys = {"device",          "rate_hz",        "max_step_s",
                                   "translation",     "rotation",       "dead_zone",
                                   "translation_speed_m_s", "rotation_rate_rad_s", "max_hand_speed_m_s",
                                   "max_turn_rate_rad_s",   "nudge_limit_m", "nudge_return_speed_m_s",
                                   "look_limit_rad",  "look_rate_rad_s", "buttons"};
  keys.push_back(spacemouse ? "spacemouse" : "radial_pairs");
  m.allowOnly(keys);

  p.rate_hz = m.number("rate_hz", 10.0, 1000.0, " Hz");
  if (spacemouse) {
    const YamlMap s = m.map("spacemouse");
    s.allowOnly({"full_scale", "max_buttons", "reconnect_interval_s"});
    p.spacemouse.full_scale = s.number("full_scale", 1.0, 100000.0);
    p.spacemouse.max_buttons = s.integer("max_buttons", 1, 64);
    p.spacemouse.reconnect_interval_s = s.number("reconnect_interval_s", 0.05, 60.0, " s");
  }
  const std::vector<std::string>& axes = deviceAxisNames(p.device);
  const std::vector<std::string> buttons = deviceButtonNames(p.device, p.spacemouse.max_buttons);

  HandsParams& h = p.hands;
  h.max_step_s = m.number("max_step_s", 0.001, 1.0, " s");
  h.translation = axisMap(m, "translation", axes);
  h.rotation = axisMap(m, "rotation", axes);
  h.dead_zone = m.number("dead_zone", 0.0, 0.9);
  if (!spacemouse) {
    const std::vector<std::string> pairs = m.stringList("radial_pairs");
    std::vector<bool> used(axes.size(), false);
    for (const std::string& text : pairs) {
      std::stringstream ss(text);
      std::string a, b, extra;
      ss >> a >> b >> extra;
      const int ia = indexOf(axes, a), ib = indexOf(axes, b);
      if (ia < 0 || ib < 0 || !extra.empty() || ia == ib) {
        throw ConfigError(m.where("radial_pairs") + ": '" + text +
                          "' is not two different axis names separated by a space (e.g. 'leftx lefty'); axes: " +
                          joined(axes));
      }
      if (used[static_cast<size_t>(ia)] || used[static_cast<size_t>(ib)]) {
        throw ConfigError(m.where("radial_pairs") + ": '" + text + "': an axis may be in one pair only");
      }
      used[static_cast<size_t>(ia)] = used[static_cast<size_t>(ib)] = true;
      h.radial_pairs.push_back({ia, ib});
    }
  }
  // Speeds at most kMaxHandSpeedCap_m_s: the mapper's jump rule measures between *receive* times, so the
  // speed it sees is the sent one times the jitter of the packet gaps (up to ~2x beside two busy processes).
  const auto capped = [](auto read) {
    try {
      return read();
    } catch (const ConfigError& e) {
      throw ConfigError(std::string(e.what()) + kHandSpeedCapWhy);
    }
  };
  // Per-axis gains: 0 switches an axis off.
  h.translation_speed_m_s =
      capped([&] { return perAxis(m, "translation_speed_m_s", 0.0, kMaxHandSpeedCap_m_s, "m/s"); });
  h.rotation_rate_rad_s = perAxis(m, "rotation_rate_rad_s", 0.0, 20.0, "rad/s");
  h.max_hand_speed_m_s = capped([&] { return m.number("max_hand_speed_m_s", 0.01, kMaxHandSpeedCap_m_s, " m/s"); });
  h.max_turn_rate_rad_s = m.number("max_turn_rate_rad_s", 0.01, 20.0, " rad/s");
  h.nudge_limit_m = m.number("nudge_limit_m", 0.0, 1.0, " m");
  h.nudge_return_speed_m_s = m.number("nudge_return_speed_m_s", 0.01, 5.0, " m/s");
  h.look_limit_rad = m.number("look_limit_rad", 0.0, 3.14159, " rad");
  h.look_rate_rad_s = m.number("look_rate_rad_s", 0.0, 20.0, " rad/s");

  const YamlMap b = m.map("buttons");
  b.allowOnly({"clutch", "nudge", "exploration", "look_left", "look_right", "look_up", "look_down"});
  // The clutch is the dead-man: a file without one could never drive the arm, so it cannot be "none".
  h.clutch_button = button(b, "clutch", buttons, false);
  h.nudge_button = button(b, "nudge", buttons, true);
  h.exploration_button = button(b, "exploration", buttons, true);
  h.look_left_button = button(b, "look_left", buttons, true);
  h.look_right_button = button(b, "look_right", buttons, true);
  h.look_up_button = button(b, "look_up", buttons, true);
  h.look_down_button = button(b, "look_down", buttons, true);
  const std::pair<const char*, int> used[] = {
      {"clutch", h.clutch_button},         {"nudge", h.nudge_button},         {"exploration", h.exploration_button},
      {"look_left", h.look_left_button},   {"look_right", h.look_right_button}, {"look_up", h.look_up_button},
      {"look_down", h.look_down_button}};
  for (size_t i = 0; i < std::size(used); ++i) {
    for (size_t j = 0; j < i; ++j) {
      if (used[i].second >= 0 && used[i].second == used[j].second) {
        throw ConfigError(b.where(used[i].first) + ": button '" + buttons[static_cast<size_t>(used[i].second)] +
                          "' is already " + used[j].first + "; each action needs its own button");
      }
    }
  }
  return p;
}

}  // namespace vpsc::input
