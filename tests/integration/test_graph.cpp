// The component graph end to end: the real executables on a private DDS domain.
#include <signal.h>

#include <fstream>
#include <regex>

#include "graph_fixture.hpp"
#include "vpsc/dual_arm.hpp"
#include "vpsc/robot_pair.hpp"

namespace vpsc::test {
namespace {

TEST(Graph, CameraRecoversAClearViewOfTheOccludedTool) {
  // The box scene's task configuration with the camera arm at the pair's start: the tool is hidden (the
  // UR5's own wrist is in the line of sight). The arbiter and solver must find a clear view.
  const RobotPair pair = ur5Pair();
  Graph g("recover");
  Observer o(pair);
  int reports = 0, first_visible_report = -1, visible_after = 0, reports_after = 0;
  std::string first_blocker;
  bool first_visible = true;
  o.on_visibility = [&](bool visible, const std::string& blocker) {
    if (reports == 0) {
      first_visible = visible;
      first_blocker = blocker;
    }
    if (visible && first_visible_report < 0) first_visible_report = reports;
    if (first_visible_report >= 0) {
      ++reports_after;
      visible_after += visible;
    }
    ++reports;
  };
  startCore(g, o);
  ASSERT_TRUE(waitFor([&] { o.poll(); }, [&] { return reports > 0; }, 10.0));
  EXPECT_FALSE(first_visible) << "the test needs an occluded start";
  EXPECT_NE(first_blocker, "nothing");
  ASSERT_TRUE(waitFor([&] { o.poll(); }, [&] { return first_visible_report >= 0; }, 30.0))
      << "no clear view within 30 s; last blocker: " << o.blocker << "; logs in " << g.logDir();
  // ... and it holds: two seconds of reports (125 Hz) after the first clear one, nearly all clear.
  ASSERT_TRUE(waitFor([&] { o.poll(); }, [&] { return reports_after >= 250; }, 10.0));
  EXPECT_GE(visible_after, 0.9 * reports_after)
      << visible_after << " of " << reports_after << " reports clear";
}

TEST(Graph, CameraRecoversAClearViewAfterAnOccludingNudge) {
  // The operator pushes the camera down the screen with the nudge for 4 s: the camera, looking down into the
  // box, is driven until its own arm (the Sawyer's head) hides the tool. Once the nudge is released (or as
  // soon as the search finds a way while it lasts), the tool must be seen again and stay in view.
  const RobotPair pair = ur5Pair();
  Graph g("nudge");
  Observer o(pair);
  int visible_run = 0, hidden_reports = 0;
  bool playing = false;
  o.on_visibility = [&](bool v, const std::string&) {
    visible_run = v ? visible_run + 1 : 0;
    if (playing && !v) ++hidden_reports;
  };
  startCore(g, o);
  ASSERT_TRUE(waitFor([&] { o.poll(); }, [&] { return visible_run >= 375; }, 40.0))  // settled: 3 s in view
      << "logs in " << g.logDir();
  node::ChildProcess& op = g.start("operator-sim", {}, kTestData + "/scenarios/nudge_down.yaml");
  playing = true;
  ASSERT_TRUE(waitFor([&] { o.poll(); }, [&] { return !op.running(); }, 60.0));
  EXPECT_EQ(op.exitCode(), 0);
  EXPECT_GT(hidden_reports, 0) << "the nudge did not hide the tool: the test lost its premise";
  EXPECT_TRUE(waitFor([&] { o.poll(); }, [&] { return visible_run >= 125; }, 20.0))
      << "no clear view held for 1 s within 20 s after the nudge; last blocker " << o.blocker << "; logs in "
      << g.logDir();
}

TEST(Graph, AnOperatorWaitingForTheCameraSaysSoWhenThereIsNone) {
  // demo.sh starts its scripted operator with --wait-for-camera (the view first); without a camera that is
  // a clear error once the start timeout has passed, not a scenario played blind.
  const RobotPair pair = ur5Pair();
  Graph g("wait-for-camera");
  Observer o(pair);
  startCore(g, o);
  // The monitor waiting for it to be done ends on its error instead of running out its duration.
  node::ChildProcess& monitor =
      g.start("monitor", {"--quiet", "--until-done", "vpsc-operator-sim", "--duration", "300"});
  node::ChildProcess& op = g.start("operator-sim", {"--wait-for-camera", "--start-timeout", "8"},
                                   kTestData + "/scenarios/reach_right.yaml");
  ASSERT_TRUE(waitFor([&] { o.poll(); }, [&] { return !op.running(); }, 60.0)) << "logs in " << g.logDir();
  EXPECT_EQ(op.exitCode(), 1) << g.log("operator-sim");
  EXPECT_NE(g.log("operator-sim").find("no image on vpsc/camera/image"), std::string::npos)
      << g.log("operator-sim");
  EXPECT_EQ(g.log("operator-sim").find("playing scenario"), std::string::npos) << g.log("operator-sim");
  EXPECT_TRUE(waitFor([&] { o.poll(); }, [&] { return !monitor.running(); }, 30.0)) << g.log("monitor");
  EXPECT_NE(g.log("monitor").find("vpsc-operator-sim failed: ending the run"), std::string::npos)
      << g.log("monitor");
}

TEST(Graph, ManipulatorFollowsTheScriptedOperator) {
  const RobotPair pair = ur5Pair();
  Graph g("follow");
  Observer o(pair);
  startCore(g, o);
  // Let the camera settle on a view first (the mapping is relative to it).
  int visible_run = 0;
  o.on_visibility = [&](bool v, const std::string&) { visible_run = v ? visible_run + 1 : 0; };
  ASSERT_TRUE(waitFor([&] { o.poll(); }, [&] { return visible_run >= 125; }, 40.0))
      << "logs in " << g.logDir();
  const Eigen::Vector3d goal0 = o.goal_W;
  const Eigen::Isometry3d ee0 = eePose(pair, o.measured.theta());
  DualArmKinematics kin(pair);
  kin.update(o.measured.theta());
  const Eigen::Vector3d camera_right_W = kin.R_W_camera.col(0);

  node::ChildProcess& op = g.start("operator-sim", {}, kTestData + "/scenarios/reach_right.yaml");
  ASSERT_TRUE(waitFor([&] { o.poll(); }, [&] { return !op.running(); }, 60.0)) << "the scenario did not end";
  EXPECT_EQ(op.exitCode(), 0) << g.log("operator-sim");
  // The arm reaches the final goal.
  const bool reached = waitFor(
      [&] { o.poll(); },
      [&] { return (eePose(pair, o.measured.theta()).translation() - o.goal_W).norm() < 0.005; }, 10.0);
  const Eigen::Vector3d moved_goal = o.goal_W - goal0;
  const Eigen::Vector3d moved_ee = eePose(pair, o.measured.theta()).translation() - ee0.translation();
  EXPECT_TRUE(reached) << "EE " << (eePose(pair, o.measured.theta()).translation() - o.goal_W).norm()
                       << " m from the goal; logs in " << g.logDir();
  // 10 cm of hand motion to the right, at scale 1: 10 cm of goal motion (less only if the camera turned while
  // the hand moved), to the right in the camera's view.
  EXPECT_LE(moved_goal.norm(), 0.1 + 1e-3);
  EXPECT_GE(moved_goal.norm(), 0.09);
  EXPECT_GT(moved_goal.normalized().dot(camera_right_W), 0.8) << "goal moved " << moved_goal.transpose();
  EXPECT_GE(moved_ee.norm(), 0.085);
}

TEST(Graph, KillingTheSolverHoldsTheArmsAndARestartResumesWithoutAJump) {
  const RobotPair pair = ur5Pair();
  Graph g("kill");
  Observer o(pair);
  startCore(g, o);
  node::ChildProcess& op = g.start("operator-sim", {}, kTestData + "/scenarios/circle.yaml");
  // Moving: the manipulator's joints change while the operator circles.
  ASSERT_TRUE(waitFor([&] { o.poll(); },
                      [&] { return o.status_message["vpsc-operator-sim"] == "playing circle"; }, 30.0));
  const Eigen::VectorXd q_moving = o.measured.theta();
  ASSERT_TRUE(waitFor([&] { o.poll(); },
                      [&] { return (o.measured.theta() - q_moving).head(6).cwiseAbs().maxCoeff() > 0.01; },
                      20.0))
      << "the manipulator does not follow the operator; logs in " << g.logDir();

  g.child("solver").kill();  // a crash: no goodbye
  const auto killed = std::chrono::steady_clock::now();
  auto since_kill = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
  };
  // The safety gate times out (50 ms on its own clock), brakes the arms and holds them: the joint states stop
  // changing.
  ASSERT_TRUE(waitFor([&] { o.poll(); }, [&] { return since_kill() > 0.5; }, 5.0));
  const Eigen::VectorXd q_held = o.measured.theta();
  const long states_before = o.joint_state_count;
  std::map<std::string, unsigned long long> cycles_before = o.status_cycles;
  ASSERT_TRUE(waitFor([&] { o.poll(); }, [&] { return since_kill() > 2.6; }, 5.0));
  EXPECT_GT(o.joint_state_count, states_before + 100) << "the robot simulator stopped publishing";
  EXPECT_LT((o.measured.theta() - q_held).cwiseAbs().maxCoeff(), 1e-12) << "the arms kept moving";
  EXPECT_NE(o.status_message["vpsc-safety-gate"].find("holding both arms"), std::string::npos)
      << o.status_message["vpsc-safety-gate"];
  // The other components keep running and working (their heartbeat counts go on).
  for (const char* c : {"arbiter", "visibility", "input-mapper", "robot-sim", "safety-gate"}) {
    EXPECT_TRUE(g.child(c).running()) << c;
    const std::string name = std::string("vpsc-") + c;
    EXPECT_GT(o.status_cycles[name], cycles_before[name]) << name << " stopped working";
  }
  EXPECT_TRUE(op.running());

