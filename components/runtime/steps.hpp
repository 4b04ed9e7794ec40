// Deterministic replay for the components whose outputs depend on timing (vpsc-solver, vpsc-arbiter).
// In normal operation a component tells StepLog, every cycle, which input samples it used (those it judged
// fresh, by stamp) and the timing-dependent decisions it took, and StepLog publishes that as a
// vpsc_msgs::ComponentStep on vpsc/steps -- recorded with everything else. Started with --lockstep, the
// component instead waits for ComponentSteps on vpsc/lockstep (vpsc-bag play --lockstep sends the recorded
// ones), waits until it holds exactly the listed input samples, runs that cycle with the recorded cycle time,
// stamp and decisions, and publishes the same step on vpsc/steps as its acknowledgement.
#pragma once

#include <chrono>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>

#include "dds.hpp"

namespace vpsc::node {

class StepLog {
 public:
  StepLog(const dds::Participant& participant, const std::string& component, bool lockstep);
  bool lockstep() const { return lockstep_; }

  /// Every input sample the component takes: its latest stamp per (topic, key).
  void saw(const char* topic, const std::string& key, const vpsc_msgs_Time& stamp);

  // ---- normal operation ----
  /// Starts the record of cycle `index`: outputs stamped `stamp`, cycle time dt_s.
  void begin(unsigned long long index, const vpsc_msgs_Time& stamp, double dt_s);
  /// The latest sample of (topic, key) was used (it was fresh).
  void used(const char* topic, const std::string& key = "");
  void setEvents(uint32_t events) { step_.events = events; }
  void setEvaluationLimit(uint32_t n) { step_.evaluation_limit = n; }

  // ---- lockstep ----
  /// The condition to attach to the component's waitset (triggers when a step arrives).
  dds_entity_t condition() const { return lockstep_reader_->condition(); }
  /// Waits for the next step for this component and then until take_inputs() has delivered every sample
  /// it lists; a resend of the step last published is acknowledged again (its acknowledgement was lost).
  /// False on shutdown. Throws if the inputs do not arrive within `input_timeout_s` (the player resends them,
  /// so this means the player is gone or the recording and the component disagree).
  template <class TakeInputs>
  bool next(dds::WaitSet& waitset, TakeInputs&& take_inputs, double input_timeout_s = 30.0);
  /// Whether the current step lists (topic, key): in lockstep, "the input was fresh".
  bool listed(const char* topic, const std::string& key = "") const;
  uint32_t events() const { return step_.events; }
  uint32_t evaluationLimit() const { return step_.evaluation_limit; }
  unsigned long long index() const { return step_.index; }
  double dtSeconds() const { return step_.dt_s; }
  vpsc_msgs_Time stamp() const { return step_.header.stamp; }

  /// Publishes the current step (normal: the record; lockstep: the acknowledgement).
  void publish();

 private:
  bool takeStep();
  bool inputsArrived() const;

  std::string component_;
  bool lockstep_;
  dds::Writer<vpsc_msgs_ComponentStep> writer_;
  std::unique_ptr<dds::Reader<vpsc_msgs_ComponentStep>> lockstep_reader_;
  vpsc_msgs_ComponentStep step_{};
  vpsc_msgs_StepInput inputs_[vpsc_msgs_MAX_STEP_INPUTS]{};
  bool has_step_ = false;
  unsigned long long last_done_ = 0;
  bool any_done_ = false;
  std::map<std::pair<std::string, std::string>, vpsc_msgs_Time> latest_;
};

template <class TakeInputs>
bool StepLog::next(dds::WaitSet& waitset, TakeInputs&& take_inputs, double input_timeout_s) {
  using Clock = std::chrono::steady_clock;
  while (!takeStep()) {
    if (!waitset.waitUntil(Clock::now() + std::chrono::milliseconds(100))) return false;
    take_inputs();
  }
  const auto give_up = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double>(input_timeout_s));
  for (;;) {
    take_inputs();
    if (inputsArrived()) return true;
    if (Clock::now() > give_up) {
      throw std::runtime_error("lockstep: the inputs of step " + std::to_string(step_.index) +
                               " did not arrive within " + std::to_string(int(input_timeout_s)) + " s");
    }
    if (!waitset.waitUntil(Clock::now() + std::chrono::milliseconds(2))) return false;
  }
}

}  // namespace vpsc::node
