// The trunk-cup robot (paper, Fig. 8 and 10, Tables I and II) and the contact-free trunk tutorial.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <numbers>

#include "core/collision_surface.hpp"
#include "core/compliance_backend.hpp"
#include "core/errors.hpp"
#include "tests/robots/run_on_cpu.hpp"
#include "robots/robot_catalog.hpp"
#include "robots/trunk_cup.hpp"
#include "solvers/pivoting.hpp"
#include "tests/sanitizer_build.hpp"

namespace softinv::robots {
namespace trunk_cup_test {
namespace {

// Table II of the paper: the trunk and the cup have 2127 + 3765 DoFs and 81 contact variables (27 contacts) on
// average; ours must be within 15 % of both at size 1.
constexpr double kPaperDofs = 2127.0 + 3765.0;
constexpr double kPaperContactVariables = 81.0;
constexpr double kTableTolerance = 0.15;
// Settle phase (targets at the unloaded rest pose, which the loaded trunk cannot hold): the cup's barycentre
// within 10 mm of it on average, less than half the cup's inner radius (22 mm), so a cup that slides along the
// trunk or swings off it fails; a cup that falls goes 100 mm and more away within a few steps. Measured 4.0 mm.
constexpr double kSettleComErrorBar = 10.0;  // mm
// Trajectory (re-anchored at the held pose, tilted by 10°, robots/trunk_cup.hpp), against the paper's Table I
// (1.34 mm, 2.21°): measured 0.55 ± 0.32 mm and 0.47 ± 0.29°; perturbed scenarios (settle 60 steps, tracking ε
// 1e-4 / 1e-5 / 3e-6, alarm 0.65 mm) gave 0.36-1.01 mm and 0.34-0.93°. Bars about twice the default's
// measure, below the paper's.
constexpr double kComErrorBar = 1.2;           // mm
constexpr double kOrientationErrorBar = 1.2;   // degrees

constexpr double kPenetrationBar = 1.5;  // mm, half the cup's wall

nlohmann::json run(Robot& robot, int steps) { return testing::run_on_cpu(robot, steps); }

TEST(TrunkCupRobot, DofsMatchTableII) {
  const auto robot = make_trunk_cup_robot({});
  EXPECT_NEAR(static_cast<double>(robot->scene().num_dofs()), kPaperDofs, kTableTolerance * kPaperDofs);
  EXPECT_EQ(robot->scene().actuators.size(), 8U);
  EXPECT_EQ(robot->scene().effectors.size(), 4U);
  EXPECT_EQ(robot->name(), "trunk-cup");
}

TEST(TrunkCupRobot, RefinedCupKeepsThePaperContactResolution) {
  // Size 1: every surface node of the cup is a contact candidate. Size 4, default spacing: a 3 mm sample of
  // them (measured 1502 of 5035), so the contacts do not multiply with the DoFs; an explicit spacing applies
  // at any size.
  const auto candidates = [](const RobotOptions& options) {
    const auto robot = make_trunk_cup_robot(options);
    const Scene& s = robot->scene();
    EXPECT_EQ(s.mesh_contacts.size(), 1U);
    return std::pair{s.mesh_contacts.front().nodes_a.size(),
                     surface_nodes(s.deformables[1]->mesh().surface).size()};
  };
  const auto [paper, paper_surface] = candidates({});
  EXPECT_EQ(paper, paper_surface);
  RobotOptions refined;
  refined.size = 4.0;
  const auto [sampled, refined_surface] = candidates(refined);
  EXPECT_LT(sampled, refined_surface / 2);
  EXPECT_GT(sampled, paper / 2);
  RobotOptions coarse;
  coarse.contact_spacing = 6.0;
  EXPECT_LT(candidates(coarse).first, paper / 2);
}

TEST(TrunkCupRobot, CupHangsOnTheTrunkAtRest) {
  // The cup's inner wall rests on the trunk: the trunk's tip is inside the cup, below the cup's top line, and
  // the cup's barycentre is below the trunk's axis (a stable hang).
  const auto robot = make_trunk_cup_robot({});
  const Scene& s = robot->scene();
  const auto& cup = dynamic_cast<const TrunkCupRobot&>(*robot);
  const Eigen::VectorXd& xc = s.deformables[1]->x;
  const auto cup_v = xc.reshaped(3, xc.size() / 3);
  const double tip = s.deformables[0]->mesh().V.col(2).maxCoeff();
  EXPECT_LT(tip, cup_v.row(2).maxCoeff());
  EXPECT_GT(tip, cup_v.row(2).minCoeff());
  EXPECT_LT(cup.cup_barycentre().y(), 0.0);
  // Bottom toward +z: the opening faces the base. The axis is a difference of barycentres of the bottom's and
  // the rim's nodes, which an unstructured mesh does not place symmetrically: within 1° (measured 0.44°).
  constexpr double kAxisToleranceDeg = 1.0;
  EXPECT_GT(cup.cup_axis().z(), std::cos(kAxisToleranceDeg * std::numbers::pi / 180.0));
}

TEST(TrunkCupRobot, HoldsTheCupWhileSettling) {
  // Reduced variant (the sanitizer build runs it): the settle phase only, targets at the rest pose.
  TrunkCupScenario scenario;
  const int steps = scenario.settle_steps;
  TrunkCupRobot robot({}, scenario);
  const nlohmann::json m = run(robot, steps);
  EXPECT_FALSE(m["cup_dropped"].get<bool>());
  EXPECT_GT(m["mean_contacts"].get<double>(), 0.0);
  EXPECT_EQ(m["trajectory_steps"].get<int>(), 0);
  EXPECT_LT(m["settle_com_error_mean"].get<double>(), kSettleComErrorBar);
  EXPECT_EQ(m["unsolved_steps"].get<int>(), 0);
}

// ~15 s in Release; under the sanitizers (~10× slower) the settle-only variant above runs instead.
TEST(TrunkCupRobot, HoldsAndTiltsTheCup) {
  if (softinv::testing::kAddressSanitizer)
    GTEST_SKIP() << "full scenario skipped under AddressSanitizer; HoldsTheCupWhileSettling covers the loop";
  const auto robot = make_trunk_cup_robot({});
  const nlohmann::json m = run(*robot, robot->default_steps());
  RecordProperty("measures", m.dump());
  EXPECT_FALSE(m["cup_dropped"].get<bool>());
  EXPECT_NEAR(m["mean_contact_variables"].get<double>(), kPaperContactVariables,
              kTableTolerance * kPaperContactVariables);
  EXPECT_EQ(m["unsolved_steps"].get<int>(), 0);
  EXPECT_EQ(m["trajectory_steps"].get<int>(), robot->default_steps() - TrunkCupScenario{}.settle_steps);
  EXPECT_LT(m["settle_com_error_mean"].get<double>(), kSettleComErrorBar);
  EXPECT_LT(m["com_error_mean"].get<double>(), kComErrorBar);
  EXPECT_LT(m["orientation_error_mean_deg"].get<double>(), kOrientationErrorBar);
  // No cup node deeper inside the trunk than half the cup's 3 mm wall (measured 0.96 mm, 6 nodes at most):
  // deeper, the proximity contacts would be losing nodes and the grasp would rest on overlap.
  EXPECT_EQ(m["initial_penetrating_nodes"].get<int>(), 0);
  EXPECT_LT(m["penetration_depth_max"].get<double>(), kPenetrationBar);
  // The trunk's nodes, which the one-way contacts do not test, sink into the cup's wall (measured 1.15 mm at
  // most, 10 nodes) but do not pass through it.
  EXPECT_LT(m["trunk_penetration_depth_max"].get<double>(), kPenetrationBar);
  // Table I's own definition: the angle in the plane the target's axis sweeps (in_plane_angle_deg).
  EXPECT_LT(m["orientation_error_plane_mean_deg"].get<double>(), kOrientationErrorBar);
}

TEST(TrunkCupMeasure, InPlaneAngleIgnoresTheOutOfPlaneTilt) {
  // Seeded random planes: b turned by θ about n, then a tilted out of the plane by φ; the in-plane angle is
  // θ.
  std::srand(7);
  for (int k = 0; k < 50; ++k) {
    const Vec3 n = Vec3::Random().normalized();
    const Vec3 a0 = n.cross(Vec3::Random()).normalized();  // in the plane
    const double theta = 0.05 + 2.0 * k / 50.0, phi = 0.4 * (k % 5) / 5.0;
    const Vec3 b = Eigen::AngleAxisd(theta, n) * a0;
    const Vec3 a = Eigen::AngleAxisd(phi, n.cross(a0).normalized()) * a0;  // tilted toward n
    EXPECT_NEAR(in_plane_angle_deg(a * 3.0, b, n * 0.5), theta * 180.0 / std::numbers::pi, 1e-9);
    EXPECT_NEAR(in_plane_angle_deg(b, b, n), 0.0, 1e-9);
  }
  EXPECT_EQ(in_plane_angle_deg(Vec3::UnitZ(), Vec3::UnitX(), Vec3::UnitZ()), 90.0);
}

TEST(TrunkRobot, TipReachesTheCircle) {
  // Reduced variant (the sanitizer build runs it): the 60 steps that take the tip's target 20 mm sideways.
  // The tip is then within kTipTolerance of it (same bar as below).
  constexpr double kTipTolerance = 1.0;  // mm
  constexpr int kReachSteps = 60;
  const auto robot = make_trunk_robot({});
  const nlohmann::json m = run(*robot, kReachSteps);
  EXPECT_LT(m["final_error"].get<double>(), kTipTolerance);
}

// ~4 s in Release: skipped under the sanitizers (TipReachesTheCircle covers the loop).
TEST(TrunkRobot, TipFollowsTheCircle) {
  if (softinv::testing::kAddressSanitizer)
    GTEST_SKIP() << "full scenario skipped under AddressSanitizer; TipReachesTheCircle covers the loop";
  // The circle (radius 20 mm about the axis) is reachable: the 8 cables bend the trunk sideways by far more.
  // Bar: 1 mm in the x–y plane, 5 % of the radius; measured 0.18 mm mean, 0.25 mm max.
  constexpr double kTipTolerance = 1.0;  // mm
  const auto robot = make_trunk_robot({});
  EXPECT_EQ(robot->scene().num_dofs(), 3 * robot->scene().deformables.front()->mesh().num_nodes());
  const nlohmann::json m = run(*robot, robot->default_steps());
  RecordProperty("measures", m.dump());
  EXPECT_LT(m["circle_max_error"].get<double>(), kTipTolerance);
  EXPECT_LT(m["final_error"].get<double>(), kTipTolerance);
}

TEST(TrunkRobot, RejectsABadSize) {
  RobotOptions o;
  o.size = -1.0;
  EXPECT_THROW(make_trunk_robot(o), InvalidArgument);
  EXPECT_THROW(make_trunk_cup_robot(o), InvalidArgument);
}

}  // namespace
}  // namespace trunk_cup_test
}  // namespace softinv::robots