  // Restart: the commands must start from where the arms hold (no jump) and ramp up within the velocity
  // limits -- each command at most two 125 Hz periods of motion (the solver's cap on its cycle time) from
  // the one before -- after which the arm follows the operator again.
  std::vector<Eigen::VectorXd> manipulator_commands;
  Eigen::VectorXd first_camera;
  o.on_command = [&](int arm, const Eigen::VectorXd& q) {
    if (arm == kManipulator && manipulator_commands.size() < 25) manipulator_commands.push_back(q);
    if (arm == kCameraArm && first_camera.size() == 0) first_camera = q;
  };
  g.start("solver");
  ASSERT_TRUE(waitFor([&] { o.poll(); },
                      [&] { return manipulator_commands.size() >= 25 && first_camera.size() > 0; }, 30.0))
      << "the restarted solver sends no commands; logs in " << g.logDir();
  const int nm = pair.manipulatorDof();
  const double cap = 2.0 / 125.0;  // s
  for (int i = 0; i < pair.cameraDof(); ++i) {
    const JointInfo& j = pair.camera_arm.model.joints()[i];
    EXPECT_LE(std::abs(first_camera[i] - q_held[nm + i]), j.max_velocity * cap + 1e-6) << j.name;
  }
  for (size_t c = 0; c < manipulator_commands.size(); ++c) {
    const Eigen::VectorXd& before = c == 0 ? Eigen::VectorXd(q_held.head(nm)) : manipulator_commands[c - 1];
    for (int i = 0; i < nm; ++i) {
      const JointInfo& j = pair.manipulator.model.joints()[i];
      EXPECT_LE(std::abs(manipulator_commands[c][i] - before[i]), j.max_velocity * cap + 1e-6)
          << j.name << ", command " << c << " after the restart";
    }
  }
  o.on_command = nullptr;
  const Eigen::VectorXd q_restart = o.measured.theta();
  EXPECT_TRUE(waitFor([&] { o.poll(); },
                      [&] { return (o.measured.theta() - q_restart).head(6).cwiseAbs().maxCoeff() > 0.01; },
                      20.0))
      << "the arm does not follow the operator after the restart";
}

TEST(Graph, WithoutAnEeGoalTheSolverHoldsTheArmsAndSaysWhy) {
  // No input mapper: the solver has joint states and viewpoint goals but no EE goal. It must not solve
  // towards a default goal; it holds the measured configuration and reports the stale input.
  const RobotPair pair = ur5Pair();
  Graph g("nogoal");
  Observer o(pair);
  for (const char* c : {"robot-sim", "safety-gate", "solver", "arbiter", "visibility"}) g.start(c);
  ASSERT_TRUE(
      waitFor([&] { o.poll(); }, [&] { return o.measured.complete() && o.solver_status_count > 50; }, 60.0))
      << "logs in " << g.logDir();
  const Eigen::VectorXd q0 = o.measured.theta();
  const long count0 = o.solver_status_count;
  ASSERT_TRUE(waitFor([&] { o.poll(); }, [&] { return o.solver_status_count > count0 + 100; }, 20.0));
  EXPECT_EQ(o.solver_state, vpsc_msgs_SOLVER_INPUTS_STALE);
  EXPECT_NE(o.solver_message.find("EE goal stale"), std::string::npos) << o.solver_message;
  EXPECT_LT((o.measured.theta() - q0).cwiseAbs().maxCoeff(), 1e-12) << "the arms moved without a goal";
  EXPECT_LT((o.command_theta - q0).cwiseAbs().maxCoeff(), 1e-12) << "commands differ from the held state";
}

TEST(Graph, TheRobotSimulatorNamesTheArmJointAndValueOfARefusedCommand) {
  // Commands straight to vpsc-robot-sim: +inf and a value 1.2e-7 rad beyond a limit. Each refusal names the
  // arm, the joint and the value, and the limit refusal shows how far beyond it is (6 decimals alone would
  // print the value like the limit).
  const RobotPair pair = ur5Pair();
  Graph g("sim-refusals");
  Observer o(pair);
  dds::Writer<vpsc_msgs_JointCommand> commands(o.participant, dds::topics::kSafeJointCommands);
  node::JointMessageBuilder builder(pair, kManipulator);
  g.start("robot-sim");
  ASSERT_TRUE(waitFor([&] { o.poll(); },
                      [&] { return o.measured.complete() && commands.matchedReaders() > 0; }, 60.0))
      << "logs in " << g.logDir();
  auto expectRefusal = [&](double elbow_rad, const std::string& expected) {
    Eigen::VectorXd q = o.measured.theta().head(pair.manipulatorDof());
    q[2] = elbow_rad;
    // Sent until it shows in the log: the command stream is best effort.
    const bool said = waitFor(
        [&] {
          o.poll();
          const vpsc_msgs_Time now = node::nowStamp();
          commands.write(builder.command(q, Eigen::VectorXd::Zero(q.size()), now, now, 1));
        },
        [&] { return g.log("robot-sim").find(expected) != std::string::npos; }, 20.0);
    EXPECT_TRUE(said) << "'" << expected << "' not in the log:\n" << g.log("robot-sim");
  };
  expectRefusal(INFINITY, "command rejected: manipulator: joint 'elbow_joint' position is not finite (inf)");
  expectRefusal(
      M_PI + 1.2e-7,
      "command rejected: manipulator: joint 'elbow_joint' command 3.141593 rad is outside its limits "
      "[-3.141593, 3.141593] by 1.2e-07 rad");
  EXPECT_TRUE(g.child("robot-sim").running()) << g.log("robot-sim");
}

/// Writes a copy of a shipped params file with one line replaced (or a line appended if `old_line` is empty).
std::string variant(const std::string& file, const std::string& old_line, const std::string& new_line,
                    const std::string& dir) {
  std::string text = node::readFile(file);
  if (old_line.empty()) {
    text += new_line + "\n";
  } else {
    const size_t at = text.find(old_line);
    EXPECT_NE(at, std::string::npos) << old_line << " not in " << file;
    if (at != std::string::npos) text.replace(at, old_line.size(), new_line);
  }
  // Relative paths in the file stay valid: the copy goes next to the original's directory layout.
  const std::string out = dir + "/" + std::filesystem::path(file).filename().string();
  std::ofstream(out) << text;
  return out;
}

TEST(Graph, MalformedParamsMakeEachComponentExitNonZeroNamingTheKey) {
  Graph g("params");
  // Copies live in a params/nodes-like folder so that "../pairs/..." still resolves.
  const std::string nodes = kParamsDir + "/nodes";
  const std::string dir = g.logDir() + "/nodes";
  std::filesystem::create_directories(dir);
  for (const char* sub : {"pairs", "scenes", "robots"}) {
    std::filesystem::remove(g.logDir() + "/" + sub);
    std::filesystem::create_directory_symlink(kParamsDir + "/" + sub, g.logDir() + "/" + sub);
  }
  for (const char* f : {"solver.yaml", "viewpoint.yaml"})
    std::filesystem::copy_file(kParamsDir + "/" + f, g.logDir() + "/" + f,
                               std::filesystem::copy_options::overwrite_existing);
  struct Case {
    std::string component, old_line, new_line, expected;
  };
  const std::vector<Case> cases = {
      {"robot-sim", "rate_hz: 500 ", "rate_hz: -5 ", "rate_hz"},
      {"robot-sim", "  camera_arm: auto", "  camera_arm: elsewhere", "start.camera_arm"},
      {"solver", "trigger: ee_goal", "trigger: sometimes", "trigger"},
      {"solver", "", "max_speed: 3", "max_speed: unknown key"},
      {"arbiter", "rate_hz: 125 ", "rate_hz: fast ", "rate_hz"},
      {"visibility", "joint_state_timeout_s: 0.2", "joint_state_timeout_s: 0", "joint_state_timeout_s"},
      {"input-mapper", "  translation_scale: 1.0", "  translation_scale: 0", "mapping.translation_scale"},
      {"monitor", "status_period_s: 0.5", "status_period_s: [1]", "status_period_s"},
  };
  for (const Case& c : cases) {
    const std::string file = variant(nodes + "/" + c.component + ".yaml", c.old_line, c.new_line, dir);
    node::ChildProcess& p = g.start(c.component, {}, file);
    ASSERT_TRUE(p.waitExit(30.0)) << c.component << " did not exit";
    EXPECT_EQ(p.exitCode(), 2) << c.component << ": " << g.log(c.component);
    EXPECT_NE(g.log(c.component).find(c.expected), std::string::npos)
        << c.component << " should name '" << c.expected << "': " << g.log(c.component);
    EXPECT_NE(g.log(c.component).find(file), std::string::npos) << "the message names the file";
  }
  // A scenario with key frames out of order.
  const std::string bad = g.logDir() + "/bad_scenario.yaml";
  std::ofstream(bad) << "name: bad\nrate_hz: 90\nkeyframes:\n  - {t: 1.0}\n  - {t: 0.5}\n";
  node::ChildProcess& p = g.start("operator-sim", {}, bad);
  ASSERT_TRUE(p.waitExit(30.0));
  EXPECT_EQ(p.exitCode(), 2);
  EXPECT_NE(g.log("operator-sim").find("keyframes[1].t: key frames must be in increasing time"),
            std::string::npos)
      << g.log("operator-sim");
  // A bad flag and a bad domain id.
  node::ChildProcess& q = g.start("solver", {"--rate", "3"});
  ASSERT_TRUE(q.waitExit(30.0));
  EXPECT_EQ(q.exitCode(), 2);
  EXPECT_NE(g.log("solver").find("unknown option '--rate'"), std::string::npos) << g.log("solver");
  // A start in collision: the pair's own camera-arm start goes through the light-bulb scene's ceiling.
  const std::string colliding =
      variant(nodes + "/robot-sim.yaml", "  camera_arm: auto", "  camera_arm: pair", dir);
  node::ChildProcess& c =
      g.start("robot-sim", {"--scene", kParamsDir + "/scenes/light_bulb.yaml"}, colliding);
  ASSERT_TRUE(c.waitExit(30.0));
  EXPECT_EQ(c.exitCode(), 2);
  EXPECT_NE(g.log("robot-sim").find("collides in scene 'light_bulb'"), std::string::npos)
      << g.log("robot-sim");
  EXPECT_NE(g.log("robot-sim").find("ceiling"), std::string::npos) << g.log("robot-sim");
  // The input mapper has no scene: --scene is an unknown option for it, not silently ignored.
  node::ChildProcess& r = g.start("input-mapper", {"--scene", kParamsDir + "/scenes/box.yaml"});
  ASSERT_TRUE(r.waitExit(30.0));
  EXPECT_EQ(r.exitCode(), 2);
  EXPECT_NE(g.log("input-mapper").find("unknown option '--scene'"), std::string::npos)
      << g.log("input-mapper");
}

TEST(Graph, AnInvalidDomainIdIsAnErrorNamingTheVariable) {
  Graph g("domain");
  node::ChildProcess p(kBinDir + "/vpsc-visibility", {"--params", kParamsDir + "/nodes/visibility.yaml"},
                       {"VPSC_DOMAIN_ID=300"}, g.logDir() + "/visibility.log");
  ASSERT_TRUE(p.waitExit(30.0));
  EXPECT_EQ(p.exitCode(), 2);
  EXPECT_NE(
      node::readFile(g.logDir() + "/visibility.log")
          .find(
              "VPSC_DOMAIN_ID: expected a DDS domain id in [0, 232] (with DDS Security [0, 230]), got '300'"),
      std::string::npos)
      << node::readFile(g.logDir() + "/visibility.log");
  // With DDS Security in the config, 231 is refused up front (not by Cyclone's governance check later).
  const std::string fragment = g.logDir() + "/security-fragment.xml";
  std::ofstream(fragment) << "<CycloneDDS><Domain id=\"any\"><Security><Authentication/></Security></Domain>"
                             "</CycloneDDS>\n";
  node::ChildProcess gate(
      kBinDir + "/vpsc-safety-gate", {"--params", kParamsDir + "/nodes/safety-gate.yaml"},
      {"VPSC_DOMAIN_ID=231", "CYCLONEDDS_URI=file://" + kParamsDir + "/dds/loopback.xml,file://" + fragment},
      g.logDir() + "/safety-gate.log");
  ASSERT_TRUE(gate.waitExit(30.0));
  EXPECT_EQ(gate.exitCode(), 2);
  EXPECT_NE(node::readFile(g.logDir() + "/safety-gate.log")
                .find("VPSC_DOMAIN_ID: expected a DDS domain id in [0, 230] with DDS Security (which "
                      "CYCLONEDDS_URI loads; [0, 232] without), got '231'"),
            std::string::npos)
      << node::readFile(g.logDir() + "/safety-gate.log");
}

}  // namespace
}  // namespace vpsc::test
