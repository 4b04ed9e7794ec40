#include "camera_sim_params.hpp"

#include <cmath>
#include <sstream>

#include "vpsc/errors.hpp"

namespace vpsc {

CameraSimNodeParams CameraSimNodeParams::load(const YamlMap& m) {
  m.allowOnly({"pair", "scene", "image_size", "samples", "rate_hz", "joint_state_timeout_s",
               "snapshot_every_s", "nice"});
  CameraSimNodeParams p;
  if (m.has("pair")) p.pair_file = resolveRelativeTo(m.file(), m.string("pair"));
  if (m.has("scene")) p.scene_file = resolveRelativeTo(m.file(), m.string("scene"));
  const Eigen::VectorXd size = m.vector("image_size", 2);
  for (int i = 0; i < 2; ++i) {
    if (!(size[i] >= 16 && size[i] <= 8192 && size[i] == std::floor(size[i]))) {
      std::ostringstream got;
      got << "[" << size[0] << ", " << size[1] << "]";
      throw ConfigError(m.where("image_size") + ": whole numbers of pixels in [16, 8192] expected, got " +
                        got.str());
    }
  }
  p.width_px = static_cast<int>(size[0]);
  p.height_px = static_cast<int>(size[1]);
  p.samples = m.integer("samples", 1, 8);
  p.rate_hz = m.number("rate_hz", 1.0, 120.0, "Hz");
  p.joint_state_timeout_s = m.number("joint_state_timeout_s", 0.001, 10.0, "s");
  p.snapshot_every_s = m.number("snapshot_every_s", 0.0, 3600.0, "s");
  p.nice = m.integer("nice", 0, 19);
  return p;
}

}  // namespace vpsc
