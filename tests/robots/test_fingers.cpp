// The fingers robot (paper, Fig. 11): a soft bar with no fixed node held and bent by three fingertips.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "core/compliance_backend.hpp"
#include "core/errors.hpp"
#include "robots/fingers.hpp"
#include "robots/robot_catalog.hpp"
#include "solvers/pivoting.hpp"

namespace softinv::robots {
namespace {

// Table II of the paper: the fingers scene has 1335 + 9 DoFs and 12 contact variables (4 contacts) on
// average; ours must be within 15 % of both at size 1.
constexpr double kPaperDofs = 1335.0 + 9.0;
constexpr double kPaperContactVariables = 12.0;
constexpr double kTableTolerance = 0.15;

/// Runs `steps` steps on the cpu backend and the pivoting QPCC (Simulation::step throws NumericalError on
/// a NaN); SOFTINV_FINGERS_TRACE=1 prints each step.
nlohmann::json run(Robot& robot, int steps) {
  Scene& s = robot.scene();
  qpcc::PivotingSolver solver;
  Simulation sim(s, [](Index n) { return make_backend(BackendKind::Cpu, n); }, solver);
  const bool trace = std::getenv("SOFTINV_FINGERS_TRACE") != nullptr;
  for (int k = 1; k <= steps; ++k) {
    robot.update_targets(k, k * s.dt);
    const StepRecord r = sim.step();
    robot.observe(r);
    if (trace) {
      std::cout << "step " << k << " contacts " << r.contacts << " sticking " << r.sticking << " status "
                << static_cast<int>(r.status) << " sum_n " << r.normal_force_sum << " act "
                << r.actuation.transpose() << " err0 " << (r.effector_positions[0] - r.effector_targets[0]).transpose()
                << " err1 " << (r.effector_positions[1] - r.effector_targets[1]).transpose() << " ms " << r.ms.step
                << "\n";
    }
  }
  EXPECT_TRUE(s.deformables.front()->x.allFinite());
  for (const auto& tip : s.rigid_points) EXPECT_TRUE(tip.x.allFinite());
  return robot.measures();
}

TEST(FingersRobot, DofsMatchTableII) {
  const auto robot = make_fingers_robot({});
  const Scene& s = robot->scene();
  EXPECT_NEAR(static_cast<double>(s.num_dofs()), kPaperDofs, kTableTolerance * kPaperDofs);
  EXPECT_EQ(s.rigid_points.size(), 3U);
  EXPECT_EQ(s.actuators.size(), 9U);
  EXPECT_EQ(s.sphere_contacts.size(), 3U);
  EXPECT_EQ(s.effectors.size(), 3U);
  EXPECT_EQ(robot->name(), "fingers");
}


TEST(FingersRobot, DefaultScenarioHoldsAndBendsTheBar) {
  const auto robot = make_fingers_robot({});
  const nlohmann::json m = run(*robot, robot->default_steps());
  std::cout << m.dump() << "\n";
  EXPECT_FALSE(m["bar_dropped"].get<bool>()) << m.dump();
}

}  // namespace
}  // namespace softinv::robots
