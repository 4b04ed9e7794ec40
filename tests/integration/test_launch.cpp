// The launch scripts: demo.sh (the README's main job) runs a scenario to the end, writes its summary and
// stops every process it started -- also on Ctrl-C; graph.sh starts, reports and stops a chosen set.
#include <signal.h>

#include <cctype>
#include <cerrno>
#include <regex>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "graph_fixture.hpp"

namespace vpsc::test {
namespace {

std::vector<pid_t> pidsIn(const std::string& dir) {
  std::vector<pid_t> pids;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".pid") continue;
    const std::string text = node::readFile(e.path());  // graph.sh writes them whole (mv), but be safe
    if (!text.empty() && std::isdigit(static_cast<unsigned char>(text[0])))
      pids.push_back(static_cast<pid_t>(std::stol(text)));
  }
  return pids;
}

bool alive(pid_t pid) {
  return ::kill(pid, 0) == 0 || errno != ESRCH;
}

TEST(Demo, ShortScenarioRunsToTheEndWritesTheSummaryAndStopsEveryComponent) {
  Graph g("demo");
  const std::string run = g.logDir() + "/run";
  node::ChildProcess demo(
      "/bin/bash",
      {kSourceDir + "/launch-scripts/demo.sh", "--no-build", "--scenario",
       kTestData + "/scenarios/short_demo.yaml", "--run-dir", run, "--domain", g.domain()},
      {}, g.logDir() + "/demo.log");
  ASSERT_TRUE(demo.waitExit(180.0)) << node::readFile(g.logDir() + "/demo.log");
  const std::string out = node::readFile(g.logDir() + "/demo.log");
  EXPECT_EQ(demo.exitCode(), 0) << out;
  EXPECT_NE(out.find("vpsc run summary: ur5_sawyer in scene 'box'"), std::string::npos) << out;
  const std::string summary = node::readFile(run + "/summary.yaml");
  EXPECT_NE(summary.find("\ncollisions: 0\n"), std::string::npos) << summary;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(summary, m, std::regex("solver_cycles: ([0-9]+)"))) << summary;
  EXPECT_GT(std::stol(m[1]), 300);  // 6 s at 125 Hz, at least
  ASSERT_TRUE(std::regex_search(summary, m, std::regex("latency_samples: ([0-9]+)"))) << summary;
  EXPECT_GT(std::stol(m[1]), 200);  // the operator's 90 Hz samples reached the arms
  // The safety gate's part: seen, never latched, forwarding at the end, its counts.
  EXPECT_NE(summary.find("\nsafety_gate:\n  seen: true\n  final_state: forwarding\n  ever_latched: false\n"),
            std::string::npos)
      << summary;
  ASSERT_TRUE(std::regex_search(summary, m, std::regex("\n  forwarded: ([0-9]+)"))) << summary;
  EXPECT_GT(std::stol(m[1]), 300);
  EXPECT_NE(out.find("safety gate            forwarding at the end; never latched"), std::string::npos) << out;
  // Every component shut down cleanly on the script's SIGTERM (each logs "stopped" on its way out).
  for (const char* c : {"robot-sim", "solver", "arbiter", "visibility", "input-mapper", "camera-sim"}) {
    EXPECT_NE(node::readFile(run + "/" + c + ".log").find("stopped"), std::string::npos) << c;
  }
  EXPECT_TRUE(pidsIn(run).empty()) << "pid files left in " << run;
  // The operator's view: a video of the run (6 s at 30 Hz) and a first snapshot.
  cv::VideoCapture video(run + "/operator-view.mp4");
  ASSERT_TRUE(video.isOpened()) << run << "/operator-view.mp4";
  int frames = 0;
  for (cv::Mat frame; video.read(frame); ++frames) ASSERT_EQ(frame.size(), cv::Size(640, 360));
  EXPECT_GE(frames, 90);
  EXPECT_EQ(cv::imread(run + "/views/view-0000.png").size(), cv::Size(640, 360));
  EXPECT_NE(out.find("the operator's view is in " + run + "/operator-view.mp4"), std::string::npos) << out;
}

