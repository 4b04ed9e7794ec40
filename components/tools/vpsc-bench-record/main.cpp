// vpsc-bench-record: how fast `vpsc-bag record` records. A synthetic topic is published as fast as the
// recorder takes it (RELIABLE, KEEP_ALL: the writer waits for the recorder, so nothing is lost and the rate
// is the recorder's) for a few seconds on a private loopback domain; the figures come from the MCAP file
// it wrote. A benchmark: it prints figures and never fails on a timing.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "vpsc/cli.hpp"
#include "mcap.hpp"
#include "node.hpp"
#include "process.hpp"

namespace {

using namespace vpsc;

struct Options {
  double seconds = 5.0;
  std::string size = "large";
  std::string bin_dir;  ///< default: this program's folder
  std::string keep;
};

cli::Command commandLine(Options& o) {
  return {
      "vpsc-bench-record",
      "",
      "How fast vpsc-bag record records: a synthetic topic published as fast as the recorder takes it, on a\n"
      "private loopback domain; the figures come from the file it wrote. A benchmark: it prints figures and\n"
      "never fails on them.",
      {cli::number("--seconds", "S", &o.seconds, 0.5, 600.0, "s", "how long to publish"),
       cli::choice("--size", "SIZE", &o.size, {"small", "large"},
                   "small: ComponentStatus (~0.1 kB); large: SolverStatus with 24 objectives (~1.1 kB)"),
       cli::path("--bin-dir", "DIR", &o.bin_dir, "where vpsc-bag is").defaultText("next to this program"),
       cli::path("--keep", "FILE", &o.keep, "keep the recording there").defaultText("deleted")}};
}

int run(const Options& options, const char* argv0) {
  const double seconds = options.seconds;
  const bool large = options.size == "large";
  const std::string bin_dir =
      options.bin_dir.empty() ? std::filesystem::path(argv0).parent_path().string() : options.bin_dir;
  const std::string& keep = options.keep;
  const std::string domain = std::to_string(100 + getpid() % 50);
  const std::string uri =
      "file://" + std::filesystem::absolute(std::string(VPSC_PARAMS_DIR) + "/dds/loopback.xml").string();
  setenv("VPSC_DOMAIN_ID", domain.c_str(), 1);
  setenv("CYCLONEDDS_URI", uri.c_str(), 1);
  const std::string file =
      keep.empty() ? "/tmp/vpsc-bench-record-" + std::to_string(getpid()) + ".mcap" : keep;
  const std::string topic = "vpsc_bench/record";

  dds::Participant participant;
  const dds_topic_descriptor_t* desc = large ? &vpsc_msgs_SolverStatus_desc : &vpsc_msgs_ComponentStatus_desc;
  dds::Entity t(
      dds::check(dds_create_topic(participant.get(), desc, topic.c_str(), nullptr, nullptr), "topic"));
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
  dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
  dds::Entity writer(dds::check(dds_create_writer(participant.get(), t.get(), qos, nullptr), "writer"));
  dds_delete_qos(qos);

  node::ChildProcess recorder(bin_dir + "/vpsc-bag", {"record", "--quiet", "--topics", topic, "-o", file},
                              {"VPSC_DOMAIN_ID=" + domain, "CYCLONEDDS_URI=" + uri}, file + ".log");
  const auto ready_by = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  for (;;) {
    dds_publication_matched_status_t st{};
    dds_get_publication_matched_status(writer.get(), &st);
    if (st.current_count > 0) break;
    if (!recorder.running()) throw std::runtime_error("vpsc-bag record exited; see " + file + ".log");
    if (std::chrono::steady_clock::now() > ready_by)
      throw std::runtime_error("the recorder did not subscribe within 20 s");
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }

  vpsc_msgs_SolverStatus big{};
  vpsc_msgs_ObjectiveValue objectives[vpsc_msgs_MAX_OBJECTIVES];
  for (uint32_t i = 0; i < vpsc_msgs_MAX_OBJECTIVES; ++i) {
    node::copyString(objectives[i].name, "objective_" + std::to_string(i));
    objectives[i].chi = 0.1 * i;
    objectives[i].weighted = -1.0 * i;
  }
  big.objectives = {vpsc_msgs_MAX_OBJECTIVES, vpsc_msgs_MAX_OBJECTIVES, objectives, false};
  node::copyString(big.message, "converged");
  vpsc_msgs_ComponentStatus small{};
  node::copyString(small.component_name, "vpsc-bench-record");
  node::copyString(small.message, "ok");
  std::fprintf(stderr, "publishing %s samples for %.1f s on DDS domain %s...\n", large ? "large" : "small",
               seconds, domain.c_str());
  long sent = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const auto end = t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(seconds));
  while (std::chrono::steady_clock::now() < end && !dds::shutdownRequested()) {
    for (int k = 0; k < 64; ++k) {
      const vpsc_msgs_Time stamp = node::nowStamp();
      if (large) {
        node::fillHeader(big.header, "world", stamp);
        big.cycle = static_cast<uint64_t>(sent);
        dds::check(dds_write(writer.get(), &big), "write");
      } else {
        node::fillHeader(small.header, "", stamp);
        small.cycles = static_cast<uint64_t>(sent);
        dds::check(dds_write(writer.get(), &small), "write");
      }
      ++sent;
    }
  }
  dds_wait_for_acks(writer.get(), DDS_SECS(30));
  const double publish_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  recorder.stop(10.0);
  const bag::McapFile f = bag::readMcap(file);
  uint64_t bytes = 0, first = 0, last = 0;
  for (const bag::Message& m : f.messages) {
    bytes += m.data.size();
    if (first == 0 || m.log_time_ns < first) first = m.log_time_ns;
    last = std::max(last, m.log_time_ns);
  }
  const double span_s = f.messages.size() > 1 ? 1e-9 * double(last - first) : publish_s;
  char host[64] = "";
  gethostname(host, sizeof host - 1);
  std::printf("vpsc-bench-record on %s (%ld cores), loopback, DDS domain %s\n", host,
              sysconf(_SC_NPROCESSORS_ONLN), domain.c_str());
  std::printf("  %s samples: %zu of %ld published recorded (%ld lost), %.0f B of CDR each\n",
              large ? "large" : "small", f.messages.size(), sent, sent - static_cast<long>(f.messages.size()),
              f.messages.empty() ? 0.0 : double(bytes) / double(f.messages.size()));
  std::printf(
      "  record throughput: %.0f messages/s, %.2f MB/s of CDR, %.2f MB/s written to the file (%.1f MB in "
      "%.2f s)\n",
      double(f.messages.size()) / span_s, 1e-6 * double(bytes) / span_s, 1e-6 * double(f.size_bytes) / span_s,
      1e-6 * double(f.size_bytes), span_s);
  if (keep.empty()) {
    std::filesystem::remove(file);
    std::filesystem::remove(file + ".log");
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  const cli::Command command = commandLine(options);
  return vpsc::node::runMain("vpsc-bench-record", cli::help(command),
                             [&] { return cli::parse(command, argc, argv) ? run(options, argv[0]) : 0; });
}
