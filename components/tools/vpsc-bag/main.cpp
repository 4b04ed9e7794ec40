// vpsc-bag: records the graph's DDS topics into MCAP files (the ROS 2 / Foxglove recording format), shows
// what a file holds, replays it (with the recorded timing, or in lockstep with one component), exports a
// topic as CSV, and compares two recordings of a topic field by field. With --foxglove, record and export
// also write the Foxglove channels derived from the graph's topics (foxglove_recording.hpp).
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "bag_file.hpp"
#include "dds.hpp"
#include "dds_raw.hpp"
#include "foxglove_recording.hpp"
#include "known_types.hpp"
#include "node.hpp"
#include "recorded_steps.hpp"
#include "recorder.hpp"
#include "vpsc/cli.hpp"
#include "vpsc/errors.hpp"

namespace {

using namespace vpsc;
using namespace vpsc::bag;
using cli::UsageError;

/// Every sub-command's options: one table each (commandLine below), filled by cli::parse.
struct RecordArgs {
  RecorderOptions recorder;
  bool all = false;
  bool foxglove = false;
  std::string pair, scene;
};
struct InfoArgs {
  std::string file;
};
struct PlayArgs {
  std::string file;
  double rate = 1.0, start_s = 0.0, delay_s = 1.0, step_timeout_s = 10.0;
  bool loop = false, fast = false;
  std::vector<std::string> topics;
  std::string lockstep;
};
struct ExportArgs {
  std::string file, topic, out;
  bool csv = false;
  // --foxglove: a new MCAP file, OUT (the second argument), with the derived channels added.
  bool foxglove = false, force = false;
  std::string foxglove_out, pair, scene;
};
struct CompareArgs {
  std::string expected, actual, topic;
  std::vector<std::string> match, ignore;
  double tolerance = 1e-9;
  size_t allow_unmatched = 0;
};
struct BagArgs {
  RecordArgs record;
  InfoArgs info;
  PlayArgs play;
  ExportArgs export_csv;
  CompareArgs compare;
};

cli::Program commandLine(BagArgs& a) {
  RecorderOptions& r = a.record.recorder;
  PlayArgs& p = a.play;
  ExportArgs& e = a.export_csv;
  CompareArgs& c = a.compare;
  return {
      "vpsc-bag",
      "Records the graph's DDS topics into MCAP files, shows what a file holds, replays it, exports a\n"
      "topic as CSV and compares two recordings. DDS domain: VPSC_DOMAIN_ID (default 0); DDS config:\n"
      "CYCLONEDDS_URI.",
      {{"vpsc-bag",
        "record",
        "Records the live graph (every topic but the camera images by default) until Ctrl-C or --duration.",
        {cli::path("--output", "FILE", &r.output, "the MCAP file to write")
             .alias("-o")
             .defaultText("vpsc-<date>-<time>.mcap"),
         cli::list("--topics", "T1,T2", &r.topics, "record only these topics")
             .oneOf("topics")
             .defaultText("every topic but vpsc/camera/image"),
         cli::flag("--all", &a.record.all, "record the camera images too (about 20 MB/s)").oneOf("topics"),
         cli::number("--duration", "S", &r.duration_s, 0.001, 1e7, "s", "stop after S seconds")
             .defaultText("until Ctrl-C"),
         cli::number("--flush-interval", "S", &r.flush_interval_s, 0.01, 60.0, "s",
                     "write the file out every S seconds (a killed recorder loses at most that)"),
         cli::number("--batch-ms", "MS", &r.batch_ms, 0.0, 1000.0, "ms",
                     "take samples every MS instead of on each one (fewer wake-ups; log times up to MS "
                     "late; 0: on each one)"),
         cli::flag("--quiet", &r.quiet, "no log line per topic found, nor the start line"),
         cli::flag("--foxglove", &a.record.foxglove,
                   "also write the Foxglove channels derived from the graph (3D, camera as JPEG, logs, "
                   "/robot_description; reads the camera images for the JPEG channel even when they are not "
                   "recorded); needs --pair and --scene"),
         cli::path("--pair", "FILE", &a.record.pair, "--foxglove: the graph's robot-pair file"),
         cli::path("--scene", "FILE", &a.record.scene, "--foxglove: the graph's scene file")}},
       {"vpsc-bag",
        "info",
        "Duration, topics, types, message counts, rates and QoS of a recording.",
        {cli::path("", "FILE", &a.info.file, "the recording")}},
       {"vpsc-bag",
        "play",
        "Republishes the recorded bytes with the recorded timing, each topic with its recorded QoS; with\n"
        "--lockstep COMPONENT instead drives COMPONENT (started with --lockstep) through its recorded\n"
        "cycles: for each recorded vpsc/steps record it sends the inputs the step used, then the step, and\n"
        "waits until the component has run it.",
        {cli::path("", "FILE", &p.file, "the recording"),
         cli::number("--rate", "R", &p.rate, 0.01, 1000.0, "", "play R times as fast").oneOf("speed"),
         cli::flag("--fast", &p.fast, "as fast as possible").oneOf("speed"),
         cli::flag("--loop", &p.loop, "play again and again until Ctrl-C"),
         cli::list("--topics", "T1,T2", &p.topics, "play only these topics"),
         cli::number("--start", "S", &p.start_s, 0.0, 1e7, "s", "skip the first S seconds"),
         cli::number("--delay", "S", &p.delay_s, 0.0, 60.0, "s",
                     "wait S seconds for readers to be discovered first"),
         cli::choice("--lockstep", "COMPONENT", &p.lockstep, {"vpsc-solver", "vpsc-arbiter"},
                     "replay COMPONENT's recorded cycles in lockstep (not with --loop, --fast, --topics, "
                     "--start)"),
         cli::number("--step-timeout", "S", &p.step_timeout_s, 0.1, 600.0, "s",
                     "--lockstep: give up when the component has not run a step within S seconds")}},
       {"vpsc-bag",
        "export",
        "Decoded samples of one topic as CSV (log_time_ns, publish_time_ns, then one column per field);\n"
        "or, with --foxglove FILE OUT, a new recording OUT: every channel and message of FILE unchanged,\n"
        "plus the Foxglove channels derived from them (made with the pair and scene of --pair/--scene, or\n"
        "those FILE names when it was recorded with --foxglove).",
        {cli::path("", "FILE", &e.file, "the recording"),
         cli::path("", "OUT", &e.foxglove_out, "--foxglove: the MCAP file to write").optional(),
         cli::text("--topic", "T", &e.topic, "the topic to export (CSV)"),
         cli::flag("--csv", &e.csv, "CSV of one topic").oneOf("format").required(),
         cli::path("--output", "OUT", &e.out, "write the CSV to OUT")
             .alias("-o")
             .defaultText("standard output"),
         cli::flag("--foxglove", &e.foxglove, "a new MCAP file OUT with the derived Foxglove channels added")
             .oneOf("format"),
         cli::path("--pair", "FILE", &e.pair, "--foxglove: the robot-pair file")
             .defaultText("the one FILE's metadata names"),
         cli::path("--scene", "FILE", &e.scene, "--foxglove: the scene file")
             .defaultText("the one FILE's metadata names"),
         cli::flag("--force", &e.force, "--foxglove: replace OUT if it exists")}},
       {"vpsc-bag",
        "compare",
        "Matches the samples of a topic by the --match fields (e.g. cycle,arm) and compares every other\n"
        "field: numbers within --tolerance, text exactly. Exit 1 on a difference, or when more expected\n"
        "samples than --allow-unmatched have no actual one.",
        {cli::path("", "EXPECTED", &c.expected, "the reference recording"),
         cli::path("", "ACTUAL", &c.actual, "the recording to check"),
         cli::text("--topic", "T", &c.topic, "the topic to compare").required(),
         cli::list("--match", "F1,F2", &c.match, "the fields that pair an actual sample with an expected one")
             .required(),
         cli::list("--ignore", "P1,P2", &c.ignore, "skip the fields under these path prefixes"),
         cli::number("--tolerance", "X", &c.tolerance, 0.0, 1e9, "", "largest |difference| of a number"),
         cli::integer("--allow-unmatched", "N", &c.allow_unmatched, 0, 1000000000,
                      "expected samples without an actual one that still pass")}}},
      ""};
}

// ------------------------------------------------------------------------------------------------ record

int record(const RecordArgs& args) {
  if (!args.foxglove && (!args.pair.empty() || !args.scene.empty())) {
    throw UsageError(std::string("record: ") + (args.pair.empty() ? "--scene" : "--pair") +
                     " is for --foxglove (the derived channels are made with the pair and the scene); give "
                     "--foxglove too, or leave it out");
  }
  if (args.foxglove && (args.pair.empty() || args.scene.empty())) {
    throw UsageError(std::string("record: --foxglove needs ") +
                     (args.pair.empty() ? "--pair FILE" : "--scene FILE") + ": the graph's " +
                     (args.pair.empty() ? "robot-pair file (e.g. params/pairs/ur5_sawyer.yaml)"
                                        : "scene file (e.g. params/scenes/box.yaml)") +
                     ", as the graph's components were given");
  }
  // Loaded before any DDS entity exists: a bad pair or scene file exits 2 naming it.
  std::unique_ptr<FoxgloveRecording> foxglove;
  RecorderOptions o = args.recorder;
  if (args.foxglove) {
    foxglove = std::make_unique<FoxgloveRecording>(args.pair, args.scene, projectDefinitions());
    o.tap = foxglove.get();
  }
  // Raw camera frames are ~20 MB/s (640x360 bgr8 at 30 Hz): recorded only when asked for.
  if (!args.all) o.exclude = {dds::topics::kCameraImage.name};
  if (o.output.empty()) {
    const std::time_t t = std::time(nullptr);
    char name[64];
    std::strftime(name, sizeof name, "vpsc-%Y%m%d-%H%M%S.mcap", std::localtime(&t));
    o.output = name;
  }
  dds::Participant participant;
  Recorder recorder(participant, o);
  recorder.run();
  uint64_t total = 0, bytes = 0;
  for (const auto& [topic, st] : recorder.stats()) {
    total += st.messages;
    bytes += st.bytes;
  }
  node::info("recorded " + std::to_string(total) + " messages (" + std::to_string(bytes) +
             " bytes of CDR) on " + std::to_string(recorder.stats().size()) + " topics into " + o.output);
  if (foxglove) {
    for (const std::string& line : foxglove->report()) node::info(line);
  }
  return 0;
}

// -------------------------------------------------------------------------------------------------- info

std::string fixed(double v, int digits) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(digits) << v;
  return os.str();
}

