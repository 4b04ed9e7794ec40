// vpsc-input-send: speaks the input PC's side of the link -- operator-input UDP packets
// (docs/components/input-bridge.md#the-operator-input-packet-version-1) from a scripted operator (a scenario
// file, as vpsc-operator-sim plays) or from a CSV of controller samples, at their times. For tests, for
// scripted input on a real deployment, and as the reference sender for anyone writing one (e.g. from OpenVR
// on Windows). No DDS.
#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>
#include <thread>

#include "vpsc/cli.hpp"
#include "operator_packet.hpp"
#include "program.hpp"
#include "scenario.hpp"
#include "udp.hpp"
#include "vpsc/errors.hpp"

namespace {

using namespace vpsc;

struct Options {
  std::string to, scenario_file, csv_file;
  double speed = 1.0;
  bool loop = false;
  uint32_t start_sequence = 0;
};

cli::Command commandLine(Options& o) {
  return {"vpsc-input-send",
          "",
          "Sends operator-input UDP packets to vpsc-input-bridge at HOST:PORT. The CSV's header:\n"
          "t_s,right_valid,right_buttons,right_x,right_y,right_z,right_qx,right_qy,right_qz,right_qw,\n"
          "left_valid,left_buttons,left_x,...,left_qw (m, tracking frame).",
          {cli::text("--to", "HOST:PORT", &o.to, "where vpsc-input-bridge listens").required(),
           cli::path("--scenario", "FILE", &o.scenario_file,
                     "an operator scenario (params/scenarios/*.yaml), sampled at its rate_hz")
               .oneOf("source")
               .required(),
           cli::path("--csv", "FILE", &o.csv_file, "controller samples, one per row, sent at their times")
               .oneOf("source")
               .required(),
           cli::number("--speed", "X", &o.speed, 0.01, 100.0, "", "play X times as fast"),
           cli::flag("--loop", &o.loop, "start again after the end (until Ctrl-C)"),
           cli::integer("--start-sequence", "N", &o.start_sequence, 0, 4294967295LL,
                        "the first packet's sequence number")}};
}

struct TimedSample {
  double t_s;
  input::OperatorSample sample;
};

const char* const kCsvColumns[] = {"t_s",        "right_valid",  "right_buttons", "right_x",  "right_y",
                                   "right_z",    "right_qx",     "right_qy",      "right_qz", "right_qw",
                                   "left_valid", "left_buttons", "left_x",        "left_y",   "left_z",
                                   "left_qx",    "left_qy",      "left_qz",       "left_qw"};
constexpr size_t kCsvCount = sizeof kCsvColumns / sizeof kCsvColumns[0];

std::vector<TimedSample> loadCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open");
  std::string line;
  int line_no = 0;
  auto cells = [&](const std::string& l) {
    std::vector<std::string> out;
    std::stringstream ss(l);
    std::string c;
    while (std::getline(ss, c, ',')) out.push_back(c);
    if (!l.empty() && l.back() == ',') out.emplace_back();
    return out;
  };
  std::string expected;
  for (const char* c : kCsvColumns) expected += (expected.empty() ? "" : ",") + std::string(c);
  if (!std::getline(in, line) || (++line_no, line != expected)) {
    throw ConfigError(path + ":1: expected the header line '" + expected + "'");
  }
  std::vector<TimedSample> rows;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    const auto c = cells(line);
    const std::string where = path + ":" + std::to_string(line_no);
    if (c.size() != kCsvCount) {
      throw ConfigError(where + ": " + std::to_string(c.size()) + " columns, expected " +
                        std::to_string(kCsvCount));
    }
    double v[kCsvCount];
    for (size_t i = 0; i < kCsvCount; ++i) {
      char* end = nullptr;
      v[i] = std::strtod(c[i].c_str(), &end);
      if (c[i].empty() || *end != '\0' || !std::isfinite(v[i])) {
        throw ConfigError(where + ": column " + kCsvColumns[i] + ": not a finite number: '" + c[i] + "'");
      }
    }
    if (!rows.empty() && v[0] <= rows.back().t_s) {
      throw ConfigError(where + ": t_s must increase, got " + c[0] + " after " +
                        std::to_string(rows.back().t_s));
    }
    TimedSample r{v[0], {}};
    for (int h = 0; h < 2; ++h) {
      const double* x = v + 1 + 9 * h;
      if (x[0] != 0.0 && x[0] != 1.0)
        throw ConfigError(where + ": " + kCsvColumns[1 + 9 * h] + " must be 0 or 1");
      const size_t buttons_column = 2 + 9 * h;
      if (x[1] < 0 || x[1] > input::kDefinedButtons || x[1] != std::floor(x[1])) {
        const std::string valid =
            " must be a whole number 0-7: bits 3-31 are reserved (bit 0 clutch, 1 nudge, 2 exploration)";
        throw ConfigError(where + ": " + kCsvColumns[buttons_column] + valid + ", got '" + c[buttons_column] +
                          "'");
      }
      input::ControllerSample& cs = r.sample.controllers[h];
      cs.tracking_valid = x[0] == 1.0;
      cs.buttons = static_cast<uint32_t>(x[1]);
      for (int i = 0; i < 3; ++i) cs.position[i] = x[2 + i];
      for (int i = 0; i < 4; ++i) cs.orientation[i] = x[5 + i];  // not judged here: the mapper does
    }
    rows.push_back(r);
  }
  if (rows.empty()) throw ConfigError(path + ": no samples after the header");
  return rows;
}

