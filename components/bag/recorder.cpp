#include "recorder.hpp"

#include <algorithm>
#include <chrono>

#include "dds_raw.hpp"
#include "known_types.hpp"
#include "node.hpp"

namespace vpsc::bag {

namespace {

const char* reliabilityName(dds_reliability_kind_t k) {
  return k == DDS_RELIABILITY_RELIABLE ? "reliable" : "best_effort";
}
const char* durabilityName(dds_durability_kind_t k) {
  switch (k) {
    case DDS_DURABILITY_VOLATILE:
      return "volatile";
    case DDS_DURABILITY_TRANSIENT_LOCAL:
      return "transient_local";
    case DDS_DURABILITY_TRANSIENT:
      return "transient";
    case DDS_DURABILITY_PERSISTENT:
      return "persistent";
  }
  return "volatile";
}

}  // namespace

Recorder::Recorder(const dds::Participant& participant, RecorderOptions options)
    : participant_(participant),
      options_(std::move(options)),
      mcap_(options_.output, "vpsc-bag", options_.chunk_bytes) {
  publications_ =
      dds::check(dds_create_reader(participant.get(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr),
                 "create DCPSPublication reader");
  publications_condition_ =
      dds::check(dds_create_readcondition(publications_, DDS_ANY_STATE), "create DCPSPublication condition");
  // The graph's topics (those named with --topics; without it all of them but the excluded ones and
  // vpsc/lockstep, which only a replay has) get their readers now, with the topic table's QoS, so that they
  // are matched as soon as a component's writer is discovered: a recording started before the graph holds the
  // session from its first sample, which lockstep replay of a whole session needs. Other topics are added as
  // their writers appear.
  // A tap's topics are read too, recorded or not (record --foxglove derives the JPEG channel from the camera
  // images, which are not recorded unless asked for).
  if (options_.tap) {
    for (const std::string& t : options_.tap->topics()) tap_topics_.insert(t);
  }
  for (const dds::TopicSpec* spec : dds::topics::kAll) {
    const bool named =
        std::find(options_.topics.begin(), options_.topics.end(), spec->name) != options_.topics.end();
    if (named || (options_.topics.empty() && stored(spec->name) && spec != &dds::topics::kLockstep) ||
        tapped(spec->name)) {
      dds::Qos qos(spec->qos);
      dds_builtintopic_endpoint_t ep{};
      ep.topic_name = const_cast<char*>(spec->name);
      ep.type_name = const_cast<char*>(spec->descriptor->m_typename);
      ep.qos = const_cast<dds_qos_t*>(qos.get());
      addStream(ep, nullptr);
    }
  }
}

bool Recorder::stored(const std::string& topic) const {
  if (!options_.topics.empty())
    return std::find(options_.topics.begin(), options_.topics.end(), topic) != options_.topics.end();
  return std::find(options_.exclude.begin(), options_.exclude.end(), topic) == options_.exclude.end();
}

Recorder::~Recorder() {
  for (auto& s : streams_) {
    if (s->reader > 0) dds_delete(s->reader);
    if (s->topic_entity > 0) dds_delete(s->topic_entity);
    if (s->discovered) dds_delete_topic_descriptor(s->discovered);
  }
  if (publications_ > 0) dds_delete(publications_);
}

void Recorder::addStream(const dds_builtintopic_endpoint_t& w, dds::WaitSet* waitset) {
  const std::string topic = w.topic_name, type = w.type_name;
  dds_reliability_kind_t reliability = DDS_RELIABILITY_BEST_EFFORT;
  dds_duration_t blocking = 0;
  dds_durability_kind_t durability = DDS_DURABILITY_VOLATILE;
  if (w.qos) {
    dds_qget_reliability(w.qos, &reliability, &blocking);
    dds_qget_durability(w.qos, &durability);
  }
  for (auto& s : streams_) {
    if (s->topic != topic) continue;
    // A later writer that offers less than the reader requests does not match: say so (once).
    if ((s->reliability == DDS_RELIABILITY_RELIABLE && reliability != DDS_RELIABILITY_RELIABLE) ||
        durability < s->durability) {
      if (refused_.insert(topic + "/qos").second) {
        node::warn("record: a writer of '" + topic + "' offers " + reliabilityName(reliability) + "/" +
                   durabilityName(durability) + ", less than the first writer's " +
                   reliabilityName(s->reliability) + "/" + durabilityName(s->durability) +
                   ": its samples are not recorded");
      }
    }
    return;
  }
  if (refused_.count(topic)) return;

  auto s = std::make_unique<Stream>();
  s->topic = topic;
  s->reliability = reliability;
  s->durability = durability;
  s->store = stored(topic);
  s->tapped = tapped(topic);
  std::string type_source;
  const dds_typeinfo_t* type_info = nullptr;
  dds_topic_descriptor_t* discovered = nullptr;  // not touched unless the call succeeds
  if (dds_builtintopic_get_endpoint_type_info(const_cast<dds_builtintopic_endpoint_t*>(&w), &type_info) ==
          DDS_RETCODE_OK &&
      type_info != nullptr &&
      dds_create_topic_descriptor(DDS_FIND_SCOPE_GLOBAL, participant_.get(), type_info, DDS_SECS(2),
                                  &discovered) == DDS_RETCODE_OK) {
    s->discovered = discovered;
    type_source = "discovery";
    s->topic_entity = dds_create_topic(participant_.get(), s->discovered, topic.c_str(), nullptr, nullptr);
  } else if (const dds_topic_descriptor_t* d = compiledDescriptor(type)) {
    type_source = "compiled-in";
    s->topic_entity = dds_create_topic(participant_.get(), d, topic.c_str(), nullptr, nullptr);
  } else {
    refused_.insert(topic);
    node::warn("record: '" + topic + "' (type '" + type +
               "'): its writer sends no type information and the type is not one of vpsc's: not recorded");
    return;
  }
  if (s->topic_entity < 0) {
    refused_.insert(topic);
    node::warn("record: cannot create topic '" + topic + "': " + dds_strretcode(-s->topic_entity));
    s->topic_entity = 0;
    if (s->discovered) dds_delete_topic_descriptor(s->discovered);
    return;
  }
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, reliability, DDS_MSECS(100));
  dds_qset_durability(qos, durability);
  dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
  uint32_t n_partitions = 0;
  char** partitions = nullptr;
  if (w.qos && dds_qget_partition(w.qos, &n_partitions, &partitions) && n_partitions > 0) {
    dds_qset_partition(qos, n_partitions, const_cast<const char**>(partitions));
  }
  for (uint32_t i = 0; i < n_partitions; ++i) dds_free(partitions[i]);
  dds_free(partitions);
  s->reader = dds_create_reader(participant_.get(), s->topic_entity, qos, nullptr);
  dds_delete_qos(qos);
  if (s->reader < 0) {
    refused_.insert(topic);
    node::warn("record: cannot create a reader of '" + topic + "': " + dds_strretcode(-s->reader));
    s->reader = 0;
    return;
  }
  s->condition = dds::check(dds_create_readcondition(s->reader, DDS_ANY_STATE), "create read condition");
  if (options_.batch_ms > 0.0) {
    // polled: nothing to attach
  } else if (waitset) {
    waitset->attach(s->condition);
  } else {
    pending_conditions_.push_back(s->condition);
  }

  if (!s->store) {
    if (!options_.quiet) {
      node::info("record: " + topic + " (" + type + ", " + reliabilityName(reliability) + "/" +
                 durabilityName(durability) + ") read for the derived channels, not recorded");
    }
    streams_.push_back(std::move(s));
    return;
  }
  uint16_t schema = 0;
  if (projectDefinitions().find(type)) {
    auto it = schema_of_type_.find(type);
    schema = it != schema_of_type_.end()
                 ? it->second
                 : (schema_of_type_[type] = mcap_.addSchema(type, "omgidl", projectIdlText()));
  }
  std::map<std::string, std::string> metadata{
      {"dds_type_name", type},
      {"reliability", reliabilityName(reliability)},
      {"durability", durabilityName(durability)},
      {"type_information", type_source},
  };
  if (w.qos) {
    dds_history_kind_t history = DDS_HISTORY_KEEP_LAST;
    int32_t depth = 1;
    if (dds_qget_history(w.qos, &history, &depth)) {
      metadata["history"] = history == DDS_HISTORY_KEEP_ALL ? "keep_all" : "keep_last";
      metadata["history_depth"] = std::to_string(depth);
    }
  }
  if (schema == 0) metadata["schema"] = "none: not a vpsc_msgs type (bytes recorded, not decodable here)";
  s->channel = mcap_.addChannel(schema, topic, "cdr", metadata);
  stats_[topic].type_name = type;
  if (!options_.quiet) {
    node::info("record: " + topic + " (" + type + ", " + reliabilityName(reliability) + "/" +
               durabilityName(durability) + ", type from " + type_source + ")");
  }
  streams_.push_back(std::move(s));
}

void Recorder::discover(dds::WaitSet& waitset) {
  for (;;) {
    void* samples[16] = {nullptr};
    dds_sample_info_t infos[16];
    const dds_return_t n = dds_take(publications_, samples, infos, 16, 16);
    if (n <= 0) break;
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const auto* ep = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
      if (!ep->topic_name || !ep->type_name) continue;
      const std::string topic = ep->topic_name;
      if (topic.rfind("DCPS", 0) == 0) continue;
      if (!stored(topic) && !tapped(topic)) continue;
      addStream(*ep, &waitset);
    }
    dds_return_loan(publications_, samples, n);
    if (n < 16) break;
  }
}

