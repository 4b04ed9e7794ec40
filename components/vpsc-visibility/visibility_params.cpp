#include "visibility_params.hpp"

#include "vpsc/errors.hpp"

namespace vpsc {

VisibilityNodeParams VisibilityNodeParams::load(const YamlMap& m) {
  m.allowOnly({"pair", "scene", "backend", "max_rate_hz", "joint_state_timeout_s", "marker"});
  VisibilityNodeParams p;
  if (m.has("pair")) p.pair_file = resolveRelativeTo(m.file(), m.string("pair"));
  if (m.has("scene")) p.scene_file = resolveRelativeTo(m.file(), m.string("scene"));
  const std::string backend = m.string("backend");
  if (backend == "marker") {
    p.backend = Backend::kMarker;
  } else if (backend != "ray_cast") {
    throw ConfigError(m.where("backend") +
                      ": expected 'ray_cast' (geometry, simulation) or 'marker' (ArUco on " +
                      "vpsc/camera/image), got '" + backend + "'");
  }
  p.max_rate_hz = m.number("max_rate_hz", 1.0, 1000.0, "Hz");
  p.joint_state_timeout_s = m.number("joint_state_timeout_s", 0.001, 10.0, "s");
  // The ray_cast backend does not use the marker block, but a wrong value in it is still an error: it would
  // surface only on the day someone switches the backend.
  if (p.backend == Backend::kMarker || m.has("marker")) {
    const YamlMap marker = m.map("marker");
    marker.allowOnly({"min_side_px", "arm_occlusion"});
    p.marker_min_side_px = marker.number("min_side_px", 1.0, 1000.0, "px");
    p.marker_arm_occlusion = marker.boolean("arm_occlusion");
  }
  return p;
}

}  // namespace vpsc
