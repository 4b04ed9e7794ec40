#include "derived_channels.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include "derived_frames.hpp"
#include "derived_style.hpp"
#include "omgidl.hpp"
#include "vpsc/collision.hpp"
#include "vpsc/dual_arm.hpp"
#include "vpsc/robot_pair.hpp"
#include "vpsc/scene.hpp"
#include "vpsc/visibility.hpp"

namespace vpsc::foxglove {
namespace {

using bag::idl::DecodeError;
using bag::idl::Value;

enum ChannelIndex : size_t {
  kTransforms = 0,
  kScene,
  kArms,
  kCameraFrustum,
  kVisibility,
  kViewpoint,
  kImage,
  kCalibration,
  kLog,
  kRobotDescription,
};

const char* const kJointStates = "vpsc/joint_states";
const char* const kEeGoal = "vpsc/ee_goal";
const char* const kVisibilityTopic = "vpsc/visibility";
const char* const kViewpointGoal = "vpsc/viewpoint_goal";
const char* const kCameraImage = "vpsc/camera/image";
const char* const kComponentStatus = "vpsc/component_status";

/// The frustum is drawn this deep (m): long enough to see where it points, short enough not to fill the
/// scene.
constexpr double kFrustumDepthM = 0.3;
/// Largest image side accepted (px): beyond any camera the project runs, and it bounds the JPEG's cost.
constexpr uint64_t kMaxImageSidePx = 8192;
constexpr double kMaxRateHz = 1000.0;

/// A message that does not fit: skipped and counted by onGraphMessage.
struct Unfit : std::runtime_error {
  using std::runtime_error::runtime_error;
};

const Value* findMember(const Value& v, const std::string& name) {
  for (const auto& [member, value] : v.members) {
    if (member == name) return &value;
  }
  return nullptr;
}

double finite(const Value& v, const std::string& what) {
  const double x = v.number();
  if (!std::isfinite(x)) throw Unfit(what + " is not finite (" + std::to_string(x) + ")");
  return x;
}

Eigen::Vector3d vector3(const Value& v, const std::string& what) {
  return Eigen::Vector3d(finite(v["x"], what + ".x"), finite(v["y"], what + ".y"),
                         finite(v["z"], what + ".z"));
}

/// header.stamp in ns since the epoch; an unset (zero) stamp is the receive time.
uint64_t stampNs(const Value& message, uint64_t receive_time_ns) {
  const Value& stamp = message["header"]["stamp"];
  const double sec = stamp["sec"].number(), nsec = stamp["nanosec"].number();
  if (sec < 0 || nsec < 0 || nsec >= 1e9) {
    throw Unfit("header.stamp " + std::to_string(static_cast<long long>(sec)) + " s " +
                std::to_string(static_cast<long long>(nsec)) + " ns is not a time (sec >= 0, nanosec < 1e9)");
  }
  const uint64_t ns = static_cast<uint64_t>(sec) * 1000000000ull + static_cast<uint64_t>(nsec);
  return ns == 0 ? receive_time_ns : ns;
}

Pose poseOf(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  Pose pose;
  pose.position = Vector3{p.x(), p.y(), p.z()};
  const Eigen::Quaterniond u = q.normalized();
  pose.orientation = Quaternion{u.x(), u.y(), u.z(), u.w()};
  return pose;
}

Pose poseOf(const Eigen::Isometry3d& X) {
  return poseOf(X.translation(), Eigen::Quaterniond(X.linear()));
}

Pose at(const Eigen::Vector3d& p) {
  return poseOf(p, Eigen::Quaterniond::Identity());
}

/// A pose at p whose +z is `axis` (unit), for cylinders and cones.
Pose zAlong(const Eigen::Vector3d& p, const Eigen::Vector3d& axis) {
  return poseOf(p, Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis));
}

/// A pose at p whose +x is `axis` (unit), for arrows.
Pose xAlong(const Eigen::Vector3d& p, const Eigen::Vector3d& axis) {
  return poseOf(p, Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitX(), axis));
}

Point3 point(const Eigen::Vector3d& p) {
  return Point3{p.x(), p.y(), p.z()};
}

std::string fixed(double x, int decimals) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(decimals);
  s << x;
  return s.str();
}

TextPrimitive text(const Eigen::Vector3d& p, const std::string& content) {
  TextPrimitive t;
  t.pose = at(p);
  t.billboard = true;
  t.font_size = 14;
  t.scale_invariant = true;
  t.color = kTextColour;
  t.text = content;
  return t;
}

SceneEntity entity(const std::string& id, const std::string& frame, const Time& stamp) {
  SceneEntity e;
  e.timestamp = stamp;
  e.frame_id = frame;
  e.id = id;
  return e;
}

