// The console's "status" message: what the graph says (filled by the node from its DDS readers, as plain
// values with the time it received each) and the console's own figures, as the JSON object every client gets
// at status_rate_hz (docs/components/console.md#status). DDS-free, no clock read. NOT thread-safe.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "console_core.hpp"

namespace vpsc::console {

/// The graph's last word on each topic the overlay shows. Each part is nullopt until its first sample;
/// `received_s` is when the node received it, on the monotonic clock that `now_s` is on. Enums are in the
/// graph's IDL order (idl/vpsc_msgs.idl), so the node converts them one to one.
struct GraphView {
  enum class Mode { kAuto, kNudge, kExploration };  ///< vpsc_msgs::ViewpointMode
  struct ModeState {                                 ///< vpsc/mode_state
    Mode mode = Mode::kAuto;
    bool recovering = false;
    bool returning = false;
    double received_s = 0.0;
  };
  struct Visibility {  ///< vpsc/visibility
    bool visible = false;
    bool target_in_view = false;
    double clear_fraction = 0.0;
    std::string blocker;
    std::string source;  ///< "ray_cast" or "aruco"
    double received_s = 0.0;
  };
  enum class GateState { kWaiting, kForwarding, kHolding, kLatched };  ///< vpsc_msgs::SafetyState
  struct Gate {                                                       ///< vpsc/safety_status
    GateState state = GateState::kWaiting;
    bool latched = false;
    bool sending = false;
    bool initialized = false;
    bool holding_manipulator = false;
    bool holding_camera = false;
    std::string last_violation;
    std::string last_reason;
    uint64_t forwarded = 0;
    uint64_t refused = 0;
    double received_s = 0.0;
  };
  enum class SolverState {  ///< vpsc_msgs::SolverState
    kConverged,
    kBudgetExhausted,
    kInvalidGoal,
    kOptimizerFailed,
    kCollisionHeld,
    kInCollision,
    kWaiting,
    kInputsStale
  };
  struct Solver {  ///< vpsc/solver_status
    SolverState state = SolverState::kWaiting;
    std::string message;
    double solve_ms = 0.0;
    double ee_error_m = 0.0;
    double ee_error_rad = 0.0;
    double min_clearance_m = 0.0;
    double received_s = 0.0;
  };
  struct EeGoal {  ///< vpsc/ee_goal
    bool engaged = false;
    int64_t stamp_ns = 0;         ///< header.stamp, ns since the Unix epoch
    /// The source_stamp of the newest goal that had one (a held goal republished without a source stamp
    /// keeps the previous one: the input behind it is that old); 0: no goal from operator input yet.
    int64_t source_stamp_ns = 0;
    double received_s = 0.0;
  };
  enum class Level { kOk, kWarn, kError };  ///< vpsc_msgs::StatusLevel
  struct Component {                        ///< vpsc/component_status, one per component_name
    std::string name;
    Level level = Level::kOk;
    std::string message;
    double received_s = 0.0;
  };
  struct Camera {  ///< vpsc/camera/image
    uint32_t width = 0;
    uint32_t height = 0;
    double rate_hz = 0.0;  ///< e.g. EventRate over the images received
    double received_s = 0.0;
  };

  std::optional<ModeState> mode;
  std::optional<Visibility> visibility;
  std::optional<Gate> gate;
  std::optional<Solver> solver;
  std::optional<EeGoal> ee_goal;
  std::optional<Camera> camera;
  /// Every component heard from, any order (the JSON lists them by name; "mapper" is the one named
  /// "vpsc-input-mapper"). The node replaces an entry when that component's status comes again.
  std::vector<Component> components;

  /// Replaces the entry named c.name or adds it.
  void setComponent(Component c);
  /// Takes a new vpsc/ee_goal sample. One without a source stamp (the mapper republishing its held goal while
  /// operator samples pause -- a browser timer's hiccup is enough) keeps the previous goal's: the newest
  /// input behind the goals is still that one, and its age at the mapper keeps growing, which is what the
  /// operator must see.
  void setEeGoal(EeGoal goal);
};

/// The name of the component whose status is the status' "mapper".
inline constexpr const char* kMapperComponent = "vpsc-input-mapper";

/// The status object (one text frame), exactly:
///   {"op":"status","serverTimeNs":wall_ns,
///    "mode":{"mode":"auto"|"nudge"|"exploration","recovering","returning","ageMs"} | null,
///    "visibility":{"visible","targetInView","clearFraction","blocker","source","ageMs"} | null,
///    "gate":{"state":"waiting"|"forwarding"|"holding"|"latched","latched","sending","initialized",
///            "holdingManipulator","holdingCamera","lastViolation","lastReason","forwarded","refused","ageMs"}
///           | null,
///    "solver":{"state":"converged"|...|"inputs_stale","message","solveMs","eeErrorM","eeErrorRad",
///              "minClearanceM","ageMs"} | null,
///    "input":{"engaged","inputAgeAtMapperMs" (header.stamp - source_stamp, ms; null without a source
///             stamp),"ageMs"} | null,
///    "mapper":{"level":"ok"|"warn"|"error","message","ageMs"} | null,
///    "latency":{"medianMs","p99Ms","samples"} | null   (core.latency(now_s)),
///    "camera":{"width","height","rateHz","ageMs"} | null,
///    "components":[{"name","level","message","ageMs"}, ...] (by name),
///    "console":{"clients","controller":N|null,"accepted","refused":{"<kind>":n,...}}}
/// ageMs = (now_s - received_s) * 1000, rounded to 0.1 ms (never negative). Non-finite numbers from the graph
/// go out as null (JSON has none). Strings with invalid UTF-8 have those bytes replaced (U+FFFD).
std::string statusJson(const GraphView& view, const ConsoleCore& core, double now_s, int64_t wall_ns);

const char* modeName(GraphView::Mode m);
const char* gateStateName(GraphView::GateState s);
const char* solverStateName(GraphView::SolverState s);
const char* levelName(GraphView::Level l);

}  // namespace vpsc::console
