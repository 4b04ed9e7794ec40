#include "steps.hpp"

#include <cstring>

#include "node.hpp"

namespace vpsc::node {

StepLog::StepLog(const dds::Participant& participant, const std::string& component, bool lockstep)
    : component_(component), lockstep_(lockstep), writer_(participant, dds::topics::kSteps) {
  if (lockstep) {
    lockstep_reader_ =
        std::make_unique<dds::Reader<vpsc_msgs_ComponentStep>>(participant, dds::topics::kLockstep);
  }
  copyString(step_.component_name, component);
  step_.inputs._buffer = inputs_;
  step_.inputs._maximum = vpsc_msgs_MAX_STEP_INPUTS;
  step_.inputs._release = false;
}

void StepLog::saw(const char* topic, const std::string& key, const vpsc_msgs_Time& stamp) {
  latest_[{topic, key}] = stamp;
}

void StepLog::begin(unsigned long long index, const vpsc_msgs_Time& stamp, double dt_s) {
  step_.index = index;
  fillHeader(step_.header, "", stamp);
  step_.dt_s = dt_s;
  step_.events = 0;
  step_.evaluation_limit = 0;
  step_.inputs._length = 0;
}

void StepLog::used(const char* topic, const std::string& key) {
  auto it = latest_.find({topic, key});
  if (it == latest_.end() || step_.inputs._length >= vpsc_msgs_MAX_STEP_INPUTS) return;
  vpsc_msgs_StepInput& in = inputs_[step_.inputs._length++];
  copyString(in.topic, topic);
  copyString(in.key, key);
  in.stamp = it->second;
}

bool StepLog::takeStep() {
  bool got = false;
  lockstep_reader_->take([&](const vpsc_msgs_ComponentStep& s, const dds_sample_info_t&) {
    if (got || component_ != s.component_name) return;  // one step at a time (the player waits for each)
    if (any_done_ && s.index == last_done_ && s.header.stamp.sec == step_.header.stamp.sec &&
        s.header.stamp.nanosec == step_.header.stamp.nanosec) {
      // A resend of the step just run: the player did not get the acknowledgement (written before this
      // process's writer had discovered the player's reader, say). Acknowledge it again, or it waits in vain.
      // (Same index, other stamp: another step -- a recording with a restarted component -- not a resend.)
      writer_.write(step_);
      return;
    }
    // An older resend, overtaken -- or a different step with an index already run, which this component
    // cannot replay in order: the player times out on it and says which step.
    if (any_done_ && s.index <= last_done_) return;
    if (s.inputs._length > vpsc_msgs_MAX_STEP_INPUTS) {
      warn("lockstep: step " + std::to_string(s.index) + " lists more than " +
           std::to_string(vpsc_msgs_MAX_STEP_INPUTS) + " inputs: ignored");
      return;
    }
    step_.index = s.index;
    step_.header = s.header;
    step_.dt_s = s.dt_s;
    step_.events = s.events;
    step_.evaluation_limit = s.evaluation_limit;
    step_.inputs._length = s.inputs._length;
    for (uint32_t i = 0; i < s.inputs._length; ++i) inputs_[i] = s.inputs._buffer[i];
    got = true;
  });
  return got;
}

bool StepLog::inputsArrived() const {
  for (uint32_t i = 0; i < step_.inputs._length; ++i) {
    auto it = latest_.find({inputs_[i].topic, inputs_[i].key});
    if (it == latest_.end() || it->second.sec != inputs_[i].stamp.sec ||
        it->second.nanosec != inputs_[i].stamp.nanosec) {
      return false;
    }
  }
  return true;
}

bool StepLog::listed(const char* topic, const std::string& key) const {
  for (uint32_t i = 0; i < step_.inputs._length; ++i) {
    if (std::strcmp(inputs_[i].topic, topic) == 0 && key == inputs_[i].key) return true;
  }
  return false;
}

void StepLog::publish() {
  writer_.write(step_);
  last_done_ = step_.index;
  any_done_ = true;
}

}  // namespace vpsc::node