/// A cone from apex `apex` opening around `axis` (unit) with half-angle `angle` (rad, [0, pi]) and slant
/// length `slant`: the set of directions within `angle` of axis, cut at the sphere of radius slant.
CylinderPrimitive cone(const Eigen::Vector3d& apex, const Eigen::Vector3d& axis, double angle, double slant,
                       const Color& colour) {
  const double height = slant * std::cos(angle);  // negative beyond pi/2: the cone opens backwards
  const Eigen::Vector3d base_centre = apex + height * axis;
  const Eigen::Vector3d up = height >= 0 ? Eigen::Vector3d(-axis) : axis;  // from the base to the apex
  CylinderPrimitive c;
  c.pose = zAlong(0.5 * (apex + base_centre), up);
  const double diameter = 2.0 * slant * std::sin(angle);
  c.size = Vector3{diameter, diameter, std::max(std::abs(height), 1e-4)};
  c.bottom_scale = 1.0;
  c.top_scale = 0.0;
  c.color = colour;
  return c;
}

/// A cone's rim as a line loop on the sphere around the apex.
LinePrimitive rim(const Eigen::Vector3d& apex, const Eigen::Vector3d& axis, double angle, double slant,
                  const Color& colour) {
  const Eigen::Vector3d u = axis.unitOrthogonal(), v = axis.cross(u);
  LinePrimitive l;
  l.type = LineType::kLineLoop;
  l.thickness = 2;
  l.scale_invariant = true;
  l.color = colour;
  constexpr int kSegments = 48;
  for (int k = 0; k < kSegments; ++k) {
    const double phi = 2.0 * M_PI * k / kSegments;
    l.points.push_back(point(
        apex + slant * (std::cos(angle) * axis + std::sin(angle) * (std::cos(phi) * u + std::sin(phi) * v))));
  }
  return l;
}

/// Skips a message when it comes sooner than `period` after the last one let through (receive time; 0:
/// every one). A receive time before the last one (a recording played again, a restart) starts again.
struct Throttle {
  double period_ns = 0;
  bool any = false;
  uint64_t last_ns = 0;
  bool admit(uint64_t t_ns) {
    if (period_ns > 0 && any && t_ns >= last_ns && static_cast<double>(t_ns - last_ns) < period_ns)
      return false;
    any = true;
    last_ns = t_ns;
    return true;
  }
};

double periodNs(double rate_hz) {
  return rate_hz > 0 ? 1e9 / rate_hz : 0.0;
}

void checkRate(double value, const char* field) {
  if (!std::isfinite(value) || value < 0 || value > kMaxRateHz) {
    throw std::invalid_argument(std::string("DerivedChannelsOptions.") + field + ": " +
                                std::to_string(value) + " Hz is out of range; valid: 0 (every input) to " +
                                std::to_string(static_cast<int>(kMaxRateHz)) + " Hz");
  }
}

const DerivedChannelsOptions& checked(const DerivedChannelsOptions& options) {
  if (options.jpeg_quality < 1 || options.jpeg_quality > 100) {
    throw std::invalid_argument(
        "DerivedChannelsOptions.jpeg_quality: " + std::to_string(options.jpeg_quality) +
        " is out of range; valid: an integer in [1, 100]");
  }
  checkRate(options.max_image_rate_hz, "max_image_rate_hz");
  checkRate(options.max_scene_rate_hz, "max_scene_rate_hz");
  return options;
}

DerivedMessage message(size_t channel, uint64_t timestamp_ns, std::string cdr) {
  DerivedMessage m;
  m.channel = channel;
  m.timestamp_ns = timestamp_ns;
  m.cdr = std::move(cdr);
  return m;
}

LogLevel logLevel(const Value& level) {
  const std::string& name = level.kind == Value::Kind::kEnum ? level.text : std::string();
  const double value = level.number();
  if (name == "STATUS_OK" || (name.empty() && value == 0)) return LogLevel::kInfo;
  if (name == "STATUS_WARN" || (name.empty() && value == 1)) return LogLevel::kWarning;
  if (name == "STATUS_ERROR" || (name.empty() && value == 2)) return LogLevel::kError;
  throw Unfit("level " + (name.empty() ? std::to_string(value) : name) +
              " is not STATUS_OK, STATUS_WARN or STATUS_ERROR");
}

}  // namespace

