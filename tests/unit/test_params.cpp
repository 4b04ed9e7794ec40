// Strict loading of solver params, robot-pair files and scene files: the shipped files load, and every kind
// of mistake is an error that names the file, the key and what is valid.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "params_variant.hpp"
#include "test_support.hpp"
#include "vpsc/collision.hpp"
#include "vpsc/errors.hpp"
#include "vpsc/robot_pair.hpp"
#include "vpsc/scene.hpp"
#include "vpsc/solver_params.hpp"
#include "vpsc/yaml_util.hpp"

namespace vpsc {
namespace {

using test::paramsPath;

using test::expectError;
using test::readFile;
using test::writeVariant;

TEST(Params, ShippedFilesLoad) {
  const SolverParams p = SolverParams::loadFile(paramsPath("solver.yaml"));
  EXPECT_EQ(p.objectives.size(),
            16u);  // the paper's 13 terms, scene_occlusion, camera_position, camera_posture
  EXPECT_EQ(p.objectives.front().name, "ee_position");
  EXPECT_DOUBLE_EQ(p.objectives.front().weight, 15.0);
  EXPECT_EQ(p.objectives[9].name, "cone_outer");
  EXPECT_EQ(p.objectives[9].groove.d, 60);
  EXPECT_DOUBLE_EQ(p.objectives[9].groove.c, 1e14);
  EXPECT_DOUBLE_EQ(p.dt(), 1.0 / 125.0);
  for (const char* pair : {"pairs/ur5_sawyer.yaml", "pairs/jaco7_pair.yaml"}) {
    const RobotPair rp = RobotPair::loadFile(paramsPath(pair));
    EXPECT_GT(rp.dof(), 12);
  }
  const Scene s = Scene::loadFile(paramsPath("scenes/tabletop_occluder.yaml"));
  EXPECT_EQ(s.objects.size(), 4u);
}

TEST(Params, SolverParamsErrorsNameTheKey) {
  auto load = [](const std::string& p) { SolverParams::loadFile(p); };
  expectError("solver.yaml", "max_evaluations: 30", "max_evaluations: 0", load,
              {"max_evaluations", "out of range", "[1, 100000]"});
  expectError("solver.yaml", "update_rate_hz: 125", "update_rate_hz: fast", load,
              {"update_rate_hz", "expected a finite number", "'fast'"});
  expectError("solver.yaml", "time_budget_ms: 2.0", "time_budget_mss: 2.0", load,
              {"time_budget_mss", "unknown key", "time_budget_ms"});
  expectError("solver.yaml", "xtol_abs: 1.0e-5 ", "", load, {"xtol_abs", "required key is missing"});
  expectError("solver.yaml", "  ee_position: ", "  ee_positon: ", load,
              {"objectives.ee_positon", "unknown key", "ee_position, ee_orientation"});
  expectError("solver.yaml", "weight: 15.0", "weight: -1", load,
              {"objectives.ee_position.weight", "out of range"});
  expectError("solver.yaml", "{t: -3.0, d: 60,", "{t: -3.0, d: 60.5,", load,
              {"objectives.cone_outer.groove.d", "expected an integer", "'60.5'"});
  expectError("solver.yaml", "scene_margin_m: 0.05", "scene_margin_m: 0.05\n  extra: 1", load,
              {"collision.extra", "unknown key"});
}

TEST(Params, RobotPairErrorsNameTheKey) {
  auto load = [](const std::string& p) { RobotPair::loadFile(p); };
  expectError("pairs/ur5_sawyer.yaml", "manipulation_axis: [0.0, 0.0, 1.0]",
              "manipulation_axis: [0.0, 0.0, 2.0]", load, {"manipulator.manipulation_axis", "unit vector"});
  expectError("pairs/ur5_sawyer.yaml", "[-0.6526, -1.3353, 2.0379,", "[-0.6526, -1.3353, 3.5,", load,
              {"manipulator.start_configuration", "elbow_joint", "outside its limits"});
  expectError("pairs/ur5_sawyer.yaml", "[-0.6526, -1.3353, 2.0379, -2.9442, -1.1266, 1.0751]", "[0, 0, 0]",
              load, {"manipulator.start_configuration", "expected 6 joint values", "got 3"});
  expectError("pairs/ur5_sawyer.yaml", "tip_link: right_hand", "tip_link: right_palm", load,
              {"sawyer.urdf", "unknown link 'right_palm'"});
  expectError("pairs/ur5_sawyer.yaml", "urdf: ../robots/ur5.urdf", "urdf: ../robots/ur6.urdf", load,
              {"ur6.urdf", "cannot open URDF"});
  expectError("pairs/ur5_sawyer.yaml", "up_axis: [0.0, -1.0, 0.0]", "up_axis: [0.0, 0.0, 1.0]", load,
              {"camera_arm.camera.up_axis", "orthogonal to optical_axis"});
  expectError("pairs/ur5_sawyer.yaml", "occlusion_links: [upper_arm_link,", "occlusion_links: [elbow_link,",
              load, {"link 'elbow_link' is not on the chain"});
  expectError("pairs/ur5_sawyer.yaml", "    link: right_hand\n", "    link: right_hand\n    fov: 90\n", load,
              {"camera_arm.camera.fov", "unknown key"});
}

TEST(Params, CameraIntrinsicsAndVisibilityPoints) {
  const RobotPair rp = RobotPair::loadFile(paramsPath("pairs/ur5_sawyer.yaml"));
  EXPECT_EQ(rp.camera_intrinsics.width_px, 1280);
  EXPECT_EQ(rp.camera_intrinsics.height_px, 720);
  EXPECT_NEAR(rp.camera_intrinsics.diagonal_fov_rad, M_PI / 2, 1e-12);
  ASSERT_EQ(rp.visibility_points_tip.size(), 6u);
  EXPECT_TRUE(rp.visibility_points_tip[0].isApprox(rp.visual_target_tip));
  auto load = [](const std::string& p) { RobotPair::loadFile(p); };
  expectError("pairs/ur5_sawyer.yaml", "image_size: [1280, 720]", "image_size: [1280.5, 720]", load,
              {"camera_arm.camera.image_size", "whole numbers of pixels"});
  expectError("pairs/ur5_sawyer.yaml", "diagonal_fov_deg: 90.0", "diagonal_fov_deg: 180.0", load,
              {"camera_arm.camera.diagonal_fov_deg", "out of range"});
  expectError("pairs/ur5_sawyer.yaml", "0.0, 0.0, 0.03]", "0.0, 0.0]", load,
              {"manipulator.visibility_points", "a multiple of 3 numbers", "got 17 numbers"});
  expectError("pairs/ur5_sawyer.yaml", "0.0, 0.0, 0.03]", "0.0, 0.0, 3.0]", load,
              {"manipulator.visibility_points", "point 5 is more than 0.5 m"});
}

TEST(Params, EndEffectorMarkers) {
  const RobotPair rp = RobotPair::loadFile(paramsPath("pairs/ur5_sawyer.yaml"));
  EXPECT_EQ(rp.markers.dictionary, "DICT_4X4_50");
  EXPECT_DOUBLE_EQ(rp.markers.side_m, 0.04);
  ASSERT_EQ(rp.markers.placements.size(), 4u);
  // Marker 0: centre on the gripper's +x side, its face out along +x, its top edge towards the flange.
  const Eigen::Isometry3d& X = rp.markers.placements[0].X_tip_marker;
  EXPECT_TRUE(X.translation().isApprox(Eigen::Vector3d(0.046, 0.0, 0.065)));
  EXPECT_TRUE(X.linear().col(2).isApprox(Eigen::Vector3d::UnitX()));
  EXPECT_TRUE(X.linear().col(1).isApprox(-Eigen::Vector3d::UnitZ()));
  EXPECT_NEAR(X.linear().determinant(), 1.0, 1e-12);  // right-handed: x = y cross z
  auto load = [](const std::string& p) { RobotPair::loadFile(p); };
  const std::string m0 =
      "{id: 0, centre: [0.046, 0.0, 0.065], normal: [1.0, 0.0, 0.0], up: [0.0, 0.0, -1.0]}";
  expectError("pairs/ur5_sawyer.yaml", "{id: 1,", "{id: 0,", load,
              {"manipulator.markers.placements", "marker id 0 is placed twice"});
  expectError("pairs/ur5_sawyer.yaml", m0,
              "{id: 0, centre: [0.046, 0.0, 0.065], normal: [2.0, 0.0, 0.0], up: [0.0, 0.0, -1.0]}", load,
              {"normal", "must be a unit vector"});
  expectError("pairs/ur5_sawyer.yaml", m0,
              "{id: 0, centre: [0.046, 0.0, 0.065], normal: [1.0, 0.0, 0.0], up: [1.0, 0.0, 0.0]}", load,
              {"up", "must be orthogonal to normal"});
  expectError("pairs/ur5_sawyer.yaml", m0,
              "{id: 0, centre: [4.6, 0.0, 0.065], normal: [1.0, 0.0, 0.0], up: [0.0, 0.0, -1.0]}", load,
              {"centre", "more than 0.5 m from the tip link"});
  expectError("pairs/ur5_sawyer.yaml", "    side: 0.04 ", "    side: 4.0 ", load,
              {"manipulator.markers.side", "out of range"});
  expectError("pairs/ur5_sawyer.yaml", "    dictionary: DICT_4X4_50\n",
              "    dictionary: DICT_4X4_50\n    size: 2\n", load, {"manipulator.markers", "size"});
}

TEST(Params, AKeyThatIsNotANameIsAConfigError) {
  // Found by tests/fuzz (fuzz_params): yaml-cpp's conversion exception escaped the loaders.
  auto load = [](const std::string& p) { RobotPair::loadFile(p); };
  expectError("pairs/ur5_sawyer.yaml", "name: ur5_sawyer\n", "name: ur5_sawyer\n? [a, b]\n: 3\n", load,
              {"(top level)", "a key that is not a plain name (a list)"});
  expectError("pairs/ur5_sawyer.yaml", "{id: 2, centre:", "{id: 2,!centre:", load,
              {"manipulator.markers.placements", "a key that is not a plain name"});
}

/// Replaces `from` with `to` (which gives `key` twice) in a shipped file, loads it, and expects the
/// duplicate-key error: the file, the dotted key path `where`, and the lines of both occurrences of
/// `key + ":"` in `to`, counted in the changed file.
template <class Loader>
void expectDuplicateKey(const std::string& shipped, const std::string& from, const std::string& to,
                        Loader load, const std::string& key, const std::string& where) {
  const std::string original = readFile(paramsPath(shipped));
  const size_t at = original.find(from);
  ASSERT_NE(at, std::string::npos) << "'" << from << "' not in " << shipped;
  std::string text = original;
  text.replace(at, from.size(), to);
  const size_t first = to.find(key + ":"), second = to.rfind(key + ":");
  ASSERT_NE(first, second) << "'" << to << "' does not give '" << key << "' twice";
  auto lineAt = [&](size_t pos) { return 1 + std::count(text.begin(), text.begin() + pos, '\n'); };
  const long first_line = lineAt(at + first), second_line = lineAt(at + second);
  const std::string lines =
      first_line == second_line
          ? "twice on line " + std::to_string(first_line)
          : "at line " + std::to_string(first_line) + " and again at line " + std::to_string(second_line);
  const std::string path = writeVariant(text);
  try {
    load(path);
    ADD_FAILURE() << "expected a duplicate-key error after replacing '" << from << "' with '" << to << "'";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path + ": " + where + ": duplicate key '" + key + "'"), std::string::npos) << msg;
    EXPECT_NE(msg.find(lines), std::string::npos) << "'" << lines << "' not in: " << msg;
  }
  std::filesystem::remove(path);
}

