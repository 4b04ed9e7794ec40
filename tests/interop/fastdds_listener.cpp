// A subscriber built with another vendor's DDS -- eProsima Fast DDS 2.9 from Debian -- from the project's own
// IDL (idl/vpsc_msgs.idl through fastddsgen): what a Fast DDS (or ROS 2 middleware) user writes to read the
// graph. It joins the graph on the loopback with unicast discovery only (the graph's params/dds/loopback.xml
// has multicast off) through the Fast DDS profile params/dds/fastdds-loopback.xml, takes samples of the
// topics asked for and prints each one as a line
//   TOPIC<TAB>field.path=value<TAB>field.path=value ...
// with the field paths and number formatting of `vpsc-bag export --csv`, so a test can compare them with what
// the graph published (tests/integration/fastdds_interop.sh). Exit 0 once every topic has --samples samples,
// 1 when --timeout passes first (naming the topics that fell short), 2 on a usage error.
//   vpsc-fastdds-listener --domain N --profile params/dds/fastdds-loopback.xml [--profile-name vpsc_loopback]
//       [--topics vpsc/joint_commands,vpsc/solver_status,vpsc/component_status] [--samples N] [--timeout S]
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <chrono>
#include <cstdio>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "vpsc_msgs.h"
#include "vpsc_msgsPubSubTypes.h"

namespace {

using namespace eprosima::fastdds::dds;

/// Field path -> value, formatted like vpsc-bag export: doubles with 17 significant digits (exact round
/// trip), booleans as 0/1, enums by name.
class Fields {
 public:
  void add(const std::string& path, double v) {
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", v);
    out_ << '\t' << path << '=' << b;
  }
  void add(const std::string& path, uint64_t v) { out_ << '\t' << path << '=' << v; }
  void add(const std::string& path, int64_t v) { out_ << '\t' << path << '=' << v; }
  void add(const std::string& path, const std::string& v) { out_ << '\t' << path << '=' << v; }
  /// Bounded strings (string<N>) are fastddsgen's fixed_string<N>.
  template <size_t N>
  void add(const std::string& path, const eprosima::fastrtps::fixed_string<N>& v) {
    add(path, std::string(v.c_str()));
  }
  void time(const std::string& path, const vpsc_msgs::Time& t) {
    add(path + ".sec", int64_t{t.sec()});
    add(path + ".nanosec", uint64_t{t.nanosec()});
  }
  void header(const vpsc_msgs::MsgHeader& h) {
    time("header.stamp", h.stamp());
    add("header.frame_id", h.frame_id());
  }
  std::string str() const { return out_.str(); }

