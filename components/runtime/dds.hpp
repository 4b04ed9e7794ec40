// Thin RAII C++ over the Cyclone DDS C API (0.10): participant, topic, reader, writer, waitset, and a
// shutdown guard condition that SIGINT/SIGTERM trigger. Every `< 0` return becomes a DdsError naming the call
// and Cyclone's return code; entities are deleted when their owner goes (deleting a participant deletes its
// children, so members are declared after the participant they belong to).
#pragma once

#include <dds/dds.h>

#include <chrono>
#include <stdexcept>
#include <string>
#include <utility>

#include "topics.hpp"

namespace vpsc::dds {

struct DdsError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Throws DdsError("what: <Cyclone's message>") for a negative return code; returns rc otherwise.
inline dds_return_t check(dds_return_t rc, const std::string& what) {
  if (rc < 0) throw DdsError(what + ": " + dds_strretcode(-rc));
  return rc;
}

/// Owns one entity handle; move-only.
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t e) : e_(e) {}
  ~Entity() { reset(); }
  Entity(Entity&& o) noexcept : e_(std::exchange(o.e_, 0)) {}
  Entity& operator=(Entity&& o) noexcept {
    if (this != &o) {
      reset();
      e_ = std::exchange(o.e_, 0);
    }
    return *this;
  }
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  dds_entity_t get() const { return e_; }
  void reset() {
    if (e_ > 0) dds_delete(e_);
    e_ = 0;
  }

 private:
  dds_entity_t e_ = 0;
};

/// A QoS object for one topic's profile (topics.hpp: kControlStream, kLatched, kStatus).
class Qos {
 public:
  explicit Qos(QosProfile profile);
  ~Qos() { dds_delete_qos(q_); }
  Qos(const Qos&) = delete;
  Qos& operator=(const Qos&) = delete;
  const dds_qos_t* get() const { return q_; }
  /// Overrides the profile's history depth. History is not matched between reader and writer, so one reader
  /// may keep more than its profile (e.g. a burst after a stall) without changing who it meets.
  void keepLast(int depth) { dds_qset_history(q_, DDS_HISTORY_KEEP_LAST, depth); }

 private:
  dds_qos_t* q_;
};

/// The DDS domain of this process: $VPSC_DOMAIN_ID if set -- 0-232, or 0-230 if CYCLONEDDS_URI loads DDS
/// Security -- else Cyclone's default (its config's Domain id, 0 without one). Throws ConfigError naming
/// the variable, the value and the valid range for any other value.
dds_domainid_t domainFromEnvironment();

class Participant {
 public:
  /// On domainFromEnvironment(). With DDS Security in the config, first checks that the private key is the
  /// certificate's (security_identity.hpp; ConfigError naming both files if not).
  Participant();
  dds_entity_t get() const { return p_.get(); }
  dds_domainid_t domain() const { return domain_; }

 private:
  dds_domainid_t domain_;
  Entity p_;
};

/// A typed writer on one topic of topics.hpp. T is the idlc-generated C struct of spec.descriptor.
template <class T>
class Writer {
 public:
  Writer(const Participant& participant, const TopicSpec& spec) : spec_(&spec) {
    topic_ = Entity(check(dds_create_topic(participant.get(), spec.descriptor, spec.name, nullptr, nullptr),
                          std::string("create topic ") + spec.name));
    Qos qos(spec.qos);
    writer_ = Entity(check(dds_create_writer(participant.get(), topic_.get(), qos.get(), nullptr),
                           std::string("create writer on ") + spec.name));
  }
  /// Publishes one sample (source timestamp: now). Returns false (never throws) if Cyclone refused it.
  bool write(const T& sample) { return dds_write(writer_.get(), &sample) >= 0; }
  /// Readers currently matched (0 before discovery completes).
  int matchedReaders() const {
    dds_publication_matched_status_t st{};
    if (dds_get_publication_matched_status(writer_.get(), &st) < 0) return 0;
    return static_cast<int>(st.current_count);
  }
  dds_entity_t get() const { return writer_.get(); }
  const TopicSpec& spec() const { return *spec_; }

 private:
  const TopicSpec* spec_;
  Entity topic_;
  Entity writer_;
};

/// A typed reader; take() hands each new valid sample to a callback while Cyclone lends it (no copy).
template <class T>
class Reader {
 public:
  /// With a listener, Cyclone calls it on its receive thread when data arrives (the reader copies it).
  /// keep_last > 0 overrides the profile's history depth (per instance) for this reader only.
  Reader(const Participant& participant, const TopicSpec& spec, const dds_listener_t* listener = nullptr,
         int keep_last = 0)
      : spec_(&spec) {
    topic_ = Entity(check(dds_create_topic(participant.get(), spec.descriptor, spec.name, nullptr, nullptr),
                          std::string("create topic ") + spec.name));
    Qos qos(spec.qos);
    if (keep_last > 0) qos.keepLast(keep_last);
    reader_ = Entity(check(dds_create_reader(participant.get(), topic_.get(), qos.get(), listener),
                           std::string("create reader on ") + spec.name));
    condition_ = Entity(check(dds_create_readcondition(reader_.get(), DDS_ANY_STATE),
                              std::string("create read condition on ") + spec.name));
  }
  /// Takes everything available; calls f(const T&, const dds_sample_info_t&) for each valid sample, oldest
  /// first. Returns the number of valid samples.
  template <class F>
  int take(F&& f) {
    constexpr int kBatch = 16;
    int valid = 0;
    for (;;) {
      void* samples[kBatch] = {nullptr};
      dds_sample_info_t infos[kBatch];
      const dds_return_t n = dds_take(reader_.get(), samples, infos, kBatch, kBatch);
      if (n <= 0) break;
      for (int i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        ++valid;
        f(*static_cast<const T*>(samples[i]), infos[i]);
      }
      dds_return_loan(reader_.get(), samples, n);
      if (n < kBatch) break;
    }
    return valid;
  }
  int matchedWriters() const {
    dds_subscription_matched_status_t st{};
    if (dds_get_subscription_matched_status(reader_.get(), &st) < 0) return 0;
    return static_cast<int>(st.current_count);
  }
  /// Triggers a waitset while samples are available.
  dds_entity_t condition() const { return condition_.get(); }
  dds_entity_t get() const { return reader_.get(); }
  const TopicSpec& spec() const { return *spec_; }

 private:
  const TopicSpec* spec_;
  Entity topic_;
  Entity reader_;
  Entity condition_;
};

/// program::installShutdownHandler (call it first in main, before any other thread starts: node::runMain
/// does), and a guard condition that wakes every WaitSet when shutdown is requested.
void installShutdownHandler();
/// Whether SIGINT/SIGTERM arrived (or requestShutdown() was called): program::shutdownRequested.
bool shutdownRequested();
void requestShutdown();

/// A waitset over reader conditions plus the process's shutdown guard condition.
class WaitSet {
 public:
  explicit WaitSet(const Participant& participant);
  ~WaitSet();
  WaitSet(const WaitSet&) = delete;
  WaitSet& operator=(const WaitSet&) = delete;
  void attach(dds_entity_t condition);
  /// Waits until a condition triggers, the deadline (steady clock) passes, or shutdown is requested.
  /// Returns false on shutdown.
  bool waitUntil(std::chrono::steady_clock::time_point deadline);

 private:
  Entity ws_;
  dds_entity_t guard_ = 0;
};

}  // namespace vpsc::dds