struct DerivedChannels::Impl {
  Impl(const RobotPair& p, const Scene& s, const bag::idl::Definitions& types,
       const DerivedChannelsOptions& o)
      : pair(p),
        scene(s),
        options(checked(o)),
        kin(p),
        collision(kin, s),
        visibility(kin, s),
        trees{ArmFrameTree(p.manipulator, "manipulator"), ArmFrameTree(p.camera_arm, "camera_arm")},
        urdf(combinedUrdf(p)) {
    for (const auto& [topic, type] :
         std::map<std::string, std::string>{{kJointStates, "vpsc_msgs::JointState"},
                                            {kEeGoal, "vpsc_msgs::EndEffectorGoal"},
                                            {kVisibilityTopic, "vpsc_msgs::Visibility"},
                                            {kViewpointGoal, "vpsc_msgs::ViewpointGoal"},
                                            {kCameraImage, "vpsc_msgs::Image"},
                                            {kComponentStatus, "vpsc_msgs::ComponentStatus"}}) {
      types_by_topic[topic] = {type, types.find(type)};
    }
    q[0] = Eigen::VectorXd::Zero(p.manipulatorDof());
    q[1] = Eigen::VectorXd::Zero(p.cameraDof());
    arms_throttle.period_ns = rays_throttle.period_ns = verdict_throttle.period_ns =
        viewpoint_throttle.period_ns = ee_goal_throttle.period_ns = periodNs(options.max_scene_rate_hz);
    image_throttle.period_ns = periodNs(options.max_image_rate_hz);
    camera_optical = Eigen::Isometry3d::Identity();
    const Eigen::Vector3d forward = p.camera_optical_axis_link, up = p.camera_up_axis_link;
    Eigen::Matrix3d R;
    R.col(0) = forward.cross(up);
    R.col(1) = -up;
    R.col(2) = forward;
    camera_optical.linear() = R;
    camera_optical.translation() = p.camera_position_link;
  }

  const RobotPair& pair;
  const Scene& scene;
  DerivedChannelsOptions options;
  DualArmKinematics kin;
  CollisionModel collision;
  VisibilityChecker visibility;
  ArmFrameTree trees[2];
  std::string urdf;
  Eigen::Isometry3d camera_optical;  ///< X_cameralink_optical
  std::map<std::string, std::pair<std::string, const bag::idl::Type*>> types_by_topic;

  Eigen::VectorXd q[2];
  bool have_q[2] = {false, false};
  Throttle arms_throttle, rays_throttle, verdict_throttle, viewpoint_throttle, ee_goal_throttle,
      image_throttle;
  std::map<std::string, std::pair<LogLevel, std::string>> last_status;
  std::vector<VisibilityRay> rays;
  uint64_t skipped = 0;
  std::string skip_reason;

  std::string urdfName(int arm, const std::string& link) const { return armPrefix(arm) + link; }

  // ---- inputs ----

  void onJointState(const Value& m, uint64_t receive_ns, std::vector<DerivedMessage>* out) {
    const std::string& arm_name = m["arm"].str();
    const int arm = arm_name == "manipulator" ? 0 : arm_name == "camera_arm" ? 1 : -1;
    if (arm < 0) {
      throw Unfit("arm '" + arm_name + "' is not in pair '" + pair.name + "' (manipulator or camera_arm)");
    }
    const RobotModel& model = kin.model(arm);
    const Value& position = m["position"];
    if (position.size() != static_cast<size_t>(model.numJoints())) {
      throw Unfit(arm_name + ": " + std::to_string(position.size()) + " joint positions, but '" +
                  model.name() + "' in pair '" + pair.name + "' has " + std::to_string(model.numJoints()));
    }
    const Value& names = m["name"];
    if (names.size() != 0) {
      if (names.size() != position.size()) {
        throw Unfit(arm_name + ": " + std::to_string(names.size()) + " joint names for " +
                    std::to_string(position.size()) + " positions");
      }
      for (size_t k = 0; k < names.size(); ++k) {
        if (names.at(k).str() != model.joints()[k].name) {
          throw Unfit(arm_name + ": joint " + std::to_string(k) + " is '" + names.at(k).str() + "', but '" +
                      model.name() + "' has '" + model.joints()[k].name + "' there");
        }
      }
    }
    Eigen::VectorXd values(model.numJoints());
    for (int k = 0; k < model.numJoints(); ++k) {
      values[k] =
          finite(position.at(static_cast<size_t>(k)), arm_name + " position[" + std::to_string(k) + "]");
    }
    const uint64_t stamp_ns = stampNs(m, receive_ns);
    const Time stamp = Time::fromNanoseconds(stamp_ns);
    q[arm] = values;
    have_q[arm] = true;

    FrameTransforms transforms;
    trees[arm].appendTransforms(values, stamp, &transforms.transforms);
    if (arm == 1) {
      transforms.transforms.push_back(
          toFrameTransform(camera_optical, urdfName(1, pair.camera_link), "camera_optical", stamp));
    }
    out->push_back(message(kTransforms, stamp_ns, encode(transforms)));

    if (!have_q[0] || !have_q[1]) return;  // the capsules and rays need both arms
    const bool arms_due = arms_throttle.admit(receive_ns), rays_due = rays_throttle.admit(receive_ns);
    if (!arms_due && !rays_due) return;
    Eigen::VectorXd theta(pair.dof());
    theta << q[0], q[1];
    kin.update(theta);
    if (arms_due) out->push_back(message(kArms, stamp_ns, encode(armsUpdate(stamp))));
    if (rays_due) out->push_back(message(kVisibility, stamp_ns, encode(raysUpdate(stamp))));
  }

