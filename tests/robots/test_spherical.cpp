// The spherical robot (paper, section IV-A, Fig. 4 and 7): an icosahedral body with 20 cells of controllable
// stiffness and a pressurised cavity, rolling over an edge toward a goal on the ground.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numbers>

#include "core/compliance_backend.hpp"
#include "core/errors.hpp"
#include "tests/robots/run_on_cpu.hpp"
#include "robots/robot_catalog.hpp"
#include "robots/spherical.hpp"
#include "solvers/pivoting.hpp"
#include "tests/sanitizer_build.hpp"

namespace softinv::robots {
namespace spherical_test {
namespace {

// Table II of the paper: the spherical robot has 3003 DoFs and 39 contact variables (13 contacts) on
// average; ours must be within 15 % of both at size 1.
constexpr double kPaperDofs = 3003.0;
constexpr double kPaperContactVariables = 39.0;
constexpr double kTableTolerance = 0.15;

nlohmann::json run(Robot& robot, int steps) { return testing::run_on_cpu(robot, steps); }

TEST(SphericalRobot, SceneMatchesThePaper) {
  const auto robot = make_spherical_robot({});
  const Scene& s = robot->scene();
  EXPECT_NEAR(static_cast<double>(s.num_dofs()), kPaperDofs, kTableTolerance * kPaperDofs);
  ASSERT_EQ(s.actuators.size(), 21U);  // 20 cells + the cavity
  for (std::size_t i = 0; i < 20; ++i) EXPECT_TRUE(std::holds_alternative<StiffnessActuator>(s.actuators[i]));
  EXPECT_TRUE(std::holds_alternative<PressureActuator>(s.actuators[20]));
  Index rows = 0;
  for (const auto& e : s.effectors) rows += e.num_rows();
  EXPECT_EQ(rows, 9);
  EXPECT_EQ(robot->name(), "spherical");
}

TEST(SphericalRobot, RestsOnAFaceOfTheGround) {
  const auto robot = make_spherical_robot({});
  const Scene& s = robot->scene();
  ASSERT_EQ(s.plane_contacts.size(), 1U);
  const PlaneObstacle& ground = s.plane_contacts.front().plane;
  const Eigen::VectorXd& x = s.deformables.front()->x;
  // A flat face on the ground: at least its 3 vertices within round-off of it (gmsh puts a plane face's
  // nodes on the plane to ~1e-12 of the 40 mm radius after our rotation), none below.
  constexpr double kRoundOff = 1e-9;  // mm
  int on_ground = 0;
  for (Index i = 0; i < x.size() / 3; ++i) {
    const double h = ground.normal.dot(x.segment<3>(3 * i) - ground.point);
    EXPECT_GE(h, -kRoundOff);
    if (h < kRoundOff) ++on_ground;
  }
  EXPECT_GE(on_ground, 3);
  const auto& spherical = dynamic_cast<const SphericalRobot&>(*robot);
  EXPECT_NEAR(spherical.direction().dot(ground.normal), 0.0, kRoundOff);
}

TEST(SphericalRobot, RejectsBadOptions) {
  RobotOptions zero_size;
  zero_size.size = 0.0;
  EXPECT_THROW(make_spherical_robot(zero_size), InvalidArgument);
  RobotOptions with_mesh;
  with_mesh.mesh = "wheel.vtk";
  EXPECT_THROW(make_spherical_robot(with_mesh), InvalidArgument);
}

TEST(SphericalRobot, RolledPointIsARigidRollWithoutSlip) {
  const Vec3 c0(0.0, 0.0, 30.0), d = Vec3::UnitX(), n = Vec3::UnitZ();
  constexpr double r = 30.0;
  const double quarter = 0.5 * std::numbers::pi * r;
  constexpr double kEps = 1e-12;  // mm, round-off of a few trig products at 30 mm
  // The contact point at the bottom goes to the front of the centre after a quarter turn's arc.
  const Vec3 bottom = rolled_point(Vec3(0.0, 0.0, 0.0), c0, d, n, r, quarter);
  EXPECT_NEAR((bottom - (c0 + quarter * d - r * d)).norm(), 0.0, 30 * kEps);
  // The top moves forward (rolling toward d, not away from it); the centre only translates.
  EXPECT_GT(rolled_point(Vec3(0.0, 0.0, 60.0), c0, d, n, r, 1.0).x(), 1.0);
  EXPECT_NEAR((rolled_point(c0, c0, d, n, r, 5.0) - (c0 + 5.0 * d)).norm(), 0.0, 30 * kEps);
}

TEST(SphericalRobot, SpreadNodesCoverTheSetEvenly) {
  std::srand(7);  // Eigen's Random draws from std::rand
  const Eigen::MatrixX3d V = Eigen::MatrixX3d::Random(200, 3) * 20.0;
  std::vector<Index> all(200);
  for (Index i = 0; i < 200; ++i) all[static_cast<std::size_t>(i)] = i;
  const std::vector<Index> chosen = spread_nodes(V, all, 30);
  ASSERT_EQ(chosen.size(), 30U);
  EXPECT_TRUE(std::is_sorted(chosen.begin(), chosen.end()));
  // Farthest-point sampling: the covering radius (largest distance of a node to the chosen set) is at most
  // the smallest distance between two chosen nodes (each was the farthest when picked).
  double separation = 1e300, covering = 0.0;
  for (const Index i : chosen)
    for (const Index j : chosen)
      if (i != j) separation = std::min(separation, (V.row(i) - V.row(j)).norm());
  for (const Index i : all) {
    double nearest = 1e300;
    for (const Index j : chosen) nearest = std::min(nearest, (V.row(i) - V.row(j)).norm());
    covering = std::max(covering, nearest);
  }
  EXPECT_LE(covering, separation);
  EXPECT_EQ(spread_nodes(V, all, 500).size(), all.size());
  EXPECT_THROW(spread_nodes(V, all, 0), InvalidArgument);
}

// The first 40 steps (settling, then the targets start to roll: they lead the rest position by 3.2 mm at
// step 40). Without actuation the body only settles (its barycentre moves back by ~0.2 mm); the stiffness
// and pressure must lean it toward the goal by at least kMinAdvance, and it stays on the ground.
TEST(SphericalRobot, FirstStepsLeanTowardTheGoal) {
  const auto robot = make_spherical_robot({});
  const nlohmann::json m = run(*robot, 40);
  constexpr double kMinAdvance = 1.0;  // mm, 30 % of the targets' lead
  EXPECT_GE(m["max_advance"].get<double>(), kMinAdvance) << m.dump();
  EXPECT_GE(m["mean_contacts"].get<double>(), 3.0) << m.dump();  // at least a face's 3 vertices
  EXPECT_EQ(m["unsolved_steps"].get<int>(), 0) << m.dump();
}

// The default scenario (250 steps, ~20 s in Release on a shared core; skipped under the sanitizers, where
// FirstStepsLeanTowardTheGoal covers the loop): one roll over the first edge to the neighbouring face.
// Leaning by deformation alone cannot bring the barycentre past the edge, half the goal distance ahead
// (12.1 mm): rolled_distance ≥ 0.75 of the goal means the body has tipped onto the next face. At the end it
// must be within kFinalTolerance of the goal: a body stuck on the first face, or rolled on to a third one,
// is ≥ 12 mm from it.
TEST(SphericalRobot, DefaultScenarioRollsOntoTheNextFace) {
  if (softinv::testing::kAddressSanitizer)
    GTEST_SKIP()
        << "full scenario skipped under AddressSanitizer; FirstStepsLeanTowardTheGoal covers the loop";
  const auto robot = make_spherical_robot({});
  const double goal = dynamic_cast<const SphericalRobot&>(*robot).goal_distance();
  const nlohmann::json m = run(*robot, robot->default_steps());
  EXPECT_GE(m["rolled_distance"].get<double>(), 0.75 * goal) << m.dump();
  constexpr double kFinalTolerance = 2.5;  // mm, a tenth of the goal distance
  EXPECT_LE(m["final_error"].get<double>(), kFinalTolerance) << m.dump();
  EXPECT_NEAR(m["mean_contact_variables"].get<double>(), kPaperContactVariables,
              kTableTolerance * kPaperContactVariables)
      << m.dump();
  EXPECT_EQ(m["unsolved_steps"].get<int>(), 0) << m.dump();
}

}  // namespace
}  // namespace spherical_test
}  // namespace softinv::robots
