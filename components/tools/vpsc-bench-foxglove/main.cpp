// vpsc-bench-foxglove: what the Foxglove live view costs, in one run. Starts the demo's graph (robot-sim,
// safety-gate, solver, arbiter, visibility, input-mapper, camera-sim, a looping scripted operator) and
// vpsc-foxglove-bridge on a private DDS domain -- or attaches to a running graph and bridge (--attach) --
// and measures with 0, 1 and N (default 8) Foxglove WebSocket clients connected, each subscribed to every
// channel (or to what the committed layout shows, --subscribe layout):
//   - the bridge's CPU (its /proc/PID/stat utime + stime over the interval) and resident memory;
//   - the delay graph -> client of vpsc/joint_states (from its DDS source timestamp) and of the JPEG camera
//     channel (from the image's capture stamp), median and p99 over every client;
//   - the solver's solve time (vpsc/solver_status solve_time_ms, median and p99) and its cycle rate.
// Same host: the clients' receive wall clock minus the message's timestamp. A benchmark: it prints figures
// (a table, and YAML with --yaml) and never fails on them.
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <thread>

#include "node.hpp"
#include "process.hpp"
#include "vpsc/cli.hpp"
#include "vpsc/statistics.hpp"
#include "ws_client.hpp"

namespace {

using namespace vpsc;
using node::SteadyClock;

constexpr const char* kJointStates = "vpsc/joint_states";
constexpr const char* kJpeg = "vpsc/foxglove/camera/image";
constexpr const char* kRawImage = "vpsc/camera/image";
constexpr const char* kTransforms = "vpsc/foxglove/transforms";
constexpr const char* kBridgeComponent = "vpsc-foxglove-bridge";

struct Options {
  double duration_s = 20.0;  ///< per phase
  double settle_s = 3.0;
  long clients = 8;
  std::string subscribe = "all";
  std::string layout = std::string(VPSC_PARAMS_DIR) + "/foxglove/vpsc.json";
  std::string subprotocol = "foxglove.websocket.v1";
  std::string attach_url;
  long bridge_pid = 0;
  long port = 0;     ///< 0: 18700 + the domain
  long domain = -1;  ///< -1: 170 + pid % 10
  std::string params_dir = VPSC_PARAMS_DIR;
  std::string bin_dir, log_dir, yaml_file;
};

cli::Command commandLine(Options& o) {
  return {
      "vpsc-bench-foxglove",
      "",
      "What the Foxglove live view costs: the bridge's CPU and memory, the delay graph -> client of the "
      "joint\n"
      "states and the camera's JPEG, and the solver's timing, with 0, 1 and --clients Foxglove WebSocket\n"
      "clients connected, in one run. Starts the demo's graph and vpsc-foxglove-bridge on a private domain,\n"
      "or attaches to running ones. A benchmark: it prints figures and never fails on them.",
      {cli::number("--duration", "S", &o.duration_s, 1.0, 3600.0, "s", "each phase's measured interval"),
       cli::number("--settle", "S", &o.settle_s, 0.0, 600.0, "s",
                   "wait after the clients of a phase receive, before measuring"),
       cli::integer("--clients", "N", &o.clients, 2, 64, "clients of the last phase (the others: 0 and 1)"),
       cli::choice("--subscribe", "WHAT", &o.subscribe, {"all", "layout"},
                   "each client subscribes to every advertised channel, or to the topics the layout's panels "
                   "show (and every FrameTransforms channel, as Foxglove's 3D panel does)"),
       cli::path("--layout", "FILE", &o.layout, "the Foxglove layout for --subscribe layout"),
       cli::choice("--subprotocol", "NAME", &o.subprotocol, {"foxglove.websocket.v1", "foxglove.sdk.v1"},
                   "the subprotocol the clients offer"),
       cli::text("--attach", "URL", &o.attach_url,
                 "measure a running graph and bridge at URL (ws://HOST:PORT) instead of starting them; the "
                 "graph's domain and config from VPSC_DOMAIN_ID and CYCLONEDDS_URI"),
       cli::integer("--bridge-pid", "PID", &o.bridge_pid, 1, 4194304,
                    "the bridge's pid with --attach (default: the pid its component status reports)"),
       cli::integer("--port", "PORT", &o.port, 1, 65535, "the started bridge's port")
           .defaultText("18700 + the domain"),
       cli::integer("--domain", "N", &o.domain, 0, 232, "the started graph's DDS domain")
           .defaultText("170 + pid % 10"),
       cli::path("--params-dir", "DIR", &o.params_dir, "the params directory"),
       cli::path("--bin-dir", "DIR", &o.bin_dir, "where the component executables are")
           .defaultText("the build's components folder, else next to this program"),
       cli::path("--log-dir", "DIR", &o.log_dir, "the component logs").defaultText("a new folder under /tmp"),
       cli::path("--yaml", "FILE", &o.yaml_file, "also write the figures as YAML to FILE")}};
}

double percentile(const std::vector<double>& v, double p) {
  return vpsc::percentile(v, p, std::nan(""));
}

/// utime + stime of a process in seconds, from /proc/PID/stat (fields 14 and 15, after the command name in
/// parentheses, which may hold spaces); NaN when it cannot be read.
double cpuSeconds(long pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(in, line)) return std::nan("");
  const size_t close = line.rfind(')');
  if (close == std::string::npos) return std::nan("");
  std::istringstream rest(line.substr(close + 2));
  std::string field;
  unsigned long long utime = 0, stime = 0;
  for (int i = 3; i <= 15 && rest >> field; ++i) {  // field 3 (state) is the first after the name
    if (i == 14) utime = std::stoull(field);
    if (i == 15) stime = std::stoull(field);
  }
  return double(utime + stime) / double(sysconf(_SC_CLK_TCK));
}