  SceneUpdate armsUpdate(const Time& stamp) const {
    const double inf = std::numeric_limits<double>::infinity();
    std::vector<double> clearance(kin.capsules.size(), inf);
    std::vector<std::string> nearest(kin.capsules.size(), "no checked pair");
    CollisionMargins all;  // every checked pair of the two arms and of an arm and the scene; none of one arm
    all.arm_arm_m = all.scene_m = inf;
    all.self_m = -inf;
    collision.forEachClosePair(kin, all, [&](const Contact& c) {
      if (c.same_arm) return;
      const std::string other_name = c.object >= 0 ? "scene object '" + scene.objects[c.object].name + "'"
                                                   : capsuleName(c.other_capsule);
      if (c.clearance_m < clearance[c.capsule]) {
        clearance[c.capsule] = c.clearance_m;
        nearest[c.capsule] = other_name;
      }
      if (c.other_capsule >= 0 && c.clearance_m < clearance[c.other_capsule]) {
        clearance[c.other_capsule] = c.clearance_m;
        nearest[c.other_capsule] = capsuleName(c.capsule);
      }
    });
    SceneUpdate update;
    for (size_t i = 0; i < kin.capsules.size(); ++i) {
      const WorldCapsule& w = kin.capsules[i];
      const std::string& link = kin.model(w.arm).capsules()[w.model_index].link;
      SceneEntity e = entity(capsuleId(i), "world", stamp);
      const Color colour = clearanceColour(clearance[i]);
      const Eigen::Vector3d axis = w.b_W - w.a_W;
      const double length = axis.norm();
      const double diameter = 2.0 * w.radius;
      for (const Eigen::Vector3d& end : {w.a_W, w.b_W}) {
        SpherePrimitive s;
        s.pose = at(end);
        s.size = Vector3{diameter, diameter, diameter};
        s.color = colour;
        e.spheres.push_back(s);
        if (length <= 1e-9) break;  // a sphere: one is enough
      }
      if (length > 1e-9) {
        CylinderPrimitive c;
        c.pose = zAlong(0.5 * (w.a_W + w.b_W), axis / length);
        c.size = Vector3{diameter, diameter, length};
        c.color = colour;
        e.cylinders.push_back(c);
      }
      e.metadata.push_back({"arm", w.arm == 0 ? "manipulator" : "camera_arm"});
      e.metadata.push_back({"link", link});
      e.metadata.push_back(
          {"clearance_m", std::isfinite(clearance[i]) ? fixed(clearance[i], 4) : std::string("not checked")});
      e.metadata.push_back({"nearest", nearest[i]});
      update.entities.push_back(std::move(e));
    }
    return update;
  }

  std::string capsuleName(int capsule) const {
    const WorldCapsule& w = kin.capsules[static_cast<size_t>(capsule)];
    return std::string(w.arm == 0 ? "manipulator" : "camera arm") + " link '" +
           kin.model(w.arm).capsules()[w.model_index].link + "'";
  }

  std::string capsuleId(size_t i) const {
    const WorldCapsule& w = kin.capsules[i];
    return armPrefix(w.arm) + kin.model(w.arm).capsules()[w.model_index].link + "/capsule_" +
           std::to_string(w.model_index);
  }

  SceneUpdate raysUpdate(const Time& stamp) {
    const VisibilityReport report = visibility.checkRays(kin, &rays);
    SceneEntity e = entity("rays", "world", stamp);
    int clear = 0;
    for (size_t k = 0; k < rays.size(); ++k) {
      const VisibilityRay& ray = rays[k];
      LinePrimitive l;
      l.type = LineType::kLineStrip;
      l.thickness = 2;
      l.scale_invariant = true;
      l.color = !ray.in_view ? kRayOutOfViewColour : ray.blocked ? kRayBlockedColour : kRayClearColour;
      l.points = {point(kin.p_W_camera), point(ray.point_W)};
      e.lines.push_back(l);
      std::string what = "clear";
      if (!ray.in_view) {
        what = "out of view";
      } else if (ray.blocked) {
        VisibilityReport one;
        one.num_points = one.points_in_view = 1;
        one.blocking_object = ray.blocking_object;
        one.blocking_capsule = ray.blocking_capsule;
        what = "blocked by " + visibility.describeBlocker(kin, one);
        e.texts.push_back(text(0.5 * (kin.p_W_camera + ray.point_W), what));
      } else {
        ++clear;
      }
      e.metadata.push_back({"ray_" + std::to_string(k), what});
    }
    e.metadata.push_back({"clear_rays", std::to_string(clear) + "/" + std::to_string(rays.size())});
    e.metadata.push_back({"blocker", visibility.describeBlocker(kin, report)});
    SceneUpdate update;
    update.entities.push_back(std::move(e));
    return update;
  }

