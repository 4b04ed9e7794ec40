// vpsc-input-mapper's DDS side: the readers, writers and listener around InputMapperCycle
// (solver/include/vpsc/input_mapper_cycle.hpp), which takes every decision; this turns messages into its
// inputs and its outputs into vpsc/ee_goal, vpsc/camera_nudge and vpsc/exploration, and gives it the clock.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>

#include "arms.hpp"
#include "node.hpp"
#include "vpsc/input_mapper_cycle.hpp"

namespace vpsc {

class InputMapperNode {
 public:
  /// Keeps a reference to pair (it must outlive it). Joins the DDS domain.
  InputMapperNode(const RobotPair& pair, const InputMapperNodeParams& params);
  ~InputMapperNode();
  InputMapperNode(const InputMapperNode&) = delete;
  InputMapperNode& operator=(const InputMapperNode&) = delete;
  /// Maps operator input until shutdown is requested; returns 0.
  int run();

 private:
  /// One step: the joint states, every operator sample waiting, the republish timer, the status. Runs on
  /// Cyclone's receive thread (the listener) for operator samples and on run()'s thread for the timer.
  void step();
  void publish(const MapperOutput& out, const vpsc_msgs_Time& source);
  double clock() const;  ///< s since the node started (the cycle's time)
  /// A data-available listener that steps `self` once it is armed.
  static dds_listener_t* makeListener(InputMapperNode* self);

  struct ListenerDeleter {
    void operator()(dds_listener_t* l) const { dds_delete_listener(l); }
  };

  const RobotPair& pair_;
  node::SteadyClock::time_point t0_;
  InputMapperCycle cycle_;
  dds::Participant participant_;
  node::StatusReporter status_;
  /// Operator samples are mapped on Cyclone's receive thread, in a data-available listener: one thread
  /// wake-up less per sample than waking run()'s thread (the mapping takes a few microseconds). The timer
  /// work runs under the same lock.
  std::mutex mutex_;
  /// The listener can fire as soon as the reader exists -- with an operator already streaming, before the
  /// node is constructed (calling an empty step aborted a restarted mapper under load). It steps only once
  /// armed; samples that arrived before wait in the reader for the next step.
  std::atomic<bool> armed_{false};
  bool ready_ = false;  ///< under mutex_: everything step() uses is constructed, and run() has not ended
  std::unique_ptr<dds_listener_t, ListenerDeleter> listener_;
  dds::Reader<vpsc_msgs_OperatorInput> operator_input_;
  dds::Reader<vpsc_msgs_JointState> joint_states_;
  dds::Writer<vpsc_msgs_EndEffectorGoal> ee_goal_;
  dds::Writer<vpsc_msgs_CameraNudge> nudge_;
  dds::Writer<vpsc_msgs_ExplorationCommand> exploration_;
  dds::WaitSet waitset_;  ///< the republish timer only
  node::JointStateCache measured_;
};

}  // namespace vpsc