/// VmRSS of a process in MB (NaN when unreadable).
double residentMb(long pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  }
  return std::nan("");
}

/// The 1-minute load average (/proc/loadavg): how busy the machine was, printed beside the figures.
double loadAverage() {
  std::ifstream in("/proc/loadavg");
  double one = std::nan("");
  in >> one;
  return one;
}

/// What one phase measured.
struct Phase {
  long clients = 0;
  double load_average = std::nan("");  ///< at the end of the phase
  double wall_s = 0.0;
  double bridge_cpu_percent = std::nan("");  ///< of one core
  double bridge_rss_mb = std::nan("");
  double self_cpu_percent = std::nan("");  ///< this process: the clients and its DDS readers
  std::vector<double> solve_ms;
  long statuses = 0;
  double cycle_rate_hz = std::nan("");
  std::map<std::string, vpsc::bench::TopicReceipts> received;  ///< every client's, pooled
  std::string bridge_status;
};

/// The graph's side of the benchmark: its DDS readers, and the children when it started the graph.
class Graph {
 public:
  explicit Graph(dds::Participant& p)
      : status_(p, dds::topics::kSolverStatus), components_(p, dds::topics::kComponentStatus), ws_(p) {
    ws_.attach(status_.condition());
    ws_.attach(components_.condition());
  }

  /// Reads what arrives until `until`; solver statuses go into `phase` when it is given.
  void pump(SteadyClock::time_point until, Phase* phase) {
    while (SteadyClock::now() < until) {
      ws_.waitUntil(until);
      status_.take([&](const vpsc_msgs_SolverStatus& s, const dds_sample_info_t&) {
        solving_ = s.state != vpsc_msgs_SOLVER_WAITING && s.state != vpsc_msgs_SOLVER_INPUTS_STALE;
        if (phase == nullptr) return;
        ++phase->statuses;
        if (solving_) phase->solve_ms.push_back(s.solve_time_ms);
        const auto now = SteadyClock::now();
        if (first_cycle_ == 0) {
          first_cycle_ = s.cycle;
          first_at_ = now;
        }
        last_cycle_ = s.cycle;
        last_at_ = now;
      });
      components_.take([&](const vpsc_msgs_ComponentStatus& c, const dds_sample_info_t& info) {
        if (!info.valid_data || std::string(c.component_name) != kBridgeComponent) return;
        bridge_pid_ = c.pid;
        bridge_status_ = c.message;
      });
    }
  }
  void startPhase() { first_cycle_ = last_cycle_ = 0; }
  double cycleRateHz() const {
    const double dt = std::chrono::duration<double>(last_at_ - first_at_).count();
    return dt > 0.0 && last_cycle_ > first_cycle_ ? double(last_cycle_ - first_cycle_) / dt : std::nan("");
  }
  bool solving() const { return solving_; }
  long bridgePid() const { return bridge_pid_; }
  const std::string& bridgeStatus() const { return bridge_status_; }