  void onVisibility(const Value& m, uint64_t receive_ns, std::vector<DerivedMessage>* out) {
    const uint64_t stamp_ns = stampNs(m, receive_ns);
    const bool visible = m["visible"].number() != 0;
    const std::string counts = std::to_string(static_cast<long long>(m["clear_rays"].number())) + "/" +
                               std::to_string(static_cast<long long>(m["num_points"].number())) +
                               " rays clear";
    if (!verdict_throttle.admit(receive_ns)) return;
    const std::string verdict = (visible ? "visible (" : "hidden: " + m["blocker"].str() + " (") + counts +
                                ", " + m["source"].str() + ")";
    const Time stamp = Time::fromNanoseconds(stamp_ns);
    // In the camera's frame, above the image centre: it stays in view wherever the camera goes.
    SceneEntity e = entity("verdict", "camera_optical", stamp);
    e.frame_locked = true;
    TextPrimitive t = text(Eigen::Vector3d(0.0, -0.12, 0.5), verdict);
    t.color = visible ? kRayClearColour : kRayBlockedColour;
    e.texts.push_back(t);
    e.metadata.push_back({"visible", visible ? "true" : "false"});
    e.metadata.push_back({"blocker", m["blocker"].str()});
    SceneUpdate update;
    update.entities.push_back(std::move(e));
    out->push_back(message(kVisibility, stamp_ns, encode(update)));
  }

  void onViewpointGoal(const Value& m, uint64_t receive_ns, std::vector<DerivedMessage>* out) {
    const uint64_t stamp_ns = stampNs(m, receive_ns);
    const double r_o = finite(m["outer_cone_rad"], "outer_cone_rad");
    const double r_i = finite(m["inner_cone_rad"], "inner_cone_rad");
    const double d = finite(m["goal_distance_m"], "goal_distance_m");
    if (r_i < 0 || r_o < r_i || r_o > M_PI) {
      throw Unfit("cones r_i " + std::to_string(r_i) + ", r_o " + std::to_string(r_o) +
                  " rad are not 0 <= r_i <= r_o <= pi");
    }
    if (!(d > 0)) throw Unfit("goal_distance_m " + std::to_string(d) + " is not > 0");
    const Eigen::Vector3d t = vector3(m["target"], "target");
    const bool candidate_active = m["camera_position_goal_active"].number() != 0;
    const Eigen::Vector3d candidate = vector3(m["camera_position_goal"], "camera_position_goal");
    const std::string mode = m["mode"].str();
    const bool recovering = m["recovering"].number() != 0;
    if (!viewpoint_throttle.admit(receive_ns)) return;
    const Time stamp = Time::fromNanoseconds(stamp_ns);

    SceneUpdate update;
    SceneEntity goal = entity("viewpoint_goal", "world", stamp);
    SpherePrimitive target;
    target.pose = at(t);
    target.size = Vector3{0.03, 0.03, 0.03};
    target.color = Color{1.0, 0.85, 0.0, 1.0};
    goal.spheres.push_back(target);
    SpherePrimitive distance;  // the goal distance d: where the camera should be, around t
    distance.pose = at(t);
    distance.size = Vector3{2 * d, 2 * d, 2 * d};
    distance.color = Color{1.0, 0.85, 0.0, 0.06};
    goal.spheres.push_back(distance);
    if (have_q[0]) {
      // The cones bound the angle between the tool's manipulation axis f_m and the camera's optical axis: a
      // camera looking at t along f_c sits at t - d f_c, so the allowed positions are the cone around -f_m.
      Eigen::VectorXd theta(pair.dof());
      theta << q[0], (have_q[1] ? q[1] : Eigen::VectorXd(kin.q(1)));
      kin.update(theta);
      const Eigen::Vector3d axis = -kin.manipulation_axis_W;
      const Color outer{0.2, 0.8, 1.0, 0.15}, inner{1.0, 0.3, 0.2, 0.25};
      goal.cylinders.push_back(cone(t, axis, r_o, d, outer));
      goal.cylinders.push_back(cone(t, axis, r_i, d, inner));
      goal.lines.push_back(rim(t, axis, r_o, d, Color{0.2, 0.8, 1.0, 1.0}));
      goal.lines.push_back(rim(t, axis, r_i, d, Color{1.0, 0.3, 0.2, 1.0}));
    }
    goal.texts.push_back(text(t + Eigen::Vector3d(0, 0, 0.12),
                              mode + (recovering ? " (recovering)" : "") + "  r_o " + fixed(r_o, 2) +
                                  " r_i " + fixed(r_i, 2) + " rad  d " + fixed(d, 2) + " m"));
    goal.metadata = {{"mode", mode},
                     {"outer_cone_rad", fixed(r_o, 4)},
                     {"inner_cone_rad", fixed(r_i, 4)},
                     {"goal_distance_m", fixed(d, 4)},
                     {"recovering", recovering ? "true" : "false"}};
    update.entities.push_back(std::move(goal));
    if (candidate_active) {
      SceneEntity c = entity("candidate", "world", stamp);
      SpherePrimitive s;
      s.pose = at(candidate);
      s.size = Vector3{0.05, 0.05, 0.05};
      s.color = Color{0.9, 0.2, 0.9, 0.9};
      c.spheres.push_back(s);
      LinePrimitive l;
      l.type = LineType::kLineStrip;
      l.thickness = 1;
      l.scale_invariant = true;
      l.color = s.color;
      l.points = {point(candidate), point(t)};
      c.lines.push_back(l);
      c.texts.push_back(text(candidate + Eigen::Vector3d(0, 0, 0.06), "search candidate"));
      update.entities.push_back(std::move(c));
    } else {
      SceneEntityDeletion gone;
      gone.timestamp = stamp;
      gone.type = SceneEntityDeletionType::kMatchingId;
      gone.id = "candidate";
      update.deletions.push_back(gone);
    }
    out->push_back(message(kViewpoint, stamp_ns, encode(update)));
  }