TEST(Params, ADuplicateKeyIsAnErrorNamingItsTwoLines) {
  // yaml-cpp keeps the first of two equal keys and drops the second without a word: a second
  // update_rate_hz further down a file, added by someone who missed the first, would silently not apply.
  auto solver = [](const std::string& p) { SolverParams::loadFile(p); };
  auto pair = [](const std::string& p) { RobotPair::loadFile(p); };
  auto scene = [](const std::string& p) { Scene::loadFile(p); };
  // At the top level.
  expectDuplicateKey("solver.yaml", "update_rate_hz: 125", "update_rate_hz: 125\nupdate_rate_hz: 250", solver,
                     "update_rate_hz", "update_rate_hz");
  // Nested two maps deep, and in a flow map on one line.
  expectDuplicateKey("pairs/ur5_sawyer.yaml", "    diagonal_fov_deg: 90.0",
                     "    diagonal_fov_deg: 90.0\n    diagonal_fov_deg: 60.0", pair, "diagonal_fov_deg",
                     "camera_arm.camera.diagonal_fov_deg");
  expectDuplicateKey("pairs/ur5_sawyer.yaml", "base_pose_world: {xyz: [0.0, -1.0, 0.05],",
                     "base_pose_world: {xyz: [0.0, -1.0, 0.05], xyz: [0.0, 1.0, 0.05],", pair, "xyz",
                     "camera_arm.base_pose_world.xyz");
  // In a map that is an item of a sequence, block and flow style.
  expectDuplicateKey("scenes/tabletop_occluder.yaml", "    radius: 0.04\n",
                     "    radius: 0.04\n    radius: 0.4\n", scene, "radius", "objects[2].radius");
  expectDuplicateKey("pairs/ur5_sawyer.yaml", "{id: 1, centre:", "{id: 1, id: 5, centre:", pair, "id",
                     "manipulator.markers.placements[1].id");
}