 private:
  std::ostringstream out_;
};

/// An enumerator's IDL name (the IDL's order); an unknown value as its number, which the test then reports.
template <size_t N>
std::string enumName(const char* const (&names)[N], uint32_t value) {
  return value < N ? names[value] : std::to_string(value);
}
const char* const kSolverStates[] = {
    "SOLVER_CONVERGED",      "SOLVER_BUDGET_EXHAUSTED", "SOLVER_INVALID_GOAL", "SOLVER_OPTIMIZER_FAILED",
    "SOLVER_COLLISION_HELD", "SOLVER_IN_COLLISION",     "SOLVER_WAITING",      "SOLVER_INPUTS_STALE"};
const char* const kStatusLevels[] = {"STATUS_OK", "STATUS_WARN", "STATUS_ERROR"};

std::string at(const std::string& name, size_t i) {
  return name + "[" + std::to_string(i) + "]";
}

std::string fields(const vpsc_msgs::JointCommand& m) {
  Fields f;
  f.add("arm", m.arm());
  f.header(m.header());
  for (size_t i = 0; i < m.name().size(); ++i) f.add(at("name", i), m.name()[i]);
  for (size_t i = 0; i < m.position().size(); ++i) f.add(at("position", i), m.position()[i]);
  for (size_t i = 0; i < m.velocity().size(); ++i) f.add(at("velocity", i), m.velocity()[i]);
  f.time("source_stamp", m.source_stamp());
  f.add("cycle", uint64_t{m.cycle()});
  return f.str();
}

std::string fields(const vpsc_msgs::SolverStatus& m) {
  Fields f;
  f.header(m.header());
  f.add("state", enumName(kSolverStates, static_cast<uint32_t>(m.state())));
  f.add("message", m.message());
  f.add("cycle", uint64_t{m.cycle()});
  f.add("solve_time_ms", m.solve_time_ms());
  f.add("evaluations", uint64_t{m.evaluations()});
  f.add("objective", m.objective());
  for (size_t i = 0; i < m.objectives().size(); ++i) {
    const auto& o = m.objectives()[i];
    f.add(at("objectives", i) + ".name", o.name());
    f.add(at("objectives", i) + ".chi", o.chi());
    f.add(at("objectives", i) + ".weighted", o.weighted());
  }
  f.add("ee_position_error_m", m.ee_position_error_m());
  f.add("ee_orientation_error_rad", m.ee_orientation_error_rad());
  f.add("min_clearance_m", m.min_clearance_m());
  f.time("source_stamp", m.source_stamp());
  return f.str();
}

std::string fields(const vpsc_msgs::ComponentStatus& m) {
  Fields f;
  f.add("component_name", m.component_name());
  f.header(m.header());
  f.add("level", enumName(kStatusLevels, static_cast<uint32_t>(m.level())));
  f.add("message", m.message());
  f.add("cycles", uint64_t{m.cycles()});
  f.add("rate_hz", m.rate_hz());
  f.add("pid", int64_t{m.pid()});
  f.add("host", m.host());
  return f.str();
}

/// One topic read with its generated type: the reader, and how a sample becomes a line.
struct TopicReader {
  std::string name;
  DataReader* reader = nullptr;
  std::function<bool(DataReader*, std::string*)> take;  // one valid sample -> its fields; false: none left
  int received = 0;
};

template <class Msg, class PubSub>
TopicReader makeReader(DomainParticipant* participant, Subscriber* subscriber, const std::string& name,
                       bool latched) {
  TypeSupport type(new PubSub());
  // The graph's type names are the IDL's module-qualified names, "vpsc_msgs::JointCommand": fastddsgen
  // registers the same, so the two match by name (XCDR1, @final types: no type-object negotiation needed).
  if (type.register_type(participant) != ReturnCode_t::RETCODE_OK)
    throw std::runtime_error("cannot register type " + type.get_type_name());
  Topic* topic = participant->create_topic(name, type.get_type_name(), TOPIC_QOS_DEFAULT);
  if (!topic) throw std::runtime_error("cannot create topic " + name);
  // The graph's QoS (components/runtime/topics.hpp): control streams BEST_EFFORT / VOLATILE; latched state
  // RELIABLE / TRANSIENT_LOCAL. A reliable reader would not match the best-effort writers.
  DataReaderQos qos = DATAREADER_QOS_DEFAULT;
  qos.reliability().kind = latched ? RELIABLE_RELIABILITY_QOS : BEST_EFFORT_RELIABILITY_QOS;
  qos.durability().kind = latched ? TRANSIENT_LOCAL_DURABILITY_QOS : VOLATILE_DURABILITY_QOS;
  qos.history().kind = KEEP_LAST_HISTORY_QOS;
  qos.history().depth = 64;  // the test polls every few ms: keep what arrived in between
  TopicReader r;
  r.name = name;
  r.reader = subscriber->create_datareader(topic, qos);
  if (!r.reader) throw std::runtime_error("cannot create a reader on " + name);
  r.take = [](DataReader* reader, std::string* line) {
    Msg m;
    SampleInfo info;
    while (reader->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;  // instance disposed / unregistered: no data
      *line = fields(m);
      return true;
    }
    return false;
  };
  return r;
}

[[noreturn]] void usage(const std::string& why) {
  std::cerr << "vpsc-fastdds-listener: " << why
            << "\nusage: vpsc-fastdds-listener --domain N --profile FASTDDS.xml [--profile-name NAME] "
               "[--topics T1,T2]\n"
               "                             [--samples N] [--timeout S]\n"
               "  topics: vpsc/joint_commands, vpsc/solver_status, vpsc/component_status\n";
  std::exit(2);
}

long number(const std::string& flag, const std::string& text, long lo, long hi) {
  size_t used = 0;
  long v = 0;
  try {
    v = std::stol(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty() || v < lo || v > hi)
    usage(flag + ": a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got '" +
          text + "'");
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  long domain = -1, samples = 20, timeout_s = 60;
  std::string profile_file, profile_name = "vpsc_loopback";
  std::string topics = "vpsc/joint_commands,vpsc/solver_status,vpsc/component_status";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) usage("missing a value after " + a);
    const std::string v = argv[++i];
    if (a == "--domain")
      domain = number(a, v, 0, 232);
    else if (a == "--samples")
      samples = number(a, v, 1, 100000);
    else if (a == "--timeout")
      timeout_s = number(a, v, 1, 3600);
    else if (a == "--topics")
      topics = v;
    else if (a == "--profile")
      profile_file = v;
    else if (a == "--profile-name")
      profile_name = v;
    else
      usage("unknown option '" + a + "'");
  }
  if (domain < 0) usage("--domain is required");
  if (profile_file.empty()) usage("--profile is required (params/dds/fastdds-loopback.xml)");

