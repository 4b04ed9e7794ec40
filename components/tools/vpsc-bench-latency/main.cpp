// vpsc-bench-latency: end-to-end latency of the graph on loopback -- operator input published -> the joint
// command made from it received -- over many samples, beside the DDS round trip measured in the same run
// (its own ping-pong through a second process) and the solver's solve time. Starts the components itself
// (robot-sim, solver, arbiter, visibility, input-mapper) on a private domain. A benchmark: it prints figures
// and never fails on a timing.
//
// With a SENDER command (after --), the input comes from outside instead: it also starts vpsc-input-bridge
// on 127.0.0.1:--bridge-port, then the sender (vpsc-input-send, vpsc-input-device, an .exe under wine...),
// and times each packet from its sender stamp to the bridge's receive stamp to the joint command made from
// it (the command's source_stamp is the sample's header.stamp), and the packets' interval jitter at both
// ends -- the input PC's side of the latency.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <thread>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

#include "clock_offset.hpp"
#include "vpsc/cli.hpp"
#include "node.hpp"
#include "process.hpp"
#include "vpsc/statistics.hpp"

namespace {

using namespace vpsc;
using node::SteadyClock;

struct Options {
  long samples = 10000, pings = 10000;
  double rate_hz = 100.0;
  std::string params_dir = VPSC_PARAMS_DIR;
  std::string bin_dir;  ///< default: see main()
  std::string log_dir, record_file, security_dir, packets_csv;
  std::string record_batch_ms = "0";  ///< passed on to vpsc-bag record as given (checked as a number)
  bool echo = false;
  // The sender mode: a program of the input PC's side sends packets to a bridge this benchmark starts.
  std::vector<std::string> sender;  ///< the program and its arguments; empty: the probe publishes the input
  long bridge_port = 0;             ///< 0: not given
  long domain = -1;                 ///< -1: from the pid
  double duration_s = 30.0;
  bool samples_given = false, pings_given = false, duration_given = false;
};

cli::Command commandLine(Options& o) {
  double batch_ms = 0.0;  // the option's range and default; the text itself goes to vpsc-bag
  return {
      "vpsc-bench-latency",
      "",
      "End-to-end latency of the graph on loopback (operator input published -> the joint command made from\n"
      "it received), beside the DDS round trip measured in the same run and the solver's solve time. Starts\n"
      "the components itself on a private domain. A benchmark: it prints figures and never fails on them.\n"
      "With -- SENDER ARGS...: also starts vpsc-input-bridge on 127.0.0.1:--bridge-port, then SENDER (which\n"
      "must send its operator-input packets there), and times each packet: sender stamp -> bridge receive ->\n"
      "joint command, and the packet interval jitter of both stamps against 1/--rate.",
      {cli::integer("--samples", "N", &o.samples, 10, 10000000, "operator samples to time (not with SENDER)")
           .storeWith([&o](const cli::Value& v) {
             o.samples = static_cast<long>(v.integer);
             o.samples_given = true;
           }),
       cli::number("--rate", "HZ", &o.rate_hz, 1.0, 1000.0, "Hz",
                   "operator input rate (the solver's rate is its params file's); with SENDER: the rate it "
                   "sends at, the jitter's reference"),
       cli::integer("--pings", "N", &o.pings, 0, 10000000, "DDS ping-pong round trips (not with SENDER)")
           .storeWith([&o](const cli::Value& v) {
             o.pings = static_cast<long>(v.integer);
             o.pings_given = true;
           }),
       cli::integer("--domain", "N", &o.domain, 0, 232, "the private DDS domain")
           .defaultText("150 + this process's pid % 50"),
       cli::integer("--bridge-port", "N", &o.bridge_port, 1, 65535,
                    "with SENDER (required): the UDP port of the bridge this benchmark starts on 127.0.0.1"),
       cli::path("--packets-csv", "FILE", &o.packets_csv,
                 "with SENDER: every packet the bridge forwarded, one row each (sequence, sender / receive / "
                 "command / safe command times in wall ns, both hands' buttons, timed after the warm-up), for "
                 "joining with a device's own event log"),
       cli::number("--duration", "S", &o.duration_s, 1.0, 3600.0, "s",
                   "with SENDER: the longest it runs; stopped (SIGTERM) after this, if it has not ended")
           .storeWith([&o](const cli::Value& v) {
             o.duration_s = v.number;
             o.duration_given = true;
           }),
       cli::path("--params-dir", "DIR", &o.params_dir, "the params directory"),
       cli::path("--bin-dir", "DIR", &o.bin_dir, "where the component executables are")
           .defaultText("the build's components folder, else next to this program"),
       cli::path("--log-dir", "DIR", &o.log_dir, "the component logs").defaultText("a new folder under /tmp"),
       cli::path("--record", "FILE", &o.record_file,
                 "also run `vpsc-bag record --all -o FILE` during the run (the recorder's overhead: compare "
                 "with a run without it)"),
       cli::number("--record-batch-ms", "MS", &batch_ms, 0.0, 1000.0, "ms",
                   "the recorder's --batch-ms (0: woken by every sample)")
           .storeWith([&o](const cli::Value& v) { o.record_batch_ms = v.text; }),
       cli::path("--security", "DIR", &o.security_dir,
                 "run everything with DDS Security, each component as its own identity and this benchmark as "
                 "vpsc-bench (DIR made by launch-scripts/security.sh create --with-bench)"),
       cli::flag("--echo", &o.echo, "be the ping-pong echo process (this benchmark starts one itself)"),
       cli::arguments("SENDER", &o.sender,
                      "after --: a program of the input PC's side and its arguments, started once the graph "
                      "runs (a name without / is looked up in PATH)")
           .optional()}};
}

const dds::TopicSpec kPing{"vpsc_bench/ping", &vpsc_msgs_OperatorInput_desc, dds::QosProfile::kControlStream};
const dds::TopicSpec kPong{"vpsc_bench/pong", &vpsc_msgs_OperatorInput_desc, dds::QosProfile::kControlStream};

/// Nearest-rank percentile; NaN (printed as such) when there are no values.
double percentile(const std::vector<double>& v, double p) {
  return vpsc::percentile(v, p, std::nan(""));
}

void printRow(const char* what, const std::vector<double>& v) {
  std::printf("  %-44s %8zu %9.3f %9.3f %9.3f\n", what, v.size(), percentile(v, 0.5), percentile(v, 0.99),
              v.empty() ? std::nan("") : *std::max_element(v.begin(), v.end()));
}

/// The echo side of the ping-pong (a child process): returns every ping on the pong topic.
int echo() {
  dds::Participant participant;
  dds::Reader<vpsc_msgs_OperatorInput> ping(participant, kPing);
  dds::Writer<vpsc_msgs_OperatorInput> pong(participant, kPong);
  dds::WaitSet ws(participant);
  ws.attach(ping.condition());
  while (ws.waitUntil(SteadyClock::now() + std::chrono::seconds(1))) {
    ping.take([&](const vpsc_msgs_OperatorInput& m, const dds_sample_info_t&) { pong.write(m); });
  }
  return 0;
}

/// `name` as a program to start: a path as given (it must be an executable file), a bare name from PATH.
std::string findProgram(const std::string& name) {
  namespace fs = std::filesystem;
  auto executable = [](const fs::path& p) {
    std::error_code ec;
    return fs::is_regular_file(p, ec) && access(p.c_str(), X_OK) == 0;
  };
  if (name.find('/') != std::string::npos) {
    if (!executable(name)) throw cli::UsageError("SENDER: '" + name + "' is not an executable file");
    return name;
  }
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "";
  for (size_t at = 0; at <= dirs.size();) {
    const size_t end = std::min(dirs.find(':', at), dirs.size());
    const std::string dir = dirs.substr(at, end - at);
    if (!dir.empty() && executable(fs::path(dir) / name)) return (fs::path(dir) / name).string();
    at = end + 1;
  }
  throw cli::UsageError("SENDER: no program '" + name + "' in PATH; give its path");
}

/// One vpsc/operator_input sample from the bridge, as the sender mode keeps it.
struct BridgedSample {
  uint32_t sequence;
  int64_t sender_ns;   ///< sender_stamp: the sender's clock at send (here, the same host's clock)
  int64_t receive_ns;  ///< header.stamp: the bridge's clock at receipt
  double taken_s;      ///< this benchmark's monotonic clock when taken (the clock-offset window's clock)
  uint32_t buttons[2];  ///< right hand's (clutch), left hand's (nudge, exploration)
};

/// The inter-packet intervals of consecutive sequence numbers (a gap breaks a pair: no interval across a lost
/// packet), ms, from one of the two stamps.
std::vector<double> intervalsMs(const std::vector<BridgedSample>& v, bool sender_side) {
  std::vector<double> out;
  for (size_t i = 1; i < v.size(); ++i) {
    if (v[i].sequence != v[i - 1].sequence + 1u) continue;
    const int64_t a = sender_side ? v[i - 1].sender_ns : v[i - 1].receive_ns;
    const int64_t b = sender_side ? v[i].sender_ns : v[i].receive_ns;
    out.push_back(1e-6 * static_cast<double>(b - a));
  }
  return out;
}

/// The jitter row: intervals' count and mean, the standard deviation of (interval - period) -- of the
/// interval itself -- and the p99 and max of |interval - period|.
void printJitterRow(const char* what, const std::vector<double>& intervals_ms, double period_ms) {
  std::vector<double> deviation;
  double sum = 0.0, sum_sq = 0.0;
  for (const double x : intervals_ms) {
    deviation.push_back(std::fabs(x - period_ms));
    sum += x - period_ms;
    sum_sq += (x - period_ms) * (x - period_ms);
  }
  const double n = static_cast<double>(intervals_ms.size());
  const double mean_dev = n > 0 ? sum / n : std::nan("");
  const double sd = n > 1 ? std::sqrt(std::max(0.0, (sum_sq - n * mean_dev * mean_dev) / (n - 1))) : std::nan("");
  std::printf("  %-44s %8zu %9.3f %9.3f %9.3f %9.3f\n", what, intervals_ms.size(), period_ms + mean_dev, sd,
              percentile(deviation, 0.99),
              deviation.empty() ? std::nan("") : *std::max_element(deviation.begin(), deviation.end()));
}

struct SenderRun {
  const Options& options;
  std::string program;  ///< options.sender's first word, resolved
  std::string log_dir;
  std::vector<std::string> env;
};

// The first packets are not measured: the camera's first view search and recovery are not the steady state
// (as the probe's 300 warm-up samples).
constexpr double kSenderWarmupS = 3.0;
// After the sender ends: the last packets' commands are still on their way.
constexpr double kSenderDrainS = 1.0;

int runSender(const SenderRun& r, dds::WaitSet& ws, dds::Reader<vpsc_msgs_JointCommand>& commands,
              dds::Reader<vpsc_msgs_JointCommand>& safe_commands, dds::Reader<vpsc_msgs_OperatorInput>& bridged,
              dds::Reader<vpsc_msgs_ComponentStatus>& component_status,
              dds::Reader<vpsc_msgs_EndEffectorGoal>& goals, dds::Reader<vpsc_msgs_SolverStatus>& solver_status,
              std::vector<node::ChildProcess>& children, const std::string& domain) {
  const Options& o = r.options;
  // The graph's own cadence settles a moment after the bridge's writer is matched to this reader (the
  // mapper's reader is matched in the same discovery round, not at the same instant).
  std::this_thread::sleep_for(std::chrono::seconds(1));
  std::string command_line;
  for (const std::string& a : o.sender) command_line += (command_line.empty() ? "" : " ") + a;
  std::fprintf(stderr, "starting the sender (%.0f Hz, at most %.0f s): %s\n", o.rate_hz, o.duration_s,
               command_line.c_str());
  const std::string sender_log = r.log_dir + "/sender.log";
  node::ChildProcess sender(r.program, std::vector<std::string>(o.sender.begin() + 1, o.sender.end()), r.env,
                            sender_log, true);
  const auto started = SteadyClock::now();
  const auto stop_at = started + std::chrono::duration_cast<SteadyClock::duration>(
                                     std::chrono::duration<double>(o.duration_s));
  std::vector<BridgedSample> samples;
  std::map<int64_t, int64_t> command_at, safe_at;  // source stamp (ns) -> first arrival here (wall ns)
  std::string bridge_status;
  auto takeAll = [&] {
    const double taken_s = node::secondsSince(started);
    bridged.take([&](const vpsc_msgs_OperatorInput& m, const dds_sample_info_t&) {
      samples.push_back({m.sample_number, node::toNanoseconds(m.sender_stamp), node::toNanoseconds(m.header.stamp),
                         taken_s, {m.controllers[0].buttons, m.controllers[1].buttons}});
    });
    component_status.take([&](const vpsc_msgs_ComponentStatus& m, const dds_sample_info_t&) {
      if (std::string(m.component_name) == "vpsc-input-bridge") bridge_status = m.message;
    });
    goals.take([](const vpsc_msgs_EndEffectorGoal&, const dds_sample_info_t&) {});
    solver_status.take([](const vpsc_msgs_SolverStatus&, const dds_sample_info_t&) {});
  };
  auto takeCommands = [&] {
    const int64_t now_ns = node::toNanoseconds(node::nowStamp());
    // The first command made from a sample counts (a held goal republished carries the same stamp).
    commands.take([&](const vpsc_msgs_JointCommand& c, const dds_sample_info_t&) {
      if (std::string(c.arm) == "manipulator") command_at.emplace(node::toNanoseconds(c.source_stamp), now_ns);
    });
    safe_commands.take([&](const vpsc_msgs_JointCommand& c, const dds_sample_info_t&) {
      if (std::string(c.arm) == "manipulator") safe_at.emplace(node::toNanoseconds(c.source_stamp), now_ns);
    });
  };
  bool stopped_by_us = false;
  std::optional<SteadyClock::time_point> drain_until;
  for (;;) {
    const auto now = SteadyClock::now();
    if (!drain_until) {
      if (!sender.running()) {
        drain_until = now + std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(kSenderDrainS));
      } else if (now >= stop_at) {
        stopped_by_us = true;
        sender.stop(10.0);  // its report, if it prints one at exit, is in its log
        continue;
      }
    } else if (now >= *drain_until) {
      break;
    }
    // Woken by the commands (their arrival time is the measurement); the samples in batches every 10 ms.
    if (!ws.waitUntil(now + std::chrono::milliseconds(10))) return 1;
    takeCommands();
    takeAll();
    for (node::ChildProcess& c : children) {
      if (!c.running()) throw std::runtime_error("a component exited during the run; see " + c.logFile());
    }
  }
  const int sender_exit = sender.exitCode();
  for (node::ChildProcess& c : children) c.stop();

