#include "derived_frames.hpp"

#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <memory>

#include "vpsc/errors.hpp"
#include "vpsc/urdf_pose.hpp"

namespace vpsc::foxglove {
namespace {

/// The pair's files were parsed when it loaded (robot_model.cpp refuses what urdfdom mishandles), so a
/// failure here means the file changed on disk since.
urdf::ModelInterfaceSharedPtr parseAgain(const std::string& path) {
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(path);
  if (!model || !model->getRoot()) {
    throw ConfigError(path + ": the URDF no longer parses (it loaded with the pair; was it changed since?)");
  }
  return model;
}

/// A joint's position when no joint state gives it: 0, or the nearest limit if 0 is outside them.
double defaultPosition(const urdf::Joint& joint) {
  if (!joint.limits || joint.type == urdf::Joint::CONTINUOUS) return 0.0;
  if (joint.limits->lower < joint.limits->upper)
    return std::clamp(0.0, joint.limits->lower, joint.limits->upper);
  return 0.0;
}

Eigen::Isometry3d jointMotion(int type, const Eigen::Vector3d& axis, double q) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  if (type == 1) X.linear() = Eigen::AngleAxisd(q, axis).toRotationMatrix();
  if (type == 2) X.translation() = q * axis;
  return X;
}

int motionType(const urdf::Joint& joint) {
  switch (joint.type) {
    case urdf::Joint::REVOLUTE:
    case urdf::Joint::CONTINUOUS:
      return 1;
    case urdf::Joint::PRISMATIC:
      return 2;
    default:
      return 0;  // fixed; floating and planar joints (never on a chain) stay at their origin
  }
}

Eigen::Vector3d unitAxis(const urdf::Joint& joint) {
  const Eigen::Vector3d axis(joint.axis.x, joint.axis.y, joint.axis.z);
  return axis.norm() > 1e-9 ? Eigen::Vector3d(axis.normalized()) : Eigen::Vector3d::UnitZ();
}

}  // namespace

std::string armPrefix(int arm) {
  return arm == 0 ? "manipulator/" : "camera_arm/";
}

FrameTransform toFrameTransform(const Eigen::Isometry3d& X_parent_child, const std::string& parent,
                                const std::string& child, const Time& stamp) {
  FrameTransform t;
  t.timestamp = stamp;
  t.parent_frame_id = parent;
  t.child_frame_id = child;
  t.translation = Vector3{X_parent_child.translation().x(), X_parent_child.translation().y(),
                          X_parent_child.translation().z()};
  const Eigen::Quaterniond q = Eigen::Quaterniond(X_parent_child.linear()).normalized();
  t.rotation = Quaternion{q.x(), q.y(), q.z(), q.w()};
  return t;
}

ArmFrameTree::ArmFrameTree(const ArmSetup& arm, const std::string& arm_name) : prefix_(arm_name + "/") {
  const RobotModel& model = arm.model;
  const urdf::ModelInterfaceSharedPtr urdf_model = parseAgain(model.sourcePath());
  const urdf::LinkConstSharedPtr root = urdf_model->getRoot();
  root_link_ = root->name;

  // From the root down, so that a parent's transform comes before its children's.
  std::deque<urdf::LinkConstSharedPtr> pending{root};
  while (!pending.empty()) {
    const urdf::LinkConstSharedPtr link = pending.front();
    pending.pop_front();
    std::vector<urdf::JointSharedPtr> children = link->child_joints;
    std::sort(children.begin(), children.end(),
              [](const urdf::JointSharedPtr& a, const urdf::JointSharedPtr& b) { return a->name < b->name; });
    for (const urdf::JointSharedPtr& j : children) {
      Joint joint;
      joint.parent = prefix_ + j->parent_link_name;
      joint.child = prefix_ + j->child_link_name;
      joint.X_parent_origin = toIsometry(j->parent_to_joint_origin_transform);
      joint.type = motionType(*j);
      joint.axis = unitAxis(*j);
      joint.default_position = defaultPosition(*j);
      for (int k = 0; k < model.numJoints(); ++k) {
        if (model.joints()[k].name == j->name) joint.chain_index = k;
      }
      joints_.push_back(joint);
      if (const urdf::LinkConstSharedPtr child = urdf_model->getLink(j->child_link_name))
        pending.push_back(child);
    }
  }

  // The pair places base_link; the root sits above it through joints off the chain (held at their default).
  const urdf::LinkConstSharedPtr base = urdf_model->getLink(model.baseLink());
  if (!base)
    throw ConfigError(model.sourcePath() + ": no link '" + model.baseLink() + "' (the model's base)");
  Eigen::Isometry3d X_root_base = Eigen::Isometry3d::Identity();
  for (urdf::LinkConstSharedPtr l = base; l && l->parent_joint; l = l->getParent()) {
    const urdf::Joint& j = *l->parent_joint;
    X_root_base = toIsometry(j.parent_to_joint_origin_transform) *
                  jointMotion(motionType(j), unitAxis(j), defaultPosition(j)) * X_root_base;
  }
  X_W_root_ = arm.X_W_base * X_root_base.inverse();
}