TEST(Demo, ALatchedSafetyGateFailsTheRunAndSaysWhy) {
  // Found by review: the demo latched 16 s in on a loaded machine, held the arms for the rest of the run and
  // exited 0 with a summary that did not mention the gate. Here the test itself is the command writer (the
  // demo runs without its solver) and sends three commands beyond a joint limit.
  Graph g("demo-latch");
  const std::string run = g.logDir() + "/run";
  node::ChildProcess demo(
      "/bin/bash",
      {kSourceDir + "/launch-scripts/demo.sh", "--no-build", "--no-record", "--without", "solver,camera-sim",
       "--scenario", kTestData + "/scenarios/short_demo.yaml", "--run-dir", run, "--domain", g.domain()},
      {}, g.logDir() + "/demo.log");
  const RobotPair pair = ur5Pair();
  dds::Participant participant;
  dds::Writer<vpsc_msgs_JointCommand> commands(participant, dds::topics::kJointCommands);
  dds::Reader<vpsc_msgs_SafetyStatus> safety(participant, dds::topics::kSafetyStatus);
  vpsc_msgs_SafetyStatus status{};
  auto poll = [&] { safety.take([&](const vpsc_msgs_SafetyStatus& s, const dds_sample_info_t&) { status = s; }); };
  ASSERT_TRUE(waitFor(poll, [&] { return status.initialized && commands.matchedReaders() > 0; }, 60.0))
      << node::readFile(g.logDir() + "/demo.log");
  node::JointMessageBuilder builder(pair, kManipulator);
  Eigen::VectorXd beyond = pair.startConfiguration().head(pair.manipulatorDof());
  beyond[2] = 3.5;  // the elbow's limit is pi
  for (unsigned long long k = 1; k <= 3; ++k) {
    const vpsc_msgs_Time now = node::nowStamp();
    commands.write(builder.command(beyond, Eigen::VectorXd::Zero(beyond.size()), now, now, k));
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_TRUE(waitFor(poll, [&] { return status.latched; }, 10.0)) << status.last_reason;
  ASSERT_TRUE(demo.waitExit(180.0)) << node::readFile(g.logDir() + "/demo.log");
  const std::string out = node::readFile(g.logDir() + "/demo.log");
  EXPECT_EQ(demo.exitCode(), 1) << out;
  EXPECT_NE(out.find("demo.sh: the safety gate LATCHED during the run and held the arms from then on"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("beyond its limits"), std::string::npos) << out;
  const std::string summary = node::readFile(run + "/summary.yaml");
  EXPECT_NE(summary.find("  ever_latched: true\n"), std::string::npos) << summary;
  EXPECT_NE(summary.find("    joint_limit: 3\n"), std::string::npos) << summary;
}

TEST(Demo, CtrlCStopsEveryProcessItStarted) {
  Graph g("ctrlc");
  const std::string run = g.logDir() + "/run";
  node::ChildProcess demo(
      "/bin/bash",
      {kSourceDir + "/launch-scripts/demo.sh", "--no-build", "--run-dir", run, "--domain", g.domain()}, {},
      g.logDir() + "/demo.log", /*new_process_group=*/true);
  // Running: every pid file is there, the operator's scenario has started and the monitor's status line runs.
  std::vector<pid_t> pids;
  const bool up = waitFor(
      [&] {
        if (std::filesystem::exists(run)) pids = pidsIn(run);
      },
      [&] {
        return pids.size() == 8 &&  // robot-sim, safety-gate, solver, arbiter, visibility, input-mapper,
                                    // camera-sim, operator
               node::readFile(run + "/operator-sim.log").find("playing") != std::string::npos &&
               node::readFile(run + "/monitor.log").find("visible") != std::string::npos;
      },
      60.0);
  ASSERT_TRUE(up) << node::readFile(g.logDir() + "/demo.log");
  demo.signal(SIGINT);  // what a terminal's Ctrl-C does: the whole foreground process group
  ASSERT_TRUE(demo.waitExit(30.0)) << "demo.sh did not stop on Ctrl-C";
  EXPECT_EQ(demo.exitCode(), 130);
  for (pid_t pid : pids) EXPECT_FALSE(alive(pid)) << "pid " << pid << " still runs";
  EXPECT_NE(node::readFile(g.logDir() + "/demo.log").find("vpsc run summary"), std::string::npos)
      << "the summary is printed on Ctrl-C too";
}

TEST(GraphScript, StartsReportsAndStopsAChosenSet) {
  Graph g("graphsh");
  const std::string run = g.logDir() + "/run", script = kSourceDir + "/launch-scripts/graph.sh";
  auto bash = [&](std::vector<std::string> args, const std::string& log) {
    args.insert(args.begin(), script);
    node::ChildProcess p("/bin/bash", args, {}, g.logDir() + "/" + log);
    EXPECT_TRUE(p.waitExit(60.0));
    return std::make_pair(p.exitCode(), node::readFile(g.logDir() + "/" + log));
  };
  auto [rc_bad, out_bad] = bash({"start", "--run-dir", run, "--components", "robot-sim,planner"}, "bad.log");
  EXPECT_EQ(rc_bad, 2);
  EXPECT_NE(out_bad.find("unknown component 'planner'"), std::string::npos) << out_bad;

  auto [rc_start, out_start] =
      bash({"start", "--run-dir", run, "--components", "robot-sim,visibility", "--domain", g.domain()},
           "start.log");
  EXPECT_EQ(rc_start, 0) << out_start;
  auto [rc_status, out_status] = bash({"status", "--run-dir", run}, "status.log");
  EXPECT_EQ(rc_status, 0) << out_status;
  EXPECT_NE(out_status.find("robot-sim: running"), std::string::npos) << out_status;
  EXPECT_NE(out_status.find("visibility: running"), std::string::npos) << out_status;
  const std::vector<pid_t> pids = pidsIn(run);
  EXPECT_EQ(pids.size(), 2u);
  auto [rc_stop, out_stop] = bash({"stop", "--run-dir", run}, "stop.log");
  EXPECT_EQ(rc_stop, 0) << out_stop;
  for (pid_t pid : pids) EXPECT_FALSE(alive(pid));
  auto [rc_after, out_after] = bash({"status", "--run-dir", run}, "after.log");
  EXPECT_EQ(rc_after, 1) << out_after;

  // A component that cannot start is reported with its log, and the others are stopped again.
  auto [rc_fail, out_fail] = bash({"start", "--run-dir", run, "--components", "robot-sim,solver", "--scene",
                                   kTestData + "/capsules.yaml", "--domain", g.domain()},
                                  "fail.log");
  EXPECT_EQ(rc_fail, 1) << out_fail;
  EXPECT_NE(out_fail.find("exited at start with status 2"), std::string::npos) << out_fail;
  EXPECT_TRUE(pidsIn(run).empty());
}

}  // namespace
}  // namespace vpsc::test