void Recorder::drain(Stream& s) {
  dds_sample_info_t info;
  while (takeRaw(s.reader, &buffer_, &info)) {
    if (!info.valid_data) continue;  // disposes/unregisters: no message
    const uint64_t now = static_cast<uint64_t>(dds_time());
    const uint64_t source = info.source_timestamp > 0 ? static_cast<uint64_t>(info.source_timestamp) : now;
    const auto* bytes = reinterpret_cast<const uint8_t*>(buffer_.data());
    if (s.store) {
      mcap_.write(s.channel, now, source, bytes, buffer_.size());
      TopicStats& st = stats_[s.topic];
      ++st.messages;
      st.bytes += buffer_.size();
    }
    if (s.tapped) options_.tap->onSample(mcap_, s.topic, now, bytes, buffer_.size());
  }
}

void Recorder::run() {
  using Clock = std::chrono::steady_clock;
  dds::WaitSet waitset(participant_);
  waitset.attach(publications_condition_);
  for (dds_entity_t c : pending_conditions_) waitset.attach(c);
  const auto start = Clock::now();
  const auto flush_period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.flush_interval_s));
  auto next_flush = start + flush_period;
  const auto end = options_.duration_s > 0.0 ? start + std::chrono::duration_cast<Clock::duration>(
                                                           std::chrono::duration<double>(options_.duration_s))
                                             : Clock::time_point::max();
  if (!options_.quiet)
    node::info("recording to " + options_.output + " on DDS domain " + std::to_string(participant_.domain()));
  if (options_.tap) options_.tap->start(mcap_, static_cast<uint64_t>(dds_time()));
  for (;;) {
    const auto wake = options_.batch_ms > 0.0
                          ? Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                               std::chrono::duration<double, std::milli>(options_.batch_ms))
                          : next_flush;
    const bool running = waitset.waitUntil(std::min({wake, next_flush, end}));
    discover(waitset);
    for (auto& s : streams_) drain(*s);
    const auto now = Clock::now();
    if (now >= next_flush) {
      mcap_.flush();
      next_flush = now + flush_period;
    }
    if (!running || now >= end) break;
  }
  mcap_.close();
}

}  // namespace vpsc::bag
