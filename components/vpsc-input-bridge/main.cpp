// vpsc-input-bridge: the solver host's end of the input PC's link. Receives operator-input UDP packets
// (solver/formats/operator_packet.hpp; docs/components/input-bridge.md#the-operator-input-packet-version-1),
// rejects malformed, truncated, oversized, damaged, out-of-order, duplicate and unconfirmed far-jumping ones
// and those of a second sender (each kind counted and reported in its status: truncated, oversized, magic,
// version, crc, field, duplicate, order, jump, sender; the first of each kind logged with its details), and
// publishes every accepted packet on vpsc/operator_input, stamped with its receive time on this host's clock
// and carrying the packet's sender time (sender_stamp). Its status also shows how far this host's clock is
// ahead of the sender's, as far as the stream tells (input::SenderClockOffset: an upper bound, for latency
// figures only -- nothing here times out or decides on the sender's clock).
// It never judges poses: the input mapper holds the EE goal for lost tracking, non-finite or non-unit poses
// and jumps, and when the stream stops.
#include <cstdio>
#include <map>
#include <sstream>

#include "clock_offset.hpp"
#include "input_bridge_params.hpp"
#include "node.hpp"
#include "operator_input.hpp"
#include "operator_packet.hpp"
#include "udp.hpp"
#include "vpsc/cli.hpp"
#include "vpsc/errors.hpp"