 private:
  dds::Reader<vpsc_msgs_SolverStatus> status_;
  dds::Reader<vpsc_msgs_ComponentStatus> components_;
  dds::WaitSet ws_;
  bool solving_ = false;
  long bridge_pid_ = 0;
  std::string bridge_status_;
  uint64_t first_cycle_ = 0, last_cycle_ = 0;
  SteadyClock::time_point first_at_, last_at_;
};

using ClientPtr = std::unique_ptr<vpsc::bench::FoxgloveClient>;

/// Waits (reading the graph meanwhile) until every client receives joint states, or fails naming why.
void waitReceiving(Graph& graph, const std::vector<ClientPtr>& clients, size_t from,
                   bool needs_joint_states) {
  const auto until = SteadyClock::now() + std::chrono::seconds(60);
  for (;;) {
    bool all = true;
    for (size_t i = from; i < clients.size(); ++i) {
      const std::string failure = clients[i]->failure();
      if (!failure.empty()) throw std::runtime_error("client " + std::to_string(i + 1) + ": " + failure);
      all = all && clients[i]->open() && clients[i]->subscribedChannels() > 0 &&
            (!needs_joint_states || clients[i]->receivedTotal(kJointStates) > 0);
    }
    if (all) return;
    if (SteadyClock::now() > until)
      throw std::runtime_error("the clients did not receive within 60 s (is the bridge serving?)");
    graph.pump(SteadyClock::now() + std::chrono::milliseconds(100), nullptr);
  }
}

Phase measure(Graph& graph, std::vector<ClientPtr>& clients, long bridge_pid, const Options& o) {
  Phase phase;
  phase.clients = static_cast<long>(clients.size());
  graph.pump(SteadyClock::now() +
                 std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(o.settle_s)),
             nullptr);
  for (ClientPtr& c : clients) c->takeReceipts();  // what arrived before the interval does not count
  graph.startPhase();
  const double cpu0 = cpuSeconds(bridge_pid), self0 = cpuSeconds(getpid());
  const auto t0 = SteadyClock::now();
  graph.pump(
      t0 + std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(o.duration_s)),
      &phase);
  const double cpu1 = cpuSeconds(bridge_pid), self1 = cpuSeconds(getpid());
  phase.wall_s = std::chrono::duration<double>(SteadyClock::now() - t0).count();
  phase.bridge_cpu_percent = 100.0 * (cpu1 - cpu0) / phase.wall_s;
  phase.self_cpu_percent = 100.0 * (self1 - self0) / phase.wall_s;
  phase.bridge_rss_mb = residentMb(bridge_pid);
  phase.load_average = loadAverage();
  phase.cycle_rate_hz = graph.cycleRateHz();
  for (ClientPtr& c : clients) {
    for (auto& [topic, r] : c->takeReceipts()) {
      vpsc::bench::TopicReceipts& all = phase.received[topic];
      all.messages += r.messages;
      all.bytes += r.bytes;
      all.delay_ms.insert(all.delay_ms.end(), r.delay_ms.begin(), r.delay_ms.end());
    }
  }
  phase.bridge_status = graph.bridgeStatus();
  return phase;
}