  // Per packet, after the warm-up: sender -> bridge receive -> the (safe) joint command made from it.
  const int64_t from_ns =
      samples.empty() ? 0 : samples.front().receive_ns + static_cast<int64_t>(kSenderWarmupS * 1e9);
  std::vector<BridgedSample> measured;
  for (const BridgedSample& b : samples)
    if (b.receive_ns >= from_ns) measured.push_back(b);
  std::vector<double> send_receive_ms, receive_command_ms, send_command_ms, send_safe_ms, above_quickest_ms;
  long without_command = 0;
  input::SenderClockOffset offset(10.0);  // as vpsc-input-bridge's status: the same estimator, the same window
  for (const BridgedSample& b : samples) {
    offset.add(static_cast<uint64_t>(std::max<int64_t>(0, b.sender_ns)), b.receive_ns, b.taken_s);
    if (b.receive_ns < from_ns) continue;  // the estimator still learns from the warm-up's packets
    send_receive_ms.push_back(1e-6 * static_cast<double>(b.receive_ns - b.sender_ns));
    if (const auto above = offset.delayAboveQuickestNs(static_cast<uint64_t>(std::max<int64_t>(0, b.sender_ns)),
                                                       b.receive_ns, b.taken_s))
      above_quickest_ms.push_back(1e-6 * static_cast<double>(*above));
    const auto c = command_at.find(b.receive_ns);
    if (c == command_at.end()) {
      ++without_command;
    } else {
      receive_command_ms.push_back(1e-6 * static_cast<double>(c->second - b.receive_ns));
      send_command_ms.push_back(1e-6 * static_cast<double>(c->second - b.sender_ns));
    }
    const auto sc = safe_at.find(b.receive_ns);
    if (sc != safe_at.end()) send_safe_ms.push_back(1e-6 * static_cast<double>(sc->second - b.sender_ns));
  }
  long gaps = 0;
  for (size_t i = 1; i < samples.size(); ++i)
    if (samples[i].sequence != samples[i - 1].sequence + 1u) ++gaps;
  if (!o.packets_csv.empty()) {
    std::ofstream csv(o.packets_csv);
    csv << "sequence,sender_ns,receive_ns,command_ns,safe_command_ns,right_buttons,left_buttons,timed\n";
    for (const BridgedSample& b : samples) {
      const auto c = command_at.find(b.receive_ns);
      const auto sc = safe_at.find(b.receive_ns);
      csv << b.sequence << ',' << b.sender_ns << ',' << b.receive_ns << ','
          << (c == command_at.end() ? std::string() : std::to_string(c->second)) << ','
          << (sc == safe_at.end() ? std::string() : std::to_string(sc->second)) << ',' << b.buttons[0] << ','
          << b.buttons[1] << ',' << (b.receive_ns >= from_ns ? 1 : 0) << '\n';
    }
    if (!csv) throw std::runtime_error("--packets-csv: cannot write '" + o.packets_csv + "'");
  }

