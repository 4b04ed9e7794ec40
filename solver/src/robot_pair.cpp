#include "vpsc/robot_pair.hpp"

#include <cmath>

#include "vpsc/errors.hpp"
#include "vpsc/yaml_util.hpp"

namespace vpsc {
namespace {

Eigen::Vector3d unitVector(const YamlMap& m, const std::string& key) {
  const Eigen::Vector3d v = m.vector3(key);
  if (std::abs(v.norm() - 1.0) > 1e-6) {
    throw ConfigError(m.where(key) + ": must be a unit vector (norm 1 within 1e-6), got norm " +
                      std::to_string(v.norm()));
  }
  return v.normalized();
}

/// Runs f; a ConfigError from it (a URDF problem, an unknown link) is re-thrown prefixed with where it was
/// referenced in the pair file.
template <class F>
auto inContext(const std::string& where, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const ConfigError& e) {
    throw ConfigError(where + ": " + e.what());
  }
}

ArmSetup loadArm(const YamlMap& m, const std::vector<const char*>& extra_keys) {
  std::vector<std::string> allowed = {
      "urdf", "base_link", "tip_link", "base_pose_world", "start_configuration", "extra_capsules"};
  allowed.insert(allowed.end(), extra_keys.begin(), extra_keys.end());
  m.allowOnly(allowed);
  const std::string urdf = resolveRelativeTo(m.file(), m.string("urdf"));
  const std::string base_link = m.string("base_link"), tip_link = m.string("tip_link");
  ArmSetup arm{
      inContext(m.where("urdf"), [&] { return RobotModel::fromUrdfFile(urdf, base_link, tip_link); }),
      m.pose("base_pose_world"), Eigen::VectorXd()};
  if (m.has("extra_capsules")) {
    for (const YamlMap& c : m.mapList("extra_capsules")) {
      c.allowOnly({"link", "a", "b", "radius"});
      const std::string link = c.string("link");
      const Capsule capsule{c.vector3("a"), c.vector3("b"), c.number("radius", 1e-4, 1.0, " m")};
      inContext(c.where("link"), [&] { arm.model.addCapsule(link, capsule); });
    }
  }
  arm.start_configuration = m.vector("start_configuration");
  arm.model.checkConfiguration(arm.start_configuration, m.where("start_configuration"));
  return arm;
}

EndEffectorMarkers loadMarkers(const YamlMap& m) {
  m.allowOnly({"dictionary", "side", "placements"});
  EndEffectorMarkers markers;
  markers.dictionary = m.string("dictionary");
  markers.side_m = m.number("side", 0.005, 0.5, " m");
  for (const YamlMap& p : m.mapList("placements")) {
    p.allowOnly({"id", "centre", "normal", "up"});
    MarkerPlacement placement;
    placement.id = p.integer("id", 0, 1023);
    for (const MarkerPlacement& other : markers.placements) {
      if (other.id == placement.id) {
        throw ConfigError(p.where("id") + ": marker id " + std::to_string(placement.id) + " is placed twice");
      }
    }
    const Eigen::Vector3d centre = p.vector3("centre");
    if (centre.norm() > 0.5) {
      throw ConfigError(p.where("centre") + ": more than 0.5 m from the tip link; is it in metres?");
    }
    const Eigen::Vector3d z = unitVector(p, "normal");
    const Eigen::Vector3d y = unitVector(p, "up");
    if (std::abs(z.dot(y)) > 1e-6) {
      throw ConfigError(p.where("up") + ": must be orthogonal to normal (|dot| <= 1e-6)");
    }
    placement.X_tip_marker.linear() << y.cross(z), y, z;
    placement.X_tip_marker.translation() = centre;
    markers.placements.push_back(placement);
  }
  if (markers.placements.empty()) throw ConfigError(m.where("placements") + ": needs at least one marker");
  return markers;
}

}  // namespace

double CameraIntrinsics::focalLengthPx() const {
  const double half_diagonal_px = 0.5 * std::hypot(double(width_px), double(height_px));
  return half_diagonal_px / std::tan(0.5 * diagonal_fov_rad);
}
double CameraIntrinsics::tanHalfFovX() const {
  return 0.5 * width_px / focalLengthPx();
}
double CameraIntrinsics::tanHalfFovY() const {
  return 0.5 * height_px / focalLengthPx();
}