int info(const InfoArgs& args) {
  const std::string& path = args.file;
  const BagFile bag(path);
  const McapFile& f = bag.file();
  uint64_t first = 0, last = 0;
  std::map<uint16_t, uint64_t> counts, bytes;
  for (const Message& m : f.messages) {
    if (counts.empty() && first == 0) first = last = m.log_time_ns;
    first = std::min(first, m.log_time_ns);
    last = std::max(last, m.log_time_ns);
    ++counts[m.channel_id];
    bytes[m.channel_id] += m.data.size();
  }
  const double duration = f.messages.empty() ? 0.0 : 1e-9 * static_cast<double>(last - first);
  std::cout << "file:      " << path << " (" << f.size_bytes << " bytes, written by '" << f.library << "')\n"
            << "summary:   "
            << (f.has_summary     ? std::string("yes")
                : !f.note.empty() ? "none: " + f.note
                                  : std::string("none: the recording was interrupted; read up to its last "
                                                "complete record"))
            << "\n"
            << "duration:  " << fixed(duration, 3) << " s\n"
            << "messages:  " << f.messages.size() << " in " << f.chunk_count << " chunks\n"
            << "topics:    " << f.channels.size() << "\n";
  size_t width = 5;
  for (const auto& [id, c] : f.channels) width = std::max(width, c.topic.size());
  for (const auto& [id, c] : f.channels) {
    const uint64_t n = counts[id];
    const double rate = duration > 0.0 ? static_cast<double>(n) / duration : 0.0;
    std::string qos;
    for (const char* k : {"reliability", "durability"}) {
      auto it = c.metadata.find(k);
      if (it != c.metadata.end()) qos += (qos.empty() ? "" : "/") + it->second;
    }
    const std::string type = bag.typeNameOf(id);
    std::cout << "  " << std::left << std::setw(static_cast<int>(width)) << c.topic << std::right
              << std::setw(8) << n << " msgs " << std::setw(9) << fixed(rate, 1) << " Hz " << std::setw(10)
              << bytes[id] << " B  " << (type.empty() ? "(no type)" : type)
              << (c.schema_id ? "" : " [no schema]") << (qos.empty() ? "" : "  " + qos) << "\n";
  }
  // Every message decoded against its schema, as play does before it sends anything. info is the
  // diagnostic: it reports what does not decode (per topic, with the first error) and still exits 0 -- only
  // a file it cannot read at all is an error (exit 3).
  const std::map<uint16_t, BagFile::DecodeCheck> checks = bag.checkDecoding();
  uint64_t checked = 0, undecodable = 0;
  for (const auto& [id, c] : checks) {
    checked += c.messages;
    undecodable += c.undecodable;
  }
  const uint64_t without_schema = f.messages.size() - checked;
  const std::string unchecked =
      without_schema ? " (" + std::to_string(without_schema) + " on topics without a schema: not checked)"
                     : "";
  if (undecodable == 0) {
    std::cout << "decoding:  all " << checked << " messages decode against their schemas" << unchecked
              << "\n";
  } else {
    std::cout << "decoding:  " << undecodable << " of " << checked
              << " messages do not decode against their schema" << unchecked
              << " (play refuses the file; export and compare refuse these topics):\n";
    for (const auto& [id, c] : checks) {
      if (c.undecodable == 0) continue;
      // Indented deeper than the topic table, whose lines scripts pick out by "^  vpsc/".
      std::cout << "    " << f.channels.at(id).topic << ": " << c.undecodable << " of " << c.messages
                << " do not decode; first: " << c.first_error << "\n";
    }
  }
  for (const Metadata& m : f.metadata) {
    std::string entries;
    for (const auto& [k, v] : m.entries) entries += (entries.empty() ? "" : ", ") + k + "=" + v;
    std::cout << "metadata:  " << m.name << ": " << entries << "\n";
  }
  if (f.skipped_private_records)
    std::cout << "skipped:   " << f.skipped_private_records << " private records\n";
  return 0;
}

