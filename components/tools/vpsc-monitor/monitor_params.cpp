#include "monitor_params.hpp"

namespace vpsc {

MonitorNodeParams MonitorNodeParams::load(const YamlMap& m) {
  m.allowOnly({"pair", "scene", "collision_check_rate_hz", "status_period_s"});
  MonitorNodeParams p;
  if (m.has("pair")) p.pair_file = resolveRelativeTo(m.file(), m.string("pair"));
  if (m.has("scene")) p.scene_file = resolveRelativeTo(m.file(), m.string("scene"));
  p.collision_check_rate_hz = m.number("collision_check_rate_hz", 1.0, 1000.0, "Hz");
  p.status_period_s = m.number("status_period_s", 0.05, 60.0, "s");
  return p;
}

}  // namespace vpsc