/// Loads `text` with YamlMap::loadFile and expects a ConfigError starting with the file's path and
/// containing every fragment.
void expectYamlRefused(const std::string& text, const std::vector<std::string>& fragments) {
  const std::string path = writeVariant(text);
  try {
    YamlMap::loadFile(path);
    ADD_FAILURE() << "expected an error for:\n" << text;
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(path + ": ", 0), 0u) << msg;
    for (const auto& f : fragments)
      EXPECT_NE(msg.find(f), std::string::npos) << "'" << f << "' not in: " << msg;
  }
  std::filesystem::remove(path);
}

TEST(Params, AnAliasAsAKeyIsAnErrorNamingItsLine) {
  // yaml-cpp resolves an alias key to the key it refers to, so `*p : 17872` after `&p port: 17871` is a
  // second `port` that the node tree drops without a word (and the duplicate-key check saw no name to
  // compare).
  expectYamlRefused("name: bridge\n&p port: 17871\n*p : 17872\n",
                    {"(top level): line 3: an alias used as a key", "write the key out"});
  expectYamlRefused("outer:\n  &k a: 1\n  b: 2\n  *k : 3\n", {"outer: line 4: an alias used as a key"});
  // As a value an alias is fine.
  const std::string path = writeVariant("a: &v 3\nb: *v\n");
  EXPECT_EQ(YamlMap::loadFile(path).integer("b", 0, 10), 3);
  std::filesystem::remove(path);
}

