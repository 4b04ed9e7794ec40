// The console's status message (console_status.hpp).
#include "console_status.hpp"

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

namespace vpsc::console {

namespace {

using Json = nlohmann::ordered_json;

// A number from the graph: JSON has no NaN or infinity (nlohmann would write null anyway; said here).
Json number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

// ms since `received_s`, to 0.1 ms, never negative (a sample stamped after now_s by a caller's race is age 0).
Json ageMs(double received_s, double now_s) {
  const double ms = (now_s - received_s) * 1e3;
  if (!std::isfinite(ms)) return nullptr;
  return std::round(std::max(0.0, ms) * 10.0) / 10.0;
}

}  // namespace

const char* modeName(GraphView::Mode m) {
  switch (m) {
    case GraphView::Mode::kAuto: return "auto";
    case GraphView::Mode::kNudge: return "nudge";
    case GraphView::Mode::kExploration: return "exploration";
  }
  return "auto";
}

const char* gateStateName(GraphView::GateState s) {
  switch (s) {
    case GraphView::GateState::kWaiting: return "waiting";
    case GraphView::GateState::kForwarding: return "forwarding";
    case GraphView::GateState::kHolding: return "holding";
    case GraphView::GateState::kLatched: return "latched";
  }
  return "waiting";
}

const char* solverStateName(GraphView::SolverState s) {
  switch (s) {
    case GraphView::SolverState::kConverged: return "converged";
    case GraphView::SolverState::kBudgetExhausted: return "budget_exhausted";
    case GraphView::SolverState::kInvalidGoal: return "invalid_goal";
    case GraphView::SolverState::kOptimizerFailed: return "optimizer_failed";
    case GraphView::SolverState::kCollisionHeld: return "collision_held";
    case GraphView::SolverState::kInCollision: return "in_collision";
    case GraphView::SolverState::kWaiting: return "waiting";
    case GraphView::SolverState::kInputsStale: return "inputs_stale";
  }
  return "waiting";
}

const char* levelName(GraphView::Level l) {
  switch (l) {
    case GraphView::Level::kOk: return "ok";
    case GraphView::Level::kWarn: return "warn";
    case GraphView::Level::kError: return "error";
  }
  return "error";
}

void GraphView::setComponent(Component c) {
  for (Component& existing : components) {
    if (existing.name == c.name) {
      existing = std::move(c);
      return;
    }
  }
  components.push_back(std::move(c));
}

void GraphView::setEeGoal(EeGoal goal) {
  if (goal.source_stamp_ns == 0 && ee_goal) goal.source_stamp_ns = ee_goal->source_stamp_ns;
  ee_goal = goal;
}

std::string statusJson(const GraphView& view, const ConsoleCore& core, double now_s, int64_t wall_ns) {
  Json j = {{"op", "status"}, {"serverTimeNs", wall_ns}};

  j["mode"] = nullptr;
  if (view.mode) {
    j["mode"] = {{"mode", modeName(view.mode->mode)},
                 {"recovering", view.mode->recovering},
                 {"returning", view.mode->returning},
                 {"ageMs", ageMs(view.mode->received_s, now_s)}};
  }

  j["visibility"] = nullptr;
  if (view.visibility) {
    const GraphView::Visibility& v = *view.visibility;
    j["visibility"] = {{"visible", v.visible},           {"targetInView", v.target_in_view},
                       {"clearFraction", number(v.clear_fraction)}, {"blocker", v.blocker},
                       {"source", v.source},             {"ageMs", ageMs(v.received_s, now_s)}};
  }

  j["gate"] = nullptr;
  if (view.gate) {
    const GraphView::Gate& g = *view.gate;
    j["gate"] = {{"state", gateStateName(g.state)},
                 {"latched", g.latched},
                 {"sending", g.sending},
                 {"initialized", g.initialized},
                 {"holdingManipulator", g.holding_manipulator},
                 {"holdingCamera", g.holding_camera},
                 {"lastViolation", g.last_violation},
                 {"lastReason", g.last_reason},
                 {"forwarded", g.forwarded},
                 {"refused", g.refused},
                 {"ageMs", ageMs(g.received_s, now_s)}};
  }

  j["solver"] = nullptr;
  if (view.solver) {
    const GraphView::Solver& s = *view.solver;
    j["solver"] = {{"state", solverStateName(s.state)},  {"message", s.message},
                   {"solveMs", number(s.solve_ms)},       {"eeErrorM", number(s.ee_error_m)},
                   {"eeErrorRad", number(s.ee_error_rad)}, {"minClearanceM", number(s.min_clearance_m)},
                   {"ageMs", ageMs(s.received_s, now_s)}};
  }

  j["input"] = nullptr;
  if (view.ee_goal) {
    const GraphView::EeGoal& e = *view.ee_goal;
    // header.stamp - source_stamp: how old the operator's input was when the mapper made this goal (both on
    // the solver laptop's clock when the input came through this console or the bridge).
    const Json input_age = e.source_stamp_ns == 0
                               ? Json(nullptr)
                               : Json(std::round(static_cast<double>(e.stamp_ns - e.source_stamp_ns) / 1e5) / 10.0);
    j["input"] = {{"engaged", e.engaged}, {"inputAgeAtMapperMs", input_age}, {"ageMs", ageMs(e.received_s, now_s)}};
  }

  std::vector<const GraphView::Component*> components;
  for (const GraphView::Component& c : view.components) components.push_back(&c);
  std::sort(components.begin(), components.end(),
            [](const auto* a, const auto* b) { return a->name < b->name; });
  j["mapper"] = nullptr;
  Json list = Json::array();
  for (const GraphView::Component* c : components) {
    const Json entry = {{"name", c->name},
                        {"level", levelName(c->level)},
                        {"message", c->message},
                        {"ageMs", ageMs(c->received_s, now_s)}};
    if (c->name == kMapperComponent) {
      j["mapper"] = {{"level", entry["level"]}, {"message", entry["message"]}, {"ageMs", entry["ageMs"]}};
    }
    list.push_back(entry);
  }

  j["latency"] = nullptr;
  if (const auto l = core.latency(now_s)) {
    j["latency"] = {{"medianMs", number(l->median_ms)}, {"p99Ms", number(l->p99_ms)}, {"samples", l->samples}};
  }

  j["camera"] = nullptr;
  if (view.camera) {
    const GraphView::Camera& c = *view.camera;
    j["camera"] = {{"width", c.width},
                   {"height", c.height},
                   {"rateHz", number(c.rate_hz)},
                   {"ageMs", ageMs(c.received_s, now_s)}};
  }

  j["components"] = std::move(list);

  Json refused = Json::object();
  for (const auto& [kind, n] : core.refusalCounts()) refused[kind] = n;
  const auto controller = core.controller();
  j["console"] = {{"clients", core.clients()},
                  {"controller", controller ? Json(*controller) : Json(nullptr)},
                  {"accepted", core.accepted()},
                  {"refused", std::move(refused)}};
  return j.dump(-1, ' ', false, Json::error_handler_t::replace);
}

}  // namespace vpsc::console