Eigen::VectorXd RobotPair::startConfiguration() const {
  Eigen::VectorXd q(dof());
  q << manipulator.start_configuration, camera_arm.start_configuration;
  return q;
}

RobotPair RobotPair::loadFile(const std::string& path) {
  const YamlMap root = YamlMap::loadFile(path);
  root.allowOnly({"name", "description", "manipulator", "camera_arm"});
  RobotPair pair;
  pair.file = path;
  pair.name = root.string("name");
  if (root.has("description")) root.string("description");

  const YamlMap man = root.map("manipulator");
  pair.manipulator = loadArm(
      man, {"manipulation_axis", "visual_target_offset", "occlusion_links", "visibility_points", "markers"});
  pair.manipulation_axis_tip = unitVector(man, "manipulation_axis");
  pair.visual_target_tip = man.vector3("visual_target_offset");
  if (pair.visual_target_tip.norm() > 1.0) {
    throw ConfigError(man.where("visual_target_offset") +
                      ": more than 1 m from the tip link; is it in metres?");
  }
  pair.occlusion_links = man.stringList("occlusion_links");
  for (const auto& l : pair.occlusion_links) {
    inContext(man.where("occlusion_links"), [&] { pair.manipulator.model.link(l); });
  }

  pair.visibility_points_tip = {pair.visual_target_tip};
  if (man.has("visibility_points")) {
    pair.visibility_points_tip.clear();
    const Eigen::VectorXd flat = man.vector("visibility_points");
    if (flat.size() % 3 != 0 || flat.size() == 0 || flat.size() > 3 * 32) {
      throw ConfigError(
          man.where("visibility_points") +
          ": must be 1 to 32 points [x, y, z, x, y, z, ...] in metres (a multiple of 3 numbers), "
          "got " +
          std::to_string(flat.size()) + " numbers");
    }
    for (int i = 0; i < flat.size(); i += 3) {
      const Eigen::Vector3d p = flat.segment<3>(i);
      if (p.norm() > 0.5) {
        throw ConfigError(man.where("visibility_points") + ": point " + std::to_string(i / 3) +
                          " is more than 0.5 m from the tip link; is it in metres?");
      }
      pair.visibility_points_tip.push_back(p);
    }
  }

  if (man.has("markers")) pair.markers = loadMarkers(man.map("markers"));

  const YamlMap cam = root.map("camera_arm");
  pair.camera_arm = loadArm(cam, {"camera"});
  const YamlMap c = cam.map("camera");
  c.allowOnly({"link", "position", "optical_axis", "up_axis", "image_size", "diagonal_fov_deg"});
  pair.camera_link = c.string("link");
  inContext(c.where("link"), [&] { pair.camera_arm.model.link(pair.camera_link); });
  pair.camera_position_link = c.vector3("position");
  pair.camera_optical_axis_link = unitVector(c, "optical_axis");
  pair.camera_up_axis_link = unitVector(c, "up_axis");
  if (std::abs(pair.camera_optical_axis_link.dot(pair.camera_up_axis_link)) > 1e-6) {
    throw ConfigError(c.where("up_axis") + ": must be orthogonal to optical_axis (|dot| <= 1e-6)");
  }
  if (c.has("image_size")) {
    const Eigen::VectorXd size = c.vector("image_size", 2);
    for (int i = 0; i < 2; ++i) {
      if (!(size[i] >= 16 && size[i] <= 16384 && size[i] == std::floor(size[i]))) {
        throw ConfigError(c.where("image_size") + ": width and height must be whole numbers of pixels in " +
                          "[16, 16384], got " + std::to_string(size[i]));
      }
    }
    pair.camera_intrinsics.width_px = static_cast<int>(size[0]);
    pair.camera_intrinsics.height_px = static_cast<int>(size[1]);
  }
  if (c.has("diagonal_fov_deg")) {
    pair.camera_intrinsics.diagonal_fov_rad =
        c.number("diagonal_fov_deg", 10.0, 170.0, " deg") * M_PI / 180.0;
  }
  return pair;
}

}  // namespace vpsc