// -------------------------------------------------------------------------------------------------- play

struct Output {
  std::unique_ptr<BlobTopic> topic;
  dds::Entity writer;
};

dds_qos_t* qosFromMetadata(const Channel& c) {
  dds_qos_t* q = dds_create_qos();
  auto get = [&](const char* k) {
    auto it = c.metadata.find(k);
    return it == c.metadata.end() ? std::string() : it->second;
  };
  const std::string rel = get("reliability"), dur = get("durability"), hist = get("history");
  dds_qset_reliability(q, rel == "reliable" ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_MSECS(100));
  dds_qset_durability(q, dur == "transient_local" || dur == "transient" || dur == "persistent"
                             ? DDS_DURABILITY_TRANSIENT_LOCAL
                             : DDS_DURABILITY_VOLATILE);
  int depth = 1;
  try {
    if (!get("history_depth").empty()) depth = std::max(1, std::stoi(get("history_depth")));
  } catch (const std::exception&) {
    throw McapError("channel '" + c.topic + "': metadata history_depth '" + get("history_depth") +
                    "' is not a number");
  }
  if (hist == "keep_all")
    dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
  else
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, depth);
  return q;
}

/// Everything `play` needs, checked before anything is sent: every selected message decodes (when its
/// channel has a schema) and every channel has a type name.
struct PlayPlan {
  std::vector<size_t> order;      // message indexes, by log time
  std::vector<std::string> keys;  // per message index
  std::map<uint16_t, Output> outputs;
};

PlayPlan preparePlay(const BagFile& bag, const dds::Participant& participant,
                     const std::vector<std::string>& topics) {
  const McapFile& f = bag.file();
  PlayPlan plan;
  plan.keys.resize(f.messages.size());
  for (const std::string& t : topics) {
    if (!f.channelOf(t)) throw UsageError("play: --topics: '" + t + "' is not in " + f.path);
  }
  std::set<uint16_t> selected;
  for (const auto& [id, c] : f.channels) {
    if (!topics.empty() && std::find(topics.begin(), topics.end(), c.topic) == topics.end()) continue;
    if (bag.typeNameOf(id).empty()) {
      throw McapError(f.path + ": channel " + std::to_string(id) + " ('" + c.topic +
                      "') has no schema and no dds_type_name metadata: its DDS type name is unknown, so it "
                      "cannot be published (select other topics with --topics)");
    }
    selected.insert(id);
  }
  for (size_t i = 0; i < f.messages.size(); ++i) {
    if (!selected.count(f.messages[i].channel_id)) continue;
    if (bag.typeOf(f.messages[i].channel_id)) plan.keys[i] = bag.keyOf(i, bag.decode(i));
    plan.order.push_back(i);
  }
  std::stable_sort(plan.order.begin(), plan.order.end(),
                   [&](size_t a, size_t b) { return f.messages[a].log_time_ns < f.messages[b].log_time_ns; });
  for (uint16_t id : selected) {
    const Channel& c = f.channels.at(id);
    Output o;
    o.topic = std::make_unique<BlobTopic>(participant.get(), c.topic, bag.typeNameOf(id), bag.keyed(id));
    dds_qos_t* q = qosFromMetadata(c);
    o.writer = dds::Entity(dds::check(dds_create_writer(participant.get(), o.topic->get(), q, nullptr),
                                      "create writer on " + c.topic));
    dds_delete_qos(q);
    plan.outputs.emplace(id, std::move(o));
  }
  return plan;
}

