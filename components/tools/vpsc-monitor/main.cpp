// vpsc-monitor: watches a running graph and reports on it -- a live status line (mode, visible, r_o, d,
// solve time, EE error, the safety gate's state), every component's warnings and errors as they change, and
// at the end a summary: time the end effector was visible, collisions (its own check of the measured joint
// states against the scene), solve time, EE error, the end-to-end latency from operator input to joint
// command, and the safety gate (its state, whether and why it latched, refusals by kind, deferred commands,
// implausible joint states, time per state). Only reads topics.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "arms.hpp"
#include "monitor_params.hpp"
#include "node.hpp"
#include "vpsc/cli.hpp"
#include "vpsc/collision.hpp"
#include "vpsc/scene.hpp"
#include "vpsc/statistics.hpp"

namespace {

using namespace vpsc;

struct Options {
  node::CommonOptions common;
  double duration_s = 0.0;   ///< 0: until Ctrl-C
  double deadline_ms = 8.0;  // a solve longer than one 125 Hz period delays the next operator sample
  std::string until_done, summary_file;
  bool quiet = false, objectives = false;
};

cli::Command commandLine(Options& o) {
  return node::commandLine(
      {"vpsc-monitor",
       "",
       "Live status line and end-of-run summary of a running graph. A component whose heartbeat stops for\n"
       "3 s is reported LOST (and 'back' when it returns).\n"
       "Params (params/nodes/monitor.yaml): pair, scene, collision_check_rate_hz, status_period_s.",
       {cli::number("--duration", "S", &o.duration_s, 0.0, 1e6, "s", "end after S seconds (0: on Ctrl-C)"),
        cli::text("--until-done", "COMPONENT", &o.until_done,
                  "end once COMPONENT (e.g. vpsc-operator-sim) reports 'done' -- or an error, or is lost (it "
                  "will never be done)"),
        cli::path("--summary", "FILE", &o.summary_file, "also write the end-of-run summary as YAML"),
        cli::flag("--quiet", &o.quiet, "no live status line"),
        cli::flag("--objectives", &o.objectives,
                  "add the four costliest solver terms (name=raw value) to the status line"),
        cli::number("--deadline-ms", "D", &o.deadline_ms, 0.01, 1e4, "ms",
                    "solves longer than this count as deadline misses (the default: one 125 Hz period)")}},
      node::kUsesPairAndScene, &o.common);
}

// The time between two visibility reports counts as observed (visible or hidden as the first said) up to this
// long; a longer gap -- the visibility node stopped or stalled -- counts only this much: nobody observed it.
constexpr double kLongestVisibilityGapS = 0.25;

/// Nearest-rank percentile; NaN (printed as such) when there are no values.
double percentile(const std::vector<double>& v, double p) {
  return vpsc::percentile(v, p, std::nan(""));
}

const char* modeName(vpsc_msgs_ViewpointMode m) {
  return m == vpsc_msgs_MODE_NUDGE ? "nudge" : m == vpsc_msgs_MODE_EXPLORATION ? "exploration" : "auto";
}

const char* safetyStateName(vpsc_msgs_SafetyState s) {
  switch (s) {
    case vpsc_msgs_SAFETY_WAITING:
      return "waiting";
    case vpsc_msgs_SAFETY_FORWARDING:
      return "forwarding";
    case vpsc_msgs_SAFETY_HOLDING:
      return "holding";
    case vpsc_msgs_SAFETY_LATCHED:
      return "latched";
  }
  return "unknown";
}

/// A YAML double-quoted scalar (reasons carry colons, quotes and brackets).
std::string yamlQuoted(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

/// The safety gate's refusals by kind, in the order of the IDL's SafetyRefusalCounts.
std::vector<std::pair<const char*, unsigned long long>> refusalsByKind(
    const vpsc_msgs_SafetyRefusalCounts& r) {
  return {{"not_finite", r.not_finite},   {"malformed", r.malformed},        {"wrong_size", r.wrong_size},
          {"joint_limit", r.joint_limit}, {"velocity", r.velocity},          {"acceleration", r.acceleration},
          {"cannot_stop", r.cannot_stop}, {"collision", r.collision},        {"stale", r.stale},
          {"rejoin", r.rejoin},           {"second_writer", r.second_writer}};
}

const char* solverStateName(vpsc_msgs_SolverState s) {
  switch (s) {
    case vpsc_msgs_SOLVER_CONVERGED:
      return "converged";
    case vpsc_msgs_SOLVER_BUDGET_EXHAUSTED:
      return "budget_exhausted";
    case vpsc_msgs_SOLVER_INVALID_GOAL:
      return "invalid_goal";
    case vpsc_msgs_SOLVER_OPTIMIZER_FAILED:
      return "optimizer_failed";
    case vpsc_msgs_SOLVER_COLLISION_HELD:
      return "collision_held";
    case vpsc_msgs_SOLVER_IN_COLLISION:
      return "in_collision";
    case vpsc_msgs_SOLVER_WAITING:
      return "waiting";
    case vpsc_msgs_SOLVER_INPUTS_STALE:
      return "inputs_stale";
  }
  return "unknown";
}

int run(const Options& options) {
  using node::SteadyClock;
  const double duration_s = options.duration_s, deadline_ms = options.deadline_ms;
  const std::string &until_done = options.until_done, &summary_file = options.summary_file;
  const bool quiet = options.quiet, objectives = options.objectives;
  const node::ParamsFile file(options.common);
  const MonitorNodeParams params = MonitorNodeParams::load(file.map());
  const double check_rate_hz = params.collision_check_rate_hz;
  const double status_period_s = params.status_period_s;
  const RobotPair pair = RobotPair::loadFile(file.pairFile());
  const Scene scene = Scene::loadFile(file.sceneFile());
  DualArmKinematics kin(pair);
  CollisionModel collision(kin, scene);

  dds::Participant participant;
  dds::Reader<vpsc_msgs_Visibility> visibility(participant, dds::topics::kVisibility);
  dds::Reader<vpsc_msgs_SolverStatus> solver_status(participant, dds::topics::kSolverStatus);
  dds::Reader<vpsc_msgs_ViewpointGoal> view_goals(participant, dds::topics::kViewpointGoal);
  dds::Reader<vpsc_msgs_JointCommand> commands(participant, dds::topics::kJointCommands);
  dds::Reader<vpsc_msgs_JointState> joint_states(participant, dds::topics::kJointStates);
  dds::Reader<vpsc_msgs_ComponentStatus> components(participant, dds::topics::kComponentStatus);
  dds::Reader<vpsc_msgs_SafetyStatus> safety(participant, dds::topics::kSafetyStatus);
  dds::WaitSet waitset(participant);
  waitset.attach(commands.condition());  // woken by each command: the latency is measured on arrival
  node::JointStateCache measured(pair);

  const auto t0 = SteadyClock::now();
  const bool tty = isatty(STDERR_FILENO) && !quiet;
  bool visible = false, have_visibility = false, in_collision = false, done = false;
  double visible_s = 0.0, observed_s = 0.0, hidden_run_s = 0.0, longest_hidden_s = 0.0;
  double visible_outside_exploration_s = 0.0, observed_outside_exploration_s = 0.0;
  SteadyClock::time_point last_visibility;
  long collisions = 0;
  double min_clearance = 1e9;
  std::string first_collision;
  std::vector<double> solve_ms, ee_error_mm, latency_ms;
  long over_deadline = 0;
  std::map<std::string, long> solver_states;
  std::map<std::string, double> mode_s;
  std::string mode = "-", solver_message, top_terms;
  double r_o = std::nan(""), d = std::nan(""), last_solve = std::nan(""), last_ee = std::nan("");
  bool recovering = false;
  std::map<std::string, std::string> component_message;
  std::map<std::string, int> component_level;
  // Heartbeats (1 Hz per component, receiver clock): three missed in a row report the component lost.
  constexpr double kHeartbeatLostS = 3.0;
  std::map<std::string, SteadyClock::time_point> last_heartbeat;
  std::map<std::string, int> component_pid;
  std::map<std::string, bool> component_lost;
  long losses = 0;
  std::vector<std::string> lost_names;
  // The safety gate: its latest status, time in each state, and whether (and why) it ever latched.
  bool gate_seen = false, gate_ever_latched = false;
  vpsc_msgs_SafetyStatus gate{};
  std::string gate_state = "-", gate_latch_reason;
  double gate_latched_at_s = 0.0;
  std::map<std::string, double> gate_state_s;
  auto last_gate_at = t0;
  auto last_check = t0, last_status = t0, last_mode_at = t0;
  std::string error;

  while (waitset.waitUntil(SteadyClock::now() + std::chrono::milliseconds(10))) {
    const auto now = SteadyClock::now();
    const double t = std::chrono::duration<double>(now - t0).count();
    visibility.take([&](const vpsc_msgs_Visibility& v, const dds_sample_info_t&) {
      if (have_visibility) {
        const double dt =
            std::min(std::chrono::duration<double>(now - last_visibility).count(), kLongestVisibilityGapS);
        observed_s += dt;
        if (visible) visible_s += dt;
        if (mode != "exploration") {  // looking away in exploration is the operator's choice
          observed_outside_exploration_s += dt;
          if (visible) visible_outside_exploration_s += dt;
        }
        hidden_run_s = visible ? 0.0 : hidden_run_s + dt;
        longest_hidden_s = std::max(longest_hidden_s, hidden_run_s);
      }
      have_visibility = true;
      last_visibility = now;
      visible = v.visible;
    });
    solver_status.take([&](const vpsc_msgs_SolverStatus& s, const dds_sample_info_t&) {
      ++solver_states[solverStateName(s.state)];
      solver_message = s.message;
      if (s.state == vpsc_msgs_SOLVER_WAITING || s.state == vpsc_msgs_SOLVER_INPUTS_STALE) return;
      solve_ms.push_back(s.solve_time_ms);
      if (s.solve_time_ms > deadline_ms) ++over_deadline;
      ee_error_mm.push_back(1000.0 * s.ee_position_error_m);
      last_solve = s.solve_time_ms;
      last_ee = 1000.0 * s.ee_position_error_m;
      if (objectives) {
        // The terms that cost most (weighted loss, highest first), each with its raw value chi.
        std::vector<std::pair<double, int>> terms;
        for (uint32_t i = 0; i < s.objectives._length; ++i)
          terms.emplace_back(s.objectives._buffer[i].weighted, static_cast<int>(i));
        std::sort(terms.rbegin(), terms.rend());
        std::ostringstream os;
        os.precision(3);
        for (size_t i = 0; i < terms.size() && i < 4; ++i)
          os << " " << s.objectives._buffer[terms[i].second].name << "="
             << s.objectives._buffer[terms[i].second].chi;
        top_terms = " |" + os.str();
      }
    });
    view_goals.take([&](const vpsc_msgs_ViewpointGoal& g, const dds_sample_info_t&) {
      r_o = g.outer_cone_rad;
      d = g.goal_distance_m;
      mode_s[mode] += std::chrono::duration<double>(now - last_mode_at).count();
      last_mode_at = now;
      mode = modeName(g.mode);
      recovering = g.recovering;
    });
    commands.take([&](const vpsc_msgs_JointCommand& c, const dds_sample_info_t&) {
      if (node::armFromKey(c.arm) != kManipulator || (c.source_stamp.sec == 0 && c.source_stamp.nanosec == 0))
        return;
      latency_ms.push_back(1e-6 * double(dds_time() - node::toNanoseconds(c.source_stamp)));
    });
    joint_states.take(
        [&](const vpsc_msgs_JointState& js, const dds_sample_info_t&) { measured.add(js, &error); });
    safety.take([&](const vpsc_msgs_SafetyStatus& s, const dds_sample_info_t&) {
      if (gate_seen) gate_state_s[gate_state] += std::chrono::duration<double>(now - last_gate_at).count();
      last_gate_at = now;
      gate_seen = true;
      gate = s;
      const std::string state = safetyStateName(s.state);
      if (s.latched && !gate_ever_latched) {
        gate_ever_latched = true;
        gate_latch_reason = s.last_reason;
        gate_latched_at_s = t;
      }
      if (state != gate_state && gate_state != "-" && (state == "latched" || gate_state == "latched")) {
        std::fprintf(stderr, "%s[%6.2f s] safety gate %s%s%s\n", tty ? "\r\033[K" : "", t,
                     state == "latched" ? "LATCHED: " : "unlatched (",
                     state == "latched" ? s.last_reason : state.c_str(), state == "latched" ? "" : ")");
      }
      gate_state = state;
    });
    components.take([&](const vpsc_msgs_ComponentStatus& s, const dds_sample_info_t&) {
      const std::string name = s.component_name;
      if (component_message[name] != s.message || component_level[name] != s.level) {
        if (s.level != vpsc_msgs_STATUS_OK) {
          std::fprintf(stderr, "%s[%6.2f s] %s %s: %s\n", tty ? "\r\033[K" : "", t, name.c_str(),
                       s.level == vpsc_msgs_STATUS_WARN ? "WARN" : "ERROR", s.message);
        }
        component_message[name] = s.message;
        component_level[name] = s.level;
      }
      if (!until_done.empty() && name == until_done) {
        if (std::string(s.message) == "done") done = true;
        if (s.level == vpsc_msgs_STATUS_ERROR) {  // it gave up: waiting on would only run out the duration
          done = true;
          std::fprintf(stderr, "%s[%6.2f s] %s failed: ending the run\n", tty ? "\r\033[K" : "", t,
                       name.c_str());
        }
      }
      last_heartbeat[name] = now;
      if (component_lost[name]) {
        std::fprintf(stderr, "%s[%6.2f s] %s back (pid %d)\n", tty ? "\r\033[K" : "", t, name.c_str(), s.pid);
        component_lost[name] = false;
      }
      component_pid[name] = s.pid;
    });
    for (const auto& [name, at] : last_heartbeat) {
      if (component_lost[name] || component_message[name] == "done") continue;
      const double silent_s = std::chrono::duration<double>(now - at).count();
      if (silent_s < kHeartbeatLostS) continue;
      component_lost[name] = true;
      ++losses;
      lost_names.push_back(name);
      std::fprintf(stderr, "%s[%6.2f s] %s LOST: no heartbeat for %.1f s (pid %d)\n", tty ? "\r\033[K" : "",
                   t, name.c_str(), silent_s, component_pid[name]);
      if (name == until_done) {
        done = true;
        std::fprintf(stderr, "%s[%6.2f s] %s will not report 'done': ending the run\n", tty ? "\r\033[K" : "",
                     t, name.c_str());
      }
    }
    if (measured.complete() &&
        std::chrono::duration<double>(now - last_check).count() >= 1.0 / check_rate_hz) {
      last_check = now;
      kin.update(measured.theta());
      const DistanceReport r = collision.distances(kin);
      min_clearance = std::min(min_clearance, r.minClearance());
      if (r.inCollision(0.0) && !in_collision) {
        ++collisions;
        if (first_collision.empty()) first_collision = collision.describe(kin, r);
      }
      in_collision = r.inCollision(0.0);
    }
    if (!quiet && std::chrono::duration<double>(now - last_status).count() >= status_period_s) {
      last_status = now;
      auto num = [](double v, int decimals) {  // "-" until a value arrived
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
        return std::isfinite(v) ? std::string(buf) : std::string("-");
      };
      std::string gate_text = gate_state == "latched" ? "LATCHED" : gate_state;
      if (gate_seen && gate.refused > 0) {
        gate_text += " (" + std::to_string(gate.refused) + " refused";
        for (const auto& [kind, n] : refusalsByKind(gate.refusals))
          if (n > 0) gate_text += ", " + std::string(kind) + " " + std::to_string(n);
        gate_text += ")";
      }
      if (gate_seen && gate.implausible_joint_states + gate.foreign_joint_states > 0) {
        gate_text += " (joint states not believed: " +
                     std::to_string(gate.implausible_joint_states + gate.foreign_joint_states) + ")";
      }
      std::fprintf(
          stderr,
          "%st %6.1f s | %-11s%s | visible %-3s | r_o %s d %s | solve %s ms | EE err %s mm | gate %s%s",
          tty ? "\r\033[K" : "", t, mode.c_str(), recovering ? " (recovering)" : "",
          have_visibility ? (visible ? "yes" : "no") : "-", num(r_o, 2).c_str(), num(d, 2).c_str(),
          num(last_solve, 2).c_str(), num(last_ee, 1).c_str(), gate_text.c_str(), top_terms.c_str());
      if (!tty) std::fprintf(stderr, "\n");
    }
    if (done || (duration_s > 0.0 && t >= duration_s)) break;
  }
  if (tty) std::fprintf(stderr, "\n");
  mode_s[mode] += std::chrono::duration<double>(SteadyClock::now() - last_mode_at).count();
  mode_s.erase("-");
  if (gate_seen)
    gate_state_s[gate_state] += std::chrono::duration<double>(SteadyClock::now() - last_gate_at).count();
  const double total_s = std::chrono::duration<double>(SteadyClock::now() - t0).count();

  std::ostringstream y;  // the summary as YAML: the same figures, machine-readable (tests read it)
  y.precision(6);
  y << "pair: " << pair.name << "\nscene: " << scene.name << "\nduration_s: " << total_s
    << "\nvisibility_observed_s: " << observed_s << "\nvisible_s: " << visible_s
    << "\nvisible_fraction: " << (observed_s > 0 ? visible_s / observed_s : 0.0)
    << "\nvisible_fraction_outside_exploration: "
    << (observed_outside_exploration_s > 0 ? visible_outside_exploration_s / observed_outside_exploration_s
                                           : 0.0)
    << "\nlongest_hidden_s: " << longest_hidden_s << "\ncollisions: " << collisions
    << "\nmin_clearance_m: " << (min_clearance < 1e8 ? min_clearance : -1.0)
    << "\nsolver_cycles: " << solve_ms.size() << "\nsolve_ms_median: " << percentile(solve_ms, 0.5)
    << "\nsolve_ms_p99: " << percentile(solve_ms, 0.99)
    << "\nsolve_ms_max: " << (solve_ms.empty() ? 0.0 : *std::max_element(solve_ms.begin(), solve_ms.end()))
    << "\ndeadline_ms: " << deadline_ms << "\nsolves_over_deadline: " << over_deadline
    << "\nee_error_mm_median: " << percentile(ee_error_mm, 0.5)
    << "\nee_error_mm_p95: " << percentile(ee_error_mm, 0.95) << "\nlatency_samples: " << latency_ms.size()
    << "\nlatency_ms_median: " << percentile(latency_ms, 0.5)
    << "\nlatency_ms_p99: " << percentile(latency_ms, 0.99) << "\nmode_s:";
  for (const auto& [name, s] : mode_s) y << "\n  " << name << ": " << s;
  y << "\ncomponents_lost: " << losses << "\nlost_components: [";
  for (size_t i = 0; i < lost_names.size(); ++i) y << (i ? ", " : "") << lost_names[i];
  y << "]";
  y << "\nsolver_states:";
  for (const auto& [name, n] : solver_states) y << "\n  " << name << ": " << n;
  y << "\nsafety_gate:\n  seen: " << (gate_seen ? "true" : "false") << "\n  final_state: " << gate_state
    << "\n  ever_latched: " << (gate_ever_latched ? "true" : "false")
    << "\n  latched_at_s: " << (gate_ever_latched ? gate_latched_at_s : -1.0)
    << "\n  latched_reason: " << yamlQuoted(gate_latch_reason) << "\n  forwarded: " << gate.forwarded
    << "\n  refused: " << gate.refused << "\n  refusals:";
  for (const auto& [kind, n] : refusalsByKind(gate.refusals)) y << "\n    " << kind << ": " << n;
  y << "\n  deferred: " << gate.deferred << "\n  implausible_joint_states: " << gate.implausible_joint_states
    << "\n  foreign_joint_states: " << gate.foreign_joint_states
    << "\n  tracking_latches: " << gate.tracking_latches << "\n  brake_dead_stops: " << gate.brake_dead_stops
    << "\n  state_s:";
  for (const auto& [state, s] : gate_state_s) y << "\n    " << state << ": " << s;
  y << "\n";
  if (!summary_file.empty()) {
    std::ofstream out(summary_file);
    out << y.str();
    if (!out) throw std::runtime_error("--summary: cannot write '" + summary_file + "'");
  }

  std::printf("\nvpsc run summary: %s in scene '%s', %.1f s\n", pair.name.c_str(), scene.name.c_str(),
              total_s);
  auto percent = [](double part, double whole) { return whole > 0 ? 100.0 * part / whole : 0.0; };
  std::printf(
      "  end effector visible   %.1f s of %.1f s (%.1f %%); outside exploration %.1f of %.1f s (%.1f %%)\n",
      visible_s, observed_s, percent(visible_s, observed_s), visible_outside_exploration_s,
      observed_outside_exploration_s, percent(visible_outside_exploration_s, observed_outside_exploration_s));
  std::printf("  longest hidden stretch %.1f s\n", longest_hidden_s);
  std::printf("  collisions             %ld (closest approach %.3f m)%s%s\n", collisions,
              min_clearance < 1e8 ? min_clearance : -1.0,
              first_collision.empty() ? "" : ", first: ", first_collision.c_str());
  std::printf("  solver                 %zu cycles, solve median %.2f ms, p99 %.2f ms\n", solve_ms.size(),
              percentile(solve_ms, 0.5), percentile(solve_ms, 0.99));
  std::printf("  EE error               median %.1f mm, p95 %.1f mm\n", percentile(ee_error_mm, 0.5),
              percentile(ee_error_mm, 0.95));
  std::printf(
      "  end-to-end latency     median %.2f ms, p99 %.2f ms (operator input -> joint command, %zu samples)\n",
      percentile(latency_ms, 0.5), percentile(latency_ms, 0.99), latency_ms.size());
  std::printf("  time per mode         ");
  for (const auto& [name, s] : mode_s) std::printf(" %s %.1f s", name.c_str(), s);
  std::printf("\n  solver states         ");
  for (const auto& [name, n] : solver_states) std::printf(" %s %ld", name.c_str(), n);
  if (!gate_seen) {
    std::printf("\n  safety gate            not seen (not in the graph?)\n");
  } else {
    std::printf("\n  safety gate            %s at the end; %s\n", gate_state.c_str(),
                gate_ever_latched ? ("LATCHED at " + std::to_string(gate_latched_at_s).substr(0, 6) +
                                     " s: " + gate_latch_reason)
                                        .c_str()
                                  : "never latched");
    std::printf("                         forwarded %llu, refused %llu", (unsigned long long)gate.forwarded,
                (unsigned long long)gate.refused);
    bool first = true;
    for (const auto& [kind, n] : refusalsByKind(gate.refusals)) {
      if (n == 0) continue;
      std::printf("%s%s %llu", first ? " (" : ", ", kind, (unsigned long long)n);
      first = false;
    }
    std::printf("%s, deferred %llu, implausible joint states %llu; time", first ? "" : ")",
                (unsigned long long)gate.deferred, (unsigned long long)gate.implausible_joint_states);
    for (const auto& [state, s] : gate_state_s) std::printf(" %s %.1f s", state.c_str(), s);
    std::printf("\n");
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  const cli::Command command = commandLine(options);
  return node::runMain("vpsc-monitor", cli::help(command),
                       [&] { return cli::parse(command, argc, argv) ? run(options) : 0; });
}