  void onEeGoal(const Value& m, uint64_t receive_ns, std::vector<DerivedMessage>* out) {
    const uint64_t stamp_ns = stampNs(m, receive_ns);
    const Value& pose = m["pose"];
    const Eigen::Vector3d p = vector3(pose["position"], "pose.position");
    const Value& o = pose["orientation"];
    const Eigen::Quaterniond q_goal(
        finite(o["w"], "pose.orientation.w"), finite(o["x"], "pose.orientation.x"),
        finite(o["y"], "pose.orientation.y"), finite(o["z"], "pose.orientation.z"));
    if (!(q_goal.norm() > 1e-6)) throw Unfit("pose.orientation is not a rotation (zero quaternion)");
    const bool engaged = m["engaged"].number() != 0;
    const Time stamp = Time::fromNanoseconds(stamp_ns);
    Eigen::Isometry3d X_W_goal = Eigen::Isometry3d::Identity();
    X_W_goal.translation() = p;
    X_W_goal.linear() = q_goal.normalized().toRotationMatrix();
    FrameTransforms transforms;
    transforms.transforms.push_back(toFrameTransform(X_W_goal, "world", "ee_goal", stamp));
    out->push_back(message(kTransforms, stamp_ns, encode(transforms)));
    if (!ee_goal_throttle.admit(receive_ns)) return;
    SceneEntity e = entity("ee_goal", "world", stamp);
    const Color axes[3] = {{0.9, 0.1, 0.1, 1.0}, {0.1, 0.9, 0.1, 1.0}, {0.1, 0.3, 1.0, 1.0}};
    for (int k = 0; k < 3; ++k) {
      ArrowPrimitive a;
      a.pose = xAlong(p, X_W_goal.linear().col(k));
      a.shaft_length = 0.06;
      a.shaft_diameter = 0.006;
      a.head_length = 0.02;
      a.head_diameter = 0.014;
      a.color = axes[k];
      e.arrows.push_back(a);
    }
    e.metadata.push_back({"engaged", engaged ? "true" : "false"});
    SceneUpdate update;
    update.entities.push_back(std::move(e));
    out->push_back(message(kViewpoint, stamp_ns, encode(update)));
  }

  CameraCalibration calibration(uint32_t width, uint32_t height, const Time& stamp) const {
    const CameraIntrinsics& intr = pair.camera_intrinsics;
    const double f = intr.focalLengthPx();
    const double fx = f * width / intr.width_px, fy = f * height / intr.height_px;
    // The project's pinhole model puts the principal point at the image centre (visibility.cpp).
    const double cx = 0.5 * width, cy = 0.5 * height;
    CameraCalibration c;
    c.timestamp = stamp;
    c.frame_id = "camera_optical";
    c.width = width;
    c.height = height;
    c.distortion_model = "plumb_bob";
    c.K = {fx, 0, cx, 0, fy, cy, 0, 0, 1};
    c.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    c.P = {fx, 0, cx, 0, 0, fy, cy, 0, 0, 0, 1, 0};
    return c;
  }

