#include "derived_frames.hpp"

#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <memory>
#include <set>

#include "vpsc/errors.hpp"

namespace vpsc::foxglove {
namespace {

Eigen::Isometry3d toIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  X.linear() = Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  return X;
}

urdf::Pose toUrdfPose(const Eigen::Isometry3d& X) {
  urdf::Pose pose;
  pose.position = urdf::Vector3(X.translation().x(), X.translation().y(), X.translation().z());
  const Eigen::Quaterniond q(X.linear());
  pose.rotation = urdf::Rotation(q.x(), q.y(), q.z(), q.w());
  return pose;
}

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
  if (joint.limits->lower < joint.limits->upper) return std::clamp(0.0, joint.limits->lower, joint.limits->upper);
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

std::string armPrefix(int arm) { return arm == 0 ? "manipulator/" : "camera_arm/"; }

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
      if (const urdf::LinkConstSharedPtr child = urdf_model->getLink(j->child_link_name)) pending.push_back(child);
    }
  }

  // The pair places base_link; the root sits above it through joints off the chain (held at their default).
  const urdf::LinkConstSharedPtr base = urdf_model->getLink(model.baseLink());
  if (!base) throw ConfigError(model.sourcePath() + ": no link '" + model.baseLink() + "' (the model's base)");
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
    const double position = j.chain_index >= 0 && j.chain_index < q.size() ? q[j.chain_index] : j.default_position;
    out->push_back(
        toFrameTransform(j.X_parent_origin * jointMotion(j.type, j.axis, position), j.parent, j.child, stamp));
  }
}

std::string combinedUrdf(const RobotPair& pair) {
  urdf::ModelInterface combined;
  combined.name_ = pair.name;
  auto world = std::make_shared<urdf::Link>();
  world->name = "world";
  combined.links_["world"] = world;
  const ArmSetup* arms[2] = {&pair.manipulator, &pair.camera_arm};
  for (int arm = 0; arm < 2; ++arm) {
    const std::string prefix = armPrefix(arm);
    const ArmFrameTree tree(*arms[arm], prefix.substr(0, prefix.size() - 1));
    const urdf::ModelInterfaceSharedPtr m = parseAgain(arms[arm]->model.sourcePath());
    std::set<const urdf::Material*> renamed;
    const auto renameMaterial = [&](urdf::Material* material) {
      if (material && renamed.insert(material).second) material->name = prefix + material->name;
    };
    for (auto& [name, material] : m->materials_) {
      renameMaterial(material.get());
      combined.materials_[material->name] = material;
    }
    for (auto& [name, link] : m->links_) {
      link->name = prefix + name;
      for (const urdf::VisualSharedPtr& visual : link->visual_array) {
        if (!visual) continue;
        if (!visual->material_name.empty()) visual->material_name = prefix + visual->material_name;
        renameMaterial(visual->material.get());
      }
      combined.links_[link->name] = link;
    }
    for (auto& [name, joint] : m->joints_) {
      joint->name = prefix + name;
      joint->parent_link_name = prefix + joint->parent_link_name;
      joint->child_link_name = prefix + joint->child_link_name;
      combined.joints_[joint->name] = joint;
    }
    auto mount = std::make_shared<urdf::Joint>();
    mount->name = "world_to_" + prefix.substr(0, prefix.size() - 1);
    mount->type = urdf::Joint::FIXED;
    mount->parent_link_name = "world";
    mount->child_link_name = prefix + tree.rootLink();
    mount->parent_to_joint_origin_transform = toUrdfPose(tree.X_W_root());
    combined.joints_[mount->name] = mount;
  }
  std::unique_ptr<TiXmlDocument> document(urdf::exportURDF(combined));
  if (!document) throw ConfigError(pair.file + ": urdfdom could not write the combined URDF");
  TiXmlPrinter printer;
  printer.SetIndent("  ");
  document->Accept(&printer);
  return std::string("<?xml version=\"1.0\"?>\n") + printer.CStr();
}

}  // namespace vpsc::foxglove