TEST(Params, ASecondYamlDocumentIsAnErrorNamingWhereItStarts) {
  // yaml-cpp's Load reads the first document only: keys after a `---` (or after `...` and a new document)
  // would silently not apply.
  expectYamlRefused("a: 1\nb: 2\n---\nb: 3\n", {"line 3: a second YAML document", "one document"});
  expectYamlRefused("a: 1\n...\n\nb: 3\n", {"line 4: a second YAML document"});
  expectYamlRefused("a: 1\n---\n", {"line 2: a second YAML document"});
  // One document with its explicit start and end markers is fine.
  const std::string path = writeVariant("---\na: 1\n...\n");
  EXPECT_NO_THROW(YamlMap::loadFile(path));
  std::filesystem::remove(path);
}

TEST(Params, EveryShippedYamlFileHasNoDuplicateKey) {
  // Everything the components, tools and tests load: params files, scenes, pairs, scenarios, test data.
  int files = 0;
  for (const std::string& dir : {std::string(VPSC_PARAMS_DIR), std::string(VPSC_TEST_DATA_DIR)}) {
    for (const auto& entry : std::filesystem::recursive_directory_iterator(dir)) {
      if (entry.path().extension() != ".yaml") continue;
      ++files;
      EXPECT_NO_THROW(YamlMap::loadFile(entry.path().string())) << entry.path();
    }
  }
  EXPECT_GE(files, 30);
}