  char host[64] = "";
  gethostname(host, sizeof host - 1);
  std::printf("vpsc-bench-latency on %s (%ld cores), loopback, DDS domain %s, sender at %.0f Hz: %s\n", host,
              sysconf(_SC_NPROCESSORS_ONLN), domain.c_str(), o.rate_hz, command_line.c_str());
  std::printf("  %-44s %8s %9s %9s %9s\n", "ms", "packets", "median", "p99", "max");
  printRow("sender stamp -> bridge receive", send_receive_ms);
  printRow("bridge receive -> joint command", receive_command_ms);
  printRow("sender stamp -> joint command", send_command_ms);
  printRow("sender stamp -> safe command to the arms", send_safe_ms);
  printRow("sender -> receive, above the quickest (10 s)", above_quickest_ms);
  std::printf("  packets: %zu received (%zu timed after the first %.0f s), %ld sequence gaps; without a joint "
              "command: %ld of %zu (superseded by a newer one before the solver's cycle, or lost)\n",
              samples.size(), measured.size(), kSenderWarmupS, gaps, without_command, measured.size());
  const auto bound = offset.upperBoundNs(samples.empty() ? 0.0 : samples.back().taken_s);
  std::printf("  clock offset (this host - sender) <= %.3f ms: the least receive - send of the last 10 s, the "
              "offset + the quickest one-way delay (one host here: the offset is 0)\n",
              bound ? 1e-6 * static_cast<double>(*bound) : std::nan(""));
  std::printf("  the bridge's status: %s\n", bridge_status.empty() ? "(none received)" : bridge_status.c_str());
  const double period_ms = 1000.0 / o.rate_hz;
  std::printf("  %-44s %8s %9s %9s %9s %9s\n", "packet interval, ms", "pairs", "mean", "std-dev", "p99|dev|",
              "max|dev|");
  printJitterRow("sender stamps", intervalsMs(measured, true), period_ms);
  printJitterRow("bridge receive stamps", intervalsMs(measured, false), period_ms);
  std::printf("  (|dev| = |interval - %.3f ms|, over consecutive sequence numbers only)\n", period_ms);
  std::printf("  the sender %s (exit status %d); its log: %s\n",
              stopped_by_us ? "was stopped after --duration" : "ended by itself", sender_exit, sender_log.c_str());
  return 0;
}