  void onImage(const Value& m, uint64_t receive_ns, std::vector<DerivedMessage>* out) {
    const uint64_t stamp_ns = stampNs(m, receive_ns);
    const double w = m["width"].number(), h = m["height"].number(), step = m["step"].number();
    const std::string& encoding = m["encoding"].str();
    const int channels = encoding == "mono8" ? 1 : (encoding == "bgr8" || encoding == "rgb8") ? 3 : 0;
    if (channels == 0) throw Unfit("encoding '" + encoding + "' is not mono8, bgr8 or rgb8");
    if (w < 1 || h < 1 || w > kMaxImageSidePx || h > kMaxImageSidePx) {
      throw Unfit("image size " + std::to_string(static_cast<long long>(w)) + "x" +
                  std::to_string(static_cast<long long>(h)) + " px is outside 1.." +
                  std::to_string(kMaxImageSidePx));
    }
    const auto width = static_cast<uint32_t>(w), height = static_cast<uint32_t>(h);
    if (step < static_cast<double>(width) * channels) {
      throw Unfit(
          "step " + std::to_string(static_cast<long long>(step)) +
          " is less than width * channels = " + std::to_string(width * static_cast<uint32_t>(channels)));
    }
    const std::string& data = m["data"].str();
    const auto row_bytes = static_cast<size_t>(step);
    if (static_cast<double>(data.size()) < step * h) {
      throw Unfit(std::to_string(data.size()) + " data bytes, but step * height = " +
                  std::to_string(static_cast<unsigned long long>(step * h)));
    }
    if (!image_throttle.admit(receive_ns)) return;
    const cv::Mat view(static_cast<int>(height), static_cast<int>(width), channels == 1 ? CV_8UC1 : CV_8UC3,
                       const_cast<char*>(data.data()), row_bytes);
    cv::Mat bgr;
    if (encoding == "rgb8") cv::cvtColor(view, bgr, cv::COLOR_RGB2BGR);
    std::vector<uchar> jpeg;
    if (!cv::imencode(".jpg", encoding == "rgb8" ? bgr : view, jpeg,
                      {cv::IMWRITE_JPEG_QUALITY, options.jpeg_quality})) {
      throw Unfit("OpenCV could not encode the image as JPEG");
    }
    const Time stamp = Time::fromNanoseconds(stamp_ns);
    CompressedImage image;
    image.timestamp = stamp;
    image.frame_id = "camera_optical";
    image.data.assign(jpeg.begin(), jpeg.end());
    image.format = "jpeg";
    out->push_back(message(kImage, stamp_ns, encode(image)));
    out->push_back(message(kCalibration, stamp_ns, encode(calibration(width, height, stamp))));
  }

  void onComponentStatus(const Value& m, uint64_t receive_ns, std::vector<DerivedMessage>* out) {
    // Recordings made before the component -> component_name rename carry the old member name.
    const Value* name = findMember(m, "component_name");
    if (!name) name = findMember(m, "component");
    if (!name) throw Unfit("no member component_name (or component, before the rename)");
    const LogLevel level = logLevel(m["level"]);
    const std::string& text = m["message"].str();
    const uint64_t stamp_ns = stampNs(m, receive_ns);
    const auto it = last_status.find(name->str());
    if (it != last_status.end() && it->second.first == level && it->second.second == text) return;
    last_status[name->str()] = {level, text};
    Log log;
    log.timestamp = Time::fromNanoseconds(stamp_ns);
    log.level = level;
    log.message = text;
    log.name = name->str();
    out->push_back(message(kLog, stamp_ns, encode(log)));
  }

  // ---- the latched ones ----

  SceneUpdate sceneUpdate(const Time& stamp) const {
    SceneUpdate update;
    for (const Shape& shape : scene.objects) {
      SceneEntity e = entity(shape.name, "world", stamp);
      const Pose pose = poseOf(shape.X_W_shape);
      switch (shape.type) {
        case ShapeType::kBox: {
          CubePrimitive c;
          c.pose = pose;
          c.size =
              Vector3{2 * shape.half_extents.x(), 2 * shape.half_extents.y(), 2 * shape.half_extents.z()};
          c.color = kSceneObjectColour;
          e.cubes.push_back(c);
          break;
        }
        case ShapeType::kSphere: {
          SpherePrimitive s;
          s.pose = pose;
          s.size = Vector3{2 * shape.radius, 2 * shape.radius, 2 * shape.radius};
          s.color = kSceneObjectColour;
          e.spheres.push_back(s);
          break;
        }
        case ShapeType::kCylinder: {
          CylinderPrimitive c;
          c.pose = pose;
          c.size = Vector3{2 * shape.radius, 2 * shape.radius, 2 * shape.half_length};
          c.color = kSceneObjectColour;
          e.cylinders.push_back(c);
          break;
        }
      }
      e.metadata.push_back({"name", shape.name});
      e.metadata.push_back({"type", shapeTypeName(shape.type)});
      e.metadata.push_back({"scene", scene.name});
      update.entities.push_back(std::move(e));
    }
    return update;
  }

  SceneUpdate frustumUpdate(const Time& stamp) const {
    const CameraIntrinsics& intr = pair.camera_intrinsics;
    const double x = intr.tanHalfFovX() * kFrustumDepthM, y = intr.tanHalfFovY() * kFrustumDepthM;
    const Eigen::Vector3d corners[4] = {
        {-x, -y, kFrustumDepthM}, {x, -y, kFrustumDepthM}, {x, y, kFrustumDepthM}, {-x, y, kFrustumDepthM}};
    SceneEntity e = entity("frustum", "camera_optical", stamp);
    e.frame_locked = true;
    LinePrimitive l;
    l.type = LineType::kLineList;
    l.thickness = 2;
    l.scale_invariant = true;
    l.color = kFrustumColour;
    for (int k = 0; k < 4; ++k) {
      l.points.push_back(point(Eigen::Vector3d::Zero()));  // the optical centre to each corner
      l.points.push_back(point(corners[k]));
      l.points.push_back(point(corners[k]));  // and the image rectangle's edges
      l.points.push_back(point(corners[(k + 1) % 4]));
    }
    e.lines.push_back(l);
    ArrowPrimitive up;  // image up (-y): which way the operator's screen is up
    up.pose = xAlong(Eigen::Vector3d(0, -y, kFrustumDepthM), -Eigen::Vector3d::UnitY());
    up.shaft_length = 0.3 * y;
    up.shaft_diameter = 0.004;
    up.head_length = 0.02;
    up.head_diameter = 0.012;
    up.color = kFrustumColour;
    e.arrows.push_back(up);
    e.metadata.push_back({"width_px", std::to_string(intr.width_px)});
    e.metadata.push_back({"height_px", std::to_string(intr.height_px)});
    e.metadata.push_back({"diagonal_fov_rad", fixed(intr.diagonal_fov_rad, 4)});
    SceneUpdate update;
    update.entities.push_back(std::move(e));
    return update;
  }
};

