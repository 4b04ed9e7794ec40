#include "vpsc/solver_params.hpp"

#include <algorithm>

#include "vpsc/errors.hpp"
#include "vpsc/objectives.hpp"
#include "vpsc/yaml_util.hpp"

namespace vpsc {

namespace {

// One loader per objective-term block (objective_params.hpp), each reading its section of the file.

/// The penalty margins of section `collision` (whose clearance_m is the solver's and read by the caller).
CollisionMargins loadCollisionMargins(const YamlMap& collision) {
  CollisionMargins m;
  m.arm_arm_m = collision.number("arm_arm_margin_m", 1e-3, 1.0, " m");
  m.self_m = collision.number("self_margin_m", 1e-3, 1.0, " m");
  m.scene_m = collision.number("scene_margin_m", 1e-3, 1.0, " m");
  return m;
}

LookAtParams loadLookAt(const YamlMap& look_at) {
  look_at.allowOnly({"ray_length_m"});
  LookAtParams p;
  p.ray_length_m = look_at.number("ray_length_m", 1.0, 1e4, " m");
  return p;
}

OcclusionParams loadOcclusion(const YamlMap& occlusion) {
  occlusion.allowOnly({"sigma_m", "scene_margin_m"});
  OcclusionParams p;
  p.sigma_m = occlusion.number("sigma_m", 1e-3, 10.0, " m");
  p.scene_margin_m = occlusion.number("scene_margin_m", 1e-3, 1.0, " m");
  return p;
}

NudgeParams loadNudge(const YamlMap& nudge) {
  nudge.allowOnly({"gain_m"});
  NudgeParams p;
  p.gain_m = nudge.number("gain_m", 0.0, 1.0, " m");
  return p;
}

}  // namespace

SolverParams SolverParams::loadFile(const std::string& path) {
  // `extends` lets a variant (params/adc.yaml) name solver.yaml as its base and give only what differs.
  const YamlMap root = YamlMap::loadFileWithExtends(path);
  root.allowOnly({"update_rate_hz", "max_evaluations", "time_budget_ms", "max_joint_acceleration_rad_s2",
                  "xtol_abs", "xtol_rel", "manipulability_min", "collision", "look_at", "occlusion", "nudge",
                  "viewpoint_moves_manipulator", "arm_collision_moves_manipulator",
                  "feedforward_max_speed_m_s", "objectives"});
  SolverParams p;
  p.file = path;
  p.update_rate_hz = root.number("update_rate_hz", 1.0, 10000.0, " Hz");
  p.max_evaluations = root.integer("max_evaluations", 1, 100000);
  p.time_budget_ms = root.number("time_budget_ms", 0.01, 10000.0, " ms");
  p.max_joint_acceleration_rad_s2 = root.number("max_joint_acceleration_rad_s2", 0.1, 1e5, " rad/s^2");
  p.xtol_abs = root.number("xtol_abs", 0.0, 1.0, " rad");
  p.xtol_rel = root.number("xtol_rel", 0.0, 1.0);

  const YamlMap manip = root.map("manipulability_min");
  manip.allowOnly({"manipulator", "camera_arm"});
  p.manipulability_min_manipulator = manip.number("manipulator", 0.0, 1.0);
  p.manipulability_min_camera_arm = manip.number("camera_arm", 0.0, 1.0);

  const YamlMap coll = root.map("collision");
  coll.allowOnly({"arm_arm_margin_m", "self_margin_m", "scene_margin_m", "clearance_m"});
  p.terms.collision.margins = loadCollisionMargins(coll);
  const CollisionMargins& m = p.terms.collision.margins;
  p.collision_clearance_m =
      coll.number("clearance_m", -0.05, std::min({m.arm_arm_m, m.self_m, m.scene_m}), " m");
  p.terms.look_at = loadLookAt(root.map("look_at"));
  p.terms.occlusion = loadOcclusion(root.map("occlusion"));
  p.terms.nudge = loadNudge(root.map("nudge"));
  p.terms.viewpoint.moves_manipulator = root.boolean("viewpoint_moves_manipulator");
  p.terms.collision.arm_collision_moves_manipulator = root.boolean("arm_collision_moves_manipulator");
  p.feedforward_max_speed_m_s = root.number("feedforward_max_speed_m_s", 0.0, 10.0, " m/s");

  const YamlMap objs = root.map("objectives");
  const auto& registered = registeredObjectiveNames();
  const std::vector<std::string> listed = objs.keys();
  if (listed.empty()) throw ConfigError(objs.where() + ": at least one objective is required");
  objs.allowOnly(registered);
  // Keep the registry's (the paper's) order whatever the file's order.
  for (const auto& name : registered) {
    if (std::find(listed.begin(), listed.end(), name) == listed.end()) continue;
    const YamlMap o = objs.map(name);
    o.allowOnly({"weight", "groove"});
    ObjectiveSettings s;
    s.name = name;
    s.weight = o.number("weight", 0.0, 1e6);
    const YamlMap g = o.map("groove");
    g.allowOnly({"t", "d", "c", "f", "g"});
    s.groove.t = g.number("t", -1e3, 1e3);
    s.groove.d = g.integer("d", 1, 100);
    s.groove.c = g.number("c", 1e-9, 1e20);
    s.groove.f = g.number("f", 0.0, 1e6);
    s.groove.g = g.integer("g", 1, 100);
    p.objectives.push_back(s);
  }
  return p;
}

}  // namespace vpsc
