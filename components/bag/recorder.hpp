// The recorder behind `vpsc-bag record`: discovers topics as their writers appear (the DCPSPublication
// built-in topic), creates a reader of each with the writer's reliability and durability (KEEP_ALL), and
// writes every sample's raw CDR into MCAP with the receive time as log time and the DDS source timestamp as
// publish time. A SampleTap (vpsc-bag record --foxglove) sees every sample of its topics as it is taken and
// writes what it derives into the same file.
#pragma once

#include <dds/dds.h>

#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "dds.hpp"
#include "mcap.hpp"

namespace vpsc::bag {

/// What a recording derives from the samples it takes, written into the same MCAP file (vpsc-bag record
/// --foxglove: the Foxglove channels). The recorder reads the tap's topics even where it does not record
/// them (the camera images), and calls it on its own thread, one call at a time.
class SampleTap {
 public:
  virtual ~SampleTap() = default;
  /// The graph topics it reads.
  virtual std::vector<std::string> topics() const = 0;
  /// Once, before the first sample: its schemas, channels, metadata and first messages, at `time_ns` (ns
  /// since the epoch).
  virtual void start(McapWriter& mcap, uint64_t time_ns) = 0;
  /// Each sample of one of its topics (valid data only): its CDR bytes, encapsulation header included, and
  /// its receive time (the log time the recorder gives it).
  virtual void onSample(McapWriter& mcap, const std::string& topic, uint64_t receive_time_ns,
                        const uint8_t* cdr, size_t size) = 0;
};

struct RecorderOptions {
  std::string output;                ///< the MCAP file to write (created or truncated)
  std::vector<std::string> topics;   ///< exact topic names; empty: every topic that appears
  std::vector<std::string> exclude;  ///< with topics empty: these are not recorded (vpsc-bag: camera images)
  double duration_s = 0.0;           ///< stop after this long; 0: until SIGINT/SIGTERM
  double flush_interval_s = 0.5;     ///< a killed recorder loses at most this much
  /// 0: woken by every sample (log time = receive time). > 0: takes what arrived every batch_ms instead
  /// (far fewer wake-ups on a small machine; log times are then up to batch_ms late).
  double batch_ms = 0.0;
  size_t chunk_bytes = 1 << 20;
  bool quiet = false;
  /// Not owned; must outlive the Recorder. nullptr: none.
  SampleTap* tap = nullptr;
};

class Recorder {
 public:
  Recorder(const dds::Participant& participant, RecorderOptions options);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;
  /// Records until the duration passes or shutdown is requested, then closes the file (summary, footer).
  void run();

  struct TopicStats {
    std::string type_name;
    uint64_t messages = 0;
    uint64_t bytes = 0;
  };
  const std::map<std::string, TopicStats>& stats() const { return stats_; }

 private:
  struct Stream {
    std::string topic;
    uint16_t channel = 0;
    dds_entity_t topic_entity = 0, reader = 0, condition = 0;
    dds_topic_descriptor_t* discovered = nullptr;  // owned, when the type came from discovery
    dds_reliability_kind_t reliability;
    dds_durability_kind_t durability;
    bool store = true;    // written into the file (false: read for the tap only)
    bool tapped = false;  // handed to the tap
  };
  void discover(dds::WaitSet& waitset);
  void addStream(const dds_builtintopic_endpoint_t& writer, dds::WaitSet* waitset);
  bool stored(const std::string& topic) const;  // recorded into the file (else at most tapped)
  bool tapped(const std::string& topic) const { return tap_topics_.count(topic) > 0; }
  void drain(Stream& s);

  const dds::Participant& participant_;
  RecorderOptions options_;
  McapWriter mcap_;
  dds_entity_t publications_ = 0, publications_condition_ = 0;
  std::vector<std::unique_ptr<Stream>> streams_;
  std::set<std::string> tap_topics_;
  std::set<std::string> refused_;  // topics that could not be recorded (said once)
  std::map<std::string, uint16_t> schema_of_type_;
  std::map<std::string, TopicStats> stats_;
  std::string buffer_;
  std::vector<dds_entity_t> pending_conditions_;  // made before run() has a waitset
};

}  // namespace vpsc::bag
