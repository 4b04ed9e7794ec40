#include "vpsc/robot_model.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <sstream>

#include "vpsc/errors.hpp"
#include "vpsc/urdf_pose.hpp"

namespace vpsc {
namespace {

/// Collects urdfdom's error messages so they can go into our exception instead of only to stderr.
class CapturingOutputHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) messages_ += (messages_.empty() ? "" : "; ") + text;
  }
  const std::string& messages() const { return messages_; }

 private:
  std::string messages_;
};

urdf::ModelInterfaceSharedPtr parseUrdf(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw ConfigError(path + ": cannot open URDF file (does it exist and is it readable?)");
  std::stringstream buffer;
  buffer << file.rdbuf();
  // urdfdom (Debian 12's liburdfdom-model) passes some attribute text to printf as the format string: a '%'
  // in a value is read as a conversion ("%1.941303951e-11" asked for 941303951 digits, 3.7 GB; found by
  // tests/fuzz). No URDF value needs one, so it is refused outside comments before urdfdom sees the text.
  {
    const std::string& text = buffer.str();
    size_t line = 1;
    for (size_t i = 0; i < text.size(); ++i) {
      if (text.compare(i, 4, "<!--") == 0) {
        const size_t end = text.find("-->", i + 4);
        if (end == std::string::npos) break;  // urdfdom reports the unclosed comment
        line += static_cast<size_t>(std::count(text.begin() + long(i), text.begin() + long(end), '\n'));
        i = end + 2;
        continue;
      }
      if (text[i] == '\n') ++line;
      if (text[i] == '%') {
        throw ConfigError(path + ":" + std::to_string(line) +
                          ": malformed URDF: '%' outside a comment (no URDF value contains one; urdfdom would "
                          "read it as a printf conversion)");
      }
    }
  }
  // console_bridge's handler is process-global; serialise parses so concurrent loads don't mix messages.
  static std::mutex parse_mutex;
  std::lock_guard<std::mutex> lock(parse_mutex);
  CapturingOutputHandler handler;
  console_bridge::useOutputHandler(&handler);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(buffer.str());
  } catch (const std::exception& e) {
    console_bridge::restorePreviousOutputHandler();
    throw ConfigError(path + ": malformed URDF: " + e.what());
  }
  console_bridge::restorePreviousOutputHandler();
  if (!model) {
    throw ConfigError(path + ": malformed URDF" +
                      (handler.messages().empty() ? std::string(" (urdfdom could not parse it)")
                                                  : ": " + handler.messages()));
  }
  // urdfdom accepts joints that form a loop (a link that is its own ancestor, cut off from the root); every
  // walk up the tree would then run forever. (Found by tests/fuzz: fuzz_urdf.)
  const size_t max_depth = model->links_.size();
  for (const auto& kv : model->links_) {
    size_t depth = 0;
    for (urdf::LinkConstSharedPtr l = kv.second; l; l = l->getParent()) {
      if (++depth > max_depth) {
        throw ConfigError(path + ": malformed URDF: the joints form a loop through link '" + kv.first +
                          "' (a URDF must be a tree)");
      }
    }
  }
  return model;
}

std::string knownLinks(const urdf::ModelInterface& model) {
  std::vector<std::string> names;
  for (const auto& kv : model.links_) names.push_back(kv.first);
  std::sort(names.begin(), names.end());
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

}  // namespace

const char* jointTypeName(JointType type) {
  switch (type) {
    case JointType::kRevolute:
      return "revolute";
    case JointType::kContinuous:
      return "continuous";
    case JointType::kPrismatic:
      return "prismatic";
  }
  return "unknown";
}

const char* jointUnit(JointType type) {
  return type == JointType::kPrismatic ? "m" : "rad";
}

