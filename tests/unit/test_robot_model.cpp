// Robot models from the project's URDFs: FK against the fact sheet, capsules, Jacobians and gradients against
// central differences, and errors for bad URDFs.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <random>

#include "test_support.hpp"
#include "vpsc/errors.hpp"
#include "vpsc/robot_model.hpp"

namespace vpsc {
namespace {

using test::dataPath;
using test::paramsPath;

struct ChainSpec {
  const char* urdf;
  const char* base;
  const char* tip;
};
const ChainSpec kChains[] = {{"ur5.urdf", "base_link", "tool0"},
                             {"sawyer.urdf", "base", "right_hand"},
                             {"jaco7.urdf", "root", "j2s7s300_end_effector"}};

RobotModel load(const ChainSpec& c) {
  return RobotModel::fromUrdfFile(paramsPath(std::string("robots/") + c.urdf), c.base, c.tip);
}

Eigen::VectorXd randomConfiguration(const RobotModel& m, std::mt19937_64& rng) {
  Eigen::VectorXd q(m.numJoints());
  for (int i = 0; i < m.numJoints(); ++i) {
    const auto& j = m.joints()[i];
    const double lo = std::isfinite(j.lower) ? j.lower : -M_PI, hi = std::isfinite(j.upper) ? j.upper : M_PI;
    q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  return q;
}

TEST(RobotModel, ForwardKinematicsMatchesFactSheet) {
  const YAML::Node root = YAML::LoadFile(dataPath("fk_sanity.yaml"))["robots"];
  int checked = 0;
  double worst_position = 0.0, worst_rotation = 0.0;
  for (const auto& robot : root) {
    const std::string urdf = robot.first.as<std::string>();
    const std::string base = robot.second["base"].as<std::string>();
    for (const auto& c : robot.second["cases"]) {
      const std::string tip = c["tip"].as<std::string>();
      const RobotModel model = RobotModel::fromUrdfFile(paramsPath("robots/" + urdf), base, tip);
      const auto qv = c["q"].as<std::vector<double>>();
      const Eigen::VectorXd q =
          Eigen::Map<const Eigen::VectorXd>(qv.data(), static_cast<Eigen::Index>(qv.size()));
      KinematicsData data(model);
      forwardKinematics(model, Eigen::Isometry3d::Identity(), q, data);
      const Eigen::Isometry3d X = linkPose(data, model.tip());
      const auto xyz = c["xyz"].as<std::vector<double>>();
      Eigen::Matrix3d R;
      for (int r = 0; r < 3; ++r) {
        const auto row = c["R_rows"][r].as<std::vector<double>>();
        for (int k = 0; k < 3; ++k) R(r, k) = row[k];
      }
      const std::string what = urdf + " " + c["name"].as<std::string>() + " " + tip;
      // Each coordinate (m) and each rotation-matrix element (rad for small angles) to 1e-6; the fact sheet
      // prints 6 decimals, so its own rounding is 5e-7.
      constexpr double kTolerance = 1e-6;
      const Eigen::Vector3d dp = X.translation() - Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
      EXPECT_LE(dp.cwiseAbs().maxCoeff(), kTolerance) << what << ": position error " << dp.transpose();
      const double dR = (X.linear() - R).cwiseAbs().maxCoeff();
      EXPECT_LE(dR, kTolerance) << what << ": largest rotation-matrix element error " << dR;
      worst_position = std::max(worst_position, dp.cwiseAbs().maxCoeff());
      worst_rotation = std::max(worst_rotation, dR);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 38);
  std::printf("worst coordinate error %.2e m, worst rotation-matrix element error %.2e\n", worst_position,
              worst_rotation);
}

TEST(RobotModel, CapsulesMatchFactSheetEstimates) {
  const YAML::Node root = YAML::LoadFile(dataPath("capsules.yaml"))["robots"];
  for (const ChainSpec& c : kChains) {
    const RobotModel model = load(c);
    KinematicsData data(model);
    forwardKinematics(model, Eigen::Isometry3d::Identity(), Eigen::VectorXd::Zero(model.numJoints()), data);
    for (const auto& entry : root[c.urdf]) {
      const std::string link = entry.first.as<std::string>();
      const auto a = entry.second["a"].as<std::vector<double>>(),
                 b = entry.second["b"].as<std::vector<double>>();
      const double radius = entry.second["radius"].as<double>();
      bool found = false;
      for (const BodyCapsule& bc : model.capsules()) {
        if (bc.link != link) continue;
        found = true;
        // Back into the link frame.
        const Eigen::Isometry3d X_link_body = model.link(link).X_body_link.inverse();
        EXPECT_LT((X_link_body * bc.capsule.a - Eigen::Vector3d(a[0], a[1], a[2])).norm(), 1e-8) << link;
        EXPECT_LT((X_link_body * bc.capsule.b - Eigen::Vector3d(b[0], b[1], b[2])).norm(), 1e-8) << link;
        EXPECT_DOUBLE_EQ(bc.capsule.radius, radius) << link;
      }
      EXPECT_TRUE(found) << c.urdf << " has no capsule on " << link;
    }
  }
}

TEST(RobotModel, JacoContinuousJointsHaveNoPositionLimitsAndWrapSmoothly) {
  const RobotModel jaco = load(kChains[2]);
  int continuous = 0;
  for (const JointInfo& j : jaco.joints()) {
    if (j.type != JointType::kContinuous) continue;
    ++continuous;
    EXPECT_TRUE(std::isinf(j.lower) && std::isinf(j.upper));
  }
  EXPECT_EQ(continuous, 4);
  // A value far beyond 2 pi is legal and FK is 2 pi periodic in it.
  Eigen::VectorXd q(7);
  q << 1, 2.5, 0.5, 4, -0.5, 3, 0.7;
  Eigen::VectorXd q_wrapped = q;
  q_wrapped[0] += 4 * M_PI;
  q_wrapped[6] -= 2 * M_PI;
  EXPECT_NO_THROW(jaco.checkConfiguration(q_wrapped, "test"));
  KinematicsData d1(jaco), d2(jaco);
  forwardKinematics(jaco, Eigen::Isometry3d::Identity(), q, d1);
  forwardKinematics(jaco, Eigen::Isometry3d::Identity(), q_wrapped, d2);
  EXPECT_TRUE(linkPose(d1, jaco.tip()).isApprox(linkPose(d2, jaco.tip()), 1e-12));
}

TEST(RobotModel, JacobianMatchesCentralDifferences) {
  std::mt19937_64 rng(11);
  Eigen::Isometry3d X_W_base = Eigen::Isometry3d::Identity();
  X_W_base.translation() = Eigen::Vector3d(0.3, -0.2, 0.1);
  X_W_base.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  for (const ChainSpec& c : kChains) {
    const RobotModel model = load(c);
    KinematicsData data(model), pert(model);
    Eigen::MatrixXd J(6, model.numJoints());
    for (int trial = 0; trial < 20; ++trial) {
      const Eigen::VectorXd q = randomConfiguration(model, rng);
      forwardKinematics(model, X_W_base, q, data);
      const LinkFrame& tip = model.tip();
      const Eigen::Isometry3d X = linkPose(data, tip);
      const Eigen::Vector3d offset(0.02, -0.03, 0.11);  // a point fixed on the tip link
      pointJacobian(model, data, tip.body, X * offset, J);
      constexpr double h = 1e-6;
      for (int k = 0; k < model.numJoints(); ++k) {
        Eigen::VectorXd qp = q, qm = q;
        qp[k] += h;
        qm[k] -= h;
        forwardKinematics(model, X_W_base, qp, pert);
        const Eigen::Isometry3d Xp = linkPose(pert, tip);
        forwardKinematics(model, X_W_base, qm, pert);
        const Eigen::Isometry3d Xm = linkPose(pert, tip);
        const Eigen::Vector3d v_fd = (Xp * offset - Xm * offset) / (2 * h);
        const Eigen::AngleAxisd dR(Xp.linear() * Xm.linear().transpose());
        const Eigen::Vector3d w_fd = dR.axis() * dR.angle() / (2 * h);
        EXPECT_LT((J.block<3, 1>(0, k) - v_fd).norm(), 1e-7) << c.urdf << " joint " << k;
        EXPECT_LT((J.block<3, 1>(3, k) - w_fd).norm(), 1e-7) << c.urdf << " joint " << k;
      }
    }
  }
}

TEST(RobotModel, WrenchBackpropagationMatchesCentralDifferences) {
  // L(q) = g1 . p(q) + g2 . v(q) for a point p and a direction v on the tip, plus a point on a middle body.
  std::mt19937_64 rng(12);
  for (const ChainSpec& c : kChains) {
    const RobotModel model = load(c);
    KinematicsData data(model);
    const int mid = model.numBodies() / 2;
    const Eigen::Vector3d g1(0.3, -1.2, 0.5), g2(-0.7, 0.2, 0.9), g3(1.1, 0.4, -0.3);
    auto loss = [&](const Eigen::VectorXd& q) {
      forwardKinematics(model, Eigen::Isometry3d::Identity(), q, data);
      const Eigen::Isometry3d X = linkPose(data, model.tip());
      return g1.dot(X * Eigen::Vector3d(0, 0, 0.1)) + g2.dot(X.linear() * Eigen::Vector3d::UnitX()) +
             g3.dot(data.X_W_body[mid] * Eigen::Vector3d(0.05, 0, 0));
    };
    for (int trial = 0; trial < 10; ++trial) {
      const Eigen::VectorXd q = randomConfiguration(model, rng);
      loss(q);
      const Eigen::Isometry3d X = linkPose(data, model.tip());
      BodyWrenches w(model.numBodies());
      w.addPointGradient(model.tip().body, X * Eigen::Vector3d(0, 0, 0.1), g1);
      w.addDirectionGradient(model.tip().body, X.linear() * Eigen::Vector3d::UnitX(), g2);
      w.addPointGradient(mid, data.X_W_body[mid] * Eigen::Vector3d(0.05, 0, 0), g3);
      Eigen::VectorXd grad = Eigen::VectorXd::Zero(model.numJoints());
      w.backpropagate(model, data, grad);
      const Eigen::VectorXd fd = test::centralDifference(loss, q);
      EXPECT_LT((grad - fd).norm(), 1e-7) << c.urdf;
    }
  }
}

TEST(RobotModel, ManipulabilityGradientMatchesCentralDifferences) {
  std::mt19937_64 rng(13);
  for (const ChainSpec& c : kChains) {
    const RobotModel model = load(c);
    KinematicsData data(model);
    ManipulabilityWorkspace ws(model.numJoints());
    Eigen::VectorXd none;
    auto m_of = [&](const Eigen::VectorXd& q) {
      forwardKinematics(model, Eigen::Isometry3d::Identity(), q, data);
      return manipulability(model, data, model.tip().body, linkPose(data, model.tip()).translation(), ws,
                            none);
    };
    for (int trial = 0; trial < 10; ++trial) {
      const Eigen::VectorXd q = randomConfiguration(model, rng);
      m_of(q);
      Eigen::VectorXd grad(model.numJoints());
      const double m =
          manipulability(model, data, model.tip().body, linkPose(data, model.tip()).translation(), ws, grad);
      EXPECT_GT(m, 0.0);
      const Eigen::VectorXd fd = test::centralDifference(m_of, q);
      EXPECT_LT((grad - fd).norm(), 1e-6 * std::max(1.0, fd.norm())) << c.urdf;
    }
  }
}

void expectConfigError(const std::function<void()>& f, const std::vector<std::string>& fragments) {
  try {
    f();
    ADD_FAILURE() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    for (const auto& frag : fragments)
      EXPECT_NE(msg.find(frag), std::string::npos) << "'" << frag << "' not in: " << msg;
  }
}

TEST(RobotModel, BadUrdfsFailWithFileAndProblem) {
  expectConfigError([] { RobotModel::fromUrdfFile(dataPath("bad/nonexistent.urdf"), "base", "l1"); },
                    {"bad/nonexistent.urdf", "cannot open"});
  expectConfigError([] { RobotModel::fromUrdfFile(dataPath("bad/malformed.urdf"), "base", "l1"); },
                    {"bad/malformed.urdf", "malformed URDF"});
  expectConfigError(
      [] { RobotModel::fromUrdfFile(dataPath("bad/revolute_without_limits.urdf"), "base", "l1"); },
      {"revolute_without_limits.urdf", "j1", "limits"});
  expectConfigError(
      [] { RobotModel::fromUrdfFile(dataPath("bad/continuous_without_velocity.urdf"), "base", "l1"); },
      {"continuous_without_velocity.urdf", "'j1'", "positive finite velocity limit", "velocity=0"});
  expectConfigError([] { RobotModel::fromUrdfFile(dataPath("bad/inverted_limits.urdf"), "base", "l1"); },
                    {"inverted_limits.urdf", "'j1'", "lower < upper", "lower=1 upper=-1"});
  // Found by tests/fuzz (fuzz_urdf): urdfdom accepts a loop of joints, and walking up the tree never ended.
  expectConfigError([] { RobotModel::fromUrdfFile(dataPath("bad/joint_loop.urdf"), "base", "tip"); },
                    {"joint_loop.urdf", "the joints form a loop through link"});
  expectConfigError([] { RobotModel::fromUrdfFileLongestChain(dataPath("bad/joint_loop.urdf")); },
                    {"joint_loop.urdf", "the joints form a loop through link"});
  // Found by tests/fuzz (fuzz_urdf): a '%' in a value reached printf as a format string inside urdfdom.
  expectConfigError([] { RobotModel::fromUrdfFile(dataPath("bad/percent_in_attribute.urdf"), "base", "l1"); },
                    {"percent_in_attribute.urdf:10", "'%' outside a comment"});
  expectConfigError([] { RobotModel::fromUrdfFile(dataPath("bad/mesh_collision.urdf"), "base", "l1"); },
                    {"mesh_collision.urdf", "link 'l1'", "cylinder or a sphere"});
  expectConfigError([] { RobotModel::fromUrdfFile(paramsPath("robots/ur5.urdf"), "base_link", "gripper"); },
                    {"ur5.urdf", "unknown link 'gripper'", "tool0"});
  expectConfigError([] { RobotModel::fromUrdfFile(paramsPath("robots/ur5.urdf"), "tool0", "base_link"); },
                    {"ur5.urdf", "'base_link' is not below base link 'tool0'"});
}

TEST(RobotModel, JointPositionsOfAnyMagnitudePrintAsTheirValue) {
  // Up to 6 decimals, trailing zeros dropped, for the positions a joint can have; a value just past a limit
  // still shows its 6 decimals.
  EXPECT_EQ(formatJointPosition(3.5), "3.5");
  EXPECT_EQ(formatJointPosition(-6.283185307), "-6.283185");
  EXPECT_EQ(formatJointPosition(10.0), "10");
  EXPECT_EQ(formatJointPosition(-0.0000001), "0");
  EXPECT_EQ(formatJointPosition(M_PI + 1.2e-6), "3.141594");
  EXPECT_EQ(formatJointPosition(999999.25), "999999.25");
  // Far larger magnitudes (a corrupt or hostile command) in exponent notation: "%.6f" into a 64-character
  // buffer cut them short -- 1e100 printed as a 63-digit integer, -1e70 as about -1e61.
  EXPECT_EQ(formatJointPosition(1e100), "1e+100");
  EXPECT_EQ(formatJointPosition(-1e70), "-1e+70");
  EXPECT_EQ(formatJointPosition(1e308), "1e+308");
  EXPECT_EQ(formatJointPosition(-1.7976931348623157e308), "-1.79769e+308");
  EXPECT_EQ(formatJointPosition(2.5e6), "2.5e+06");
  EXPECT_EQ(formatJointPosition(INFINITY), "inf");
  EXPECT_EQ(formatJointPosition(-INFINITY), "-inf");
  EXPECT_EQ(formatJointPosition(NAN), "nan");
}

TEST(RobotModel, ConfigurationChecksNameJointAndLimits) {
  const RobotModel ur5 = load(kChains[0]);
  expectConfigError([&] { ur5.checkConfiguration(Eigen::VectorXd::Zero(5), "start"); },
                    {"start", "expected 6", "got 5"});
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  q[2] = 3.5;
  expectConfigError([&] { ur5.checkConfiguration(q, "start"); },
                    {"joint 2 'elbow_joint' = 3.5", "outside its limits [-3.141593, 3.141593] by 0.36 rad"});
  // Just beyond (past the tolerance): printed like the limit, the excess tells them apart.
  q[2] = M_PI + 1.2e-7;
  expectConfigError([&] { ur5.checkConfiguration(q, "start"); },
                    {"start: joint 2 'elbow_joint' = 3.141593 is outside its limits [-3.141593, 3.141593] by "
                     "1.2e-07 rad"});
  // Far beyond: the value and the excess as they are.
  struct Far {
    double q;
    const char *printed, *excess;
  };
  for (const Far& far :
       {Far{1e100, "1e+100", "1e+100"}, Far{-1e70, "-1e+70", "1e+70"}, Far{1e308, "1e+308", "1e+308"}}) {
    q[2] = far.q;
    expectConfigError([&] { ur5.checkConfiguration(q, "start"); },
                      {std::string("joint 2 'elbow_joint' = ") + far.printed +
                       " is outside its limits [-3.141593, 3.141593] by " + far.excess + " rad"});
  }
  // Not finite: said so (not "outside its limits"), with the value.
  q[2] = 0.0;
  q[1] = INFINITY;
  expectConfigError([&] { ur5.checkConfiguration(q, "start"); },
                    {"start: joint 1 'shoulder_lift_joint' = inf is not finite"});
  q[1] = std::nan("");
  expectConfigError([&] { ur5.checkConfiguration(q, "start"); },
                    {"start: joint 1 'shoulder_lift_joint' = nan is not finite"});
}

}  // namespace
}  // namespace vpsc
