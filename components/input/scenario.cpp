#include "scenario.hpp"

#include "vpsc/errors.hpp"
#include "operator_packet.hpp"

namespace vpsc::input {

namespace {

Eigen::Quaterniond fromRpy(const Eigen::Vector3d& rpy) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()));
}

}  // namespace

Scenario loadScenario(const YamlMap& m) {
  m.allowOnly({"name", "description", "rate_hz", "keyframes"});
  Scenario s;
  s.name = m.string("name");
  s.rate_hz = m.number("rate_hz", 1.0, 2000.0, "Hz");
  KeyFrame current;
  for (const YamlMap& k : m.mapList("keyframes")) {
    k.allowOnly({"t", "right", "left", "clutch", "nudge", "exploration_button"});
    const double t = k.number("t", 0.0, 3600.0, "s");
    if (!s.frames.empty() && t <= s.frames.back().t_s) {
      throw ConfigError(k.where("t") + ": key frames must be in increasing time, got " + std::to_string(t) +
                        " after " + std::to_string(s.frames.back().t_s));
    }
    current.t_s = t;
    int hand = 0;
    for (const char* side : {"right", "left"}) {
      if (k.has(side)) {
        const YamlMap h = k.map(side);
        h.allowOnly({"position", "rpy", "tracked"});
        if (h.has("position")) current.hands[hand].position_T = h.vector3("position");
        if (h.has("rpy")) current.hands[hand].orientation_T = fromRpy(h.vector3("rpy"));
        if (h.has("tracked")) current.hands[hand].tracked = h.boolean("tracked");
      }
      ++hand;
    }
    auto button = [&](int hand_index, const char* key, unsigned bit) {
      if (!k.has(key)) return;
      current.buttons[hand_index] =
          k.boolean(key) ? current.buttons[hand_index] | bit : current.buttons[hand_index] & ~bit;
    };
    button(0, "clutch", kPacketButtonClutch);
    button(1, "nudge", kPacketButtonNudge);
    button(1, "exploration_button", kPacketButtonExploration);
    s.frames.push_back(current);
  }
  if (s.frames.empty()) throw ConfigError(m.where("keyframes") + ": needs at least one key frame");
  return s;
}

KeyFrame scenarioAt(const Scenario& s, double t) {
  size_t i = 0;
  while (i + 1 < s.frames.size() && s.frames[i + 1].t_s <= t) ++i;
  KeyFrame f = s.frames[i];
  if (i + 1 < s.frames.size() && t > s.frames[i].t_s) {
    const KeyFrame& b = s.frames[i + 1];
    const double u = (t - f.t_s) / (b.t_s - f.t_s);
    for (int h = 0; h < 2; ++h) {
      f.hands[h].position_T = (1 - u) * s.frames[i].hands[h].position_T + u * b.hands[h].position_T;
      f.hands[h].orientation_T = s.frames[i].hands[h].orientation_T.slerp(u, b.hands[h].orientation_T);
    }
  }
  f.t_s = t;
  return f;
}

}  // namespace vpsc::input
