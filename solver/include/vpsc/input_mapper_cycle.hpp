// What vpsc-input-mapper decides around InputMapper, DDS-free: one operator at a time (a second writer is
// ignored while the followed one is fresh), the EE goal's start at the measured manipulator pose, no camera
// frame without fresh joint states (hold), operator input gone quiet (disengage, hold), when the held goal is
// republished, and what the status says. It never reads a clock: every call takes the mapper's time (s,
// monotonic) from its caller. The node (components/vpsc-input-mapper) turns messages into its inputs and its
// outputs into messages.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <string>

#include "vpsc/dual_arm.hpp"
#include "vpsc/input_mapping.hpp"
#include "vpsc/robot_pair.hpp"

namespace vpsc {

class YamlMap;

/// params/nodes/input-mapper.yaml (`pair` is the node's: a path, resolved by the node).
struct InputMapperNodeParams {
  /// While operator samples pause (three periods), the held EE goal is republished this often (Hz).
  double rate_hz = 125.0;
  /// No operator sample for this long (s, the mapper's clock): disengage and hold; another writer may be
  /// followed.
  double input_timeout_s = 0.25;
  /// Joint states older than this (s): no camera frame to map into, the goal holds.
  double joint_state_timeout_s = 0.2;
  InputMappingParams mapping;
  /// Every key, each checked against its range; an unknown, missing or out-of-range one throws ConfigError
  /// naming the file, the key, the value and what is valid.
  static InputMapperNodeParams fromYaml(const YamlMap& map);
};

/// One vpsc/operator_input sample as the node read it.
struct OperatorSample {
  ControllerSample controllers[2];  ///< [0] manipulator hand, [1] camera hand
  std::uint64_t writer = 1;         ///< DDS publication handle, nonzero
};

/// What a step ends with.
struct MapperStepEnd {
  /// The held goal is due again (operator samples paused): publish output() without a source stamp.
  bool republish = false;
  /// The component status: a warning (else OK) and its text.
  bool warn = true;
  std::string status;
};

class InputMapperCycle {
 public:
  /// Keeps a reference to pair (it must outlive it). The first republish is due a period after start_s.
  InputMapperCycle(const RobotPair& pair, const InputMapperNodeParams& params, double start_s = 0.0);

  /// The start of a step (each operator sample's arrival, or the republish timer): the latest measured
  /// configuration [manipulator; camera arm] (rad) and how old the older arm's sample is (s; inf before both
  /// arrived). Fresh ones give the camera frame; the first fresh ones start the EE goal at the manipulator.
  /// Returns whether the EE goal started now.
  bool observeJoints(const Eigen::VectorXd& theta, double age_s);
  /// An operator sample received at now_s. Returns the output to publish at once, or nullptr: from a second
  /// writer while the followed one is fresh (ignored), or before the goal has started. After input_timeout_s
  /// without samples it first disengages (as endStep() would have), so the gap never moves the goal.
  const MapperOutput* onOperatorSample(const OperatorSample& sample, double now_s);
  /// After the step's samples: input gone quiet disengages; whether the held goal is due again; the status.
  MapperStepEnd endStep(double now_s);
  /// When the held goal is next due (the node's timer wakes then).
  double nextRepublishS() const { return next_republish_s_; }

  const MapperOutput& output() const { return mapper_.output(); }
  bool started() const { return mapper_.initialized(); }
  /// The followed writer changed (the previous one went silent) since the last call.
  bool takeWriterSwitch();
  const InputMapperNodeParams& params() const { return params_; }

 private:
  /// Operator input lost: the goal holds where it is and the clutch must be pressed again.
  void disengage();

  InputMapperNodeParams params_;
  InputMapper mapper_;
  DualArmKinematics kin_;
  double period_s_;
  bool joints_fresh_ = false;
  bool mapped_this_step_ = false;
  std::uint64_t followed_writer_ = 0;  ///< 0: none yet
  bool writer_switched_ = false;
  double input_at_s_ = -std::numeric_limits<double>::infinity();
  double ignored_at_s_ = -std::numeric_limits<double>::infinity();
  double next_republish_s_;
};

}  // namespace vpsc
