#include "camera_capture_params.hpp"

namespace vpsc {

CameraCaptureNodeParams CameraCaptureNodeParams::load(const YamlMap& m) {
  m.allowOnly({"device", "width", "height", "rate_hz"});
  CameraCaptureNodeParams p;
  p.device = m.string("device");
  p.width_px = m.integer("width", 16, 8192);
  p.height_px = m.integer("height", 16, 8192);
  p.rate_hz = m.number("rate_hz", 1.0, 240.0, "Hz");
  return p;
}

}  // namespace vpsc