std::string formatJointPosition(double q) {
  if (!std::isfinite(q)) return std::isnan(q) ? "nan" : q > 0 ? "inf" : "-inf";
  char text[64];
  // No joint goes near 1e6 rad or m: beyond that a value is a corrupt command, shown in exponent notation
  // ("%.6f" of up to 309 integer digits would not fit the buffer and print a wrong, cut-off number).
  if (std::fabs(q) >= kLargestFixedPointJointPosition) {
    std::snprintf(text, sizeof text, "%.6g", q);
    return text;
  }
  std::snprintf(text, sizeof text, "%.6f", q);
  std::string s = text;
  s.erase(s.find_last_not_of('0') + 1);  // "%.6f" always prints the point: only decimals are dropped
  if (s.back() == '.') s.pop_back();
  if (s == "-0") s = "0";
  return s;
}

std::string limitsAndExcess(const JointInfo& joint, double q) {
  const double excess = q < joint.lower ? joint.lower - q : q - joint.upper;
  char by[32];
  std::snprintf(by, sizeof by, "%.2g", excess);
  return "[" + formatJointPosition(joint.lower) + ", " + formatJointPosition(joint.upper) + "] by " + by +
         " " + jointUnit(joint.type);
}

RobotModel RobotModel::fromUrdfFile(const std::string& urdf_path, const std::string& base_link,
                                    const std::string& tip_link) {
  const urdf::ModelInterfaceSharedPtr urdf_model = parseUrdf(urdf_path);
  const auto where = [&](const std::string& what) { return urdf_path + ": " + what; };
  for (const auto& name : {base_link, tip_link}) {
    if (!urdf_model->getLink(name)) {
      throw ConfigError(where("unknown link '" + name + "'; the URDF has: " + knownLinks(*urdf_model)));
    }
  }

  // Walk up from the tip to the base.
  std::vector<urdf::LinkConstSharedPtr> chain;
  for (urdf::LinkConstSharedPtr l = urdf_model->getLink(tip_link); l; l = l->getParent()) {
    chain.push_back(l);
    if (l->name == base_link) break;
  }
  if (chain.back()->name != base_link) {
    throw ConfigError(where("tip link '" + tip_link + "' is not below base link '" + base_link +
                            "' in the kinematic tree"));
  }
  std::reverse(chain.begin(), chain.end());

  RobotModel model;
  model.name_ = urdf_model->getName();
  model.source_path_ = urdf_path;
  model.base_link_ = base_link;
  model.tip_link_ = tip_link;
  model.links_.push_back(LinkFrame{base_link, 0, Eigen::Isometry3d::Identity()});

  for (size_t i = 1; i < chain.size(); ++i) {
    const urdf::JointConstSharedPtr joint = chain[i]->parent_joint;
    const LinkFrame parent = model.links_.back();
    const Eigen::Isometry3d X_body_jointorigin =
        parent.X_body_link * toIsometry(joint->parent_to_joint_origin_transform);
    if (joint->type == urdf::Joint::FIXED) {
      model.links_.push_back(LinkFrame{chain[i]->name, parent.body, X_body_jointorigin});
      continue;
    }
    JointInfo info;
    info.name = joint->name;
    info.X_parentbody_joint = X_body_jointorigin;
    switch (joint->type) {
      case urdf::Joint::REVOLUTE:
        info.type = JointType::kRevolute;
        break;
      case urdf::Joint::CONTINUOUS:
        info.type = JointType::kContinuous;
        break;
      case urdf::Joint::PRISMATIC:
        info.type = JointType::kPrismatic;
        break;
      default:
        throw ConfigError(
            where("joint '" + joint->name +
                  "' on the chain is floating or planar; only revolute, continuous, prismatic and "
                  "fixed joints are supported"));
    }
    const Eigen::Vector3d axis(joint->axis.x, joint->axis.y, joint->axis.z);
    if (!(axis.norm() > 1e-9)) throw ConfigError(where("joint '" + joint->name + "' has a zero axis"));
    info.axis = axis.normalized();
    if (!joint->limits) {
      throw ConfigError(where("joint '" + joint->name +
                              "' has no <limit> element; a velocity limit (and, for " +
                              jointTypeName(info.type) + " joints, position limits) is required"));
    }
    if (info.type != JointType::kContinuous) {
      if (!(joint->limits->lower < joint->limits->upper)) {
        std::ostringstream msg;
        msg << "joint '" << joint->name << "' (" << jointTypeName(info.type)
            << ") needs position limits with lower < upper, got lower=" << joint->limits->lower
            << " upper=" << joint->limits->upper;
        throw ConfigError(where(msg.str()));
      }
      info.lower = joint->limits->lower;
      info.upper = joint->limits->upper;
    }
    if (!(joint->limits->velocity > 0.0) || !std::isfinite(joint->limits->velocity)) {
      std::ostringstream msg;
      msg << "joint '" << joint->name
          << "' needs a positive finite velocity limit, got velocity=" << joint->limits->velocity;
      throw ConfigError(where(msg.str()));
    }
    info.max_velocity = joint->limits->velocity;
    model.joints_.push_back(info);
    model.links_.push_back(LinkFrame{chain[i]->name, model.numJoints(), Eigen::Isometry3d::Identity()});
  }

  // Links rigidly attached to chain links but not on the chain (tool frames, sensor mounts, covers).
  std::vector<LinkFrame> pending = model.links_;
  while (!pending.empty()) {
    const LinkFrame parent = pending.back();
    pending.pop_back();
    for (const auto& child_joint : urdf_model->getLink(parent.name)->child_joints) {
      if (child_joint->type != urdf::Joint::FIXED || model.findLink(child_joint->child_link_name)) continue;
      LinkFrame child{child_joint->child_link_name, parent.body,
                      parent.X_body_link * toIsometry(child_joint->parent_to_joint_origin_transform)};
      model.links_.push_back(child);
      pending.push_back(child);
    }
  }

  // Collision geometry: cylinders become their enclosing capsules, spheres degenerate capsules.
  for (const LinkFrame& link : model.links_) {
    const urdf::LinkConstSharedPtr urdf_link = urdf_model->getLink(link.name);
    for (const auto& collision : urdf_link->collision_array) {
      if (!collision || !collision->geometry) continue;
      const Eigen::Isometry3d X_body_geom = link.X_body_link * toIsometry(collision->origin);
      Capsule c;
      if (collision->geometry->type == urdf::Geometry::CYLINDER) {
        const auto& cyl = static_cast<const urdf::Cylinder&>(*collision->geometry);
        if (!(cyl.radius > 0.0) || !(cyl.length >= 0.0)) {
          throw ConfigError(where("link '" + link.name + "': cylinder needs radius > 0 and length >= 0"));
        }
        c.a = X_body_geom * Eigen::Vector3d(0, 0, -0.5 * cyl.length);
        c.b = X_body_geom * Eigen::Vector3d(0, 0, 0.5 * cyl.length);
        c.radius = cyl.radius;
      } else if (collision->geometry->type == urdf::Geometry::SPHERE) {
        const auto& sph = static_cast<const urdf::Sphere&>(*collision->geometry);
        if (!(sph.radius > 0.0))
          throw ConfigError(where("link '" + link.name + "': sphere needs radius > 0"));
        c.a = c.b = X_body_geom.translation();
        c.radius = sph.radius;
      } else {
        throw ConfigError(where("link '" + link.name +
                                "': collision geometry must be a cylinder or a sphere (vpsc models links as "
                                "capsules); boxes and meshes are not supported"));
      }
      model.capsules_.push_back(BodyCapsule{link.name, link.body, c});
    }
  }
  return model;
}

