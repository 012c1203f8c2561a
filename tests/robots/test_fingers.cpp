// The fingers robot (paper, Fig. 11): a soft bar with no fixed node held and bent by three fingertips.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <limits>

#include "core/collision_sphere.hpp"
#include "core/collision_surface.hpp"
#include "core/compliance_backend.hpp"
#include "core/errors.hpp"
#include "robots/fingers.hpp"
#include "robots/robot_catalog.hpp"
#include "solvers/pivoting.hpp"
#include "tests/sanitizer_build.hpp"

namespace softinv::robots {
namespace fingers_test {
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
  PhaseTimes sum;
  for (int k = 1; k <= steps; ++k) {
    robot.update_targets(k, k * s.dt);
    const StepRecord r = sim.step();
    robot.observe(r);
    for (auto [total, t] : {std::pair{&sum.assembly, r.ms.assembly}, {&sum.factorization, r.ms.factorization},
                            {&sum.free_motion, r.ms.free_motion}, {&sum.collision, r.ms.collision},
                            {&sum.rows, r.ms.rows}, {&sum.compliance, r.ms.compliance}, {&sum.qpcc, r.ms.qpcc},
                            {&sum.correction, r.ms.correction}, {&sum.step, r.ms.step}})
      *total += t;
    if (trace) {
      std::cout << "step " << k << " contacts " << r.contacts << " sticking " << r.sticking << " status "
                << static_cast<int>(r.status) << " sum_n " << r.normal_force_sum << " act "
                << r.actuation.transpose() << " err0 " << (r.effector_positions[0] - r.effector_targets[0]).transpose()
                << " err1 " << (r.effector_positions[1] - r.effector_targets[1]).transpose() << " ms " << r.ms.step
                << "\n";
    }
  }
  if (trace) {
    std::cout << "mean ms: assembly " << sum.assembly / steps << " factorization " << sum.factorization / steps
              << " free_motion " << sum.free_motion / steps << " collision " << sum.collision / steps << " rows "
              << sum.rows / steps << " compliance " << sum.compliance / steps << " qpcc " << sum.qpcc / steps
              << " correction " << sum.correction / steps << " step " << sum.step / steps << "\n"
              << robot.measures().dump() << "\n";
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


TEST(FingersRobot, StartsTouchingWithOneFingerOppositeThePair) {
  const auto robot = make_fingers_robot({});
  const auto& fingers = dynamic_cast<const FingersRobot&>(*robot);
  const Scene& s = robot->scene();
  const Eigen::VectorXd& x = s.deformables.front()->x;
  const Vec3& n = fingers.bend_normal();
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (Index i = 0; i < x.size() / 3; ++i) {
    lo = std::min(lo, n.dot(x.segment<3>(3 * i)));
    hi = std::max(hi, n.dot(x.segment<3>(3 * i)));
  }
  // Each sphere's surface lies the contact distance off its face (gap 0), up to round-off at 100 mm.
  constexpr double kRoundOff = 1e-9;  // mm
  const double offset = s.sphere_contacts.front().sphere.radius + s.proximity.contact_distance;
  EXPECT_NEAR(n.dot(s.rigid_points[0].x.head<3>()), lo - offset, kRoundOff);
  EXPECT_NEAR(n.dot(s.rigid_points[1].x.head<3>()), lo - offset, kRoundOff);
  EXPECT_NEAR(n.dot(s.rigid_points[2].x.head<3>()), hi + offset, kRoundOff);
  // Gravity along +x, the bar's length; nothing is fixed.
  EXPECT_EQ(bar_body_settings().gravity, Vec3(9810.0, 0.0, 0.0));
}

TEST(FingersRobot, ScenarioBendsAndStraightens) {
  const FingersScenario sc;
  EXPECT_DOUBLE_EQ(sc.bend_at(sc.settle_steps), 0.0);
  EXPECT_DOUBLE_EQ(sc.bend_at(sc.settle_steps + sc.bend_steps), 1.0);
  EXPECT_DOUBLE_EQ(sc.bend_at(sc.total_steps()), 0.0);
}

TEST(FingersRobot, RejectsBadOptions) {
  RobotOptions zero_size;
  zero_size.size = 0.0;
  EXPECT_THROW(make_fingers_robot(zero_size), InvalidArgument);
  RobotOptions missing;
  missing.mesh = "/nonexistent/bar.vtk";
  EXPECT_THROW(make_fingers_robot(missing), Error);
}

/// Mean ‖p − t‖ over the scenario's steps and points if the bar were held rigidly straight at rest: the
/// error the controller must beat by bending it, mm.
double held_straight_error(const FingersScenario& sc) {
  double sum = 0.0;
  for (int k = 1; k <= sc.total_steps(); ++k) sum += sc.bend_at(k) * (2.0 * sc.end_shift + sc.middle_shift) / 3.0;
  return sum / sc.total_steps();
}

// The default scenario (180 steps, ~11 s in Release): the bar, with no fixed node, stays in the grasp (its
// barycentre moves < drop_band along gravity: a lost grasp falls h²g ≈ 1 mm in the first step alone and
// ~160 mm in 180 steps), the three controlled points follow the arc with at most half the error of a bar
// held straight (1.48 mm) and within kTrackingBar, every QPCC is solved, and the fingertips' contact patches
// give Table II's contact variables.
TEST(FingersRobot, DefaultScenarioHoldsAndBendsTheBar) {
  if (softinv::testing::kAddressSanitizer)
    GTEST_SKIP() << "full scenario skipped under AddressSanitizer; FirstStepsHoldTheBar covers the loop";
  const auto robot = make_fingers_robot({});
  const nlohmann::json m = run(*robot, robot->default_steps());
  EXPECT_FALSE(m["bar_dropped"].get<bool>()) << m.dump();
  EXPECT_LE(m["tracking_error_mean"].get<double>(), 0.5 * held_straight_error(FingersScenario{})) << m.dump();
  // Measured 0.599 mm (0.603 with one contact per fingertip); the bar leaves 10 % for round-off-driven changes
  // of the QPCC's local optimum.
  constexpr double kTrackingBar = 0.66;  // mm
  EXPECT_LE(m["tracking_error_mean"].get<double>(), kTrackingBar) << m.dump();
  EXPECT_EQ(m["unsolved_steps"].get<int>(), 0) << m.dump();
  // The paper averages 12 contact variables (4 contacts) with three fingertips: each fingertip's local
  // minimum plus the bar nodes of its 2 mm patch give 13.0 (9 with the local minima alone).
  EXPECT_NEAR(m["mean_contact_variables"].get<double>(), kPaperContactVariables,
              kTableTolerance * kPaperContactVariables) << m.dump();
  // All three fingers hold (3 sticking contacts nearly every step), not the two-finger local optimum that
  // pinches with two and bends by their shear (2.0 sticking on average, 1.8 mm error).
  constexpr double kThreeFingerGrasp = 2.5;
  EXPECT_GE(m["mean_sticking"].get<double>(), kThreeFingerGrasp) << m.dump();
  // No fingertip goes into the bar: the contacts keep 1 mm (kFingertipContactDistance), measured 0.83 mm at
  // the closest; a sphere inside the bar would hold it by overlap, as the wrap grasp's stem does its cup.
  ASSERT_FALSE(m["fingertip_clearance_min"].is_null()) << m.dump();
  EXPECT_GT(m["fingertip_clearance_min"].get<double>(), 0.0) << m.dump();
}

// At rest each fingertip touches the bar at its local minimum of the distance; the patch adds the bar nodes
// within patch_distance of the sphere, each once and none at the local minimum's own corner.
TEST(FingersRobot, ContactPatchesAddDistinctNodes) {
  const auto robot = make_fingers_robot({});
  const Scene& s = robot->scene();
  const auto& body = *s.deformables.front();
  const CollisionSurface surface(0, body.mesh().surface, body.x);
  for (const auto& model : s.sphere_contacts) {
    SphereObstacle one = model.sphere;
    one.patch_distance = 0.0;
    const Eigen::VectorXd& centre = s.rigid_points[static_cast<std::size_t>(one.body) - 1].x;
    const auto local = sphere_contacts(surface, one, centre, s.proximity);
    const auto patch = sphere_contacts(surface, model.sphere, centre, s.proximity);
    ASSERT_EQ(local.size(), 1U);
    ASSERT_GE(patch.size(), local.size());
    std::vector<Index> nodes;
    for (std::size_t k = local.size(); k < patch.size(); ++k) {
      EXPECT_EQ(patch[k].a.weights[0], 1.0);
      EXPECT_LT(patch[k].gap + s.proximity.contact_distance, model.sphere.patch_distance);
      nodes.push_back(patch[k].a.nodes[0]);
    }
    std::sort(nodes.begin(), nodes.end());
    EXPECT_EQ(std::adjacent_find(nodes.begin(), nodes.end()), nodes.end());
  }
  SphereObstacle bad = s.sphere_contacts.front().sphere;
  bad.patch_distance = -1.0;
  EXPECT_THROW(sphere_contacts(surface, bad, s.rigid_points.front().x, s.proximity), InvalidArgument);
}

// The first 40 steps (settling, then a third of the bend): the grasp holds the bar against gravity.
TEST(FingersRobot, FirstStepsHoldTheBar) {
  const auto robot = make_fingers_robot({});
  const nlohmann::json m = run(*robot, 40);
  constexpr double kHeld = 1.0;  // mm along gravity: the free fall of one step is h²g = 0.98 mm
  EXPECT_LE(m["max_drift"].get<double>(), kHeld) << m.dump();
  EXPECT_EQ(m["unsolved_steps"].get<int>(), 0) << m.dump();
  EXPECT_GE(m["mean_contacts"].get<double>(), 3.0) << m.dump();
}

// The published bar.vtk (a 35 × 35 section turned by 45° about x): the same grasp holds it.
TEST(FingersRobot, ReferenceMeshHoldsTheBar) {
  if (softinv::testing::kAddressSanitizer) GTEST_SKIP() << "full scenario skipped under AddressSanitizer";
  const std::filesystem::path bar = std::filesystem::path(SOFTINV_SHARED_DIR) / "meshes" / "bar.vtk";
  if (!std::filesystem::exists(bar)) GTEST_SKIP() << "reference mesh not found: " << bar;
  RobotOptions options;
  options.mesh = bar.string();
  const auto robot = make_fingers_robot(options);
  EXPECT_EQ(robot->scene().num_dofs(), 1335 + 9);
  const nlohmann::json m = run(*robot, robot->default_steps());
  EXPECT_FALSE(m["bar_dropped"].get<bool>()) << m.dump();
  EXPECT_EQ(m["unsolved_steps"].get<int>(), 0) << m.dump();
}

}  // namespace
}  // namespace fingers_test
}  // namespace softinv::robots