  // The participant comes from a Fast DDS XML profile -- params/dds/fastdds-loopback.xml, the file the docs
  // give Fast DDS and ROS 2 users -- so the test proves that file joins the graph.
  auto* factory = DomainParticipantFactory::get_instance();
  if (factory->load_XML_profiles_file(profile_file) != ReturnCode_t::RETCODE_OK) {
    std::cerr << "vpsc-fastdds-listener: --profile: Fast DDS cannot load '" << profile_file << "'\n";
    return 2;
  }
  DomainParticipant* participant =
      factory->create_participant_with_profile(static_cast<DomainId_t>(domain), profile_name);
  if (!participant) {
    std::cerr << "vpsc-fastdds-listener: cannot create a participant with profile '" << profile_name
              << "' of " << profile_file << " on domain " << domain << "\n";
    return 1;
  }
  Subscriber* subscriber = participant->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
  std::vector<TopicReader> readers;
  try {
    std::stringstream list(topics);
    for (std::string t; std::getline(list, t, ',');) {
      if (t == "vpsc/joint_commands")
        readers.push_back(makeReader<vpsc_msgs::JointCommand, vpsc_msgs::JointCommandPubSubType>(
            participant, subscriber, t, false));
      else if (t == "vpsc/solver_status")
        readers.push_back(makeReader<vpsc_msgs::SolverStatus, vpsc_msgs::SolverStatusPubSubType>(
            participant, subscriber, t, false));
      else if (t == "vpsc/component_status")
        readers.push_back(makeReader<vpsc_msgs::ComponentStatus, vpsc_msgs::ComponentStatusPubSubType>(
            participant, subscriber, t, true));
      else
        usage("--topics: unknown topic '" + t + "'");
    }
  } catch (const std::exception& e) {
    std::cerr << "vpsc-fastdds-listener: " << e.what() << "\n";
    return 1;
  }
  if (readers.empty()) usage("--topics: no topic given");

  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(timeout_s);
  bool done = false;
  while (!done && std::chrono::steady_clock::now() < deadline) {
    done = true;
    for (TopicReader& r : readers) {
      std::string line;
      while (r.received < samples && r.take(r.reader, &line)) {
        std::cout << r.name << line << "\n";
        ++r.received;
      }
      done = done && r.received >= samples;
    }
    std::cout.flush();
    if (!done) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  int rc = 0;
  for (const TopicReader& r : readers) {
    std::cerr << "vpsc-fastdds-listener: " << r.name << ": " << r.received << " samples\n";
    if (r.received < samples) rc = 1;
  }
  if (rc) std::cerr << "vpsc-fastdds-listener: timed out after " << timeout_s << " s\n";
  participant->delete_contained_entities();
  DomainParticipantFactory::get_instance()->delete_participant(participant);
  return rc;
}