std::string fmt(double v, const char* format = "%.2f") {
  if (std::isnan(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

/// Per client and second: messages, and MB for the bytes.
double perClientRate(const Phase& p, const std::string& topic, bool bytes) {
  auto it = p.received.find(topic);
  if (it == p.received.end() || p.clients == 0) return p.clients == 0 ? std::nan("") : 0.0;
  const double n = bytes ? double(it->second.bytes) / 1e6 : double(it->second.messages);
  return n / double(p.clients) / p.wall_s;
}
std::vector<double> delays(const Phase& p, const std::string& topic) {
  auto it = p.received.find(topic);
  return it == p.received.end() ? std::vector<double>{} : it->second.delay_ms;
}

int run(Options& o, const char* argv0) {
  const bool attach = !o.attach_url.empty();
  if (o.bin_dir.empty()) {
    o.bin_dir = std::filesystem::path(argv0).parent_path().parent_path().string() + "/components";
    if (!std::filesystem::exists(o.bin_dir + "/vpsc-solver"))
      o.bin_dir = std::filesystem::path(argv0).parent_path().string();
  }
  std::set<std::string> layout_topics;
  if (o.subscribe == "layout") {
    try {
      layout_topics = vpsc::bench::layoutTopics(o.layout);
    } catch (const std::runtime_error& e) {
      throw cli::UsageError(e.what());  // a bad --layout is a bad input to the command line: exit 2
    }
  }
  if (!attach && o.bridge_pid != 0) throw cli::UsageError("--bridge-pid: only with --attach");

  std::string url = o.attach_url, domain;
  std::vector<node::ChildProcess> children;
  if (attach) {
    if (url.rfind("ws://", 0) != 0)
      throw cli::UsageError("--attach: expected ws://HOST:PORT (the bridge's address), got '" + url + "'");
    const char* d = std::getenv("VPSC_DOMAIN_ID");
    domain = d != nullptr ? d : "0";
  } else {
    if (o.domain < 0) o.domain = 170 + getpid() % 10;
    if (o.port == 0) o.port = 18700 + o.domain;
    domain = std::to_string(o.domain);
    url = "ws://127.0.0.1:" + std::to_string(o.port);
    if (o.log_dir.empty()) {
      char tmpl[] = "/tmp/vpsc-bench-foxglove-XXXXXX";
      if (mkdtemp(tmpl) == nullptr) throw std::runtime_error("cannot create a log directory under /tmp");
      o.log_dir = tmpl;
    }
    std::filesystem::create_directories(o.log_dir);
    const std::string uri =
        "file://" + std::filesystem::absolute(o.params_dir + "/dds/loopback.xml").string();
    setenv("VPSC_DOMAIN_ID", domain.c_str(), 1);
    setenv("CYCLONEDDS_URI", uri.c_str(), 1);
    const std::vector<std::string> env{"VPSC_DOMAIN_ID=" + domain, "CYCLONEDDS_URI=" + uri};
    const std::string nodes = o.params_dir + "/nodes/";
    if (!std::filesystem::exists(o.bin_dir + "/vpsc-foxglove-bridge"))
      throw std::runtime_error("no " + o.bin_dir + "/vpsc-foxglove-bridge (build it, or give --bin-dir)");
    // The bridge first, so that it sees the graph's latched topics from their start.
    children.emplace_back(o.bin_dir + "/vpsc-foxglove-bridge",
                          std::vector<std::string>{"--params", nodes + "foxglove-bridge.yaml", "--address",
                                                   "127.0.0.1", "--port", std::to_string(o.port)},
                          env, o.log_dir + "/foxglove-bridge.log");
    for (const char* c :
         {"robot-sim", "safety-gate", "solver", "arbiter", "visibility", "input-mapper", "camera-sim"}) {
      children.emplace_back(o.bin_dir + "/vpsc-" + c,
                            std::vector<std::string>{"--params", nodes + c + ".yaml"}, env,
                            o.log_dir + "/" + c + ".log");
    }
    // A looping operator, so the arms move for the whole run (the soak's closed loop of the demo's moves).
    children.emplace_back(o.bin_dir + "/vpsc-operator-sim",
                          std::vector<std::string>{"--params", o.params_dir + "/scenarios/box_loop.yaml",
                                                   "--loop", "--wait-for-camera"},
                          env, o.log_dir + "/operator-sim.log");
    std::fprintf(stderr, "starting the graph and the bridge on DDS domain %s, %s (logs in %s)...\n",
                 domain.c_str(), url.c_str(), o.log_dir.c_str());
  }

  dds::Participant participant;
  Graph graph(participant);
  // Ready: the solver solves and the bridge reports its status (so its pid is known).
  const auto ready_by = SteadyClock::now() + std::chrono::seconds(120);
  while (!graph.solving() || (o.bridge_pid == 0 && graph.bridgePid() == 0)) {
    graph.pump(SteadyClock::now() + std::chrono::milliseconds(100), nullptr);
    for (node::ChildProcess& c : children) {
      if (!c.running()) throw std::runtime_error("a component exited at start; see " + c.logFile());
    }
    if (SteadyClock::now() > ready_by) {
      throw std::runtime_error(
          std::string("within 120 s: ") + (graph.solving() ? "" : "no solving vpsc/solver_status; ") +
          (graph.bridgePid() == 0 ? "no vpsc/component_status of vpsc-foxglove-bridge" : ""));
    }
  }
  const long bridge_pid = o.bridge_pid != 0 ? o.bridge_pid : graph.bridgePid();
  if (std::isnan(cpuSeconds(bridge_pid)))
    throw std::runtime_error("cannot read /proc/" + std::to_string(bridge_pid) +
                             "/stat: the bridge is not on this host (give --bridge-pid)");

  vpsc::bench::FoxgloveClient::Options client_options;
  client_options.url = url;
  client_options.subprotocol = o.subprotocol;
  client_options.timed_topics = {kJointStates, kJpeg, kRawImage, kTransforms};
  client_options.subscribe = [&](const std::string& topic, const std::string& schema_name) {
    if (o.subscribe == "all") return true;
    const bool transforms =
        schema_name.size() >= 15 && schema_name.compare(schema_name.size() - 15, 15, "FrameTransforms") == 0;
    return transforms || layout_topics.count(topic) != 0;
  };

  std::vector<Phase> phases;
  std::vector<ClientPtr> clients;
  std::fprintf(stderr, "0 clients: measuring %.0f s...\n", o.duration_s);
  phases.push_back(measure(graph, clients, bridge_pid, o));
  clients.push_back(std::make_unique<vpsc::bench::FoxgloveClient>(client_options));
  waitReceiving(graph, clients, 0, o.subscribe == "all" || layout_topics.count(kJointStates) != 0);
  std::fprintf(stderr, "1 client: measuring %.0f s...\n", o.duration_s);
  phases.push_back(measure(graph, clients, bridge_pid, o));
  while (clients.size() < static_cast<size_t>(o.clients))
    clients.push_back(std::make_unique<vpsc::bench::FoxgloveClient>(client_options));
  waitReceiving(graph, clients, 1, o.subscribe == "all" || layout_topics.count(kJointStates) != 0);
  std::fprintf(stderr, "%ld clients: measuring %.0f s...\n", o.clients, o.duration_s);
  phases.push_back(measure(graph, clients, bridge_pid, o));
  const std::string server = clients.front()->serverName();
  size_t subscribed = clients.front()->subscribedChannels();
  clients.clear();
  for (node::ChildProcess& c : children) c.stop();

  // ---- the table
  char host[64] = "";
  gethostname(host, sizeof host - 1);
  std::printf("vpsc-bench-foxglove on %s (%ld cores), loopback, DDS domain %s, %s (%s, pid %ld)\n", host,
              sysconf(_SC_NPROCESSORS_ONLN), domain.c_str(), url.c_str(), server.c_str(), bridge_pid);
  std::printf("  %s graph; each client subscribed to %s (%zu channels), subprotocol %s; %.0f s per phase\n",
              attach ? "an attached" : "the demo's (box scene, looping operator, camera-sim)",
              o.subscribe == "all" ? "every channel" : "the layout's topics", subscribed,
              o.subprotocol.c_str(), o.duration_s);
  std::printf("  %-36s", "");
  for (const Phase& p : phases)
    std::printf(" %14s", (std::to_string(p.clients) + (p.clients == 1 ? " client" : " clients")).c_str());
  std::printf("\n");
  auto row = [&](const char* what, auto value) {
    std::printf("  %-36s", what);
    for (const Phase& p : phases) std::printf(" %14s", value(p).c_str());
    std::printf("\n");
  };
  const double cpu0 = phases[0].bridge_cpu_percent;
  row("load average (1 min) at the end", [](const Phase& p) { return fmt(p.load_average, "%.1f"); });
  row("bridge CPU, % of one core", [](const Phase& p) { return fmt(p.bridge_cpu_percent, "%.1f"); });
  row("  per client, above 0 clients", [&](const Phase& p) {
    return p.clients == 0 ? std::string("-") : fmt((p.bridge_cpu_percent - cpu0) / double(p.clients), "%.1f");
  });
  row("clients' CPU (this program), %", [](const Phase& p) { return fmt(p.self_cpu_percent, "%.1f"); });
  row("bridge resident memory, MB", [](const Phase& p) { return fmt(p.bridge_rss_mb, "%.1f"); });
  row("solve time median / p99, ms", [](const Phase& p) {
    return fmt(percentile(p.solve_ms, 0.5), "%.3f") + " / " + fmt(percentile(p.solve_ms, 0.99), "%.3f");
  });
  row("solver cycle rate, Hz", [](const Phase& p) { return fmt(p.cycle_rate_hz, "%.1f"); });
  for (const char* topic : {kJointStates, kTransforms, kJpeg, kRawImage}) {
    const std::string name(topic);
    std::printf("  %s\n", topic);
    row("  delay median / p99, ms", [&](const Phase& p) {
      const std::vector<double> d = delays(p, name);
      return p.clients == 0 ? std::string("-")
                            : fmt(percentile(d, 0.5), "%.1f") + " / " + fmt(percentile(d, 0.99), "%.1f");
    });
    row("  per client: messages/s, MB/s", [&](const Phase& p) {
      return p.clients == 0 ? std::string("-")
                            : fmt(perClientRate(p, name, false), "%.1f") + ", " +
                                  fmt(perClientRate(p, name, true), "%.2f");
    });
  }
  row("all channels per client, MB/s", [&](const Phase& p) {
    if (p.clients == 0) return std::string("-");
    double mb = 0.0;
    for (const auto& [topic, r] : p.received) mb += double(r.bytes) / 1e6;
    return fmt(mb / double(p.clients) / p.wall_s, "%.2f");
  });
  for (const Phase& p : phases)
    std::printf("  bridge status with %ld clients: %s\n", p.clients, p.bridge_status.c_str());

  if (!o.yaml_file.empty()) {
    std::ofstream y(o.yaml_file);
    y << "host: " << host << "\ncores: " << sysconf(_SC_NPROCESSORS_ONLN) << "\nurl: " << url
      << "\nsubscribe: " << o.subscribe << "\nchannels_subscribed: " << subscribed
      << "\nduration_s: " << o.duration_s << "\nphases:\n";
    for (const Phase& p : phases) {
      y << "  - clients: " << p.clients << "\n    load_average: " << fmt(p.load_average, "%.2f")
        << "\n    bridge_cpu_percent: " << fmt(p.bridge_cpu_percent, "%.2f")
        << "\n    clients_cpu_percent: " << fmt(p.self_cpu_percent, "%.2f")
        << "\n    bridge_rss_mb: " << fmt(p.bridge_rss_mb, "%.1f")
        << "\n    solve_time_ms: {median: " << fmt(percentile(p.solve_ms, 0.5), "%.4f")
        << ", p99: " << fmt(percentile(p.solve_ms, 0.99), "%.4f") << ", samples: " << p.solve_ms.size() << "}"
        << "\n    solver_cycle_rate_hz: " << fmt(p.cycle_rate_hz, "%.2f") << "\n    topics:\n";
      for (const auto& [topic, r] : p.received) {
        y << "      " << topic << ": {messages_per_client_s: " << fmt(perClientRate(p, topic, false), "%.2f")
          << ", mb_per_client_s: " << fmt(perClientRate(p, topic, true), "%.3f");
        if (!r.delay_ms.empty())
          y << ", delay_ms: {median: " << fmt(percentile(r.delay_ms, 0.5), "%.3f")
            << ", p99: " << fmt(percentile(r.delay_ms, 0.99), "%.3f") << "}";
        y << "}\n";
      }
    }
    if (!y) throw std::runtime_error("--yaml: cannot write '" + o.yaml_file + "'");
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  const cli::Command command = commandLine(options);
  return vpsc::node::runMain("vpsc-bench-foxglove", cli::help(command),
                             [&] { return cli::parse(command, argc, argv) ? run(options, argv[0]) : 0; });
}
