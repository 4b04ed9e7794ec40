// The Foxglove channels derived from the graph (solver/foxglove/derived_channels.hpp), fed the committed
// recording (tests/data/bags/box_session.mcap) and hand-made graph messages, every output decoded with
// foxgloveSchemaIdl() and the project's decoder: the frames compose to the project's FK, the scene is the
// scene file's, the capsules' colours follow their clearance, the JPEG is the image, the calibration the
// pair's intrinsics, logs come on change only, the combined URDF parses, and bad inputs are skipped and
// counted.
#include <gtest/gtest.h>
#include <urdf_parser/urdf_parser.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include "cdr_writer.hpp"
#include "derived_channels.hpp"
#include "derived_frames.hpp"
#include "derived_style.hpp"
#include "mcap.hpp"
#include "omgidl.hpp"
#include "test_support.hpp"
#include "vpsc/collision.hpp"
#include "vpsc/dual_arm.hpp"
#include "vpsc/robot_pair.hpp"
#include "vpsc/scene.hpp"
#include "vpsc/visibility.hpp"

namespace vpsc::foxglove {
namespace {

using bag::idl::Definitions;
using bag::idl::Value;

std::string readText(const std::string& path) {
  std::ifstream file(path);
  std::stringstream s;
  s << file.rdbuf();
  return s.str();
}

const Definitions& graphTypes() {
  static const Definitions d = Definitions::parse(readText(VPSC_IDL_FILE), VPSC_IDL_FILE);
  return d;
}
const Definitions& foxgloveTypes() {
  static const Definitions d = Definitions::parse(foxgloveSchemaIdl(), "foxglove_schemas.idl");
  return d;
}

/// Every derived message decodes with its channel's schema from foxgloveSchemaIdl().
Value decodeDerived(const DerivedMessage& m) {
  const DerivedChannel& channel = DerivedChannels::channels().at(m.channel);
  const bag::idl::Type* type = foxgloveTypes().find(channel.schema_name);
  if (!type) throw std::runtime_error("no schema " + channel.schema_name);
  return bag::idl::decodeValue(*type, reinterpret_cast<const uint8_t*>(m.cdr.data()), m.cdr.size());
}

Value decodeGraph(const std::string& type_name, const std::string& cdr) {
  return bag::idl::decodeValue(*graphTypes().find(type_name), reinterpret_cast<const uint8_t*>(cdr.data()),
                               cdr.size());
}

uint64_t timeNs(const Value& t) {
  return static_cast<uint64_t>(t["sec"].number()) * 1000000000ull + static_cast<uint64_t>(t["nsec"].number());
}

Eigen::Vector3d vec(const Value& v) {
  return {v["x"].number(), v["y"].number(), v["z"].number()};
}

Eigen::Isometry3d isometry(const Value& translation, const Value& rotation) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = vec(translation);
  X.linear() = Eigen::Quaterniond(rotation["w"].number(), rotation["x"].number(), rotation["y"].number(),
                                  rotation["z"].number())
                   .toRotationMatrix();
  return X;
}

Eigen::Isometry3d poseOf(const Value& pose) {
  return isometry(pose["position"], pose["orientation"]);
}

std::string metadata(const Value& entity, const std::string& key) {
  for (const Value& kv : entity["metadata"].elements) {
    if (kv["key"].str() == key) return kv["value"].str();
  }
  return "<no " + key + ">";
}

const Value* entityById(const Value& update, const std::string& id) {
  for (const Value& e : update["entities"].elements) {
    if (e["id"].str() == id) return &e;
  }
  return nullptr;
}

std::vector<DerivedMessage> onChannel(const std::vector<DerivedMessage>& all, size_t channel) {
  std::vector<DerivedMessage> out;
  for (const DerivedMessage& m : all) {
    if (m.channel == channel) out.push_back(m);
  }
  return out;
}

// ---- hand-made graph messages (the layouts of idl/vpsc_msgs.idl) ----

void header(CdrWriter& w, uint64_t stamp_ns, const std::string& frame) {
  w.i32(static_cast<int32_t>(stamp_ns / 1000000000ull));
  w.u32(static_cast<uint32_t>(stamp_ns % 1000000000ull));
  w.string(frame);
}

std::string jointStateCdr(const std::string& arm, uint64_t stamp_ns, const std::vector<std::string>& names,
                          const std::vector<double>& position) {
  CdrWriter w;
  w.string(arm);
  header(w, stamp_ns, "");
  w.count(names.size());
  for (const std::string& n : names) w.string(n);
  w.count(position.size());
  for (double q : position) w.f64(q);
  w.count(0);  // velocity
  w.count(0);  // effort
  return std::move(w).take();
}

std::vector<std::string> jointNames(const RobotModel& model) {
  std::vector<std::string> names;
  for (const JointInfo& j : model.joints()) names.push_back(j.name);
  return names;
}

std::vector<double> toStd(const Eigen::VectorXd& q) {
  return std::vector<double>(q.data(), q.data() + q.size());
}

std::string imageCdr(uint64_t stamp_ns, uint32_t width, uint32_t height, const std::string& encoding,
                     uint32_t step, const std::string& data) {
  CdrWriter w;
  header(w, stamp_ns, "camera_optical");
  w.u32(width);
  w.u32(height);
  w.string(encoding);
  w.u32(step);
  w.bytes(data);
  return std::move(w).take();
}

std::string statusCdr(const std::string& component, uint64_t stamp_ns, uint32_t level,
                      const std::string& text) {
  CdrWriter w;
  w.string(component);
  header(w, stamp_ns, "");
  w.u32(level);  // StatusLevel: STATUS_OK, STATUS_WARN, STATUS_ERROR
  w.string(text);
  w.u64(1);     // cycles
  w.f64(1.0);   // rate_hz
  w.i32(1234);  // pid
  w.string("host");
  return std::move(w).take();
}

void feed(DerivedChannels& d, const std::string& topic, uint64_t receive_ns, const std::string& cdr,
          std::vector<DerivedMessage>* out) {
  d.onGraphMessage(topic, receive_ns, reinterpret_cast<const uint8_t*>(cdr.data()), cdr.size(), out);
}

struct Fixture {
  explicit Fixture(const std::string& pair_file, DerivedChannelsOptions options = {})
      : pair(RobotPair::loadFile(test::paramsPath(pair_file))),
        scene(Scene::loadFile(test::paramsPath("scenes/box.yaml"))),
        derived(pair, scene, graphTypes(), options) {}
  RobotPair pair;
  Scene scene;
  DerivedChannels derived;
};

DerivedChannelsOptions everyInput() {
  DerivedChannelsOptions o;
  o.max_image_rate_hz = 0;
  o.max_scene_rate_hz = 0;
  return o;
}

/// Composes the transforms of one FrameTransforms message from `frame` up to "world".
Eigen::Isometry3d worldPose(const std::map<std::string, std::pair<std::string, Eigen::Isometry3d>>& parent_of,
                            const std::string& frame) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  std::string f = frame;
  for (size_t depth = 0; f != "world"; ++depth) {
    const auto it = parent_of.find(f);
    if (it == parent_of.end() || depth > 100)
      throw std::runtime_error("frame '" + f + "' does not reach world");
    X = it->second.second * X;
    f = it->second.first;
  }
  return X;
}