void ArmFrameTree::appendTransforms(const Eigen::VectorXd& q, const Time& stamp,
                                    std::vector<FrameTransform>* out) const {
  out->push_back(toFrameTransform(X_W_root_, "world", prefix_ + root_link_, stamp));
  for (const Joint& j : joints_) {
    const double position =
        j.chain_index >= 0 && j.chain_index < q.size() ? q[j.chain_index] : j.default_position;
    out->push_back(toFrameTransform(j.X_parent_origin * jointMotion(j.type, j.axis, position), j.parent,
                                    j.child, stamp));
  }
}

namespace {

/// The shortest text that reads back as x; round-off below 1e-12 (m, rad) as 0.
std::string number(double x) {
  if (std::abs(x) < 1e-12) x = 0.0;  // also no "-0"
  char text[32];
  for (int digits = 15; digits <= 17; ++digits) {
    std::snprintf(text, sizeof text, "%.*g", digits, x);
    if (std::strtod(text, nullptr) == x) break;
  }
  return text;
}

TiXmlElement* originElement(const Eigen::Isometry3d& X) {
  // URDF's rpy: R = Rz(yaw) Ry(pitch) Rx(roll).
  const Eigen::Matrix3d& R = X.linear();
  const double roll = std::atan2(R(2, 1), R(2, 2)), pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  auto* origin = new TiXmlElement("origin");
  origin->SetAttribute("xyz", number(X.translation().x()) + " " + number(X.translation().y()) + " " +
                                  number(X.translation().z()));
  origin->SetAttribute("rpy", number(roll) + " " + number(pitch) + " " + number(yaw));
  return origin;
}

/// A visual of one primitive (cylinder along its z, or sphere) at X_link_shape.
TiXmlElement* visualElement(const Eigen::Isometry3d& X_link_shape, const char* shape, double radius,
                            double length, const std::string& material_name) {
  auto* visual = new TiXmlElement("visual");
  visual->LinkEndChild(originElement(X_link_shape));
  auto* geometry = new TiXmlElement("geometry");
  auto* primitive = new TiXmlElement(shape);
  primitive->SetAttribute("radius", number(radius));
  if (length > 0) primitive->SetAttribute("length", number(length));
  geometry->LinkEndChild(primitive);
  visual->LinkEndChild(geometry);
  auto* material = new TiXmlElement("material");
  material->SetAttribute("name", material_name);
  visual->LinkEndChild(material);
  return visual;
}

/// The pair's extra capsules of `link` (the gripper, the camera housing: not in the URDF) as visuals: a
/// cylinder and a sphere at each end. The model appends them after the URDF's own collision capsules.
void appendExtraCapsules(const RobotModel& model, size_t urdf_capsules, const std::string& link,
                         const std::string& material_name, TiXmlElement* link_element) {
  const LinkFrame* frame = model.findLink(link);
  if (!frame) return;
  const Eigen::Isometry3d X_link_body = frame->X_body_link.inverse();
  for (size_t i = urdf_capsules; i < model.capsules().size(); ++i) {
    const BodyCapsule& c = model.capsules()[i];
    if (c.link != link) continue;
    const Eigen::Vector3d a = X_link_body * c.capsule.a, b = X_link_body * c.capsule.b;
    const double length = (b - a).norm();
    for (const Eigen::Vector3d& end : {a, b}) {
      Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
      X.translation() = end;
      link_element->LinkEndChild(visualElement(X, "sphere", c.capsule.radius, 0, material_name));
    }
    if (length > 1e-9) {
      Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
      X.translation() = 0.5 * (a + b);
      X.linear() =
          Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), (b - a) / length).toRotationMatrix();
      link_element->LinkEndChild(visualElement(X, "cylinder", c.capsule.radius, length, material_name));
    }
  }
}

void prefixAttribute(TiXmlElement* element, const char* attribute, const std::string& prefix) {
  if (const char* value = element ? element->Attribute(attribute) : nullptr) {
    element->SetAttribute(attribute, prefix + value);
  }
}

/// The colour an arm's links are drawn in (the URDFs carry collision geometry only).
const char* armColour(int arm) {
  return arm == 0 ? "0.55 0.6 0.7 1" : "0.7 0.6 0.5 1";
}

