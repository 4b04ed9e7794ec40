// A recorded session (MCAP) opened for tests, DDS-free: the messages of a topic in log order with their
// decoded values (decoded by the schema the file carries), and the recorded vpsc/steps cycles of a component
// with the input samples each one lists -- what an in-process replay feeds a cycle class.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "bag_file.hpp"
#include "recorded_steps.hpp"

namespace vpsc::test {

/// One decoded message: its leaf fields by path ("header.stamp.sec", "position[2]", "inputs[0].topic").
/// Accessors throw std::runtime_error naming the topic, the message and the path when it is absent.
class RecordedValue {
 public:
  RecordedValue(std::string where, std::vector<bag::idl::Field> fields);
  bool has(const std::string& path) const { return by_path_.count(path) != 0; }
  /// The field as written (integers exact, doubles with 17 significant digits, enums by name).
  const std::string& text(const std::string& path) const;
  /// A numeric field as a double: doubles exactly as recorded.
  double number(const std::string& path) const;
  int64_t integer(const std::string& path) const;
  uint64_t unsignedInteger(const std::string& path) const;
  /// Elements of the sequence (or array) at `path`: how many "path[i]" leaves or sub-structs exist.
  size_t count(const std::string& path) const;
  /// The doubles of a sequence of doubles at `path`.
  std::vector<double> numbers(const std::string& path) const;
  const std::vector<bag::idl::Field>& fields() const { return fields_; }

 private:
  const bag::idl::Field& field(const std::string& path) const;
  std::string where_;
  std::vector<bag::idl::Field> fields_;
  std::map<std::string, size_t> by_path_;
};

struct RecordedMessage {
  size_t index = 0;  ///< in the file's messages
  std::string topic;
  std::string key;  ///< the instance key ("" unkeyed)
  uint64_t log_time_ns = 0;
  RecordedValue value;
};

class RecordedSession {
 public:
  /// Reads and validates the file (bag::McapError on a bad one).
  explicit RecordedSession(const std::string& path);
  const bag::BagFile& bag() const { return bag_; }
  /// The messages of `topic` in log order (empty if the topic is absent).
  std::vector<RecordedMessage> messages(const std::string& topic) const;
  /// Message i of the file, decoded.
  RecordedMessage message(size_t i) const;
  /// The recorded vpsc/steps of `component` in log order.
  std::vector<bag::RecordedStep> steps(const std::string& component) const;
  /// The index of the sample a step lists (topic, key, stamp), or -1 when the recording lacks it (it was
  /// received before the recorder started).
  long long sampleOf(const bag::RecordedStep::Input& input) const;

 private:
  bag::BagFile bag_;
  std::map<bag::SampleId, size_t> samples_;
};

}  // namespace vpsc::test
