#include "vpsc/scene.hpp"

#include <cmath>

#include "vpsc/errors.hpp"
#include "vpsc/robot_pair.hpp"
#include "vpsc/yaml_util.hpp"

namespace vpsc {

Scene Scene::loadFile(const std::string& path) {
  const YamlMap root = YamlMap::loadFile(path);
  root.allowOnly(
      {"name", "description", "notes", "manipulator_configurations", "camera_arm_configurations",
       "expected_view_direction", "objects"});
  Scene scene;
  scene.file = path;
  scene.name = root.string("name");
  if (root.has("description")) root.string("description");
  if (root.has("notes")) scene.notes = root.string("notes");
  if (root.has("expected_view_direction")) {
    const Eigen::Vector3d d = root.vector3("expected_view_direction");
    if (std::abs(d.norm() - 1.0) > 1e-6) {
      throw ConfigError(root.where("expected_view_direction") +
                        ": must be a unit vector (norm 1 within 1e-6)");
    }
    scene.expected_view_direction = d;
  }
  if (root.has("manipulator_configurations")) {
    const YamlMap configs = root.map("manipulator_configurations");
    for (const std::string& pair_name : configs.keys()) {
      scene.manipulator_configurations[pair_name] = configs.vector(pair_name);
    }
  }
  if (root.has("camera_arm_configurations")) {
    const YamlMap configs = root.map("camera_arm_configurations");
    for (const std::string& pair_name : configs.keys()) {
      scene.camera_arm_configurations[pair_name] = configs.vector(pair_name);
    }
  }
  constexpr double kMaxSize = 100.0;  // m: anything larger is a typo, not furniture
  for (const YamlMap& obj : root.mapList("objects")) {
    Shape shape;
    shape.name = obj.string("name");
    for (const Shape& other : scene.objects) {
      if (other.name == shape.name)
        throw ConfigError(obj.where("name") + ": duplicate object name '" + shape.name + "'");
    }
    const std::string type = obj.string("type");
    shape.X_W_shape = obj.pose("pose");
    if (type == "box") {
      obj.allowOnly({"name", "type", "pose", "size"});
      const Eigen::Vector3d size = obj.vector3("size");
      if ((size.array() <= 0.0).any() || (size.array() > kMaxSize).any()) {
        throw ConfigError(obj.where("size") + ": box extents must be in (0, 100] m");
      }
      shape.type = ShapeType::kBox;
      shape.half_extents = 0.5 * size;
    } else if (type == "sphere") {
      obj.allowOnly({"name", "type", "pose", "radius"});
      shape.type = ShapeType::kSphere;
      shape.radius = obj.number("radius", 1e-6, kMaxSize, " m");
    } else if (type == "cylinder") {
      obj.allowOnly({"name", "type", "pose", "radius", "length"});
      shape.type = ShapeType::kCylinder;
      shape.radius = obj.number("radius", 1e-6, kMaxSize, " m");
      shape.half_length = 0.5 * obj.number("length", 1e-6, kMaxSize, " m");
    } else {
      throw ConfigError(obj.where("type") + ": unknown object type '" + type +
                        "'; valid: box, cylinder, sphere");
    }
    scene.objects.push_back(shape);
  }
  return scene;
}

std::optional<Eigen::VectorXd> Scene::cameraArmConfiguration(const RobotPair& pair) const {
  const auto it = camera_arm_configurations.find(pair.name);
  if (it == camera_arm_configurations.end()) return std::nullopt;
  pair.camera_arm.model.checkConfiguration(it->second, file + ": camera_arm_configurations." + pair.name);
  return it->second;
}

Eigen::VectorXd Scene::taskStart(const RobotPair& pair) const {
  Eigen::VectorXd theta = pair.startConfiguration();
  theta.head(pair.manipulatorDof()) = manipulatorConfiguration(pair);
  if (const auto q = cameraArmConfiguration(pair)) theta.tail(pair.cameraDof()) = *q;
  return theta;
}

Eigen::VectorXd Scene::manipulatorConfiguration(const RobotPair& pair) const {
  const auto it = manipulator_configurations.find(pair.name);
  if (it == manipulator_configurations.end()) {
    std::string have;
    for (const auto& kv : manipulator_configurations) have += (have.empty() ? "" : ", ") + kv.first;
    throw ConfigError(file + ": manipulator_configurations has no entry for robot pair '" + pair.name +
                      "' (it has: " + (have.empty() ? "none" : have) + ")");
  }
  pair.manipulator.model.checkConfiguration(it->second, file + ": manipulator_configurations." + pair.name);
  return it->second;
}

}  // namespace vpsc
