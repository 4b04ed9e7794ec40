#include "recorded_session.hpp"

#include <set>
#include <stdexcept>

namespace vpsc::test {

RecordedValue::RecordedValue(std::string where, std::vector<bag::idl::Field> fields)
    : where_(std::move(where)), fields_(std::move(fields)) {
  for (size_t i = 0; i < fields_.size(); ++i) by_path_[fields_[i].path] = i;
}

const bag::idl::Field& RecordedValue::field(const std::string& path) const {
  auto it = by_path_.find(path);
  if (it == by_path_.end()) throw std::runtime_error(where_ + ": no field '" + path + "'");
  return fields_[it->second];
}

const std::string& RecordedValue::text(const std::string& path) const {
  return field(path).text;
}

double RecordedValue::number(const std::string& path) const {
  const bag::idl::Field& f = field(path);
  if (!f.numeric)
    throw std::runtime_error(where_ + ": field '" + path + "' is not numeric: '" + f.text + "'");
  return std::stod(f.text);  // 17 significant digits: the recorded double exactly
}

int64_t RecordedValue::integer(const std::string& path) const {
  return std::stoll(field(path).text);
}

uint64_t RecordedValue::unsignedInteger(const std::string& path) const {
  return std::stoull(field(path).text);
}

size_t RecordedValue::count(const std::string& path) const {
  size_t n = 0;
  for (;; ++n) {
    const std::string element = path + "[" + std::to_string(n) + "]";
    // A leaf element, or the first leaf of a struct element ("element.x...").
    auto it = by_path_.lower_bound(element);
    if (it == by_path_.end() || it->first.compare(0, element.size(), element) != 0) break;
    const char next = it->first.size() > element.size() ? it->first[element.size()] : '\0';
    if (next != '\0' && next != '.' && next != '[') break;
  }
  return n;
}

std::vector<double> RecordedValue::numbers(const std::string& path) const {
  std::vector<double> v(count(path));
  for (size_t i = 0; i < v.size(); ++i) v[i] = number(path + "[" + std::to_string(i) + "]");
  return v;
}

RecordedSession::RecordedSession(const std::string& path) : bag_(path) {
  std::set<std::string> topics;
  for (const auto& [id, c] : bag_.file().channels) topics.insert(c.topic);
  samples_ = bag::indexSamples(bag_, topics);
}

RecordedMessage RecordedSession::message(size_t i) const {
  const bag::McapFile& f = bag_.file();
  const bag::Message& m = f.messages.at(i);
  const std::string& topic = f.channels.at(m.channel_id).topic;
  std::vector<bag::idl::Field> fields = bag_.decode(i);
  std::string key = bag_.keyOf(i, fields);
  return RecordedMessage{
      i, topic, std::move(key), m.log_time_ns,
      RecordedValue(f.path + ": message " + std::to_string(i) + " on " + topic, std::move(fields))};
}

std::vector<RecordedMessage> RecordedSession::messages(const std::string& topic) const {
  std::vector<RecordedMessage> out;
  const bag::Channel* c = bag_.file().channelOf(topic);
  if (!c) return out;
  for (size_t i = 0; i < bag_.file().messages.size(); ++i) {
    if (bag_.file().messages[i].channel_id == c->id) out.push_back(message(i));
  }
  return out;
}

std::vector<bag::RecordedStep> RecordedSession::steps(const std::string& component) const {
  return bag::readComponentSteps(bag_, "vpsc/steps", component);
}

long long RecordedSession::sampleOf(const bag::RecordedStep::Input& input) const {
  auto it = samples_.find({input.topic, input.key, input.stamp.ns()});
  return it == samples_.end() ? -1 : static_cast<long long>(it->second);
}

}  // namespace vpsc::test