TEST(Params, TaskScenesHaveAConfigurationForEveryPair) {
  for (const char* name : {"refrigerator", "light_bulb", "box"}) {
    const Scene s = Scene::loadFile(paramsPath(std::string("scenes/") + name + ".yaml"));
    EXPECT_FALSE(s.notes.empty()) << name;
    EXPECT_NEAR(s.expected_view_direction.norm(), 1.0, 1e-9) << name;
    for (const char* pair : {"pairs/ur5_sawyer.yaml", "pairs/jaco7_pair.yaml"}) {
      const RobotPair rp = RobotPair::loadFile(paramsPath(pair));
      EXPECT_EQ(s.manipulatorConfiguration(rp).size(), rp.manipulatorDof()) << name << " " << pair;
    }
  }
  // A scene without one for the pair says which it has.
  const Scene table = Scene::loadFile(paramsPath("scenes/tabletop_occluder.yaml"));
  try {
    table.manipulatorConfiguration(RobotPair::loadFile(paramsPath("pairs/ur5_sawyer.yaml")));
    ADD_FAILURE() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("no entry for robot pair 'ur5_sawyer' (it has: none)"),
              std::string::npos)
        << e.what();
  }
  auto load = [](const std::string& p) {
    const Scene s = Scene::loadFile(p);
    s.manipulatorConfiguration(RobotPair::loadFile(paramsPath("pairs/ur5_sawyer.yaml")));
  };
  expectError("scenes/box.yaml", "ur5_sawyer: [-0.8523, -1.2302, 1.8299,",
              "ur5_sawyer: [-0.8523, -1.2302, 4.8299,", load,
              {"manipulator_configurations.ur5_sawyer", "elbow_joint", "outside its limits"});
  expectError("scenes/box.yaml", "expected_view_direction: [0.0, 0.0, 1.0]",
              "expected_view_direction: [0.0, 0.0, 2.0]", load, {"expected_view_direction", "unit vector"});
}

TEST(Params, TheLiveGraphStartsCollisionFreeInEveryScene) {
  // vpsc-robot-sim's default start (start: auto): the scene's configuration of each arm if it has one, else
  // the pair file's. It refuses a start in collision, so every shipped scene and pair must give a free one.
  for (const char* name : {"refrigerator", "light_bulb", "box", "tabletop_occluder"}) {
    const Scene s = Scene::loadFile(paramsPath(std::string("scenes/") + name + ".yaml"));
    for (const char* pair : {"pairs/ur5_sawyer.yaml", "pairs/jaco7_pair.yaml"}) {
      const RobotPair rp = RobotPair::loadFile(paramsPath(pair));
      Eigen::VectorXd theta = rp.startConfiguration();
      if (s.manipulator_configurations.count(rp.name))
        theta.head(rp.manipulatorDof()) = s.manipulatorConfiguration(rp);
      if (const auto q = s.cameraArmConfiguration(rp)) theta.tail(rp.cameraDof()) = *q;
      DualArmKinematics kin(rp);
      const CollisionModel collision(kin, s);
      kin.update(theta);
      const DistanceReport d = collision.distances(kin);
      EXPECT_FALSE(d.inCollision(0.0)) << name << " " << pair << ": " << collision.describe(kin, d);
    }
  }
  auto load = [](const std::string& p) {
    const Scene s = Scene::loadFile(p);
    s.cameraArmConfiguration(RobotPair::loadFile(paramsPath("pairs/ur5_sawyer.yaml")));
  };
  expectError("scenes/light_bulb.yaml", "ur5_sawyer: [-0.8534, -0.8378, 2.6667,",
              "ur5_sawyer: [-0.8534, -0.8378,", load, {"camera_arm_configurations.ur5_sawyer", "7"});
}

TEST(Params, SceneErrorsNameTheKey) {
  auto load = [](const std::string& p) { Scene::loadFile(p); };
  expectError("scenes/tabletop_occluder.yaml", "type: sphere", "type: cone", load,
              {"objects[3].type", "unknown object type 'cone'", "box, cylinder, sphere"});
  expectError("scenes/tabletop_occluder.yaml", "size: [0.12, 0.12, 0.30]", "size: [0.12, -0.12, 0.30]", load,
              {"objects[1].size", "(0, 100] m"});
  expectError("scenes/tabletop_occluder.yaml", "name: post", "name: table", load,
              {"objects[2].name", "duplicate"});
  expectError("scenes/tabletop_occluder.yaml", "radius: 0.04", "radius: 0.04\n    size: [1, 1, 1]", load,
              {"objects[2].size", "unknown key"});
  expectError("scenes/tabletop_occluder.yaml", "rpy: [0, 0, 0.3]", "rpy: [0, 0]", load,
              {"objects[1].pose.rpy", "expected 3 numbers, got 2"});
}

