// vpsc-operator-sim: the stand-in for the Windows input PC. Plays a scripted operator from a scenario file
// (params/scenarios/*.yaml): both controllers' poses over time (key frames, linear / slerp in between),
// clutch, nudge and exploration buttons, lost tracking -- published on vpsc/operator_input at the scenario's
// rate, exactly as the input bridge publishes real controllers. Starts when the input mapper is up (its
// first EE goal), ends after the last key frame.
#include <cmath>
#include <sstream>
#include <thread>

#include "node.hpp"
#include "scenario.hpp"
#include "vpsc/cli.hpp"
#include "vpsc/errors.hpp"
#include "vpsc/input_mapping.hpp"

namespace {

using namespace vpsc;
using input::KeyFrame;
using input::Scenario;

struct Options {
  node::CommonOptions common;
  double start_timeout_s = 60.0;
  double speed = 1.0;
  bool loop = false, wait_for_camera = false;
};

cli::Command commandLine(Options& o) {
  cli::Command command = node::commandLine(
      {"vpsc-operator-sim",
       "",
       "Plays a scripted operator on vpsc/operator_input (format: docs/components/operator-sim.md, params/scenarios/).",
       {cli::number("--start-timeout", "S", &o.start_timeout_s, 0.0, 3600.0, "s",
                    "how long to wait for the input mapper (and the camera, with --wait-for-camera)"),
        cli::flag("--wait-for-camera", &o.wait_for_camera,
                  "also wait for the first image on vpsc/camera/image (an operator starts once the view is "
                  "there)"),
        cli::number("--speed", "X", &o.speed, 0.01, 100.0, "", "play X times as fast"),
        cli::flag("--loop", &o.loop, "play it again and again until stopped (soak runs, fault injection)")}},
      node::kUsesNone, &o.common);
  for (cli::Option& option : command.options) {
    if (option.name == "--params") {
      option.value_name = "SCENARIO.yaml";
      option.help = "the operator scenario (params/scenarios/*.yaml)";
    }
  }
  return command;
}

int run(const Options& o) {
  using node::SteadyClock;
  const double start_timeout_s = o.start_timeout_s, speed = o.speed;
  const bool loop = o.loop, wait_for_camera = o.wait_for_camera;
  const node::CommonOptions& options = o.common;
  const Scenario scenario = input::loadScenario(YamlMap::loadFile(options.params_file));

  dds::Participant participant;
  node::StatusReporter status(participant);
  dds::Writer<vpsc_msgs_OperatorInput> writer(participant, dds::topics::kOperatorInput);
  dds::Reader<vpsc_msgs_EndEffectorGoal> ee_goals(participant, dds::topics::kEeGoal);
  dds::WaitSet waitset(participant);
  waitset.attach(ee_goals.condition());
  // A start that gives up says so on vpsc/component_status first (vpsc-monitor --until-done ends on it).
  const std::string timeout_text = (std::ostringstream() << start_timeout_s).str();
  auto fail = [&](const std::string& why) {
    status.set(vpsc_msgs_STATUS_ERROR, why);
    throw std::runtime_error(why);
  };
  status.set(vpsc_msgs_STATUS_WARN, "waiting for the input mapper");
  const auto wait_until = SteadyClock::now() + std::chrono::duration_cast<SteadyClock::duration>(
                                                   std::chrono::duration<double>(start_timeout_s));
  bool mapper_ready = false;
  while (!mapper_ready) {
    if (!waitset.waitUntil(std::min(wait_until, SteadyClock::now() + std::chrono::milliseconds(100))))
      return 0;
    ee_goals.take([&](const vpsc_msgs_EndEffectorGoal&, const dds_sample_info_t&) { mapper_ready = true; });
    mapper_ready = mapper_ready && writer.matchedReaders() > 0;
    status.tick();  // heartbeats while waiting: a slow start is not a lost operator
    if (!mapper_ready && SteadyClock::now() >= wait_until) {
      fail("no input mapper on DDS domain " + std::to_string(participant.domain()) + " within " +
           timeout_text + " s of the start (--start-timeout; is the graph running?)");
    }
  }
  if (wait_for_camera) {  // the reader goes once the view is there: images are large
    status.set(vpsc_msgs_STATUS_WARN, "waiting for the camera's first image");
    dds::Reader<vpsc_msgs_Image> images(participant, dds::topics::kCameraImage);
    dds::WaitSet image_wait(participant);
    image_wait.attach(images.condition());
    bool seen = false;
    while (!seen) {
      if (!image_wait.waitUntil(std::min(wait_until, SteadyClock::now() + std::chrono::milliseconds(100))))
        return 0;
      images.take([&](const vpsc_msgs_Image&, const dds_sample_info_t&) { seen = true; });
      status.tick();
      if (!seen && SteadyClock::now() >= wait_until) {
        fail("no image on " + std::string(dds::topics::kCameraImage.name) + " on DDS domain " +
             std::to_string(participant.domain()) + " within " + timeout_text +
             " s of the start (--start-timeout; --wait-for-camera: is a camera running?)");
      }
    }
  }
  const double end_s = scenario.frames.back().t_s;
  node::info("playing scenario '" + scenario.name + "' (" + std::to_string(end_s) + " s at " +
             std::to_string(int(scenario.rate_hz)) + " Hz)");
  status.set(vpsc_msgs_STATUS_OK, "playing " + scenario.name);
  const auto period = std::chrono::duration_cast<SteadyClock::duration>(
      std::chrono::duration<double>(1.0 / scenario.rate_hz));
  dds::WaitSet timer(participant);  // only the shutdown guard: wakes at the sample times
  auto t0 = SteadyClock::now();
  auto next = t0;
  int plays = 1;
  uint32_t sample = 0;
  unsigned previous_buttons[2] = {0, 0};
  for (;;) {
    const double t = speed * std::chrono::duration<double>(SteadyClock::now() - t0).count();
    const KeyFrame f = input::scenarioAt(scenario, std::min(t, end_s));
    vpsc_msgs_OperatorInput msg{};
    node::fillHeader(msg.header, "tracking", node::nowStamp());
    msg.sender_stamp = msg.header.stamp;  // sender and publisher in one: its send time is the sample's time
    msg.sample_number = sample++;
    for (int h = 0; h < 2; ++h) {
      msg.controllers[h].tracking_valid = f.hands[h].tracked;
      msg.controllers[h].pose = node::toMsg(f.hands[h].position_T, f.hands[h].orientation_T);
      msg.controllers[h].buttons = f.buttons[h];
      if (f.buttons[h] != previous_buttons[h]) {
        std::ostringstream os;
        os << "t " << t << " s: " << (h == 0 ? "right" : "left") << " buttons " << f.buttons[h];
        node::info(os.str());
        previous_buttons[h] = f.buttons[h];
      }
    }
    writer.write(msg);
    status.countCycle();
    status.tick();
    if (t >= end_s) {
      if (!loop) break;
      // Again from the start: the mapper sees the hands jump back, holds its goal and waits for the clutch,
      // as after a real operator's pause.
      t0 = SteadyClock::now();
      node::info("scenario '" + scenario.name + "': play " + std::to_string(++plays));
    }
    next += period;
    if (!timer.waitUntil(next)) return 0;
  }
  node::info("scenario '" + scenario.name + "' done: " + std::to_string(sample) + " samples");
  status.set(vpsc_msgs_STATUS_OK, "done");
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // let the last reliable status go out
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  const vpsc::cli::Command command = commandLine(options);
  return vpsc::node::runMain("vpsc-operator-sim", vpsc::cli::help(command),
                             [&] { return vpsc::cli::parse(command, argc, argv) ? run(options) : 0; });
}
