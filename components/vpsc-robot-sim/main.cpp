// vpsc-robot-sim: the stand-in for both arms' drivers. Integrates the joint commands (the safety gate's
// vpsc/safe_joint_commands, or with `command_topic: vpsc/joint_commands` the solver's directly; one instance
// per arm) within every joint's velocity and position limits, publishes the joint states
// (vpsc/joint_states) a real driver would, holds position when commands stop (timeout on this process's own
// clock), refuses commands outside the joint limits, and checks the arms against each other and the scene.
#include <cmath>
#include <sstream>

#include "arms.hpp"
#include "node.hpp"
#include "robot_sim_params.hpp"
#include "vpsc/cli.hpp"
#include "vpsc/collision.hpp"
#include "vpsc/errors.hpp"
#include "vpsc/scene.hpp"
#include "vpsc/simulated_arms.hpp"

namespace {

vpsc::cli::Command commandLine(vpsc::node::CommonOptions& o) {
  using namespace vpsc;
  return node::commandLine(
      {"vpsc-robot-sim",
       "",
       "Simulates both arms: integrates vpsc/safe_joint_commands (or vpsc/joint_commands) within the joint\n"
       "limits, publishes vpsc/joint_states. Params (params/nodes/robot-sim.yaml): pair, scene,\n"
       "command_topic, rate_hz, publish_rate_hz, command_timeout_s, collision_check_rate_hz, start\n"
       "{manipulator, camera_arm}.",
       {}},
      node::kUsesPairAndScene, &o);
}

// A command exactly at a limit must pass although the solver's bound and the URDF's value went through
// different arithmetic: this much beyond is still "at" the limit (rad or m).
constexpr double kLimitTolerance = 1e-9;
// The longest step integrated at once: after a stall (suspended, overloaded) the arms must not jump by what a
// long step at full velocity would give; the lost time is simply not simulated.
constexpr double kMaxStepS = 0.05;

int run(const vpsc::node::CommonOptions& options) {
  using namespace vpsc;
  using node::SteadyClock;
  const node::ParamsFile file(options);
  const RobotSimNodeParams p = RobotSimNodeParams::load(file.map());
  const dds::TopicSpec& command_topic = p.command_topic == RobotSimNodeParams::CommandTopic::kJointCommands
                                            ? dds::topics::kJointCommands
                                            : dds::topics::kSafeJointCommands;
  const RobotPair pair = RobotPair::loadFile(file.pairFile());
  const Scene scene = Scene::loadFile(file.sceneFile());

  Eigen::VectorXd theta = pair.startConfiguration();
  const int nm = pair.manipulatorDof(), nc = pair.cameraDof();
  std::string source[2] = {"the pair file's start", "the pair file's start"};
  const bool scene_has[2] = {scene.manipulator_configurations.count(pair.name) > 0,
                             scene.camera_arm_configurations.count(pair.name) > 0};
  for (int arm = 0; arm < 2; ++arm) {
    using Start = RobotSimNodeParams::Start;
    if (p.start[arm] == Start::kPair || (p.start[arm] == Start::kAuto && !scene_has[arm])) continue;
    source[arm] = "the scene file's configuration";
    if (arm == kManipulator) {
      theta.head(nm) = scene.manipulatorConfiguration(pair);  // throws naming the file if it has none
    } else if (const auto q = scene.cameraArmConfiguration(pair)) {
      theta.tail(nc) = *q;
    } else {
      throw ConfigError(file.map().where("start.camera_arm") + ": " + scene.file +
                        " has no camera_arm_configurations entry for '" + pair.name + "'");
    }
  }
  SimulatedArms arms(pair);
  arms.reset(theta);
  DualArmKinematics kin(pair);
  CollisionModel collision(kin, scene);
  // Real arms cannot start inside the furniture: a start in collision is a configuration error.
  kin.update(theta);
  const DistanceReport start_clearance = collision.distances(kin);
  if (start_clearance.inCollision(0.0)) {
    throw ConfigError(file.map().file() + ": the start configuration (manipulator: " + source[kManipulator] +
                      ", camera arm: " + source[kCameraArm] + ") collides in scene '" + scene.name +
                      "': " + collision.describe(kin, start_clearance) + "; give " + scene.file +
                      " a collision-free manipulator_configurations / camera_arm_configurations entry for '" +
                      pair.name + "' and start from it");
  }

  dds::Participant participant;
  node::StatusReporter status(participant);
  dds::Reader<vpsc_msgs_JointCommand> commands(participant, command_topic);
  dds::Writer<vpsc_msgs_JointState> states(participant, dds::topics::kJointStates);
  dds::WaitSet waitset(participant);
  waitset.attach(commands.condition());
  node::JointMessageBuilder builders[2] = {{pair, kManipulator}, {pair, kCameraArm}};

  Eigen::VectorXd target = arms.state(), previous = arms.state(),
                  velocity = Eigen::VectorXd::Zero(pair.dof());
  Eigen::VectorXd lower(pair.dof()), upper(pair.dof()), q;
  {
    int k = 0;
    for (const RobotModel* m : {&pair.manipulator.model, &pair.camera_arm.model})
      for (const JointInfo& j : m->joints()) lower[k] = j.lower, upper[k++] = j.upper;
  }
  SteadyClock::time_point last_command[2] = {node::longAgo(), node::longAgo()};
  bool ever_commanded[2] = {false, false};
  long rejected = 0, collisions = 0;
  // What the status message last said (it is rebuilt only when one of these changes).
  bool status_built = false, said_collision = false, said_waiting = false;
  std::string said_hold;
  long said_collisions = 0, said_rejected = 0;
  bool in_collision = false;
  std::string last_error;

  const auto step_period =
      std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(1.0 / p.rate_hz));
  const double publish_period_s = 1.0 / p.publish_rate_hz;
  const double check_period_s = p.collision_check_rate_hz > 0 ? 1.0 / p.collision_check_rate_hz : 1e18;
  auto next_step = SteadyClock::now();
  auto last_step = next_step, last_publish = next_step - std::chrono::seconds(1), last_check = next_step;
  node::info("starting from " + source[kManipulator] + " (manipulator) and " + source[kCameraArm] +
             " (camera arm)");
  node::info("simulating " + pair.name + " in scene '" + scene.name + "' at " +
             std::to_string(int(p.rate_hz)) + " Hz on DDS domain " + std::to_string(participant.domain()) +
             ", following " + command_topic.name);