DerivedChannels::DerivedChannels(const RobotPair& pair, const Scene& scene,
                                 const bag::idl::Definitions& graph_types, DerivedChannelsOptions options)
    : impl_(std::make_unique<Impl>(pair, scene, graph_types, options)) {}

DerivedChannels::~DerivedChannels() = default;

const std::vector<DerivedChannel>& DerivedChannels::channels() {
  static const std::vector<DerivedChannel> list = {
      {"vpsc/foxglove/transforms", kFrameTransformsSchema, false, false},
      {"vpsc/foxglove/scene", kSceneUpdateSchema, true, false},
      {"vpsc/foxglove/arms", kSceneUpdateSchema, false, false},
      {"vpsc/foxglove/camera_frustum", kSceneUpdateSchema, true, false},
      {"vpsc/foxglove/visibility", kSceneUpdateSchema, false, false},
      {"vpsc/foxglove/viewpoint", kSceneUpdateSchema, false, false},
      {"vpsc/foxglove/camera/image", kCompressedImageSchema, false, true},
      {"vpsc/foxglove/camera/calibration", kCameraCalibrationSchema, true, false},
      {"vpsc/foxglove/log", kLogSchema, false, false},
      {"/robot_description", kStringSchema, true, false},
  };
  return list;
}

const std::vector<std::string>& DerivedChannels::inputTopics() {
  static const std::vector<std::string> topics = {kJointStates,   kEeGoal,      kVisibilityTopic,
                                                  kViewpointGoal, kCameraImage, kComponentStatus};
  return topics;
}

void DerivedChannels::onGraphMessage(const std::string& topic, uint64_t receive_time_ns, const uint8_t* cdr,
                                     size_t size, std::vector<DerivedMessage>* out) {
  Impl& d = *impl_;
  const auto type = d.types_by_topic.find(topic);
  if (type == d.types_by_topic.end()) return;  // not an input: nothing to derive
  std::vector<DerivedMessage> derived;
  try {
    if (!type->second.second) {
      throw Unfit("type " + type->second.first + " is not in the graph's type definitions");
    }
    const Value m = bag::idl::decodeValue(*type->second.second, cdr, size);
    if (topic == kJointStates) d.onJointState(m, receive_time_ns, &derived);
    if (topic == kEeGoal) d.onEeGoal(m, receive_time_ns, &derived);
    if (topic == kVisibilityTopic) d.onVisibility(m, receive_time_ns, &derived);
    if (topic == kViewpointGoal) d.onViewpointGoal(m, receive_time_ns, &derived);
    if (topic == kCameraImage) d.onImage(m, receive_time_ns, &derived);
    if (topic == kComponentStatus) d.onComponentStatus(m, receive_time_ns, &derived);
  } catch (const std::exception& e) {
    // Decode errors, members missing from another IDL version, values that do not fit the pair: a recording
    // or a live graph may hold anything, and none of it may stop the others.
    ++d.skipped;
    d.skip_reason = topic + ": " + e.what();
    return;
  }
  for (DerivedMessage& m : derived) out->push_back(std::move(m));
}

std::vector<DerivedMessage> DerivedChannels::initialMessages(uint64_t time_ns) const {
  const Impl& d = *impl_;
  const Time stamp = Time::fromNanoseconds(time_ns);
  std::vector<DerivedMessage> out;
  out.push_back(message(kScene, time_ns, encode(d.sceneUpdate(stamp))));
  out.push_back(message(kCameraFrustum, time_ns, encode(d.frustumUpdate(stamp))));
  const CameraIntrinsics& intr = d.pair.camera_intrinsics;
  out.push_back(message(kCalibration, time_ns,
                        encode(d.calibration(static_cast<uint32_t>(intr.width_px),
                                             static_cast<uint32_t>(intr.height_px), stamp))));
  out.push_back(message(kRobotDescription, time_ns, encode(StringMessage{d.urdf})));
  return out;
}

const std::string& DerivedChannels::robotDescriptionUrdf() const {
  return impl_->urdf;
}
uint64_t DerivedChannels::skippedMessages() const {
  return impl_->skipped;
}
const std::string& DerivedChannels::lastSkipReason() const {
  return impl_->skip_reason;
}

}  // namespace vpsc::foxglove