RobotModel RobotModel::fromUrdfFileLongestChain(const std::string& urdf_path) {
  const urdf::ModelInterfaceSharedPtr urdf_model = parseUrdf(urdf_path);
  const urdf::LinkConstSharedPtr root = urdf_model->getRoot();
  if (!root) throw ConfigError(urdf_path + ": the URDF has no root link");
  std::string best_tip = root->name;
  int best_depth = -1;
  std::vector<std::string> names;
  for (const auto& kv : urdf_model->links_) names.push_back(kv.first);
  std::sort(names.begin(), names.end());
  for (const auto& name : names) {
    const urdf::LinkConstSharedPtr l = urdf_model->getLink(name);
    if (!l->child_links.empty()) continue;
    int depth = 0;
    for (urdf::LinkConstSharedPtr p = l; p && p->parent_joint; p = p->getParent()) {
      if (p->parent_joint->type != urdf::Joint::FIXED) ++depth;
    }
    if (depth > best_depth) {
      best_depth = depth;
      best_tip = name;
    }
  }
  return fromUrdfFile(urdf_path, root->name, best_tip);
}

const LinkFrame* RobotModel::findLink(const std::string& name) const {
  for (const auto& l : links_) {
    if (l.name == name) return &l;
  }
  return nullptr;
}

