#include "vpsc/input_mapper_cycle.hpp"

#include <algorithm>
#include <cmath>

#include "vpsc/yaml_util.hpp"

namespace vpsc {

namespace {
/// The held goal is republished once operator samples have paused for this many periods (see step()).
constexpr double kRepublishAfterPeriods = 3.0;
/// The status says a second operator writer is being ignored for this long after its last sample: long
/// enough to be read on the monitor, short enough to clear soon after it stops.
constexpr double kIgnoredWriterNoticeS = 1.0;
}  // namespace

InputMapperNodeParams InputMapperNodeParams::fromYaml(const YamlMap& m) {
  m.allowOnly({"pair", "rate_hz", "input_timeout_s", "joint_state_timeout_s", "mapping"});
  InputMapperNodeParams p;
  p.rate_hz = m.number("rate_hz", 1.0, 1000.0, "Hz");
  p.input_timeout_s = m.number("input_timeout_s", 0.001, 10.0, "s");
  p.joint_state_timeout_s = m.number("joint_state_timeout_s", 0.001, 10.0, "s");
  p.mapping = InputMappingParams::fromYaml(m.map("mapping"));
  return p;
}

InputMapperCycle::InputMapperCycle(const RobotPair& pair, const InputMapperNodeParams& params, double start_s)
    : params_(params),
      mapper_(params.mapping),
      kin_(pair),
      period_s_(1.0 / params.rate_hz),
      next_republish_s_(start_s + period_s_) {}

bool InputMapperCycle::observeJoints(const Eigen::VectorXd& theta, double age_s) {
  mapped_this_step_ = false;
  joints_fresh_ = age_s <= params_.joint_state_timeout_s;
  if (!joints_fresh_) return false;
  kin_.update(theta);
  if (mapper_.initialized()) return false;
  EeGoal start;
  start.position_W = kin_.p_W_tip;
  start.orientation_W = Eigen::Quaterniond(kin_.R_W_tip);
  mapper_.reset(start);
  return true;
}

const MapperOutput* InputMapperCycle::onOperatorSample(const OperatorSample& sample, double now_s) {
  // One operator at a time: samples from a second writer are ignored until the first one has been silent
  // for input_timeout_s (two interleaved hands would look like tracking glitches).
  if (followed_writer_ != 0 && sample.writer != followed_writer_) {
    if (now_s - input_at_s_ <= params_.input_timeout_s) {
      ignored_at_s_ = now_s;
      return nullptr;
    }
    writer_switched_ = true;
  }
  // Input that went quiet disengages before the next sample is mapped, whether or not a step noticed the
  // timeout in between (the timer's step comes up to a period after it): mapped on the old clutch state, a
  // sample after a gap moved the goal by everything the hand -- or another operator's hand -- did meanwhile.
  const bool was_stale = now_s - input_at_s_ > params_.input_timeout_s;
  if (was_stale && mapper_.initialized() && mapper_.output().engaged) disengage();
  followed_writer_ = sample.writer;
  input_at_s_ = now_s;
  if (!mapper_.initialized()) return nullptr;
  MapperInput in;
  in.time_s = now_s;
  in.controllers[0] = sample.controllers[0];
  in.controllers[1] = sample.controllers[1];
  in.R_W_camera = kin_.R_W_camera;
  if (!joints_fresh_) in.controllers[0].tracking_valid = false;  // no camera frame to map into: hold
  mapped_this_step_ = true;
  return &mapper_.update(in);
}

MapperStepEnd InputMapperCycle::endStep(double now_s) {
  MapperStepEnd end;
  if (!mapper_.initialized()) {
    end.status = "waiting for joint states of both arms";
    return end;
  }
  const bool input_stale = now_s - input_at_s_ > params_.input_timeout_s;
  if (input_stale && mapper_.output().engaged) disengage();
  // Republish the held goal only once operator samples have paused for three periods: an extra goal just
  // before a real one would start the solver's cycle early and make the real one wait for the next.
  if (mapped_this_step_) {
    next_republish_s_ = now_s + kRepublishAfterPeriods * period_s_;
  } else if (now_s >= next_republish_s_) {
    end.republish = true;
    next_republish_s_ = std::max(next_republish_s_ + period_s_, now_s);
  }
  mapped_this_step_ = false;
  std::string why = input_stale ? "no operator input: EE goal held" : mapper_.output().status;
  if (why.empty() && now_s - ignored_at_s_ < kIgnoredWriterNoticeS) {
    why = "ignoring a second operator input writer";
  }
  if (!joints_fresh_) why = "joint states stale: EE goal held";
  end.warn = !why.empty();
  end.status = why.empty() ? (mapper_.output().engaged ? "engaged" : "clutch released") : why;
  return end;
}

void InputMapperCycle::disengage() {
  mapper_.update(
      MapperInput());  // both controllers invalid: the goal holds, the clutch must be pressed again
}

bool InputMapperCycle::takeWriterSwitch() {
  const bool switched = writer_switched_;
  writer_switched_ = false;
  return switched;
}

}  // namespace vpsc
