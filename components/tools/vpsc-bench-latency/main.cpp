// vpsc-bench-latency: end-to-end latency of the graph on loopback -- operator input published -> the joint
// command made from it received -- over many samples, beside the DDS round trip measured in the same run
// (its own ping-pong through a second process) and the solver's solve time. Starts the components itself
// (robot-sim, solver, arbiter, visibility, input-mapper) on a private domain. A benchmark: it prints figures
// and never fails on a timing.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>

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
  std::string log_dir, record_file, security_dir;
  std::string record_batch_ms = "0";  ///< passed on to vpsc-bag record as given (checked as a number)
  bool echo = false;
};

cli::Command commandLine(Options& o) {
  double batch_ms = 0.0;  // the option's range and default; the text itself goes to vpsc-bag
  return {
      "vpsc-bench-latency",
      "",
      "End-to-end latency of the graph on loopback (operator input published -> the joint command made from\n"
      "it received), beside the DDS round trip measured in the same run and the solver's solve time. Starts\n"
      "the components itself on a private domain. A benchmark: it prints figures and never fails on them.",
      {cli::integer("--samples", "N", &o.samples, 10, 10000000, "operator samples to time"),
       cli::number("--rate", "HZ", &o.rate_hz, 1.0, 1000.0, "Hz",
                   "operator input rate (the solver's rate is its params file's)"),
       cli::integer("--pings", "N", &o.pings, 0, 10000000, "DDS ping-pong round trips"),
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
       cli::flag("--echo", &o.echo, "be the ping-pong echo process (this benchmark starts one itself)")}};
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

int run(Options& options, const char* argv0) {
  if (options.echo) return echo();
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
  const std::string domain = std::to_string(150 + getpid() % 50);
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

  // Ready when the mapper and the solver are matched and commands flow.
  std::fprintf(stderr, "starting the graph on DDS domain %s (logs in %s)...\n", domain.c_str(),
               log_dir.c_str());
  const auto ready_by = SteadyClock::now() + std::chrono::seconds(60);
  bool flowing = false;
  while (!flowing || input.matchedReaders() == 0 || ping.matchedReaders() == 0) {
    if (!ws.waitUntil(SteadyClock::now() + std::chrono::milliseconds(100))) return 1;
    commands.take([&](const vpsc_msgs_JointCommand&, const dds_sample_info_t&) { flowing = true; });
    goals.take([](const vpsc_msgs_EndEffectorGoal&, const dds_sample_info_t&) {});
    for (node::ChildProcess& c : children) {
      if (!c.running()) throw std::runtime_error("a component exited at start; see " + c.logFile());
    }
    if (SteadyClock::now() > ready_by)
      throw std::runtime_error("the graph did not start within 60 s; logs in " + log_dir);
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
