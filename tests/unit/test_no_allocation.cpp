// The project's objective and gradient evaluation must not allocate after warm-up: count every operator new
// while evaluating (NLopt's own work arrays are outside this contract, so solve() is not counted here).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "test_support.hpp"
#include "vpsc/solver.hpp"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

namespace vpsc {
namespace {

TEST(NoAllocation, ObjectiveAndGradientEvaluationAfterWarmUp) {
  for (const char* pair_file : {"pairs/ur5_sawyer.yaml", "pairs/jaco7_pair.yaml"}) {
    const RobotPair pair = RobotPair::loadFile(test::paramsPath(pair_file));
    const Scene scene = Scene::loadFile(test::paramsPath("scenes/tabletop_occluder.yaml"));
    SolverParams params = SolverParams::loadFile(test::paramsPath("solver.yaml"));
    params.terms.collision.margins = CollisionMargins{0.3, 0.1, 0.3};  // many active pairs
    DualArmSolver solver(pair, scene, params);
    Eigen::VectorXd theta = pair.startConfiguration();
    Eigen::VectorXd grad(theta.size());
    ViewpointGoal view;
    view.nudge_camera = Eigen::Vector3d(0.1, 0.2, 0.0);
    view.ee_blend = 0.5;
    DualArmKinematics k(pair);
    k.update(theta);
    ASSERT_TRUE(solver.setGoals(
        EeGoal{k.p_W_tip + Eigen::Vector3d(0.05, 0, 0), Eigen::Quaterniond(k.R_W_tip)}, view));
    solver.evaluate(theta, &grad);  // warm-up

    g_allocations = 0;
    g_counting = true;
    double sink = 0;
    for (int i = 0; i < 200; ++i) {
      theta[i % theta.size()] += 1e-3;
      sink += solver.evaluate(theta, &grad);
      sink += solver.evaluate(theta, nullptr);
      sink += solver.evaluateManipulability(i % 2, theta, nullptr);
    }
    g_counting = false;
    EXPECT_TRUE(std::isfinite(sink));
    EXPECT_EQ(g_allocations.load(), 0) << pair_file;

    // The counter itself works: an allocation while counting is seen.
    g_allocations = 0;
    g_counting = true;
    auto* probe = new std::vector<double>(10);
    g_counting = false;
    delete probe;
    EXPECT_GE(g_allocations.load(), 1);
  }
}

}  // namespace
}  // namespace vpsc