namespace {

using namespace vpsc;
using node::SteadyClock;

// The longest wait for a packet: the status (and a shutdown request) is looked at between packets, so a
// silent input PC must not keep the loop asleep.
constexpr int kReceiveWaitMs = 100;
// The clock offset's window: long enough to hold some of the quickest packets of any stream (a few per
// second are enough), short enough that a step of the sender's clock (NTP) is forgotten within seconds, and
// a drift of 50 ppm moves the offset only 0.5 ms within it.
constexpr double kClockOffsetWindowS = 10.0;

struct Options {
  node::CommonOptions common;
  long port_override = -1;  ///< -1: the params file's port
};

cli::Command commandLine(Options& o) {
  return node::commandLine(
      {"vpsc-input-bridge",
       "",
       "Operator-input UDP packets -> vpsc/operator_input. Params (params/nodes/input-bridge.yaml):\n"
       "listen_address, port, restart_after_s, silence_warning_s.",
       {cli::integer("--port", "N", &o.port_override, 0, 65535,
                     "the UDP port instead of the file's (0: any free port, printed at start)")}},
      node::kUsesNone, &o.common);
}

int run(const Options& o) {
  const long port_override = o.port_override;
  const node::CommonOptions& options = o.common;
  const InputBridgeNodeParams p = InputBridgeNodeParams::load(YamlMap::loadFile(options.params_file));
  const std::string& address = p.listen_address;
  const auto port = port_override >= 0 ? static_cast<uint16_t>(port_override) : p.port;
  const double restart_after_s = p.restart_after_s;
  const double silence_warning_s = p.silence_warning_s;
  input::UdpSocket socket = [&] {
    try {
      return input::UdpSocket::bound(address, port);
    } catch (const std::runtime_error& e) {
      throw ConfigError(options.params_file + ": " + e.what());
    }
  }();

  dds::Participant participant;
  node::StatusReporter status(participant);
  dds::Writer<vpsc_msgs_OperatorInput> writer(participant, dds::topics::kOperatorInput);
  node::info("listening on UDP " + address + ":" + std::to_string(socket.localPort()) +
             " for operator-input packets (format version " + std::to_string(input::kPacketVersion) +
             "); publishing on DDS domain " + std::to_string(participant.domain()));

  input::PacketSequence sequence(restart_after_s);
  input::SenderClockOffset clock_offset(kClockOffsetWindowS);
  std::map<std::string, uint64_t> rejected;  // reason -> count
  uint64_t accepted = 0;
  std::string sender;
  auto last_accepted = node::longAgo();
  const auto t0 = SteadyClock::now();
  int readers = -1;  // unknown yet: the first look logs it
  uint8_t buffer[input::kPacketSize + 1];  // one byte more: an oversized datagram shows as such
  while (!dds::shutdownRequested()) {
    std::string from;
    const long n = socket.receive(buffer, sizeof buffer, kReceiveWaitMs, &from);
    const auto now = SteadyClock::now();
    if (n >= 0) {
      input::OperatorSample s;
      std::string detail;
      const input::PacketError e = input::decodePacket(buffer, static_cast<size_t>(n), &s, &detail);
      const bool silent = node::secondsSince(last_accepted) > restart_after_s;
      const char* reason = nullptr;
      if (e != input::PacketError::kNone) {
        reason = input::packetErrorName(e);
      } else if (!sender.empty() && from != sender && !silent) {
        reason = "sender";  // one input PC at a time; another may take over after restart_after_s
      } else {
        if (from != sender) {
          if (!sender.empty()) node::warn("input PC changed from " + sender + " to " + from);
          sender = from;
          sequence = input::PacketSequence(restart_after_s);
          clock_offset.reset();  // another host, another clock
        }
        const auto v = sequence.check(s.sequence, std::chrono::duration<double>(now - t0).count());
        if (v == input::PacketSequence::Verdict::kDuplicate) reason = "duplicate";
        if (v == input::PacketSequence::Verdict::kOutOfOrder) reason = "order";
        if (v == input::PacketSequence::Verdict::kJump) {
          reason = "jump";
          detail = "sequence " + std::to_string(s.sequence) + ", more than " +
                   std::to_string(input::PacketSequence::kLargestPlausibleGap) +
                   " from the stream in progress: a new stream only once " +
                   std::to_string(input::PacketSequence::kPacketsConfirmingNewStream) +
                   " consecutive numbers arrive without one of the stream in progress";
        }
      }
      if (reason) {
        // The first of each kind in the log, with what was wrong (a sender's author needs that); the rest
        // only counted in the status, so that a flood of them cannot flood the log.
        if (rejected[reason]++ == 0) {
          node::warn(std::string("rejected a packet from ") + from + ": " + reason +
                     (detail.empty() ? "" : " (" + detail + ")") +
                     "; further ones are counted in the status");
        }
      } else {
        if (accepted == 0) node::info("first packet from " + from);
        ++accepted;
        last_accepted = now;
        const vpsc_msgs_Time receive_stamp = node::nowStamp();
        const vpsc_msgs_OperatorInput msg = input::toOperatorInputMsg(s, receive_stamp);
        writer.write(msg);
        clock_offset.add(s.sender_time_ns, node::toNanoseconds(receive_stamp),
                         std::chrono::duration<double>(now - t0).count());
        status.countCycle();
      }
    }
    // Who gets the samples, logged as it changes: a deployment sees whether the mapper is reached, and a test
    // starts sending once its recorder is matched (operator input is best effort: a sample sent before the
    // match is nobody's).
    if (const int now_readers = writer.matchedReaders(); now_readers != readers) {
      node::info("vpsc/operator_input: " + std::to_string(now_readers) + (now_readers == 1 ? " reader" : " readers"));
      readers = now_readers;
    }
    std::ostringstream os;
    const bool quiet = node::secondsSince(last_accepted) > silence_warning_s;
    if (accepted == 0) {
      os << "waiting for operator-input packets on UDP port " << socket.localPort();
    } else if (quiet) {
      os << "no valid packet from " << sender << " for " << int(node::secondsSince(last_accepted) * 1000)
         << " ms";
    } else {
      os << "receiving from " << sender;
    }
    os << "; accepted " << accepted << ", gaps " << sequence.gaps();
    if (!rejected.empty()) {
      os << "; rejected:";
      for (const auto& [why, count] : rejected) os << " " << why << " " << count;
    }
    if (const auto bound_ns = clock_offset.upperBoundNs(node::secondsSince(t0))) {
      // This host's clock minus the sender's, at most: the least receive - send time of the last
      // kClockOffsetWindowS, the offset plus the quickest one-way delay (clock_offset.hpp). Last, and short:
      // the status message is 191 characters, and the counts before it matter more.
      char text[48];
      std::snprintf(text, sizeof text, "; clock offset <= %.3f ms", 1e-6 * static_cast<double>(*bound_ns));
      os << text;
    }
    // The level (and the log line) change only with the state; the counts ride along in the heartbeat.
    status.update(accepted > 0 && !quiet ? vpsc_msgs_STATUS_OK : vpsc_msgs_STATUS_WARN, os.str());
    status.tick();
  }
  node::info("stopped: accepted " + std::to_string(accepted) + " packets");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  const vpsc::cli::Command command = commandLine(options);
  return vpsc::node::runMain("vpsc-input-bridge", vpsc::cli::help(command),
                             [&] { return vpsc::cli::parse(command, argc, argv) ? run(options) : 0; });
}