  while (waitset.waitUntil(next_step)) {
    commands.take([&](const vpsc_msgs_JointCommand& c, const dds_sample_info_t&) {
      const int arm = node::armFromKey(c.arm);
      std::string error;
      if (arm < 0) {
        error = std::string("command for unknown arm '") + c.arm + "'";
      } else if (node::readJoints(pair, arm, c.name, c.position, &q, &error)) {
        const int offset = arm == kManipulator ? 0 : nm;
        for (int i = 0; i < q.size() && error.empty(); ++i) {
          if (q[i] < lower[offset + i] - kLimitTolerance || q[i] > upper[offset + i] + kLimitTolerance) {
            const RobotModel& model = arm == kManipulator ? pair.manipulator.model : pair.camera_arm.model;
            const JointInfo& joint = model.joints()[size_t(i)];
            error = std::string(node::armKey(arm)) + ": joint '" + joint.name + "' command " +
                    formatJointPosition(q[i]) + " " + jointUnit(joint.type) + " is outside its limits " +
                    limitsAndExcess(joint, q[i]);
          }
          // Like a real arm's servo interface: a target this far from the arm is a jump nobody planned.
          const double offset_rad = std::abs(q[i] - arms.state()[offset + i]);
          if (error.empty() && offset_rad > p.max_command_offset_rad) {
            std::ostringstream os;
            os << node::armKey(arm) << ": joint '" << c.name._buffer[i] << "' command " << offset_rad
               << " rad from the arm (max_command_offset_rad " << p.max_command_offset_rad << ")";
            error = os.str();
          }
        }
        if (error.empty()) {
          target.segment(offset, q.size()) = q;
          last_command[arm] = SteadyClock::now();
          ever_commanded[arm] = true;
        }
      }
      if (!error.empty()) {
        ++rejected;
        if (error != last_error) node::warn("command rejected: " + error);
        last_error = error;
      }
    });
    const auto now = SteadyClock::now();
    if (now < next_step) continue;  // woken by a command: it takes effect at the next step
    next_step += step_period;
    if (next_step < now) next_step = now + step_period;  // fell behind (suspended): do not race to catch up

    std::string hold;
    for (int arm = 0; arm < 2; ++arm) {
      const int offset = arm == kManipulator ? 0 : nm, n = arm == kManipulator ? nm : nc;
      const double age = std::chrono::duration<double>(now - last_command[arm]).count();
      if (ever_commanded[arm] && age > p.command_timeout_s) {
        target.segment(offset, n) = arms.state().segment(offset, n);  // hold where the arm is
        hold += std::string(hold.empty() ? "" : "; ") + node::armKey(arm) + ": no command within " +
                std::to_string(p.command_timeout_s).substr(0, 5) + " s, holding position";
      }
    }
    const double dt = std::min(std::chrono::duration<double>(now - last_step).count(), kMaxStepS);
    last_step = now;
    previous = arms.state();
    arms.step(target, dt);
    if (dt > 0) velocity = (arms.state() - previous) / dt;
    status.countCycle();

    if (std::chrono::duration<double>(now - last_check).count() >= check_period_s) {
      last_check = now;
      kin.update(arms.state());
      const DistanceReport d = collision.distances(kin);
      if (d.inCollision(0.0) && !in_collision) {
        ++collisions;
        node::log(node::Level::kError, "collision: " + collision.describe(kin, d));
      }
      in_collision = d.inCollision(0.0);
    }
    if (std::chrono::duration<double>(now - last_publish).count() >= publish_period_s) {
      last_publish = now;
      const vpsc_msgs_Time stamp = node::nowStamp();
      states.write(builders[kManipulator].state(arms.state().head(nm), velocity.head(nm), stamp));
      states.write(builders[kCameraArm].state(arms.state().tail(nc), velocity.tail(nc), stamp));
    }
    // The status message changes rarely: rebuilt only when what it says changed (this loop runs at 500 Hz).
    const bool waiting = !ever_commanded[0] || !ever_commanded[1];
    if (status_built && in_collision == said_collision && waiting == said_waiting && hold == said_hold &&
        collisions == said_collisions && rejected == said_rejected) {
      status.tick();
      continue;
    }
    status_built = true;
    said_collision = in_collision;
    said_waiting = waiting;
    said_hold = hold;
    said_collisions = collisions;
    said_rejected = rejected;
    std::ostringstream msg;
    if (in_collision) {
      msg << "in collision";
    } else if (!hold.empty()) {
      msg << hold;
    } else if (waiting) {
      msg << "waiting for joint commands (holding the start configuration)";
    } else {
      msg << "following commands";
    }
    msg << " | collisions " << collisions << ", rejected commands " << rejected;
    status.set(in_collision                    ? vpsc_msgs_STATUS_ERROR
               : hold.empty() && rejected == 0 ? vpsc_msgs_STATUS_OK
                                               : vpsc_msgs_STATUS_WARN,
               msg.str());
    status.tick();
  }
  node::info("stopped: " + std::to_string(collisions) + " collisions, " + std::to_string(rejected) +
             " rejected commands");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  vpsc::node::CommonOptions options;
  const vpsc::cli::Command command = commandLine(options);
  return vpsc::node::runMain("vpsc-robot-sim", vpsc::cli::help(command),
                             [&] { return vpsc::cli::parse(command, argc, argv) ? run(options) : 0; });
}
