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

}  // namespace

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
  pair.manipulator = loadArm(man, {"manipulation_axis", "visual_target_offset", "occlusion_links"});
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

  const YamlMap cam = root.map("camera_arm");
  pair.camera_arm = loadArm(cam, {"camera"});
  const YamlMap c = cam.map("camera");
  c.allowOnly({"link", "position", "optical_axis", "up_axis"});
  pair.camera_link = c.string("link");
  inContext(c.where("link"), [&] { pair.camera_arm.model.link(pair.camera_link); });
  pair.camera_position_link = c.vector3("position");
  pair.camera_optical_axis_link = unitVector(c, "optical_axis");
  pair.camera_up_axis_link = unitVector(c, "up_axis");
  if (std::abs(pair.camera_optical_axis_link.dot(pair.camera_up_axis_link)) > 1e-6) {
    throw ConfigError(c.where("up_axis") + ": must be orthogonal to optical_axis (|dot| <= 1e-6)");
  }
  return pair;
}

}  // namespace vpsc