/// Appends one arm's links, joints and materials, renamed "<arm>/<name>", to `robot` (see combinedUrdf()),
/// and returns the arm's frame tree (its root link, its root's world pose).
ArmFrameTree appendArm(const RobotPair& pair, int arm, TiXmlElement* robot) {
  // Written from the files' own XML, not through urdfdom's model, so every number stays as the file gives it
  // (urdfdom's exportURDF prints 6 significant digits).
  const ArmSetup& setup = arm == 0 ? pair.manipulator : pair.camera_arm;
  const std::string prefix = armPrefix(arm), arm_name = prefix.substr(0, prefix.size() - 1);
  const std::string& path = setup.model.sourcePath();
  ArmFrameTree tree(setup, arm_name);
  const RobotModel& model = setup.model;
  // How many of the model's capsules come from the URDF (its links' collision elements); the rest are the
  // pair's extra capsules.
  size_t urdf_capsules = 0;
  {
    const urdf::ModelInterfaceSharedPtr parsed = parseAgain(path);
    for (const LinkFrame& link : model.links()) {
      if (const urdf::LinkConstSharedPtr l = parsed->getLink(link.name)) {
        for (const auto& collision : l->collision_array)
          urdf_capsules += collision && collision->geometry ? 1 : 0;
      }
    }
  }
  TiXmlDocument source;
  if (!source.LoadFile(path.c_str()) || !source.RootElement()) {
    throw ConfigError(path +
                      ": the URDF no longer reads as XML (it loaded with the pair; was it changed since?)");
  }
  // The arm's colour, for the visuals made from its collision geometry.
  const std::string colour_name = prefix + "vpsc_colour";
  auto* colour = new TiXmlElement("material");
  colour->SetAttribute("name", colour_name);
  auto* rgba = new TiXmlElement("color");
  rgba->SetAttribute("rgba", armColour(arm));
  colour->LinkEndChild(rgba);
  robot->LinkEndChild(colour);
  for (TiXmlElement* e = source.RootElement()->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const std::string tag = e->ValueStr();
    // Transmissions, Gazebo and other extensions name joints and links in their own ways and draw nothing.
    if (tag != "link" && tag != "joint" && tag != "material") continue;
    auto* copy = static_cast<TiXmlElement*>(e->Clone());
    prefixAttribute(copy, "name", prefix);
    if (tag == "joint") {
      prefixAttribute(copy->FirstChildElement("parent"), "link", prefix);
      prefixAttribute(copy->FirstChildElement("child"), "link", prefix);
      prefixAttribute(copy->FirstChildElement("mimic"), "joint", prefix);
    }
    if (tag == "link") {
      bool has_visual = false;
      for (TiXmlElement* v = copy->FirstChildElement("visual"); v; v = v->NextSiblingElement("visual")) {
        has_visual = true;
        prefixAttribute(v->FirstChildElement("material"), "name", prefix);
      }
      // No visuals (vpsc's URDFs model links by their collision capsules): draw the collision geometry.
      for (TiXmlElement* c = copy->FirstChildElement("collision"); c && !has_visual;
           c = c->NextSiblingElement("collision")) {
        auto* visual = new TiXmlElement("visual");
        if (const TiXmlElement* origin = c->FirstChildElement("origin")) visual->InsertEndChild(*origin);
        if (const TiXmlElement* geometry = c->FirstChildElement("geometry"))
          visual->InsertEndChild(*geometry);
        auto* material = new TiXmlElement("material");
        material->SetAttribute("name", colour_name);
        visual->LinkEndChild(material);
        copy->InsertBeforeChild(c, *visual);
        delete visual;
      }
      appendExtraCapsules(model, urdf_capsules, e->Attribute("name") ? e->Attribute("name") : "", colour_name,
                          copy);
    }
    robot->LinkEndChild(copy);
  }
  return tree;
}

std::string printed(TiXmlDocument& doc) {
  TiXmlPrinter printer;
  printer.SetIndent("  ");
  doc.Accept(&printer);
  return printer.CStr();
}

}  // namespace

std::string combinedUrdf(const RobotPair& pair) {
  TiXmlDocument out;
  out.LinkEndChild(new TiXmlDeclaration("1.0", "", ""));
  auto* robot = new TiXmlElement("robot");
  robot->SetAttribute("name", pair.name);
  out.LinkEndChild(robot);
  auto* world = new TiXmlElement("link");
  world->SetAttribute("name", "world");
  robot->LinkEndChild(world);
  for (int arm = 0; arm < 2; ++arm) {
    const ArmFrameTree tree = appendArm(pair, arm, robot);
    const std::string prefix = armPrefix(arm), arm_name = prefix.substr(0, prefix.size() - 1);
    auto* mount = new TiXmlElement("joint");
    mount->SetAttribute("name", "world_to_" + arm_name);
    mount->SetAttribute("type", "fixed");
    mount->LinkEndChild(originElement(tree.X_W_root()));
    auto* parent = new TiXmlElement("parent");
    parent->SetAttribute("link", "world");
    mount->LinkEndChild(parent);
    auto* child = new TiXmlElement("child");
    child->SetAttribute("link", prefix + tree.rootLink());
    mount->LinkEndChild(child);
    robot->LinkEndChild(mount);
  }
  return printed(out);
}

std::string armUrdf(const RobotPair& pair, int arm) {
  TiXmlDocument out;
  out.LinkEndChild(new TiXmlDeclaration("1.0", "", ""));
  auto* robot = new TiXmlElement("robot");
  const std::string prefix = armPrefix(arm);
  robot->SetAttribute("name", pair.name + "/" + prefix.substr(0, prefix.size() - 1));
  out.LinkEndChild(robot);
  appendArm(pair, arm, robot);
  return printed(out);
}

}  // namespace vpsc::foxglove