std::map<std::string, std::pair<std::string, Eigen::Isometry3d>> parents(const Value& transforms) {
  std::map<std::string, std::pair<std::string, Eigen::Isometry3d>> out;
  for (const Value& t : transforms["transforms"].elements) {
    EXPECT_EQ(out.count(t["child_frame_id"].str()), 0u) << t["child_frame_id"].str() << " has two parents";
    out[t["child_frame_id"].str()] = {t["parent_frame_id"].str(), isometry(t["translation"], t["rotation"])};
  }
  return out;
}

double poseError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return std::max((a.translation() - b.translation()).norm(),
                  (a.linear() - b.linear()).cwiseAbs().maxCoeff());
}

/// Checks one arm's frames of a transforms message against DualArmKinematics (X_W_body * X_body_link) at q.
void expectFramesMatchFk(const RobotPair& pair, const Value& transforms, int arm,
                         const Eigen::VectorXd& q_arm, int* links_checked) {
  const auto parent_of = parents(transforms);
  DualArmKinematics kin(pair);
  Eigen::VectorXd theta = pair.startConfiguration();
  theta.segment(kin.offset(arm), q_arm.size()) = q_arm;
  kin.update(theta);
  const std::string prefix = arm == kManipulator ? "manipulator/" : "camera_arm/";
  for (const LinkFrame& link : kin.model(arm).links()) {
    const Eigen::Isometry3d expected = linkPose(kin.data(arm), link);
    EXPECT_LT(poseError(worldPose(parent_of, prefix + link.name), expected), 1e-9) << prefix << link.name;
    ++*links_checked;
  }
  if (arm == kCameraArm) {
    const Eigen::Isometry3d optical = worldPose(parent_of, "camera_optical");
    EXPECT_LT((optical.translation() - kin.p_W_camera).norm(), 1e-9);
    EXPECT_LT((optical.linear() - kin.R_W_camera).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(DerivedChannels, TheChannelsAreTheDocumentedOnesWithSchemasInTheFoxgloveIdl) {
  const std::vector<std::string> topics = {"vpsc/foxglove/transforms",   "vpsc/foxglove/scene",
                                           "vpsc/foxglove/arms",         "vpsc/foxglove/camera_frustum",
                                           "vpsc/foxglove/visibility",   "vpsc/foxglove/viewpoint",
                                           "vpsc/foxglove/camera/image", "vpsc/foxglove/camera/calibration",
                                           "vpsc/foxglove/log",          "/robot_description"};
  const auto& channels = DerivedChannels::channels();
  ASSERT_EQ(channels.size(), topics.size());
  for (size_t i = 0; i < topics.size(); ++i) {
    EXPECT_EQ(channels[i].topic, topics[i]);
    EXPECT_NE(foxgloveTypes().find(channels[i].schema_name), nullptr) << channels[i].schema_name;
  }
  EXPECT_TRUE(channels[1].latched && channels[3].latched && channels[7].latched && channels[9].latched);
  EXPECT_TRUE(channels[6].bulky);
  for (const std::string& topic : DerivedChannels::inputTopics()) EXPECT_EQ(topic.rfind("vpsc/", 0), 0u);
}

struct ReplayCounts {
  int joint_states = 0, links_checked = 0, ee_goals = 0, viewpoints = 0, logs = 0, verdicts = 0;
  int status_changes = 0;
};

// A whole recording: every output decodes, nothing valid is skipped, and every joint-state message's frames
// compose to the project's FK for every link of its arm; the other outputs match their inputs.
void replay(const std::string& recording, ReplayCounts* counts) {
  Fixture f("pairs/ur5_sawyer.yaml");
  const bag::McapFile file = bag::readMcap(test::dataPath(recording));
  ReplayCounts& n = *counts;
  int& joint_states = n.joint_states;
  int& links_checked = n.links_checked;
  int& ee_goals = n.ee_goals;
  int& viewpoints = n.viewpoints;
  int& logs = n.logs;
  int& verdicts = n.verdicts;
  int& status_changes = n.status_changes;
  std::map<std::string, std::pair<std::string, std::string>> last_status;
  for (const bag::Message& m : file.messages) {
    const std::string& topic = file.channels.at(m.channel_id).topic;
    std::vector<DerivedMessage> out;
    feed(f.derived, topic, m.log_time_ns, m.data, &out);
    for (const DerivedMessage& d : out) ASSERT_NO_THROW(decodeDerived(d)) << topic;
    if (topic == "vpsc/joint_states") {
      const Value in = decodeGraph("vpsc_msgs::JointState", m.data);
      const int arm = in["arm"].str() == "manipulator" ? kManipulator : kCameraArm;
      Eigen::VectorXd q(static_cast<Eigen::Index>(in["position"].size()));
      for (Eigen::Index k = 0; k < q.size(); ++k) q[k] = in["position"].at(static_cast<size_t>(k)).number();
      const auto transforms = onChannel(out, 0);
      ASSERT_EQ(transforms.size(), 1u);
      const Value t = decodeDerived(transforms[0]);
      const uint64_t stamp = static_cast<uint64_t>(in["header"]["stamp"]["sec"].number()) * 1000000000ull +
                             static_cast<uint64_t>(in["header"]["stamp"]["nanosec"].number());
      EXPECT_EQ(transforms[0].timestamp_ns, stamp);
      for (const Value& one : t["transforms"].elements) ASSERT_EQ(timeNs(one["timestamp"]), stamp);
      expectFramesMatchFk(f.pair, t, arm, q, &links_checked);
      ++joint_states;
    } else if (topic == "vpsc/ee_goal") {
      const Value in = decodeGraph("vpsc_msgs::EndEffectorGoal", m.data);
      const auto transforms = onChannel(out, 0);
      ASSERT_EQ(transforms.size(), 1u);
      const auto parent_of = parents(decodeDerived(transforms[0]));
      EXPECT_LT(poseError(worldPose(parent_of, "ee_goal"), poseOf(in["pose"])), 1e-9);
      ++ee_goals;
    } else if (topic == "vpsc/viewpoint_goal") {
      const Value in = decodeGraph("vpsc_msgs::ViewpointGoal", m.data);
      const auto updates = onChannel(out, 5);
      ASSERT_LE(updates.size(), 1u);
      if (updates.empty()) continue;  // throttled (max_scene_rate_hz)
      const Value u = decodeDerived(updates[0]);
      const Value* goal = entityById(u, "viewpoint_goal");
      ASSERT_NE(goal, nullptr);
      EXPECT_LT((poseOf((*goal)["spheres"].at(0)["pose"]).translation() - vec(in["target"])).norm(), 1e-12);
      EXPECT_NEAR((*goal)["spheres"].at(1)["size"]["x"].number(), 2 * in["goal_distance_m"].number(), 1e-12);
      EXPECT_EQ(metadata(*goal, "mode"), in["mode"].str());
      // The cones (outer, inner) have their tip at t and their rim on the sphere of radius d around it.
      ASSERT_EQ((*goal)["cylinders"].size(), 2u);  // the session's joint states come before its goals
      const double d = in["goal_distance_m"].number();
      const double angles[2] = {in["outer_cone_rad"].number(), in["inner_cone_rad"].number()};
      for (size_t k = 0; k < 2; ++k) {
        const Value& cone = (*goal)["cylinders"].at(k);
        const Eigen::Isometry3d X = poseOf(cone["pose"]);
        EXPECT_EQ(cone["top_scale"].number(), 0.0);
        const Eigen::Vector3d tip = X * Eigen::Vector3d(0, 0, 0.5 * cone["size"]["z"].number());
        EXPECT_LT((tip - vec(in["target"])).norm(), 1e-9);
        const double radius = 0.5 * cone["size"]["x"].number(), height = cone["size"]["z"].number();
        EXPECT_NEAR(std::hypot(radius, height), d, 1e-9);
        EXPECT_NEAR(std::atan2(radius, height), std::min(angles[k], M_PI - angles[k]), 1e-9);
      }
      const bool active = in["camera_position_goal_active"].number() != 0;
      EXPECT_EQ(entityById(u, "candidate") != nullptr, active);
      EXPECT_EQ(u["deletions"].size(), active ? 0u : 1u);
      ++viewpoints;
    } else if (topic == "vpsc/visibility") {
      const Value in = decodeGraph("vpsc_msgs::Visibility", m.data);
      for (const DerivedMessage& d : onChannel(out, 4)) {
        const Value update = decodeDerived(d);
        const Value* verdict = entityById(update, "verdict");
        ASSERT_NE(verdict, nullptr);
        EXPECT_EQ(metadata(*verdict, "blocker"), in["blocker"].str());
        EXPECT_NE(
            (*verdict)["texts"].at(0)["text"].str().find(in["visible"].number() != 0 ? "visible" : "hidden"),
            std::string::npos);
        ++verdicts;
      }
    } else if (topic == "vpsc/component_status") {
      // The recording is from before the component -> component_name rename: the key is the first member.
      const Value in = decodeGraph("vpsc_msgs::ComponentStatus", m.data);
      const std::string name = in.members.front().second.str();
      const std::pair<std::string, std::string> now{in["level"].str(), in["message"].str()};
      const auto it = last_status.find(name);
      const bool change = it == last_status.end() || it->second != now;
      last_status[name] = now;
      status_changes += change ? 1 : 0;
      const auto log = onChannel(out, 8);
      ASSERT_EQ(log.size(), change ? 1u : 0u);
      if (change) {
        const Value l = decodeDerived(log[0]);
        EXPECT_EQ(l["name"].str(), name);
        EXPECT_EQ(l["message"].str(), now.second);
        ++logs;
      }
    }
  }
  EXPECT_EQ(f.derived.skippedMessages(), 0u) << recording << ": " << f.derived.lastSkipReason();
  EXPECT_EQ(logs, status_changes);
}

TEST(DerivedChannels, TheRecordedSessionsFramesComposeToTheProjectsFk) {
  ReplayCounts n;
  replay("bags/box_session.mcap", &n);  // the box demo: no component status recorded
  EXPECT_GT(n.joint_states, 100);
  EXPECT_GT(n.links_checked, 1000);
  EXPECT_GT(n.ee_goals, 0);
  EXPECT_GT(n.viewpoints, 0);
  EXPECT_GT(n.verdicts, 0);
}

TEST(DerivedChannels, TheRecordedComponentStatusesBecomeLogsOnChange) {
  ReplayCounts n;
  replay("bags/small.mcap", &n);  // the graph's start: joint states and component status
  EXPECT_GT(n.joint_states, 10);
  EXPECT_GT(n.logs, 0);
}

// Both arms are the same Jaco: the prefixes keep their frames apart, and each composes to its own FK.
TEST(DerivedChannels, TheJacoPairsFramesAreApartAndComposeToTheProjectsFk) {
  Fixture f("pairs/jaco7_pair.yaml", everyInput());
  std::mt19937_64 rng(20);
  int links_checked = 0;
  for (int trial = 0; trial < 20; ++trial) {
    for (int arm = 0; arm < 2; ++arm) {
      const RobotModel& model = arm == 0 ? f.pair.manipulator.model : f.pair.camera_arm.model;
      const Eigen::VectorXd q = model.sampleConfiguration(rng);
      std::vector<DerivedMessage> out;
      feed(f.derived, "vpsc/joint_states", 1000 + uint64_t(trial),
           jointStateCdr(arm == 0 ? "manipulator" : "camera_arm", 5000000000ull + uint64_t(trial),
                         jointNames(model), toStd(q)),
           &out);
      const auto transforms = onChannel(out, 0);
      ASSERT_EQ(transforms.size(), 1u) << f.derived.lastSkipReason();
      const Value t = decodeDerived(transforms[0]);
      for (const Value& one : t["transforms"].elements) {
        const std::string child = one["child_frame_id"].str();
        EXPECT_TRUE(child.rfind(arm == 0 ? "manipulator/" : "camera_arm/", 0) == 0 ||
                    child == "camera_optical")
            << child;
      }
      expectFramesMatchFk(f.pair, t, arm, q, &links_checked);
    }
  }
  EXPECT_EQ(links_checked,
            20 * int(f.pair.manipulator.model.links().size() + f.pair.camera_arm.model.links().size()));
}

TEST(DerivedChannels, TheInitialMessagesAreTheScenesObjectsTheFrustumTheCalibrationAndTheUrdf) {
  Fixture f("pairs/ur5_sawyer.yaml");
  const std::vector<DerivedMessage> initial = f.derived.initialMessages(1700000000123456789ull);
  std::set<size_t> channels;
  for (const DerivedMessage& m : initial) {
    channels.insert(m.channel);
    EXPECT_EQ(m.timestamp_ns, 1700000000123456789ull);
    EXPECT_TRUE(DerivedChannels::channels()[m.channel].latched);
  }
  EXPECT_EQ(channels, (std::set<size_t>{1, 3, 7, 9}));

  const Value scene = decodeDerived(onChannel(initial, 1).at(0));
  ASSERT_EQ(scene["entities"].size(), f.scene.objects.size());
  for (size_t i = 0; i < f.scene.objects.size(); ++i) {
    const Shape& shape = f.scene.objects[i];
    const Value& e = scene["entities"].at(i);
    EXPECT_EQ(e["id"].str(), shape.name);
    EXPECT_EQ(e["frame_id"].str(), "world");
    EXPECT_EQ(metadata(e, "name"), shape.name);
    EXPECT_EQ(timeNs(e["timestamp"]), 1700000000123456789ull);
    ASSERT_EQ(shape.type, ShapeType::kBox);  // box.yaml has boxes only
    ASSERT_EQ(e["cubes"].size(), 1u);
    const Value& cube = e["cubes"].at(0);
    EXPECT_LT(poseError(poseOf(cube["pose"]), shape.X_W_shape), 1e-12);
    EXPECT_LT((vec(cube["size"]) - 2 * shape.half_extents).norm(), 1e-12);
  }

  const Value frustum = decodeDerived(onChannel(initial, 3).at(0));
  const Value& fe = frustum["entities"].at(0);
  EXPECT_EQ(fe["frame_id"].str(), "camera_optical");
  EXPECT_NE(fe["frame_locked"].number(), 0);
  // The frustum's corners lie on the image's edges: x/z = tan(fov_x / 2), y/z = tan(fov_y / 2).
  for (const Value& p : fe["lines"].at(0)["points"].elements) {
    if (p["z"].number() == 0) continue;
    EXPECT_NEAR(std::abs(p["x"].number() / p["z"].number()), f.pair.camera_intrinsics.tanHalfFovX(), 1e-12);
    EXPECT_NEAR(std::abs(p["y"].number() / p["z"].number()), f.pair.camera_intrinsics.tanHalfFovY(), 1e-12);
  }

  const Value calibration = decodeDerived(onChannel(initial, 7).at(0));
  const double fpx = f.pair.camera_intrinsics.focalLengthPx();
  EXPECT_EQ(calibration["width"].number(), f.pair.camera_intrinsics.width_px);
  EXPECT_EQ(calibration["height"].number(), f.pair.camera_intrinsics.height_px);
  const std::vector<double> K = {fpx, 0, 640, 0, fpx, 360, 0, 0, 1};
  for (size_t k = 0; k < 9; ++k) EXPECT_DOUBLE_EQ(calibration["K"].at(k).number(), K[k]) << k;
  EXPECT_EQ(calibration["frame_id"].str(), "camera_optical");

  EXPECT_EQ(decodeDerived(onChannel(initial, 9).at(0))["data"].str(), f.derived.robotDescriptionUrdf());
}

void expectCombinedUrdf(const Fixture& f) {
  const urdf::ModelInterfaceSharedPtr combined = urdf::parseURDF(f.derived.robotDescriptionUrdf());
  ASSERT_TRUE(combined);
  ASSERT_TRUE(combined->getRoot());
  EXPECT_EQ(combined->getRoot()->name, "world");
  size_t links = 1;
  const ArmSetup* arms[2] = {&f.pair.manipulator, &f.pair.camera_arm};
  for (int arm = 0; arm < 2; ++arm) {
    const std::string prefix = arm == 0 ? "manipulator/" : "camera_arm/";
    const urdf::ModelInterfaceSharedPtr own = urdf::parseURDFFile(arms[arm]->model.sourcePath());
    ASSERT_TRUE(own);
    for (const auto& [name, link] : own->links_) {
      EXPECT_TRUE(combined->getLink(prefix + name)) << prefix << name;
      ++links;
    }
    for (const auto& [name, joint] : own->joints_)
      EXPECT_TRUE(combined->getJoint(prefix + name)) << prefix << name;
    // Mounted where the frame tree puts its root.
    const urdf::JointConstSharedPtr mount =
        combined->getJoint(prefix.substr(0, prefix.size() - 1).insert(0, "world_to_"));
    ASSERT_TRUE(mount);
    EXPECT_EQ(mount->child_link_name, prefix + own->getRoot()->name);
    const ArmFrameTree tree(*arms[arm], prefix.substr(0, prefix.size() - 1));
    const urdf::Pose& origin = mount->parent_to_joint_origin_transform;
    Eigen::Isometry3d X_W_root = Eigen::Isometry3d::Identity();
    X_W_root.translation() = Eigen::Vector3d(origin.position.x, origin.position.y, origin.position.z);
    X_W_root.linear() =
        Eigen::Quaterniond(origin.rotation.w, origin.rotation.x, origin.rotation.y, origin.rotation.z)
            .toRotationMatrix();
    EXPECT_LT(poseError(X_W_root, tree.X_W_root()), 1e-9);
    // Every link is drawn: its collision geometry as visuals when the file has none, and the pair's extra
    // capsules (sphere, sphere, cylinder each) on their links.
    std::map<std::string, size_t> extra;
    const RobotModel& model = arms[arm]->model;
    size_t urdf_capsules = 0;
    for (const auto& [name, link] : own->links_) {
      if (model.findLink(name)) urdf_capsules += link->collision_array.size();
    }
    for (size_t i = urdf_capsules; i < model.capsules().size(); ++i) extra[model.capsules()[i].link] += 3;
    for (const auto& [name, link] : own->links_) {
      EXPECT_EQ(combined->getLink(prefix + name)->visual_array.size(),
                (link->visual_array.empty() ? link->collision_array.size() : link->visual_array.size()) +
                    extra[name])
          << prefix << name;
    }
  }
  EXPECT_EQ(combined->links_.size(), links);
}

TEST(DerivedChannels, TheCombinedUrdfParsesWithEveryLinkOfBothArmsPrefixedBelowWorld) {
  expectCombinedUrdf(Fixture("pairs/ur5_sawyer.yaml"));
  expectCombinedUrdf(Fixture("pairs/jaco7_pair.yaml"));  // the same robot twice: prefixes keep them apart
}

/// Each arm's own URDF (the /<arm>/robot_description parameters) names its links as that arm's transforms
/// name their frames, is rooted at the arm's prefixed root link (no world), and has a joint for every
/// transform between two of its links.
void expectArmUrdfsNameTheTransformsFrames(const char* pair_file) {
  Fixture f(pair_file, everyInput());
  std::mt19937_64 rng(2);
  for (int arm = 0; arm < 2; ++arm) {
    const std::string prefix = arm == 0 ? "manipulator/" : "camera_arm/";
    SCOPED_TRACE(std::string(pair_file) + " " + prefix);
    const RobotModel& model = arm == 0 ? f.pair.manipulator.model : f.pair.camera_arm.model;
    std::vector<DerivedMessage> out;
    feed(f.derived, "vpsc/joint_states", 1000,
         jointStateCdr(arm == 0 ? "manipulator" : "camera_arm", 5000000000ull, jointNames(model),
                       toStd(model.sampleConfiguration(rng))),
         &out);
    const auto transforms = onChannel(out, 0);
    ASSERT_EQ(transforms.size(), 1u) << f.derived.lastSkipReason();
    std::set<std::string> frames;
    std::set<std::pair<std::string, std::string>> edges;  // parent, child: both the arm's frames
    const Value decoded = decodeDerived(transforms[0]);
    for (const Value& t : decoded["transforms"].elements) {
      const std::string parent = t["parent_frame_id"].str(), child = t["child_frame_id"].str();
      const bool parent_ours = parent.rfind(prefix, 0) == 0, child_ours = child.rfind(prefix, 0) == 0;
      if (parent_ours) frames.insert(parent);
      if (child_ours) frames.insert(child);
      if (parent_ours && child_ours) edges.emplace(parent, child);
    }
    ASSERT_FALSE(frames.empty());

    const urdf::ModelInterfaceSharedPtr own = urdf::parseURDF(armUrdf(f.pair, arm));
    ASSERT_TRUE(own);
    ASSERT_TRUE(own->getRoot());
    const ArmFrameTree tree(arm == 0 ? f.pair.manipulator : f.pair.camera_arm,
                            prefix.substr(0, prefix.size() - 1));
    EXPECT_EQ(own->getRoot()->name, prefix + tree.rootLink());
    std::set<std::string> links;
    for (const auto& [name, link] : own->links_) links.insert(name);
    EXPECT_EQ(links, frames);
    std::set<std::pair<std::string, std::string>> joints;
    for (const auto& [name, joint] : own->joints_) {
      EXPECT_EQ(name.rfind(prefix, 0), 0u) << name;
      joints.emplace(joint->parent_link_name, joint->child_link_name);
    }
    EXPECT_EQ(joints, edges);
  }
}

TEST(DerivedChannels, EachArmsOwnUrdfNamesItsLinksAsThatArmsTransformsNameTheirFrames) {
  expectArmUrdfsNameTheTransformsFrames("pairs/ur5_sawyer.yaml");
  expectArmUrdfsNameTheTransformsFrames("pairs/jaco7_pair.yaml");
}

/// Feeds both arms at theta and returns the decoded arms and visibility updates.
std::pair<Value, Value> armsAndRays(Fixture& f, const Eigen::VectorXd& theta, uint64_t receive_ns) {
  std::vector<DerivedMessage> out;
  feed(f.derived, "vpsc/joint_states", receive_ns,
       jointStateCdr("manipulator", receive_ns, jointNames(f.pair.manipulator.model),
                     toStd(theta.head(f.pair.manipulatorDof()))),
       &out);
  out.clear();
  feed(f.derived, "vpsc/joint_states", receive_ns + 1,
       jointStateCdr("camera_arm", receive_ns + 1, jointNames(f.pair.camera_arm.model),
                     toStd(theta.tail(f.pair.cameraDof()))),
       &out);
  const auto arms = onChannel(out, 2), rays = onChannel(out, 4);
  if (arms.size() != 1 || rays.size() != 1)
    throw std::runtime_error("no arms/rays: " + f.derived.lastSkipReason());
  return {decodeDerived(arms[0]), decodeDerived(rays[0])};
}

std::string capsuleId(const DualArmKinematics& kin, int i) {
  const WorldCapsule& w = kin.capsules[static_cast<size_t>(i)];
  return std::string(w.arm == 0 ? "manipulator/" : "camera_arm/") +
         kin.model(w.arm).capsules()[w.model_index].link + "/capsule_" + std::to_string(w.model_index);
}

void expectColourFollowsClearance(const Value& e) {
  const std::string text = metadata(e, "clearance_m");
  const double clearance = text == "not checked" ? std::nan("") : std::stod(text);
  const Color expected = clearanceColour(clearance);
  for (const char* kind : {"spheres", "cylinders"}) {
    for (const Value& p : e[kind].elements) {
      // The metadata rounds to 0.1 mm; the colour's slope is 2 / kClearanceGreenM per m.
      EXPECT_NEAR(p["color"]["r"].number(), expected.r, 2e-3) << e["id"].str();
      EXPECT_NEAR(p["color"]["g"].number(), expected.g, 2e-3) << e["id"].str();
      EXPECT_NEAR(p["color"]["b"].number(), expected.b, 1e-12) << e["id"].str();
    }
  }
}

TEST(DerivedChannels, CapsuleColoursFollowClearanceAndACollisionIsRed) {
  Fixture f("pairs/ur5_sawyer.yaml", everyInput());
  DualArmKinematics kin(f.pair);
  const CollisionModel collision(kin, f.scene);

  // The task start: clear of everything; each capsule drawn where the kinematics puts it.
  const Eigen::VectorXd start = f.scene.taskStart(f.pair);
  kin.update(start);
  const auto [arms, rays] = armsAndRays(f, start, 1000);
  ASSERT_EQ(arms["entities"].size(), kin.capsules.size());
  for (int i = 0; i < int(kin.capsules.size()); ++i) {
    const Value* e = entityById(arms, capsuleId(kin, i));
    ASSERT_NE(e, nullptr) << capsuleId(kin, i);
    expectColourFollowsClearance(*e);
    const WorldCapsule& w = kin.capsules[size_t(i)];
    EXPECT_LT((poseOf((*e)["spheres"].at(0)["pose"]).translation() - w.a_W).norm(), 1e-12);
    EXPECT_NEAR((*e)["spheres"].at(0)["size"]["x"].number(), 2 * w.radius, 1e-12);
  }

  // The visibility rays: as many green as VisibilityChecker counts clear, the blocker named.
  const VisibilityChecker checker(kin, f.scene);
  const VisibilityReport report = checker.check(kin);
  const Value& r = rays["entities"].at(0);
  ASSERT_EQ(r["lines"].size(), f.pair.visibility_points_tip.size());
  int green = 0;
  for (const Value& l : r["lines"].elements)
    green += l["color"]["g"].number() > 0.5 && l["color"]["r"].number() < 0.5;
  EXPECT_EQ(green, report.clear_rays);
  EXPECT_EQ(metadata(r, "blocker"), checker.describeBlocker(kin, report));

  // Seeded random camera-arm configurations until the tool is in view but some ray is blocked: those rays
  // red, the others green, the first blocker named as VisibilityChecker names it.
  {
    std::mt19937_64 rng(11);
    bool found = false;
    for (int trial = 0; trial < 5000 && !found; ++trial) {
      Eigen::VectorXd theta = start;
      theta.tail(f.pair.cameraDof()) = f.pair.camera_arm.model.sampleConfiguration(rng);
      kin.update(theta);
      const VisibilityReport blocked = checker.check(kin);
      if (blocked.points_in_view != blocked.num_points || blocked.clear_rays == blocked.num_points) continue;
      found = true;
      const auto [blocked_arms, blocked_rays] = armsAndRays(f, theta, 50000 + uint64_t(trial) * 10);
      const Value& e = blocked_rays["entities"].at(0);
      int red = 0, clear = 0;
      for (const Value& l : e["lines"].elements) {
        red += l["color"]["r"].number() > 0.5 && l["color"]["g"].number() < 0.5;
        clear += l["color"]["g"].number() > 0.5 && l["color"]["r"].number() < 0.5;
      }
      EXPECT_EQ(clear, blocked.clear_rays);
      EXPECT_EQ(red, blocked.num_points - blocked.clear_rays);
      const std::string blocker = checker.describeBlocker(kin, blocked);
      EXPECT_EQ(metadata(e, "blocker"), blocker);
      ASSERT_EQ(e["texts"].size(), size_t(red));
      EXPECT_EQ(e["texts"].at(0)["text"].str(), "blocked by " + blocker);
    }
    EXPECT_TRUE(found) << "no seeded camera-arm configuration with a blocked ray";
  }

  // Seeded random configurations until one puts an arm into the scene by more than 1 cm.
  std::mt19937_64 rng(7);
  bool found = false;
  for (int trial = 0; trial < 2000 && !found; ++trial) {
    Eigen::VectorXd theta(f.pair.dof());
    theta << f.pair.manipulator.model.sampleConfiguration(rng),
        f.pair.camera_arm.model.sampleConfiguration(rng);
    kin.update(theta);
    const DistanceReport d = collision.distances(kin);
    if (!(d.min_arm_scene_m < -0.01)) continue;
    found = true;
    const auto [hit_arms, hit_rays] = armsAndRays(f, theta, 100000 + uint64_t(trial) * 10);
    const Value* e = entityById(hit_arms, capsuleId(kin, d.arm_scene_capsule));
    ASSERT_NE(e, nullptr);
    EXPECT_LE(std::stod(metadata(*e, "clearance_m")), d.min_arm_scene_m + 1e-4);
    for (const Value& p : (*e)["cylinders"].elements) {
      EXPECT_EQ(p["color"]["r"].number(), 1.0);
      EXPECT_EQ(p["color"]["g"].number(), 0.0);
    }
    for (const Value& other : hit_arms["entities"].elements) expectColourFollowsClearance(other);
  }
  EXPECT_TRUE(found) << "no seeded configuration in collision with the scene";
  EXPECT_EQ(f.derived.skippedMessages(), 0u) << f.derived.lastSkipReason();
}

/// A test image: a smooth colour gradient (JPEG keeps it close), each channel different.
std::string gradient(uint32_t width, uint32_t height, int channels, uint32_t step) {
  std::string data(size_t(step) * height, '\0');
  for (uint32_t v = 0; v < height; ++v) {
    for (uint32_t u = 0; u < width; ++u) {
      for (int c = 0; c < channels; ++c) {
        const double value = c == 0   ? 255.0 * u / width
                             : c == 1 ? 255.0 * v / height
                                      : 128.0 + 60.0 * std::sin(u * 0.02);
        data[size_t(v) * step + size_t(u) * size_t(channels) + size_t(c)] =
            static_cast<char>(static_cast<uint8_t>(value));
      }
    }
  }
  return data;
}

TEST(DerivedChannels, TheImageBecomesAJpegOfItsSizeAndPixelsWithAScaledCalibration) {
  for (const std::string encoding : {"bgr8", "rgb8", "mono8"}) {
    Fixture f("pairs/ur5_sawyer.yaml", everyInput());
    const int channels = encoding == "mono8" ? 1 : 3;
    const uint32_t width = 640, height = 360, step = width * uint32_t(channels) + 16;  // padded rows
    const std::string pixels = gradient(width, height, channels, step);
    std::vector<DerivedMessage> out;
    feed(f.derived, "vpsc/camera/image", 10,
         imageCdr(1700000000000000042ull, width, height, encoding, step, pixels), &out);
    ASSERT_EQ(out.size(), 2u) << encoding << ": " << f.derived.lastSkipReason();
    const Value image = decodeDerived(onChannel(out, 6).at(0));
    EXPECT_EQ(image["format"].str(), "jpeg");
    EXPECT_EQ(image["frame_id"].str(), "camera_optical");
    EXPECT_EQ(timeNs(image["timestamp"]), 1700000000000000042ull);
    const std::string& jpeg = image["data"].str();
    const cv::Mat decoded = cv::imdecode(std::vector<uchar>(jpeg.begin(), jpeg.end()),
                                         channels == 1 ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
    ASSERT_EQ(decoded.cols, int(width));
    ASSERT_EQ(decoded.rows, int(height));
    // Close to the pixels, in the image's own channel order (OpenCV decodes to BGR).
    double error = 0;
    for (uint32_t v = 0; v < height; ++v) {
      for (uint32_t u = 0; u < width; ++u) {
        for (int c = 0; c < channels; ++c) {
          const int decoded_channel = encoding == "rgb8" ? 2 - c : c;
          const double got = channels == 1 ? decoded.at<uint8_t>(int(v), int(u))
                                           : decoded.at<cv::Vec3b>(int(v), int(u))[decoded_channel];
          error +=
              std::abs(got - uint8_t(pixels[size_t(v) * step + size_t(u) * size_t(channels) + size_t(c)]));
        }
      }
    }
    EXPECT_LT(error / (width * height * uint32_t(channels)), 3.0) << encoding;

    const Value calibration = decodeDerived(onChannel(out, 7).at(0));
    EXPECT_EQ(timeNs(calibration["timestamp"]), 1700000000000000042ull);
    EXPECT_EQ(calibration["width"].number(), width);
    EXPECT_EQ(calibration["height"].number(), height);
    // The pair's camera is 1280x720: half the size, half the focal length, the centre at the image's.
    const double fpx = f.pair.camera_intrinsics.focalLengthPx() / 2;
    const std::vector<double> K = {fpx, 0, 320, 0, fpx, 180, 0, 0, 1};
    for (size_t k = 0; k < 9; ++k) EXPECT_DOUBLE_EQ(calibration["K"].at(k).number(), K[k]) << k;
  }
}

TEST(DerivedChannels, ImagesAreCompressedAtMostAtTheirRateOnTheReceiveClock) {
  DerivedChannelsOptions options;
  options.max_image_rate_hz = 10;  // one image per 100 ms
  Fixture f("pairs/ur5_sawyer.yaml", options);
  const std::string pixels = gradient(64, 48, 1, 64);
  int sent = 0;
  for (int k = 0; k < 30; ++k) {  // 30 images, 30 ms apart: at 0, 120, 240, ... 840 ms
    std::vector<DerivedMessage> out;
    feed(f.derived, "vpsc/camera/image", 1000000000ull + uint64_t(k) * 30000000ull,
         imageCdr(5, 64, 48, "mono8", 64, pixels), &out);
    sent += int(onChannel(out, 6).size());
    EXPECT_EQ(onChannel(out, 6).size(), onChannel(out, 7).size());  // a calibration with each image sent
  }
  EXPECT_EQ(sent, 8);
  EXPECT_EQ(f.derived.skippedMessages(), 0u);
}

TEST(DerivedChannels, LogsComeOnTheFirstStatusAndOnEveryChangeOnly) {
  Fixture f("pairs/ur5_sawyer.yaml");
  struct Step {
    std::string component;
    uint32_t level;
    std::string text;
    bool logs;
    LogLevel expected;
  };
  const std::vector<Step> steps = {
      {"vpsc-solver", 0, "running", true, LogLevel::kInfo},
      {"vpsc-solver", 0, "running", false, {}},
      {"vpsc-arbiter", 0, "running", true, LogLevel::kInfo},
      {"vpsc-solver", 1, "running", true, LogLevel::kWarning},
      {"vpsc-solver", 1, "running", false, {}},
      {"vpsc-solver", 1, "slow", true, LogLevel::kWarning},
      {"vpsc-solver", 2, "slow", true, LogLevel::kError},
      {"vpsc-arbiter", 0, "running", false, {}},
  };
  for (size_t k = 0; k < steps.size(); ++k) {
    std::vector<DerivedMessage> out;
    feed(f.derived, "vpsc/component_status", k,
         statusCdr(steps[k].component, 1000 + k, steps[k].level, steps[k].text), &out);
    ASSERT_EQ(out.size(), steps[k].logs ? 1u : 0u) << k;
    if (!steps[k].logs) continue;
    const Value log = decodeDerived(out[0]);
    EXPECT_EQ(log["name"].str(), steps[k].component);
    EXPECT_EQ(log["message"].str(), steps[k].text);
    EXPECT_EQ(log["level"].number(), double(static_cast<uint32_t>(steps[k].expected)));
    EXPECT_EQ(timeNs(log["timestamp"]), 1000 + k);
  }
}

TEST(DerivedChannels, BadInputsAreSkippedAndCountedNeverThrown) {
  Fixture f("pairs/ur5_sawyer.yaml", everyInput());
  const std::vector<std::string> ur5 = jointNames(f.pair.manipulator.model);
  const std::vector<double> q = toStd(f.pair.manipulator.start_configuration);
  std::vector<double> nan_q = q;
  nan_q[2] = std::nan("");
  const std::string good = jointStateCdr("manipulator", 1, ur5, q);
  std::vector<std::string> renamed = ur5;
  renamed[1] = "elbow";
  struct Bad {
    std::string topic, cdr, reason;
  };
  const std::vector<Bad> bad = {
      {"vpsc/joint_states",
       jointStateCdr("manipulator", 1, {ur5.begin(), ur5.end() - 1}, {q.begin(), q.end() - 1}),
       "5 joint positions"},
      {"vpsc/joint_states", jointStateCdr("left_arm", 1, ur5, q),
       "arm 'left_arm' is not in pair 'ur5_sawyer'"},
      {"vpsc/joint_states", jointStateCdr("manipulator", 1, ur5, nan_q), "position[2] is not finite"},
      {"vpsc/joint_states", jointStateCdr("manipulator", 1, renamed, q), "joint 1 is 'elbow'"},
      {"vpsc/joint_states", good.substr(0, good.size() / 2), "vpsc/joint_states: "},
      {"vpsc/camera/image", imageCdr(1, 4, 4, "yuv422", 8, std::string(32, '\0')), "encoding 'yuv422'"},
      {"vpsc/camera/image", imageCdr(1, 4, 4, "bgr8", 8, std::string(32, '\0')), "step 8 is less than"},
      {"vpsc/camera/image", imageCdr(1, 4, 4, "mono8", 4, std::string(15, '\0')), "15 data bytes"},
      {"vpsc/camera/image", imageCdr(1, 0, 4, "mono8", 4, ""), "image size 0x4"},
      {"vpsc/component_status", statusCdr("vpsc-solver", 1, 7, "x"), "vpsc/component_status: "},
  };
  uint64_t expected = 0;
  for (const Bad& b : bad) {
    std::vector<DerivedMessage> out;
    EXPECT_NO_THROW(feed(f.derived, b.topic, 5, b.cdr, &out));
    EXPECT_TRUE(out.empty()) << b.reason;
    EXPECT_EQ(f.derived.skippedMessages(), ++expected) << b.reason;
    EXPECT_NE(f.derived.lastSkipReason().find(b.reason), std::string::npos)
        << "wanted '" << b.reason << "' in: " << f.derived.lastSkipReason();
  }
  // A topic that is not an input is neither derived nor counted.
  std::vector<DerivedMessage> out;
  feed(f.derived, "vpsc/solver_status", 5, good, &out);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(f.derived.skippedMessages(), expected);
  // And a good message still works after all that.
  feed(f.derived, "vpsc/joint_states", 5, good, &out);
  EXPECT_EQ(out.size(), 1u) << f.derived.lastSkipReason();

  // Definitions without the input's type: skipped, naming the type.
  const Definitions other = Definitions::parse("module m { @final struct T { int32 x; }; };", "other.idl");
  DerivedChannels bare(f.pair, f.scene, other);
  out.clear();
  bare.onGraphMessage("vpsc/joint_states", 5, reinterpret_cast<const uint8_t*>(good.data()), good.size(),
                      &out);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(bare.skippedMessages(), 1u);
  EXPECT_NE(bare.lastSkipReason().find("vpsc_msgs::JointState"), std::string::npos) << bare.lastSkipReason();
}

TEST(DerivedChannels, OptionsOutOfRangeThrowNamingTheField) {
  const RobotPair pair = RobotPair::loadFile(test::paramsPath("pairs/ur5_sawyer.yaml"));
  const Scene scene = Scene::loadFile(test::paramsPath("scenes/box.yaml"));
  const auto expectThrow = [&](DerivedChannelsOptions o, const std::string& field) {
    try {
      DerivedChannels d(pair, scene, graphTypes(), o);
      ADD_FAILURE() << field << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  DerivedChannelsOptions o;
  o.jpeg_quality = 0;
  expectThrow(o, "jpeg_quality");
  o.jpeg_quality = 101;
  expectThrow(o, "jpeg_quality");
  o = {};
  o.max_image_rate_hz = -1;
  expectThrow(o, "max_image_rate_hz");
  o.max_image_rate_hz = std::nan("");
  expectThrow(o, "max_image_rate_hz");
  o = {};
  o.max_scene_rate_hz = std::numeric_limits<double>::infinity();
  expectThrow(o, "max_scene_rate_hz");
  o = {};
  o.jpeg_quality = 1;
  o.max_image_rate_hz = 0;
  o.max_scene_rate_hz = 1000;
  EXPECT_NO_THROW(DerivedChannels(pair, scene, graphTypes(), o));
}

}  // namespace
}  // namespace vpsc::foxglove