/// Every field of two SolverParams that differs (all but `file`, which names where each came from), by name
/// and both values; empty when they are the same.
std::vector<std::string> solverParamsDifferences(const SolverParams& a, const SolverParams& b) {
  std::vector<std::string> out;
  auto field = [&](const std::string& name, const auto& x, const auto& y) {
    if (x == y) return;
    std::ostringstream msg;
    msg << name << ": " << x << " vs " << y;
    out.push_back(msg.str());
  };
  field("update_rate_hz", a.update_rate_hz, b.update_rate_hz);
  field("max_evaluations", a.max_evaluations, b.max_evaluations);
  field("time_budget_ms", a.time_budget_ms, b.time_budget_ms);
  field("max_joint_acceleration_rad_s2", a.max_joint_acceleration_rad_s2, b.max_joint_acceleration_rad_s2);
  field("xtol_abs", a.xtol_abs, b.xtol_abs);
  field("xtol_rel", a.xtol_rel, b.xtol_rel);
  field("manipulability_min_manipulator", a.manipulability_min_manipulator, b.manipulability_min_manipulator);
  field("manipulability_min_camera_arm", a.manipulability_min_camera_arm, b.manipulability_min_camera_arm);
  field("collision_clearance_m", a.collision_clearance_m, b.collision_clearance_m);
  const ObjectiveTermParams &ta = a.terms, &tb = b.terms;
  field("terms.viewpoint.moves_manipulator", ta.viewpoint.moves_manipulator, tb.viewpoint.moves_manipulator);
  field("terms.collision.margins.arm_arm_m", ta.collision.margins.arm_arm_m, tb.collision.margins.arm_arm_m);
  field("terms.collision.margins.self_m", ta.collision.margins.self_m, tb.collision.margins.self_m);
  field("terms.collision.margins.scene_m", ta.collision.margins.scene_m, tb.collision.margins.scene_m);
  field("terms.collision.arm_collision_moves_manipulator", ta.collision.arm_collision_moves_manipulator,
        tb.collision.arm_collision_moves_manipulator);
  field("terms.look_at.ray_length_m", ta.look_at.ray_length_m, tb.look_at.ray_length_m);
  field("terms.occlusion.sigma_m", ta.occlusion.sigma_m, tb.occlusion.sigma_m);
  field("terms.occlusion.scene_margin_m", ta.occlusion.scene_margin_m, tb.occlusion.scene_margin_m);
  field("terms.nudge.gain_m", ta.nudge.gain_m, tb.nudge.gain_m);
  field("feedforward_max_speed_m_s", a.feedforward_max_speed_m_s, b.feedforward_max_speed_m_s);
  field("gradient_mode", static_cast<int>(a.gradient_mode), static_cast<int>(b.gradient_mode));
  field("objectives.size", a.objectives.size(), b.objectives.size());
  for (size_t i = 0; i < std::min(a.objectives.size(), b.objectives.size()); ++i) {
    const ObjectiveSettings &x = a.objectives[i], &y = b.objectives[i];
    const std::string at = "objectives[" + std::to_string(i) + "].";
    field(at + "name", x.name, y.name);
    field(at + "weight", x.weight, y.weight);
    field(at + "groove.t", x.groove.t, y.groove.t);
    field(at + "groove.d", x.groove.d, y.groove.d);
    field(at + "groove.c", x.groove.c, y.groove.c);
    field(at + "groove.f", x.groove.f, y.groove.f);
    field(at + "groove.g", x.groove.g, y.groove.g);
  }
  return out;
}