void sleepUntil(std::chrono::steady_clock::time_point t) {
  while (!dds::shutdownRequested() && std::chrono::steady_clock::now() < t) {
    std::this_thread::sleep_until(
        std::min(t, std::chrono::steady_clock::now() + std::chrono::milliseconds(50)));
  }
}

int playTimed(const BagFile& bag, const std::vector<std::string>& topics, double rate, bool loop,
              double start_s, double delay_s) {
  const McapFile& f = bag.file();
  // --start past the last selected message would play nothing -- and with --loop spin a core forever:
  // refused before any DDS entity exists.
  uint64_t first_ns = UINT64_MAX, last_ns = 0;
  for (const Message& m : f.messages) {
    const std::string& topic = f.channels.at(m.channel_id).topic;
    if (!topics.empty() && std::find(topics.begin(), topics.end(), topic) == topics.end()) continue;
    first_ns = std::min(first_ns, m.log_time_ns);
    last_ns = std::max(last_ns, m.log_time_ns);
  }
  if (first_ns != UINT64_MAX && start_s * 1e9 > static_cast<double>(last_ns - first_ns)) {
    throw UsageError("play: --start " + fixed(start_s, 3) +
                     " s is past the last message: the messages to play span " +
                     fixed(1e-9 * static_cast<double>(last_ns - first_ns), 3) + " s of " + f.path);
  }
  dds::Participant participant;
  PlayPlan plan = preparePlay(bag, participant, topics);
  if (plan.order.empty()) throw UsageError("play: no messages to play in " + f.path);
  const uint64_t t_first = f.messages[plan.order.front()].log_time_ns;
  const uint64_t t_begin = t_first + static_cast<uint64_t>(start_s * 1e9);
  const uint64_t to_send = static_cast<uint64_t>(std::count_if(  // per pass
      plan.order.begin(), plan.order.end(), [&](size_t i) { return f.messages[i].log_time_ns >= t_begin; }));
  node::info("play: " + std::to_string(plan.order.size()) + " messages on " +
             std::to_string(plan.outputs.size()) + " topics" +
             (rate > 0.0 ? " at " + fixed(rate, 2) + "x" : " as fast as possible") + " on DDS domain " +
             std::to_string(participant.domain()));
  sleepUntil(std::chrono::steady_clock::now() +
             std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                 std::chrono::duration<double>(delay_s)));
  uint64_t sent = 0, failed = 0;
  do {
    const auto wall0 = std::chrono::steady_clock::now();
    for (size_t i : plan.order) {
      const Message& m = f.messages[i];
      if (m.log_time_ns < t_begin) continue;
      if (rate > 0.0) {
        sleepUntil(wall0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                               std::chrono::duration<double>(1e-9 * double(m.log_time_ns - t_begin) / rate)));
      }
      // After the wait, not only before it: a signal ends the wait early, and the message it was waiting
      // for must then not go out (it would be sent ahead of its time).
      if (dds::shutdownRequested()) break;
      const Output& o = plan.outputs.at(m.channel_id);
      if (o.topic->write(o.writer.get(), m.data, plan.keys[i]) < 0)
        ++failed;
      else
        ++sent;
    }
  } while (loop && !dds::shutdownRequested());
  // Let reliable readers catch up before the writers go away.
  for (auto& [id, o] : plan.outputs) dds_wait_for_acks(o.writer.get(), DDS_SECS(2));
  const std::string failures = failed ? ", " + std::to_string(failed) + " writes failed" : std::string();
  if (!loop && sent + failed < to_send) {
    // Stopped before the end: not a complete replay, so not exit 0 (130, as an interrupted lockstep replay).
    node::info("play: stopped by a signal after " + std::to_string(sent + failed) + " of " +
               std::to_string(to_send) + " messages; nothing more was sent" + failures);
    return 130;
  }
  // --loop ends only by a signal: that is its normal end.
  node::info("play: sent " + std::to_string(sent) + " messages" +
             (loop ? " (--loop, stopped by a signal)" : "") + failures);
  return failed ? 1 : 0;
}