int run(Options& options, const char* argv0) {
  if (options.echo) return echo();
  const bool with_sender = !options.sender.empty();
  if (with_sender && options.bridge_port == 0)
    throw cli::UsageError("SENDER needs --bridge-port N: the port the bridge listens on and SENDER sends to");
  if (with_sender && (options.samples_given || options.pings_given))
    throw cli::UsageError(std::string(options.samples_given ? "--samples" : "--pings") +
                          " is for the probe's own input; with SENDER the sender decides how many packets (and "
                          "--duration bounds its run)");
  if (!with_sender && (options.bridge_port != 0 || options.duration_given || !options.packets_csv.empty()))
    throw cli::UsageError(std::string(options.bridge_port != 0 ? "--bridge-port"
                                      : options.duration_given ? "--duration"
                                                               : "--packets-csv") +
                          " goes with a SENDER command after --");
  std::string sender_program;
  if (with_sender) sender_program = findProgram(options.sender.front());
  long &samples = options.samples, &pings = options.pings;
  double& rate_hz = options.rate_hz;
  std::string &params_dir = options.params_dir, &bin_dir = options.bin_dir, &log_dir = options.log_dir;
  std::string &record_file = options.record_file, &record_batch_ms = options.record_batch_ms;
  std::string& security_dir = options.security_dir;
  if (bin_dir.empty()) {
    bin_dir = std::filesystem::path(argv0).parent_path().parent_path().string() + "/components";
    if (!std::filesystem::exists(bin_dir + "/vpsc-solver"))
      bin_dir = std::filesystem::path(argv0).parent_path().string();
  }
  if (!security_dir.empty()) {
    security_dir = std::filesystem::absolute(security_dir).string();
    if (!std::filesystem::exists(security_dir + "/config/vpsc-bench.xml")) {
      // A deployment's material leaves the benchmark's identity out: its probe may publish operator input.
      throw cli::UsageError("--security: no identity vpsc-bench in '" + security_dir +
                            "' (expected config/vpsc-bench.xml): the benchmark needs its own material, made "
                            "with launch-scripts/security.sh create --dir DIR --with-bench (not for a "
                            "deployment: vpsc-bench may publish vpsc/operator_input)");
    }
  }
  if (log_dir.empty()) {
    char tmpl[] = "/tmp/vpsc-bench-latency-XXXXXX";
    if (mkdtemp(tmpl) == nullptr) throw std::runtime_error("cannot create a log directory under /tmp");
    log_dir = tmpl;
  }
  std::filesystem::create_directories(log_dir);
  // A private domain on the loopback config: nothing else on this machine sees these samples.
  const std::string domain = std::to_string(options.domain >= 0 ? options.domain : 150 + getpid() % 50);
  const std::string uri = "file://" + std::filesystem::absolute(params_dir + "/dds/loopback.xml").string();
  // With --security every process gets its identity's config after the network config.
  auto uriFor = [&](const std::string& identity) {
    return security_dir.empty() ? uri : uri + ",file://" + security_dir + "/config/" + identity + ".xml";
  };
  auto envFor = [&](const std::string& identity) {
    return std::vector<std::string>{"VPSC_DOMAIN_ID=" + domain, "CYCLONEDDS_URI=" + uriFor(identity)};
  };
  setenv("VPSC_DOMAIN_ID", domain.c_str(), 1);
  setenv("CYCLONEDDS_URI", uriFor("vpsc-bench").c_str(), 1);
  if (!security_dir.empty()) setenv("VPSC_SECURITY_DIR", security_dir.c_str(), 1);  // the configs' ${...}

  std::vector<node::ChildProcess> children;
  for (const char* c : {"robot-sim", "safety-gate", "solver", "arbiter", "visibility", "input-mapper"}) {
    children.emplace_back(bin_dir + "/vpsc-" + c,
                          std::vector<std::string>{"--params", params_dir + "/nodes/" + c + ".yaml"},
                          envFor(std::string("vpsc-") + c), log_dir + "/" + c + ".log");
  }
  children.emplace_back(std::string(argv0), std::vector<std::string>{"--echo"}, envFor("vpsc-bench"),
                        log_dir + "/echo.log");
  if (with_sender) {
    // The bridge on the loopback only (the shipped file listens on every interface): this benchmark's packets
    // come from this host, and nothing else should reach its graph.
    const std::string bridge_params = log_dir + "/input-bridge.yaml";
    std::ofstream(bridge_params) << "listen_address: 127.0.0.1\nport: " << options.bridge_port
                                 << "\nrestart_after_s: 1.0\nsilence_warning_s: 0.5\n";
    children.emplace_back(bin_dir + "/vpsc-input-bridge", std::vector<std::string>{"--params", bridge_params},
                          envFor("vpsc-input-bridge"), log_dir + "/input-bridge.log");
  }
  if (!record_file.empty()) {
    children.emplace_back(
        bin_dir + "/vpsc-bag",
        std::vector<std::string>{"record", "--all", "-o", record_file, "--batch-ms", record_batch_ms},
        envFor("vpsc-recorder"), log_dir + "/bag.log");
  }

  dds::Participant participant;
  dds::Writer<vpsc_msgs_OperatorInput> input(participant, dds::topics::kOperatorInput);
  dds::Reader<vpsc_msgs_EndEffectorGoal> goals(participant, dds::topics::kEeGoal);
  dds::Reader<vpsc_msgs_JointCommand> commands(participant, dds::topics::kJointCommands);
  // What the arms get: the safety gate's forwarded commands (the solver's, with their source stamps).
  dds::Reader<vpsc_msgs_JointCommand> safe_commands(participant, dds::topics::kSafeJointCommands);
  dds::Reader<vpsc_msgs_SolverStatus> status(participant, dds::topics::kSolverStatus);
  dds::Writer<vpsc_msgs_OperatorInput> ping(participant, kPing);
  dds::Reader<vpsc_msgs_OperatorInput> pong(participant, kPong);
  dds::WaitSet ws(participant);
  ws.attach(commands.condition());
  ws.attach(safe_commands.condition());
  dds::WaitSet pong_ws(participant);
  pong_ws.attach(pong.condition());

  // Sender mode: the bridge's samples, kept deep (taken in batches, not woken for: a wake-up per sample
  // would compete with the graph), and the bridge's status.
  std::optional<dds::Reader<vpsc_msgs_OperatorInput>> bridged;
  std::optional<dds::Reader<vpsc_msgs_ComponentStatus>> component_status;
  if (with_sender) {
    bridged.emplace(participant, dds::topics::kOperatorInput, nullptr, 8192);
    component_status.emplace(participant, dds::topics::kComponentStatus);
  }

  // Ready when the mapper and the solver are matched and commands flow (and the bridge's writer is matched).
  std::fprintf(stderr, "starting the graph on DDS domain %s (logs in %s)...\n", domain.c_str(),
               log_dir.c_str());
  const auto ready_by = SteadyClock::now() + std::chrono::seconds(60);
  bool flowing = false;
  while (!flowing || input.matchedReaders() == 0 || ping.matchedReaders() == 0 ||
         (bridged && bridged->matchedWriters() == 0)) {
    if (!ws.waitUntil(SteadyClock::now() + std::chrono::milliseconds(100))) return 1;
    commands.take([&](const vpsc_msgs_JointCommand&, const dds_sample_info_t&) { flowing = true; });
    goals.take([](const vpsc_msgs_EndEffectorGoal&, const dds_sample_info_t&) {});
    for (node::ChildProcess& c : children) {
      if (!c.running()) throw std::runtime_error("a component exited at start; see " + c.logFile());
    }
    if (SteadyClock::now() > ready_by)
      throw std::runtime_error("the graph did not start within 60 s; logs in " + log_dir);
  }

  if (with_sender) {
    SenderRun r{options, sender_program, log_dir, envFor("vpsc-bench")};
    return runSender(r, ws, commands, safe_commands, *bridged, *component_status, goals, status, children,
                     domain);
  }

  // The operator: clutch held, the hand on a 3 cm circle at 0.25 Hz (real solves, not a resting arm).
  std::map<long long, SteadyClock::time_point> sent, warmup_sent,
      sent_safe;  // source stamp (ns) -> when published
  std::vector<double> e2e_ms, e2e_safe_ms, mapper_ms, solve_ms;
  long commands_without_sample = 0;
  const auto period =
      std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(1.0 / rate_hz));
  const long warmup = 300;  // 3 s: the camera's first view search and recovery are not the steady state
  auto next = SteadyClock::now();
  std::fprintf(stderr, "timing %ld operator samples at %.0f Hz (%.0f s)...\n", samples, rate_hz,
               double(samples + warmup) / rate_hz);
  for (long i = 0; i < samples + warmup + 20; ++i) {
    if (i < samples + warmup) {
      vpsc_msgs_OperatorInput m{};
      const vpsc_msgs_Time stamp = node::nowStamp();
      node::fillHeader(m.header, "tracking", stamp);
      m.sender_stamp = stamp;  // this probe is the sender, on the graph's host
      m.sample_number = static_cast<uint32_t>(i);
      const double t = double(i) / rate_hz, a = 2.0 * M_PI * 0.25 * t;
      m.controllers[0].tracking_valid = m.controllers[1].tracking_valid = true;
      m.controllers[0].pose =
          node::toMsg(Eigen::Vector3d(0.2 + 0.03 * std::cos(a), 1.0 + 0.03 * std::sin(a), -0.3),
                      Eigen::Quaterniond::Identity());
      m.controllers[1].pose = node::toMsg(Eigen::Vector3d(-0.2, 1.0, -0.3), Eigen::Quaterniond::Identity());
      m.controllers[0].buttons = i >= 5 ? 1u : 0u;  // clutch after a few samples (press edge needed)
      (i >= warmup ? sent : warmup_sent)[node::toNanoseconds(stamp)] = SteadyClock::now();
      if (i >= warmup) sent_safe[node::toNanoseconds(stamp)] = sent[node::toNanoseconds(stamp)];
      input.write(m);
    }
    next += period;
    while (SteadyClock::now() < next) {
      if (!ws.waitUntil(next)) return 1;
      const auto now = SteadyClock::now();
      // The mapper's hop from its own stamps (same host clock): published minus the operator sample's stamp.
      // Read here, not woken for: a wake-up of this process per goal would compete with the solver.
      goals.take([&](const vpsc_msgs_EndEffectorGoal& g, const dds_sample_info_t&) {
        if (sent.count(node::toNanoseconds(g.source_stamp)) != 0)
          mapper_ms.push_back(
              1e-6 * double(node::toNanoseconds(g.header.stamp) - node::toNanoseconds(g.source_stamp)));
      });
      commands.take([&](const vpsc_msgs_JointCommand& c, const dds_sample_info_t&) {
        if (std::string(c.arm) != "manipulator" || (c.source_stamp.sec == 0 && c.source_stamp.nanosec == 0))
          return;
        auto it = sent.find(node::toNanoseconds(c.source_stamp));
        if (it == sent.end()) {
          if (warmup_sent.count(node::toNanoseconds(c.source_stamp)) == 0) ++commands_without_sample;
          return;
        }
        e2e_ms.push_back(std::chrono::duration<double, std::milli>(now - it->second).count());
        sent.erase(it);  // the first command made from a sample counts
      });
      safe_commands.take([&](const vpsc_msgs_JointCommand& c, const dds_sample_info_t&) {
        if (std::string(c.arm) != "manipulator") return;
        auto it = sent_safe.find(node::toNanoseconds(c.source_stamp));
        if (it == sent_safe.end()) return;  // the gate's own holds carry no source stamp
        e2e_safe_ms.push_back(std::chrono::duration<double, std::milli>(now - it->second).count());
        sent_safe.erase(it);
      });
    }
    status.take([&](const vpsc_msgs_SolverStatus& s, const dds_sample_info_t&) {
      if (s.state != vpsc_msgs_SOLVER_WAITING && s.state != vpsc_msgs_SOLVER_INPUTS_STALE && i >= warmup)
        solve_ms.push_back(s.solve_time_ms);
    });
  }
  const long lost = static_cast<long>(sent.size());

  // DDS round trip in the same run, with the graph still running: ping -> echo process -> pong.
  std::vector<double> rtt_ms;
  long ping_lost = 0;
  for (long i = 0; i < pings; ++i) {
    vpsc_msgs_OperatorInput m{};
    m.sample_number = static_cast<uint32_t>(i);
    const auto t0 = SteadyClock::now();
    ping.write(m);
    bool got = false;
    const auto until = t0 + std::chrono::milliseconds(100);
    while (!got && SteadyClock::now() < until) {
      if (!pong_ws.waitUntil(until)) return 1;
      pong.take([&](const vpsc_msgs_OperatorInput& r, const dds_sample_info_t&) {
        if (r.sample_number == static_cast<uint32_t>(i)) got = true;
      });
    }
    if (got) {
      rtt_ms.push_back(std::chrono::duration<double, std::milli>(SteadyClock::now() - t0).count());
    } else {
      ++ping_lost;
    }
    // Paced like the operator input: each ping finds the processes idle, as each operator sample does.
    if (!pong_ws.waitUntil(t0 + period)) return 1;
    pong.take([](const vpsc_msgs_OperatorInput&, const dds_sample_info_t&) {});
  }
  for (node::ChildProcess& c : children) c.stop();

  char host[64] = "";
  gethostname(host, sizeof host - 1);
  std::printf("vpsc-bench-latency on %s (%ld cores), loopback, DDS domain %s%s\n", host,
              sysconf(_SC_NPROCESSORS_ONLN), domain.c_str(),
              record_file.empty() ? "" : (", recording every topic to " + record_file).c_str());
  std::printf("  %-44s %8s %9s %9s %9s\n", "ms", "samples", "median", "p99", "max");
  printRow("operator input -> joint command (end to end)", e2e_ms);
  printRow("operator input -> safe command to the arms", e2e_safe_ms);
  printRow("operator input -> EE goal published (mapper)", mapper_ms);
  printRow("solve time (solver status)", solve_ms);
  printRow("DDS round trip (ping-pong via a 2nd process)", rtt_ms);
  std::printf("  samples without a command: %ld of %ld; pings lost: %ld\n", lost, samples, ping_lost);
  if (commands_without_sample > 0)
    std::printf("  commands with an unknown source stamp: %ld\n", commands_without_sample);
  const double target = percentile(solve_ms, 0.99) + 1.0;
  std::printf("  target: end-to-end p99 <= solve p99 + 1 ms = %.3f ms: %s (%.3f ms)\n", target,
              percentile(e2e_ms, 0.99) <= target ? "met" : "NOT met", percentile(e2e_ms, 0.99));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  const cli::Command command = commandLine(options);
  return vpsc::node::runMain("vpsc-bench-latency", cli::help(command),
                             [&] { return cli::parse(command, argc, argv) ? run(options, argv[0]) : 0; });
}