std::string joined(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

TEST(Params, AdcYamlExtendingSolverYamlLoadsAsTheFullFileDid) {
  // tests/data/params/adc_before_extends.yaml is params/adc.yaml as it was before it named solver.yaml as its
  // base: every key written out.
  const SolverParams before = SolverParams::loadFile(test::dataPath("params/adc_before_extends.yaml"));
  const SolverParams now = SolverParams::loadFile(paramsPath("adc.yaml"));
  EXPECT_EQ(joined(solverParamsDifferences(before, now)), "");
  EXPECT_EQ(now.file, paramsPath("adc.yaml"));
  // The comparison sees a difference where there is one: the two shipped sets differ in their objectives
  // only (and these are the fields that say so).
  const SolverParams vpsc = SolverParams::loadFile(paramsPath("solver.yaml"));
  const std::vector<std::string> differences = solverParamsDifferences(vpsc, now);
  ASSERT_FALSE(differences.empty());
  for (const std::string& d : differences)
    EXPECT_EQ(d.rfind("objectives", 0), 0u)
        << "solver.yaml and adc.yaml differ outside the objective set: " << d;
  SolverParams changed = now;
  changed.terms.nudge.gain_m += 0.01;
  ASSERT_EQ(solverParamsDifferences(now, changed).size(), 1u);
  EXPECT_EQ(solverParamsDifferences(now, changed)[0].rfind("terms.nudge.gain_m: ", 0), 0u);
}

/// A folder of params files for the `extends` tests, removed when done.
class ExtendsFolder {
 public:
  ExtendsFolder()
      : dir_(::testing::TempDir() + "vpsc_extends_" + std::to_string(::getpid()) + "_" +
             std::to_string(counter_++)) {
    std::filesystem::create_directories(dir_);
  }
  ~ExtendsFolder() { std::filesystem::remove_all(dir_); }
  /// Writes `text` to dir/name and returns its path.
  std::string write(const std::string& name, const std::string& text) const {
    const std::string path = dir_ + "/" + name;
    std::filesystem::create_directories(std::filesystem::path(path).parent_path());
    std::ofstream(path) << text;
    return path;
  }
  /// Writes params/solver.yaml with `from` replaced by `to` as dir/name.
  std::string writeSolverYaml(const std::string& name, const std::string& from = "",
                              const std::string& to = "") const {
    std::string text = readFile(paramsPath("solver.yaml"));
    if (!from.empty()) {
      const size_t at = text.find(from);
      EXPECT_NE(at, std::string::npos) << from;
      if (at != std::string::npos) text.replace(at, from.size(), to);
    }
    return write(name, text);
  }

 private:
  static inline int counter_ = 0;
  std::string dir_;
};

/// Loads `path` as solver params and expects a ConfigError with every fragment.
void expectSolverParamsError(const std::string& path, const std::vector<std::string>& fragments) {
  try {
    SolverParams::loadFile(path);
    ADD_FAILURE() << path << " loaded";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    for (const auto& f : fragments)
      EXPECT_NE(msg.find(f), std::string::npos) << "'" << f << "' not in: " << msg;
  }
}

TEST(Params, ExtendsReplacesTheBasesTopLevelKeysWhole) {
  const ExtendsFolder dir;
  const std::string base = dir.writeSolverYaml("base.yaml");
  const SolverParams from_base = SolverParams::loadFile(base);
  // A scalar and a section replaced; everything else is the base's.
  const std::string child =
      dir.write("variants/child.yaml", "extends: ../base.yaml\nmax_evaluations: 12\nnudge: {gain_m: 0.08}\n");
  const SolverParams p = SolverParams::loadFile(child);
  EXPECT_EQ(p.file, child);
  SolverParams expected = from_base;
  expected.max_evaluations = 12;
  expected.terms.nudge.gain_m = 0.08;
  EXPECT_EQ(joined(solverParamsDifferences(expected, p)), "");
  // A chain of three: the last file's keys win, then its base's, then the first base's.
  const std::string grandchild =
      dir.write("grandchild.yaml", "extends: variants/child.yaml\nmax_evaluations: 7\nxtol_abs: 1.0e-4\n");
  const SolverParams g = SolverParams::loadFile(grandchild);
  expected.max_evaluations = 7;
  expected.xtol_abs = 1e-4;
  EXPECT_EQ(joined(solverParamsDifferences(expected, g)), "");
  // A section is replaced, not merged: the child's collision map must give all of its keys.
  const std::string partial =
      dir.write("partial.yaml", "extends: base.yaml\ncollision: {arm_arm_margin_m: 0.2}\n");
  expectSolverParamsError(partial, {partial + ": collision.self_margin_m: required key is missing"});
}

TEST(Params, ExtendsErrorsNameTheFileThatHoldsTheValue) {
  const ExtendsFolder dir;
  // A bad value in the base: the base is named, not the file that extends it.
  const std::string bad_base =
      dir.writeSolverYaml("bad_base.yaml", "max_evaluations: 30", "max_evaluations: 0");
  const std::string child = dir.write("child.yaml", "extends: bad_base.yaml\nnudge: {gain_m: 0.08}\n");
  expectSolverParamsError(child, {bad_base + ": max_evaluations: value 0 is out of range"});
  const std::string bad_nested = dir.writeSolverYaml("bad_nested.yaml", "sigma_m: 0.2", "sigma_m: wide");
  expectSolverParamsError(dir.write("child2.yaml", "extends: bad_nested.yaml\n"),
                          {bad_nested + ": occlusion.sigma_m: expected a finite number, got 'wide'"});
  // A bad or unknown key in the extending file: that file is named.
  const std::string base = dir.writeSolverYaml("base.yaml");
  const std::string bad_child = dir.write("bad_child.yaml", "extends: base.yaml\nnudge: {gain_m: 2}\n");
  expectSolverParamsError(bad_child, {bad_child + ": nudge.gain_m: value 2 m is out of range"});
  const std::string unknown = dir.write("unknown.yaml", "extends: base.yaml\nmax_evaluation: 10\n");
  expectSolverParamsError(unknown, {unknown + ": max_evaluation: unknown key", "max_evaluations"});
  const std::string unknown_objective =
      dir.write("unknown_objective.yaml", "extends: base.yaml\nobjectives: {ee_positon: {weight: 1}}\n");
  expectSolverParamsError(unknown_objective, {unknown_objective + ": objectives.ee_positon: unknown key"});
  // A key that no file of the chain gives: the chain is named.
  const std::string lacking = dir.writeSolverYaml("lacking.yaml", "xtol_abs: 1.0e-5 ", "");
  const std::string lacking_child = dir.write("lacking_child.yaml", "extends: lacking.yaml\n");
  expectSolverParamsError(
      lacking_child, {lacking_child + ", which extends " + lacking + ": xtol_abs: required key is missing"});
}

TEST(Params, ExtendsRefusesACycleAMissingBaseAndABadValue) {
  const ExtendsFolder dir;
  const std::string self = dir.write("self.yaml", "extends: self.yaml\nmax_evaluations: 3\n");
  expectSolverParamsError(self, {self + ": extends: 'self.yaml'", "comes back to a file already in it"});
  const std::string a = dir.write("a.yaml", "extends: b.yaml\n");
  const std::string b = dir.write("b.yaml", "extends: sub/../a.yaml\n");
  expectSolverParamsError(
      a, {b + ": extends: 'sub/../a.yaml'", a + " -> " + b + " -> ", "may not extend itself"});
  const std::string missing = dir.write("missing.yaml", "extends: nope.yaml\n");
  expectSolverParamsError(missing, {missing + ": extends: 'nope.yaml': file not found"});
  for (const char* value : {"", "[a.yaml, b.yaml]", "{file: a.yaml}", "''"}) {
    const std::string bad = dir.write("bad_extends.yaml", std::string("extends: ") + value + "\n");
    expectSolverParamsError(bad, {bad + ": extends: expected the path of a base params file"});
  }
  // A folder is not a params file.
  const std::string folder = dir.write("folder.yaml", "extends: .\n");
  expectSolverParamsError(folder, {folder + ": extends: '.': file not found"});
}

TEST(Params, OnlySolverParamsFilesMayExtend) {
  // The other loaders read one file: `extends` there is an unknown key, not a silently ignored one.
  expectError("scenes/tabletop_occluder.yaml",
              "objects:", "extends: box.yaml\nobjects:", [](const std::string& p) { Scene::loadFile(p); },
              {"extends", "unknown key"});
}

TEST(Params, MissingAndMalformedFiles) {
  EXPECT_THROW(SolverParams::loadFile("/nonexistent/solver.yaml"), ConfigError);
  const std::string path = writeVariant("update_rate_hz: [1, 2\n");
  try {
    SolverParams::loadFile(path);
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("YAML syntax error"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

TEST(Scene, TaskStartIsThePairsStartWithTheScenesArmConfigurations) {
  const RobotPair pair = RobotPair::loadFile(paramsPath("pairs/ur5_sawyer.yaml"));
  const Scene box = Scene::loadFile(paramsPath("scenes/box.yaml"));
  const Eigen::VectorXd theta = box.taskStart(pair);
  ASSERT_EQ(theta.size(), pair.manipulatorDof() + pair.cameraDof());
  EXPECT_TRUE(theta.head(pair.manipulatorDof()).isApprox(box.manipulatorConfiguration(pair), 0.0));
  const auto camera = box.cameraArmConfiguration(pair);
  EXPECT_TRUE(theta.tail(pair.cameraDof()) ==
              (camera ? *camera : Eigen::VectorXd(pair.startConfiguration().tail(pair.cameraDof()))));
  Scene none = box;
  none.manipulator_configurations.clear();
  EXPECT_THROW(none.taskStart(pair), ConfigError);  // the task has no start for this pair: named, not guessed
}

}  // namespace
}  // namespace vpsc