/// The lockstep player: see kUsage and idl/vpsc_msgs.idl (ComponentStep).
int playLockstep(const BagFile& bag, const std::string& component, double step_timeout_s) {
  const McapFile& f = bag.file();
  const Channel* steps_channel = f.channelOf(dds::topics::kSteps.name);
  if (!steps_channel) {
    throw McapError(f.path + ": no '" + std::string(dds::topics::kSteps.name) +
                    "' topic: the recording has no cycle records to replay in lockstep (record it with the "
                    "steps topic)");
  }
  struct Step {
    size_t message;
    uint64_t index;
    std::vector<std::pair<std::string, std::string>> inputs;  // (topic, key)
    std::vector<int64_t> stamps;
  };
  std::vector<Step> steps;
  std::set<std::string> input_topics;
  for (const RecordedStep& r : readComponentSteps(bag, dds::topics::kSteps.name, component)) {
    Step s{r.message, r.index, {}, {}};
    for (const RecordedStep::Input& in : r.inputs) {
      s.inputs.emplace_back(in.topic, in.key);
      s.stamps.push_back(in.stamp.ns());
      input_topics.insert(in.topic);
    }
    steps.push_back(std::move(s));
  }
  if (steps.empty())
    throw McapError(f.path + ": no steps of '" + component + "' on " + dds::topics::kSteps.name);
  std::stable_sort(steps.begin(), steps.end(),
                   [](const Step& a, const Step& b) { return a.index < b.index; });
  // Input samples by (topic, key, stamp).
  const std::map<SampleId, size_t> samples = indexSamples(bag, input_topics);
  // A step can be replayed when the file holds every input it lists. Steps whose inputs arrived before the
  // recorder started (or that best-effort delivery lost to it) cannot: leading ones are skipped -- the
  // component then starts from the recorded joint states, mid-session -- and any later one is skipped with
  // a warning (the outputs after it may differ).
  auto complete = [&](const Step& s) {
    for (size_t j = 0; j < s.inputs.size(); ++j) {
      if (!samples.count({s.inputs[j].first, s.inputs[j].second, s.stamps[j]})) return false;
    }
    return true;
  };
  size_t leading = 0;
  while (leading < steps.size() && !complete(steps[leading])) ++leading;
  if (leading == steps.size()) {
    throw McapError(f.path + ": no step of " + component + " has all its inputs in the recording");
  }
  std::vector<Step> playable;
  uint64_t gaps = 0, incomplete = 0;
  for (size_t k = leading; k < steps.size(); ++k) {
    if (!complete(steps[k])) {
      ++incomplete;
      continue;
    }
    if (!playable.empty() && steps[k].index != playable.back().index + 1)
      gaps += steps[k].index - playable.back().index - 1;
    playable.push_back(std::move(steps[k]));
  }
  steps = std::move(playable);
  if (leading > 0) {
    node::warn("lockstep: the first " + std::to_string(leading) +
               " recorded steps used inputs from before the recording started: starting at step " +
               std::to_string(steps.front().index) + " (mid-session: the first outputs may differ)");
  }
  if (gaps > 0) {
    node::warn("lockstep: " + std::to_string(gaps) + " steps are missing or incomplete in the recording (" +
               std::to_string(incomplete) +
               " incomplete): the replay skips them and the outputs after a gap may differ");
  }
  dds::Participant participant;
  std::vector<std::string> topics(input_topics.begin(), input_topics.end());
  PlayPlan plan = preparePlay(bag, participant, topics);
  BlobTopic lockstep_topic(participant.get(), dds::topics::kLockstep.name, "vpsc_msgs::ComponentStep", true);
  dds::Qos lockstep_qos(dds::topics::kLockstep.qos);
  dds::Entity lockstep_writer(
      dds::check(dds_create_writer(participant.get(), lockstep_topic.get(), lockstep_qos.get(), nullptr),
                 "create lockstep writer"));
  dds::Reader<vpsc_msgs_ComponentStep> done(participant, dds::topics::kSteps);
  std::map<std::string, uint16_t> channel_of;
  for (const auto& [id, c] : f.channels) channel_of[c.topic] = id;

  // The component must be there: its lockstep reader, its input readers and its steps writer.
  const auto discovery_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  auto matched = [](dds_entity_t w) {
    dds_publication_matched_status_t st{};
    dds_get_publication_matched_status(w, &st);
    return st.current_count > 0;
  };
  for (;;) {
    std::string missing;
    if (!matched(lockstep_writer.get())) missing = dds::topics::kLockstep.name;
    for (const auto& [id, o] : plan.outputs) {
      if (!matched(o.writer.get())) missing += (missing.empty() ? "" : ", ") + f.channels.at(id).topic;
    }
    if (done.matchedWriters() == 0)
      missing += (missing.empty() ? "" : ", ") + std::string(dds::topics::kSteps.name);
    if (missing.empty()) break;
    if (std::chrono::steady_clock::now() > discovery_deadline || dds::shutdownRequested()) {
      throw std::runtime_error("lockstep: no " + component + " started with --lockstep found on DDS domain " +
                               std::to_string(participant.domain()) + " within 10 s (unmatched: " + missing +
                               ")");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }

  node::info("lockstep: replaying " + std::to_string(steps.size()) + " steps of " + component);
  const auto t0 = std::chrono::steady_clock::now();
  std::map<std::pair<std::string, std::string>, int64_t> last_sent;
  uint64_t resends = 0;
  for (const Step& s : steps) {
    auto send = [&](bool all) {
      for (size_t j = 0; j < s.inputs.size(); ++j) {
        auto& last = last_sent[s.inputs[j]];
        if (!all && last == s.stamps[j]) continue;  // the component holds it already
        const size_t i = samples.at({s.inputs[j].first, s.inputs[j].second, s.stamps[j]});
        const Output& o = plan.outputs.at(channel_of.at(s.inputs[j].first));
        dds::check(o.topic->write(o.writer.get(), f.messages[i].data, plan.keys[i]),
                   "write " + s.inputs[j].first);
        last = s.stamps[j];
      }
      dds::check(lockstep_topic.write(lockstep_writer.get(), f.messages[s.message].data, component),
                 "write step");
    };
    send(false);
    const auto give_up =
        std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                               std::chrono::duration<double>(step_timeout_s));
    auto resend_at = std::chrono::steady_clock::now() + std::chrono::milliseconds(200);
    bool acknowledged = false;
    while (!acknowledged) {
      done.take([&](const vpsc_msgs_ComponentStep& d, const dds_sample_info_t&) {
        if (component == d.component_name && d.index == s.index) acknowledged = true;
      });
      if (acknowledged) break;
      const auto now = std::chrono::steady_clock::now();
      if (dds::shutdownRequested()) return 130;
      if (now > give_up) {
        throw std::runtime_error("lockstep: " + component + " did not complete step " +
                                 std::to_string(s.index) + " within " + fixed(step_timeout_s, 1) + " s");
      }
      if (now > resend_at) {  // a best-effort input lost: send them all again (the component waits for them)
        send(true);
        ++resends;
        resend_at = now + std::chrono::milliseconds(200);
      }
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  node::info("lockstep: " + std::to_string(steps.size()) + " steps of " + component + " replayed in " +
             fixed(wall, 2) + " s (" + std::to_string(resends) + " resends)");
  return 0;
}

/// The topics `play` sends: --topics, or every graph topic of the file. The derived Foxglove channels of a
/// --foxglove recording are not graph topics: never published.
std::vector<std::string> playedTopics(const McapFile& f, const std::vector<std::string>& requested) {
  auto derived = [&](const Channel& c) { return c.metadata.count(kDerivedChannelKey) > 0; };
  for (const std::string& t : requested) {
    const Channel* c = f.channelOf(t);
    if (c && derived(*c)) {
      throw UsageError("play: --topics: '" + t +
                       "' is a derived Foxglove channel (record/export --foxglove), "
                       "not a graph topic: play publishes graph topics only");
    }
  }
  if (!requested.empty()) return requested;
  std::vector<std::string> graph;
  size_t skipped = 0;
  for (const auto& [id, c] : f.channels) {
    if (derived(c))
      ++skipped;
    else
      graph.push_back(c.topic);
  }
  if (skipped == 0) return requested;  // every topic
  if (graph.empty())
    throw UsageError("play: " + f.path + " holds only derived Foxglove channels: nothing to play");
  node::info("play: the " + std::to_string(skipped) + " derived Foxglove channels are not published");
  return graph;
}

int play(const PlayArgs& args) {
  const std::string& path = args.file;
  const BagFile bag(path);  // validated before any DDS entity exists
  if (!args.lockstep.empty()) {
    if (args.loop || args.fast || !args.topics.empty() || args.start_s > 0.0)
      throw UsageError(
          "play: --lockstep replays every recorded step once; --loop/--fast/--topics/--start do not apply");
    return playLockstep(bag, args.lockstep, args.step_timeout_s);
  }
  return playTimed(bag, playedTopics(bag.file(), args.topics), args.fast ? 0.0 : args.rate, args.loop,
                   args.start_s, args.delay_s);
}

// ------------------------------------------------------------------------------------------------ export

std::string csvCell(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

int exportFoxglove(const ExportArgs& args);

int exportCsv(const ExportArgs& args) {
  if (args.foxglove) return exportFoxglove(args);
  if (!args.foxglove_out.empty()) {
    throw UsageError("export: a second argument ('" + args.foxglove_out +
                     "') is the output of --foxglove; a CSV export writes to -o OUT");
  }
  if (!args.pair.empty() || !args.scene.empty() || args.force)
    throw UsageError("export: --pair, --scene and --force are for --foxglove, not --csv");
  if (args.topic.empty()) throw UsageError("export: --csv needs --topic T, the topic to export");
  const std::string &path = args.file, &topic = args.topic, &out = args.out;
  const BagFile bag(path);
  const Channel* c = bag.file().channelOf(topic);
  if (!c) {
    std::string list;
    for (const auto& [id, ch] : bag.file().channels) list += (list.empty() ? "" : ", ") + ch.topic;
    throw UsageError("export: '" + topic + "' is not in " + path + "; it has: " + list);
  }
  std::vector<std::string> columns;
  std::map<std::string, size_t> column_of;
  std::vector<std::pair<size_t, std::vector<idl::Field>>> rows;
  for (size_t i = 0; i < bag.file().messages.size(); ++i) {
    if (bag.file().messages[i].channel_id != c->id) continue;
    auto fields = bag.decode(i);
    for (const idl::Field& fl : fields) {
      if (column_of.emplace(fl.path, columns.size()).second) columns.push_back(fl.path);
    }
    rows.emplace_back(i, std::move(fields));
  }
  std::ofstream file;
  if (!out.empty()) {
    file.open(out);
    if (!file) throw std::runtime_error("export: cannot write " + out + ": " + std::strerror(errno));
  }
  std::ostream& os = out.empty() ? std::cout : file;
  os << "log_time_ns,publish_time_ns";
  for (const std::string& col : columns) os << "," << csvCell(col);
  os << "\n";
  std::vector<std::string> cells(columns.size());
  for (const auto& [i, fields] : rows) {
    std::fill(cells.begin(), cells.end(), std::string());
    for (const idl::Field& fl : fields) cells[column_of.at(fl.path)] = fl.text;
    const Message& m = bag.file().messages[i];
    os << m.log_time_ns << "," << m.publish_time_ns;
    for (const std::string& cell : cells) os << "," << csvCell(cell);
    os << "\n";
  }
  if (!os) throw std::runtime_error("export: write failed");
  if (!out.empty())
    node::info("export: " + std::to_string(rows.size()) + " samples of " + topic + " to " + out);
  return 0;
}

// ------------------------------------------------------------------------------------- export --foxglove

/// The definitions the graph's topics of `f` are decoded with for the derivation: the IDL its input topics'
/// schemas store (a recording made before an IDL change decodes with its own IDL); nullptr when it has none
/// of them (then the compiled-in IDL).
std::unique_ptr<idl::Definitions> graphTypesOf(const McapFile& f) {
  std::string text, from;
  for (const std::string& topic : foxglove::DerivedChannels::inputTopics()) {
    const Channel* c = f.channelOf(topic);
    if (!c || c->schema_id == 0) continue;
    const Schema& sc = f.schemas.at(c->schema_id);
    if (sc.encoding != "omgidl") continue;
    if (from.empty()) {
      text = sc.data;
      from = topic;
    } else if (sc.data != text) {
      throw McapError(f.path + ": the schemas of '" + from + "' and '" + topic +
                      "' are different IDL texts; export --foxglove decodes the graph's topics with one IDL");
    }
  }
  if (from.empty()) return nullptr;
  try {
    return std::make_unique<idl::Definitions>(
        idl::Definitions::parse(text, f.path + ": schema of '" + from + "'"));
  } catch (const idl::IdlError& e) {
    throw McapError(e.what());
  }
}

/// Thrown out of the export loop on SIGINT/SIGTERM.
struct Interrupted {};

int exportFoxglove(const ExportArgs& args) {
  namespace fs = std::filesystem;
  const std::string &in = args.file, &out = args.foxglove_out;
  if (out.empty()) {
    throw UsageError(
        "export: --foxglove needs OUT, the MCAP file to write (vpsc-bag export --foxglove FILE OUT)");
  }
  if (!args.topic.empty() || !args.out.empty()) {
    throw UsageError(std::string("export: ") + (args.topic.empty() ? "-o/--output" : "--topic") +
                     " is for --csv; --foxglove writes the whole recording to OUT ('" + out + "')");
  }
  std::error_code ec;
  if (fs::exists(out, ec)) {
    if (fs::equivalent(in, out, ec)) {
      throw UsageError(
          "export: OUT '" + out + "' is FILE '" + in +
          "' itself: --foxglove writes a new file and never changes the recording; give another OUT");
    }
    if (fs::is_directory(out, ec))
      throw UsageError("export: OUT '" + out + "' is a directory; give the path of the MCAP file to write");
    // --force replaces a recording, never a device or a FIFO: the rename would put the file in its place.
    if (!fs::is_regular_file(out, ec)) {
      throw UsageError("export: OUT '" + out +
                       "' exists and is not a regular file (a device, FIFO or socket); give the path of the "
                       "MCAP file to write");
    }
    if (!args.force) throw UsageError("export: OUT '" + out + "' exists; give --force to replace it");
  }
  const BagFile bag(in);  // a bad recording: McapError, exit 3
  const McapFile& f = bag.file();

  // The pair and the scene: the flags, else what a --foxglove recording stored.
  std::string pair = args.pair, scene = args.scene;
  FoxgloveSources stored;
  const Metadata* md = f.metadataOf(kFoxgloveMetadataName);
  if (pair.empty() || scene.empty()) {
    const std::string missing = pair.empty() && scene.empty() ? "--pair FILE and --scene FILE"
                                : pair.empty()                ? "--pair FILE"
                                                              : "--scene FILE";
    if (!md) {
      throw UsageError("export: --foxglove needs " + missing + ": " + in + " has no '" +
                       kFoxgloveMetadataName +
                       "' metadata to take them from (it was not recorded with --foxglove)");
    }
    stored = sourcesFromMetadata(*md, in);
    if (pair.empty()) pair = stored.pair_file;
    if (scene.empty()) scene = stored.scene_file;
  }
  auto from_metadata = [&](bool is_pair) {
    return std::string("the ") + (is_pair ? "pair" : "scene") + " file " + in + "'s metadata names (" +
           (is_pair ? stored.pair_file : stored.scene_file) + ", " + (is_pair ? "pair '" : "scene '") +
           (is_pair ? stored.pair_name : stored.scene_name) + "')";
  };
  const std::unique_ptr<idl::Definitions> graph_types = graphTypesOf(f);
  std::unique_ptr<FoxgloveRecording> foxglove;
  try {
    foxglove =
        std::make_unique<FoxgloveRecording>(pair, scene, graph_types ? *graph_types : projectDefinitions());
  } catch (const ConfigError& e) {
    const bool pair_stored = args.pair.empty(), scene_stored = args.scene.empty();
    if (!pair_stored && !scene_stored) throw;  // both given: the error names the file
    throw UsageError("export: " + std::string(e.what()) + " -- " +
                     (pair_stored && scene_stored ? "the pair and scene come from " + in + "'s metadata"
                      : pair_stored               ? from_metadata(true)
                                                  : from_metadata(false)) +
                     "; give --pair FILE / --scene FILE");
  }
  if (args.pair.empty() && foxglove->sources().pair_name != stored.pair_name) {
    throw UsageError("export: " + from_metadata(true) + " now holds pair '" + foxglove->sources().pair_name +
                     "'; give --pair FILE");
  }
  if (args.scene.empty() && foxglove->sources().scene_name != stored.scene_name) {
    throw UsageError("export: " + from_metadata(false) + " now holds scene '" +
                     foxglove->sources().scene_name + "'; give --scene FILE");
  }

  // The derived channels of an earlier --foxglove recording or export are made again from the graph's topics
  // -- but the camera's JPEG images and calibration only when the file has the raw images (recorded with
  // --all); without them the recorded ones are kept as they are.
  auto has_messages = [&](const std::string& topic) {
    const Channel* c = f.channelOf(topic);
    if (!c) return false;
    for (const Message& m : f.messages) {
      if (m.channel_id == c->id) return true;
    }
    return false;
  };
  std::vector<std::string> kept;
  if (!has_messages(dds::topics::kCameraImage.name)) {
    for (const std::string& t : FoxgloveRecording::cameraTopics()) {
      if (f.channelOf(t)) kept.push_back(t);
    }
  }
  foxglove->omit(kept);
  auto made_again = [&](const Channel& c) {
    if (std::find(kept.begin(), kept.end(), c.topic) != kept.end()) return false;
    return FoxgloveRecording::isDerivedTopic(c.topic) || c.metadata.count(kDerivedChannelKey) > 0;
  };
  std::string kept_list;
  for (const std::string& t : kept) kept_list += (kept_list.empty() ? "" : ", ") + t;

  // Written beside OUT and renamed when complete: a failed export leaves no half file under OUT's name.
  const std::string partial = out + ".partial";
  uint64_t copied = 0, replaced = 0;
  try {
    McapWriter w(partial, "vpsc-bag");
    std::map<uint16_t, uint16_t> schema_ids, channel_ids;
    for (const auto& [id, c] : f.channels) {
      if (made_again(c)) {
        ++replaced;
        continue;
      }
      uint16_t schema = 0;
      if (c.schema_id != 0) {
        auto it = schema_ids.find(c.schema_id);
        if (it == schema_ids.end()) {
          const Schema& sc = f.schemas.at(c.schema_id);
          it = schema_ids.emplace(c.schema_id, w.addSchema(sc.name, sc.encoding, sc.data)).first;
        }
        schema = it->second;
      }
      channel_ids[id] = w.addChannel(schema, c.topic, c.message_encoding, c.metadata);
    }
    for (const Metadata& m : f.metadata) {
      if (m.name != kFoxgloveMetadataName) w.addMetadata(m);
    }
    uint64_t first = UINT64_MAX;
    for (const Message& m : f.messages) first = std::min(first, m.log_time_ns);
    if (first == UINT64_MAX) {  // no messages: the latched ones at the time of the export
      first = static_cast<uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::system_clock::now().time_since_epoch())
                                        .count());
    }
    // The latched messages first (the scene, the frustum, the calibration, the URDF), at the first log time.
    foxglove->start(w, first);
    const std::vector<std::string>& inputs = foxglove::DerivedChannels::inputTopics();
    for (const Message& m : f.messages) {
      // SIGINT/SIGTERM: stop, leaving no partial file and nothing under OUT's name.
      if (dds::shutdownRequested()) throw Interrupted{};
      auto it = channel_ids.find(m.channel_id);
      if (it == channel_ids.end()) continue;  // a replaced derived channel
      const auto* data = reinterpret_cast<const uint8_t*>(m.data.data());
      w.write(it->second, m.log_time_ns, m.publish_time_ns, data, m.data.size());
      ++copied;
      const std::string& topic = f.channels.at(m.channel_id).topic;
      if (std::find(inputs.begin(), inputs.end(), topic) != inputs.end())
        foxglove->onSample(w, topic, m.log_time_ns, data, m.data.size());
    }
    w.close();
  } catch (const McapError& e) {  // writing OUT (the input was read whole before): not a bad recording
    fs::remove(partial, ec);
    throw std::runtime_error(std::string("export: ") + e.what());
  } catch (const Interrupted&) {
    fs::remove(partial, ec);
    node::info("export: stopped by a signal after " + std::to_string(copied) + " messages; " + out +
               " not written");
    return 130;
  } catch (...) {
    fs::remove(partial, ec);
    throw;
  }
  fs::rename(partial, out, ec);
  if (ec) {
    const std::string why = ec.message();
    fs::remove(partial, ec);
    throw std::runtime_error("export: cannot move the written file " + partial + " to " + out + ": " + why);
  }
  node::info(
      "export: " + std::to_string(copied) + " messages of " + in + " copied on " +
      std::to_string(f.channels.size() - replaced) + " channels" +
      (replaced ? " (" + std::to_string(replaced) + " derived channels of the input made again)" : "") +
      (kept.empty() ? "" : " (kept as recorded, no raw camera images to make them from: " + kept_list + ")") +
      " into " + out);
  for (const std::string& line : foxglove->report()) node::info(line);
  return 0;
}

// ----------------------------------------------------------------------------------------------- compare

int compare(const CompareArgs& args) {
  const std::string& topic = args.topic;
  const std::vector<std::string>&match = args.match, &ignore = args.ignore;
  const double tolerance = args.tolerance;
  const std::vector<std::string> files = {args.expected, args.actual};
  struct Side {
    std::map<std::string, std::vector<idl::Field>> by_key;
    size_t count = 0;
  };
  auto load = [&](const std::string& path) {
    const BagFile bag(path);
    const Channel* c = bag.file().channelOf(topic);
    if (!c) throw UsageError("compare: '" + topic + "' is not in " + path);
    Side side;
    for (size_t i = 0; i < bag.file().messages.size(); ++i) {
      if (bag.file().messages[i].channel_id != c->id) continue;
      auto fields = bag.decode(i);
      std::string key;
      for (const std::string& m : match) {
        const idl::Field* fl = idl::findField(fields, m);
        if (!fl) throw UsageError("compare: --match: " + topic + " has no field '" + m + "'");
        key += fl->text + "|";
      }
      ++side.count;
      side.by_key[key] = std::move(fields);  // a repeated key: the last sample counts
    }
    return side;
  };
  const Side expected = load(files[0]), actual = load(files[1]);
  auto ignored = [&](const std::string& path) {
    for (const std::string& p : ignore) {
      if (path.compare(0, p.size(), p) == 0 &&
          (path.size() == p.size() || path[p.size()] == '.' || path[p.size()] == '['))
        return true;
    }
    return false;
  };
  size_t matched = 0, unmatched = 0, differing = 0;
  double max_diff = 0.0;
  std::string max_where, first_text_diff;
  for (const auto& [key, ef] : expected.by_key) {
    auto it = actual.by_key.find(key);
    if (it == actual.by_key.end()) {
      if (unmatched++ < 5) node::warn("compare: no actual sample for " + key);
      continue;
    }
    ++matched;
    bool differs = false;
    std::map<std::string, const idl::Field*> af;
    for (const idl::Field& fl : it->second) af[fl.path] = &fl;
    for (const idl::Field& e : ef) {
      if (ignored(e.path)) continue;
      auto a = af.find(e.path);
      if (a == af.end()) {
        differs = true;
        if (first_text_diff.empty()) first_text_diff = key + " " + e.path + ": missing in actual";
        continue;
      }
      if (e.numeric && a->second->numeric) {
        const double d = std::abs(std::stod(e.text) - std::stod(a->second->text));
        if (d > max_diff || std::isnan(d)) {
          max_diff = std::isnan(d) ? INFINITY : d;
          max_where = key + " " + e.path + ": expected " + e.text + ", actual " + a->second->text;
        }
        differs = differs || !(d <= tolerance);
      } else if (e.text != a->second->text) {
        differs = true;
        if (first_text_diff.empty())
          first_text_diff =
              key + " " + e.path + ": expected '" + e.text + "', actual '" + a->second->text + "'";
      }
    }
    differing += differs;
  }
  std::cout << "compare " << topic << ": " << expected.count << " expected, " << actual.count
            << " actual samples; " << matched << " matched by " << match.size() << " field(s), " << unmatched
            << " expected unmatched\n"
            << "  max |difference| " << max_diff << (max_where.empty() ? "" : " at " + max_where) << "\n"
            << "  " << differing << " matched samples differ beyond tolerance " << tolerance << "\n";
  if (!first_text_diff.empty()) std::cout << "  first non-numeric difference: " << first_text_diff << "\n";
  const bool ok = matched > 0 && unmatched <= args.allow_unmatched && differing == 0;
  std::cout << (ok ? "compare: identical within tolerance\n" : "compare: DIFFERENT\n");
  return ok ? 0 : 1;
}

int run(const std::string& command, const BagArgs& args) {
  if (command == "record")
    return record(args.record);  // its errors are about the output, not a recording read
  try {
    if (command == "info") return info(args.info);
    if (command == "play") return play(args.play);
    if (command == "export") return exportCsv(args.export_csv);
    return compare(args.compare);
  } catch (const McapError& e) {
    node::log(node::Level::kError, std::string("bad recording: ") + e.what());
    return 3;
  }
}

}  // namespace

int main(int argc, char** argv) {
  BagArgs args;
  const cli::Program program = commandLine(args);
  return vpsc::node::runMain("vpsc-bag", cli::help(program), [&] {
    const cli::Command* command = cli::parse(program, argc, argv);
    return command ? run(command->subcommand, args) : 0;
  });
}