const LinkFrame& RobotModel::link(const std::string& name) const {
  if (const LinkFrame* l = findLink(name)) return *l;
  std::string known;
  for (const auto& l : links_) known += (known.empty() ? "" : ", ") + l.name;
  throw ConfigError(source_path_ + ": link '" + name + "' is not on the chain " + base_link_ + " -> " +
                    tip_link_ + " (nor fixed to it); links there: " + known);
}

void RobotModel::addCapsule(const std::string& link_name, const Capsule& capsule_in_link) {
  const LinkFrame& l = link(link_name);
  Capsule c;
  c.a = l.X_body_link * capsule_in_link.a;
  c.b = l.X_body_link * capsule_in_link.b;
  c.radius = capsule_in_link.radius;
  capsules_.push_back(BodyCapsule{link_name, l.body, c});
}

void RobotModel::checkConfiguration(const Eigen::VectorXd& q, const std::string& what,
                                    double tolerance) const {
  if (q.size() != numJoints()) {
    throw ConfigError(what + ": expected " + std::to_string(numJoints()) + " joint values for " + name_ +
                      " (" + base_link_ + " -> " + tip_link_ + "), got " + std::to_string(q.size()));
  }
  for (int i = 0; i < numJoints(); ++i) {
    const JointInfo& j = joints_[i];
    const std::string joint = what + ": joint " + std::to_string(i) + " '" + j.name + "' = ";
    if (!std::isfinite(q[i])) throw ConfigError(joint + formatJointPosition(q[i]) + " is not finite");
    if (q[i] < j.lower - tolerance || q[i] > j.upper + tolerance) {
      throw ConfigError(joint + formatJointPosition(q[i]) + " is outside its limits " +
                        limitsAndExcess(j, q[i]));
    }
  }
}

KinematicsData::KinematicsData(const RobotModel& model)
    : X_W_body(model.numBodies(), Eigen::Isometry3d::Identity()),
      joint_axis_W(3, model.numJoints()),
      joint_origin_W(3, model.numJoints()) {}

void forwardKinematics(const RobotModel& model, const Eigen::Isometry3d& X_W_base, const Eigen::VectorXd& q,
                       KinematicsData& data) {
  data.X_W_body[0] = X_W_base;
  const auto& joints = model.joints();
  for (int k = 0; k < model.numJoints(); ++k) {
    const JointInfo& j = joints[k];
    const Eigen::Isometry3d X_W_joint = data.X_W_body[k] * j.X_parentbody_joint;
    Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
    if (j.type == JointType::kPrismatic) {
      motion.translation() = q[k] * j.axis;
    } else {
      motion.linear() = Eigen::AngleAxisd(q[k], j.axis).toRotationMatrix();
    }
    data.X_W_body[k + 1] = X_W_joint * motion;
    data.joint_axis_W.col(k) = X_W_joint.linear() * j.axis;
    data.joint_origin_W.col(k) = X_W_joint.translation();
  }
}

Eigen::Isometry3d linkPose(const KinematicsData& data, const LinkFrame& link) {
  return data.X_W_body[link.body] * link.X_body_link;
}

