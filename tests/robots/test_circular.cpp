// The circular robot on its slope (paper, Fig. 6) and the contact-free wheel tutorial.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>

#include "core/compliance_backend.hpp"
#include "core/errors.hpp"
#include "robots/circular.hpp"
#include "robots/robot_catalog.hpp"
#include "solvers/pivoting.hpp"
#include "tests/sanitizer_build.hpp"

namespace softinv::robots {
namespace circular_test {
namespace {

// Table II of the paper: the circular robot has 2238 DoFs and 9 contact variables (3 contacts) on
// average; ours must be within 15 % of both at size 1.
constexpr double kPaperDofs = 2238.0;
constexpr double kPaperContactVariables = 9.0;
constexpr double kTableTolerance = 0.15;

struct RunSummary {
  nlohmann::json measures;
  Vec3 final_position = Vec3::Zero();
};

/// Runs `steps` steps of `robot` on the cpu backend and the pivoting QPCC; every position is checked finite
/// by Simulation::step (it throws NumericalError on a NaN), and again here.
RunSummary run(Robot& robot, int steps) {
  Scene& s = robot.scene();
  qpcc::PivotingSolver solver;
  Simulation sim(
      s, [](Index n) { return make_backend(BackendKind::Cpu, n); }, solver);
  RunSummary out;
  for (int k = 1; k <= steps; ++k) {
    robot.update_targets(k, k * s.dt);
    const StepRecord r = sim.step();
    robot.observe(r);
    out.final_position = r.effector_positions.front();
  }
  EXPECT_TRUE(s.deformables.front()->x.allFinite());
  out.measures = robot.measures();
  return out;
}

TEST(CircularRobot, DofsMatchTableII) {
  const auto robot = make_circular_robot({});
  EXPECT_NEAR(static_cast<double>(robot->scene().num_dofs()), kPaperDofs, kTableTolerance * kPaperDofs);
  EXPECT_EQ(robot->scene().actuators.size(), 4U);
  EXPECT_EQ(robot->name(), "circular");
}

TEST(CircularRobot, StartsTouchingTheSlope) {
  const auto robot = make_circular_robot({});
  const Scene& s = robot->scene();
  ASSERT_EQ(s.plane_contacts.size(), 1U);
  const PlaneObstacle& plane = s.plane_contacts.front().plane;
  const Vec3 n = plane.normal.normalized();
  const Eigen::VectorXd& x = s.deformables.front()->x;
  double lowest = std::numeric_limits<double>::infinity();
  for (Index i = 0; i < x.size() / 3; ++i)
    lowest = std::min(lowest, n.dot(x.segment<3>(3 * i) - plane.point));
  // The plane goes through the lowest node: its height is 0 up to the round-off of n·x at 20 mm.
  constexpr double kRoundOff = 1e-12;
  EXPECT_NEAR(lowest, 0.0, kRoundOff);
  // Uphill is along the plane and rises.
  const auto& circular = dynamic_cast<const CircularRobot&>(*robot);
  EXPECT_NEAR(circular.uphill().dot(n), 0.0, kRoundOff);
  EXPECT_NEAR(circular.uphill().y(), std::sin(10.0 * std::numbers::pi / 180.0), kRoundOff);
}

TEST(CircularRobot, RejectsBadOptions) {
  RobotOptions steep;
  steep.slope_deg = 60.0;
  EXPECT_THROW(make_circular_robot(steep), InvalidArgument);
  RobotOptions nan_slope;
  nan_slope.slope_deg = std::nan("");
  EXPECT_THROW(make_circular_robot(nan_slope), InvalidArgument);
  RobotOptions zero_size;
  zero_size.size = 0.0;
  EXPECT_THROW(make_circular_robot(zero_size), InvalidArgument);
}

TEST(CircularRobot, ScenarioShiftIsPiecewiseLinear) {
  const CircularScenario sc;
  EXPECT_DOUBLE_EQ(sc.shift_at(sc.settle_steps), 0.0);
  EXPECT_DOUBLE_EQ(sc.shift_at(sc.settle_steps + sc.ramp_up_steps), sc.up_distance);
  EXPECT_DOUBLE_EQ(sc.shift_at(sc.total_steps()), sc.up_distance - sc.down_distance);
}

// The default scenario: the target goes 40 mm up the slope and 20 mm back. The ring must roll at least a
// quarter of a turn's arc (2π·20/4 = 31.4 mm) uphill: that needs rolling, since the cables alone move the
// barycentre of a ring whose contacts stick by at most a few mm. It must end near the target: within
// kFinalTolerance of it in the plane (the target stops moving 30 steps before the end). 320 steps take
// ~10 s in Release; under the sanitizers (~10× slower) the short variant below runs instead.
TEST(CircularRobot, DefaultScenarioRollsUpTheSlopeAndReachesTheTarget) {
  if (softinv::testing::kAddressSanitizer)
    GTEST_SKIP() << "full scenario skipped under AddressSanitizer; FirstStepsRollUphill covers the loop";
  const auto robot = make_circular_robot({});
  const RunSummary run_summary = run(*robot, robot->default_steps());
  const auto& m = run_summary.measures;
  const double quarter_turn = 0.5 * std::numbers::pi * 20.0;
  EXPECT_GE(m["rolled_distance"].get<double>(), quarter_turn) << m.dump();
  constexpr double kFinalTolerance = 1.0;  // mm, 5 % of the radius
  EXPECT_LE(m["final_error"].get<double>(), kFinalTolerance) << m.dump();
  EXPECT_NEAR(m["mean_contact_variables"].get<double>(), kPaperContactVariables,
              kTableTolerance * kPaperContactVariables)
      << m.dump();
  EXPECT_EQ(m["unsolved_steps"].get<int>(), 0) << m.dump();
}

// The settling and the first 50 steps of the ramp (the target then leads the rest position by 13.3 mm):
// the ring must follow uphill by at least kMinAdvance, which a ring that stands still or rolls down (as with
// contacts that do not hold, or a too heavy energy weight) cannot; it stays on the slope (some contact).
TEST(CircularRobot, FirstStepsRollUphill) {
  const auto robot = make_circular_robot({});
  const RunSummary run_summary = run(*robot, 70);
  const auto& m = run_summary.measures;
  constexpr double kMinAdvance = 4.0;  // mm, 30 % of the target's lead
  EXPECT_GE(m["rolled_distance"].get<double>(), kMinAdvance) << m.dump();
  EXPECT_GE(m["mean_contacts"].get<double>(), 1.0) << m.dump();
  EXPECT_EQ(m["unsolved_steps"].get<int>(), 0) << m.dump();
}

TEST(CircularRobot, ContactCandidatesLieOnBothRimEdges) {
  const TetMesh mesh = ring_mesh({});
  constexpr int kSectors = 22;
  const std::vector<Index> nodes = ring_contact_nodes(mesh, kSectors, 2);
  ASSERT_FALSE(nodes.empty());
  EXPECT_LE(nodes.size(), static_cast<std::size_t>(2 * kSectors));
  // Every candidate is on the outer cylinder (radius 20, up to gmsh's round-off) and on one of the edges.
  constexpr double kOnSurface = 1e-6;  // mm
  int bottom = 0, top = 0;
  for (const Index i : nodes) {
    EXPECT_NEAR(std::hypot(mesh.V(i, 0), mesh.V(i, 1)), 20.0, kOnSurface);
    bottom += std::abs(mesh.V(i, 2)) < kOnSurface;
    top += std::abs(mesh.V(i, 2) - 10.0) < kOnSurface;
  }
  EXPECT_EQ(bottom + top, static_cast<int>(nodes.size()));
  EXPECT_EQ(bottom, top);
  EXPECT_THROW(ring_contact_nodes(mesh, 2, 2), InvalidArgument);
  EXPECT_THROW(ring_contact_nodes(mesh, kSectors, 1), InvalidArgument);
}

TEST(CircularRobot, ReferenceMeshHasTheReferenceDofs) {
  const std::filesystem::path wheel = std::filesystem::path(SOFTINV_SHARED_DIR) / "meshes" / "wheel.vtk";
  if (!std::filesystem::exists(wheel)) GTEST_SKIP() << "reference mesh not found: " << wheel;
  RobotOptions options;
  options.mesh = wheel.string();
  const auto robot = make_circular_robot(options);
  EXPECT_EQ(robot->scene().num_dofs(), 2238);
  // 18 angles × 2 edges; nearest nodes may coincide on a coarse rim, never more.
  const CircularScenario defaults;
  const auto most =
      static_cast<std::size_t>(defaults.collision_sectors) * static_cast<std::size_t>(defaults.collision_levels);
  EXPECT_LE(robot->scene().plane_contacts.front().nodes.size(), most);
  EXPECT_GE(robot->scene().plane_contacts.front().nodes.size(), most / 2);
}

TEST(WheelRobot, TracksItsTargetWithoutContacts) {
  const auto robot = make_wheel_robot({});
  EXPECT_TRUE(robot->scene().plane_contacts.empty());
  // The drop and the first quarter of the sway (80 of the 300 default steps keep the test short under ASan).
  const RunSummary run_summary = run(*robot, 80);
  const auto& m = run_summary.measures;
  // The target moves at most 0.1 mm per step; the rim's top follows within 0.05 mm (quasi-static, the ring
  // is soft and damped); a wrong cable sign would leave it mm away.
  constexpr double kTrackingTolerance =
      0.05;  // mm (measured 6e-4: ε = 1e-3 and the corotational nonlinearity)
  EXPECT_LE(m["mean_error"].get<double>(), kTrackingTolerance) << m.dump();
  EXPECT_LE(m["final_error"].get<double>(), kTrackingTolerance) << m.dump();
}

}  // namespace
}  // namespace circular_test
}  // namespace softinv::robots