std::vector<TimedSample> sampleScenario(const input::Scenario& s) {
  std::vector<TimedSample> rows;
  const double end = s.duration(), dt = 1.0 / s.rate_hz;
  for (long i = 0;; ++i) {
    const double t = std::min(static_cast<double>(i) * dt, end);
    const input::KeyFrame f = input::scenarioAt(s, t);
    TimedSample r{t, {}};
    for (int h = 0; h < 2; ++h) {
      input::ControllerSample& cs = r.sample.controllers[h];
      cs.tracking_valid = f.hands[h].tracked;
      cs.buttons = f.buttons[h];
      for (int k = 0; k < 3; ++k) cs.position[k] = f.hands[h].position_T[k];
      const Eigen::Quaterniond& q = f.hands[h].orientation_T;
      cs.orientation[0] = q.x();
      cs.orientation[1] = q.y();
      cs.orientation[2] = q.z();
      cs.orientation[3] = q.w();
    }
    rows.push_back(r);
    if (t >= end) break;
  }
  return rows;
}

int run(const Options& options) {
  const std::string &to = options.to, &scenario_file = options.scenario_file, &csv_file = options.csv_file;
  const double speed = options.speed;
  const bool loop = options.loop;
  uint32_t sequence = options.start_sequence;
  std::string host;
  uint16_t port = 0;
  try {
    input::parseHostPort(to, "--to", &host, &port);
  } catch (const std::invalid_argument& e) {
    throw cli::UsageError(e.what());
  }
  const std::vector<TimedSample> rows =
      csv_file.empty() ? sampleScenario(input::loadScenario(YamlMap::loadFile(scenario_file)))
                       : loadCsv(csv_file);
  input::UdpSocket socket = input::UdpSocket::connectedTo(host, port);
  program::info("sending " + std::to_string(rows.size()) + " samples (" + std::to_string(rows.back().t_s) +
             " s) to " + host + ":" + std::to_string(port));
  long sent = 0, failed = 0;
  do {
    const auto t0 = std::chrono::steady_clock::now();
    for (const TimedSample& r : rows) {
      const auto at = t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                               std::chrono::duration<double>(r.t_s / speed));
      while (std::chrono::steady_clock::now() < at) {
        if (program::shutdownRequested()) break;
        std::this_thread::sleep_until(
            std::min(at, std::chrono::steady_clock::now() + std::chrono::milliseconds(50)));
      }
      if (program::shutdownRequested()) break;
      input::OperatorSample s = r.sample;
      s.sequence = sequence++;
      s.sender_time_ns = static_cast<uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                   std::chrono::system_clock::now().time_since_epoch())
                                                   .count());
      const input::Packet p = input::encodePacket(s);
      if (socket.send(p.data(), p.size()))
        ++sent;
      else
        ++failed;  // nobody listening yet: keep going
    }
  } while (loop && !program::shutdownRequested());
  program::info("sent " + std::to_string(sent) + " packets" +
             (failed ? " (" + std::to_string(failed) + " refused: no bridge listening?)" : std::string()));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  const cli::Command command = commandLine(options);
  return vpsc::program::runMain("vpsc-input-send", cli::help(command),
                             [&] { return cli::parse(command, argc, argv) ? run(options) : 0; });
}