void pointJacobian(const RobotModel& model, const KinematicsData& data, int body, const Eigen::Vector3d& p_W,
                   Eigen::Ref<Eigen::MatrixXd> J) {
  J.setZero();
  for (int k = 0; k < body; ++k) {
    const Eigen::Vector3d z = data.joint_axis_W.col(k);
    if (model.joints()[k].type == JointType::kPrismatic) {
      J.block<3, 1>(0, k) = z;
    } else {
      J.block<3, 1>(0, k) = z.cross(p_W - data.joint_origin_W.col(k));
      J.block<3, 1>(3, k) = z;
    }
  }
}

void BodyWrenches::backpropagate(const RobotModel& model, const KinematicsData& data,
                                 Eigen::Ref<Eigen::VectorXd> grad_q) const {
  // Joint k moves bodies k+1 .. n; sum their wrenches from the tip down.
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();
  for (int k = model.numJoints() - 1; k >= 0; --k) {
    force += force_.col(k + 1);
    torque += torque_.col(k + 1);
    const Eigen::Vector3d z = data.joint_axis_W.col(k);
    if (model.joints()[k].type == JointType::kPrismatic) {
      grad_q[k] += z.dot(force);
    } else {
      grad_q[k] += z.dot(torque - data.joint_origin_W.col(k).cross(force));
    }
  }
}

}  // namespace vpsc

namespace vpsc {

double manipulability(const RobotModel& model, const KinematicsData& data, int body,
                      const Eigen::Vector3d& p_W, ManipulabilityWorkspace& ws,
                      Eigen::Ref<Eigen::VectorXd> grad_q) {
  pointJacobian(model, data, body, p_W, ws.J);
  const Eigen::Matrix<double, 6, 6> A = ws.J * ws.J.transpose();
  const double det = A.determinant();
  const double m = std::sqrt(std::max(det, 0.0));
  if (grad_q.size() != model.numJoints()) return m;
  grad_q.setZero();
  if (!(m > 1e-12)) return m;  // at a singularity the gradient is undefined; report zero
  const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(A);
  ws.X = ldlt.solve(ws.J);
  const int n = model.numJoints();
  const auto& joints = model.joints();
  for (int k = 0; k < std::min(n, body); ++k) {
    const Eigen::Vector3d zk = data.joint_axis_W.col(k);
    const Eigen::Vector3d ok = data.joint_origin_W.col(k);
    const bool k_prismatic = joints[k].type == JointType::kPrismatic;
    ws.dJ.setZero();
    for (int i = 0; i < body; ++i) {
      const Eigen::Vector3d zi = data.joint_axis_W.col(i);
      const Eigen::Vector3d oi = data.joint_origin_W.col(i);
      // Derivatives of joint i's axis and of (p - o_i) with respect to q_k.
      Eigen::Vector3d dz = Eigen::Vector3d::Zero();
      Eigen::Vector3d dr;
      if (k_prismatic) {
        dr = i > k ? Eigen::Vector3d::Zero() : zk;
      } else {
        if (i > k) dz = zk.cross(zi);
        dr = i > k ? zk.cross(p_W - oi) : zk.cross(p_W - ok);
      }
      if (joints[i].type == JointType::kPrismatic) {
        ws.dJ.block<3, 1>(0, i) = dz;
      } else {
        ws.dJ.block<3, 1>(0, i) = dz.cross(p_W - oi) + zi.cross(dr);
        ws.dJ.block<3, 1>(3, i) = dz;
      }
    }
    grad_q[k] = m * (ws.X.array() * ws.dJ.array()).sum();
  }
  return m;
}

Eigen::VectorXd RobotModel::sampleConfiguration(std::mt19937_64& rng) const {
  Eigen::VectorXd q(numJoints());
  for (int j = 0; j < numJoints(); ++j) {
    const JointInfo& joint = joints_[size_t(j)];
    const double lo = std::isfinite(joint.lower) ? joint.lower : -M_PI;
    const double hi = std::isfinite(joint.upper) ? joint.upper : M_PI;
    q[j] = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  return q;
}

}  // namespace vpsc
