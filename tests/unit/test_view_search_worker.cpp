// The background viewpoint search: a job runs on its own thread, its answer is polled once, a second job is
// refused while one runs or waits to be polled, and the answers are those of the synchronous cores.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "test_support.hpp"
#include "vpsc/view_search_worker.hpp"

namespace vpsc {
namespace {

using test::paramsPath;

struct BoxSetup {
  BoxSetup()
      : pair(RobotPair::loadFile(paramsPath("pairs/ur5_sawyer.yaml"))),
        scene(Scene::loadFile(paramsPath("scenes/box.yaml"))),
        params(ViewpointParams::loadFile(paramsPath("viewpoint.yaml"))),
        theta(pair.startConfiguration()) {
    // The tool in the box, the camera arm at the pair's start: the UR5's own wrist hides the tool.
    theta.head(pair.manipulatorDof()) = scene.manipulatorConfiguration(pair);
  }
  RobotPair pair;
  Scene scene;
  ViewpointParams params;
  Eigen::VectorXd theta;
};

/// Polls until an answer arrives (the job is a few ms to ~2 s of work); false after 60 s.
bool waitForResult(ViewSearchWorker& w, ViewSearchWorker::Result* r) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!w.poll(r)) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

TEST(ViewSearchWorker, FindsTheSameCandidateAsTheSynchronousSearchAndAnswersOnce) {
  BoxSetup s;
  ViewSearchWorker w(s.pair, s.scene, s.params, 1);
  const ArbiterOutput nothing_avoided;
  ASSERT_TRUE(w.request(ViewSearchWorker::Job::kCandidate, s.theta, nothing_avoided, {}));
  EXPECT_FALSE(w.request(ViewSearchWorker::Job::kCandidate, s.theta, nothing_avoided, {}))
      << "a second job while one runs or waits to be polled";
  ViewSearchWorker::Result r;
  ASSERT_TRUE(waitForResult(w, &r));
  EXPECT_EQ(r.kind, ViewSearchWorker::Job::kCandidate);
  EXPECT_TRUE(r.error.empty()) << r.error;
  EXPECT_GE(r.wall_ms, 0.0);
  ASSERT_TRUE(r.candidate.found);
  ViewSearchWorker::Result again;
  EXPECT_FALSE(w.poll(&again)) << "an answer is handed out once";
  EXPECT_FALSE(w.busy());

  // The same search done synchronously, as vpsc-eval-occlusion does it.
  DualArmKinematics kin(s.pair);
  const VisibilityChecker checker(kin, s.scene);
  const ViewpointSampler sampler(kin, checker, s.scene, s.params.sampler);
  CameraPathPlanner planner(s.scene, sampler.shoulder_W(),
                            s.params.sampler.reach_fraction * sampler.cameraArmReach(), s.params.path);
  kin.update(s.theta);
  planner.update(kin, kin.p_W_camera);
  const ViewpointCandidate expected = sampler.best(kin, nullptr, 0, &planner);
  EXPECT_LT((r.candidate.position_W - expected.position_W).norm(), 1e-12);
  EXPECT_LT((r.candidate.waypoint_W - expected.waypoint_W).norm(), 1e-12);
}

TEST(ViewSearchWorker, PlansARecoveryPathThatEndsAtAPostureOfTheLibrary) {
  BoxSetup s;
  ViewSearchWorker w(s.pair, s.scene, s.params, 7);
  ArbiterOutput out;
  ASSERT_TRUE(w.request(ViewSearchWorker::Job::kRecovery, s.theta, out, {}));
  ViewSearchWorker::Result r;
  ASSERT_TRUE(waitForResult(w, &r));
  EXPECT_EQ(r.kind, ViewSearchWorker::Job::kRecovery);
  EXPECT_TRUE(r.error.empty()) << r.error;
  ASSERT_GE(r.plan.posture_index, 0) << "no recovery path from the pair's start in the box scene";
  ASSERT_FALSE(r.plan.path.empty());
  const Eigen::VectorXd start_camera = s.theta.tail(s.pair.cameraDof());
  EXPECT_LT((r.plan.path.front() - start_camera).cwiseAbs().maxCoeff(), 1e-9) << "the path starts at the arm";
  // The worker is free again: a second plan, avoiding the first one's posture, reuses the library.
  ASSERT_LT(r.plan.posture_index, 64);
  out.avoided_postures = 1ull << r.plan.posture_index;
  const int first = r.plan.posture_index;
  ASSERT_TRUE(w.request(ViewSearchWorker::Job::kRecovery, s.theta, out, {}));
  ASSERT_TRUE(waitForResult(w, &r));
  EXPECT_EQ(r.kind, ViewSearchWorker::Job::kRecovery);
  EXPECT_NE(r.plan.posture_index, first);
  EXPECT_FALSE(w.request(ViewSearchWorker::Job::kNone, s.theta, out, {}));
}

TEST(ViewSearchWorker, StopsCleanlyWithAJobRunning) {
  BoxSetup s;
  const auto t0 = std::chrono::steady_clock::now();
  {
    ViewSearchWorker w(s.pair, s.scene, s.params, 3);
    ASSERT_TRUE(w.request(ViewSearchWorker::Job::kRecovery, s.theta, ArbiterOutput(), {}));
  }  // the destructor waits for the job and joins
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 60.0);
}

}  // namespace
}  // namespace vpsc
