/// Actuator rows: cable (length, rest length, Jacobian, the published trunk and wheel cables), surface
/// pressure (cavity volume against analytic volumes, Jacobian, closedness), stiffness (row against finite
/// differences of the force in E, bounds) and rigid force actuators; actuator limits.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>

#include "core/cable_actuator.hpp"
#include "core/elastic_force.hpp"
#include "core/errors.hpp"
#include "core/mesh_generation.hpp"
#include "core/mesh_io.hpp"
#include "core/point_embedding.hpp"
#include "core/pressure_actuator.hpp"
#include "core/rigid_force_actuator.hpp"
#include "core/stiffness_actuator.hpp"
#include "test_constraint_fd.hpp"

namespace softinv {
namespace constraint_actuators_test {
namespace {

using test::Positions;
using ::testing::HasSubstr;

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kStep = 1e-3;  // mm, central differences
// Cable: L is smooth with |∂³L| ≲ 3 / ℓ² along one coordinate for a segment of length ℓ ≥ 4 mm here, so the
// truncation error is ≲ h² · 3/ℓ² / 6 ≈ 3e-8; round-off ≈ eps · 40 mm / h ≈ 1e-11.
constexpr double kCableFdTol = 1e-7;
// Pressure: V is linear in each single coordinate (a node appears once per triangle), so central
// differences are exact but for round-off: eps · Σ|terms| (≲ 1e5 mm³) / 2h ≈ 1e-8 for entries of O(10) mm².
constexpr double kPressureFdTol = 1e-6;

TetMesh small_box() {
  BoxParams p;
  p.lx = 20.0;
  p.ly = 10.0;
  p.lz = 10.0;
  return generate_box(p, 5.0);
}

TEST(ActuatorLimits, DisplacementBoundsCombineCourseAndStep) {
  ActuatorLimits l;
  l.force_min = 0.0;
  l.displacement_max = 12.0;
  l.max_displacement_change = 1.5;
  Bounds b = displacement_bounds(l, 11.0);
  EXPECT_EQ(b.lower, 9.5);
  EXPECT_EQ(b.upper, 12.0);
  EXPECT_FALSE(course_recovery(l, 11.0));
  EXPECT_FALSE(course_recovery(l, 13.5));  // outside its course by less than a step: back onto it
  b = displacement_bounds(l, 13.5);
  EXPECT_EQ(b.lower, 12.0);
  EXPECT_EQ(b.upper, 12.0);
  // Pushed beyond its course by more than a step: no farther out, back by at most a step.
  EXPECT_TRUE(course_recovery(l, 14.0));
  b = displacement_bounds(l, 14.0);
  EXPECT_EQ(b.lower, 12.5);
  EXPECT_EQ(b.upper, 14.0);
  l.displacement_min = 5.0;
  EXPECT_TRUE(course_recovery(l, 2.0));
  b = displacement_bounds(l, 2.0);
  EXPECT_EQ(b.lower, 2.0);
  EXPECT_EQ(b.upper, 3.5);
  EXPECT_FALSE(course_recovery(ActuatorLimits{}, 3.0));
  b = displacement_bounds(ActuatorLimits{}, 3.0);
  EXPECT_TRUE(std::isinf(b.lower) && std::isinf(b.upper) && !b.empty());
  l.force_max = -1.0;
  EXPECT_THAT([&] { validate_limits(l, "cable 3"); },
              ::testing::ThrowsMessage<InvalidArgument>(HasSubstr("cable 3: expected min ≤ max for force_min")));
  l.force_max = 1.0;
  l.max_displacement_change = -1.0;
  EXPECT_THROW(validate_limits(l, "x"), InvalidArgument);
}

TEST(CableActuator, StraightCableLengthRestLengthAndRow) {
  const TetMesh mesh = small_box();
  const CableActuator cable =
      make_cable(mesh, 0, {Vec3(2, 5, 5), Vec3(10, 5, 5), Vec3(18, 5, 5)}, Vec3(-5, 5, 5), ActuatorLimits{});
  const Eigen::VectorXd rest = test::flat_positions(mesh);
  EXPECT_NEAR(cable.rest_length(), 23.0, 64 * kEps * 23.0);
  EXPECT_NEAR(cable.value({rest}), 0.0, 1e3 * kEps * 23.0);  // embedded points reproduce the given ones
  // Stretch along x by 1.1 (affine: embedded points follow exactly); the pull point stays at x = −5.
  Eigen::VectorXd stretched = rest;
  for (Index i = 0; i < mesh.num_nodes(); ++i) stretched[3 * i] *= 1.1;
  EXPECT_NEAR(cable.length({stretched}), 19.8 + 5.0, 1e3 * kEps * 25.0);
  EXPECT_NEAR(cable.value({stretched}), 23.0 - 24.8, 1e3 * kEps * 25.0);
  // On a straight cable the inner points' terms cancel: H = −e_x ⊗ (weights of the last point).
  ConstraintRows rows({mesh.num_dofs()});
  cable.add_rows({rest}, rows);
  const Eigen::MatrixXd H(rows.jacobian(0));
  Eigen::VectorXd expected = Eigen::VectorXd::Zero(mesh.num_dofs());
  const BodyPoint& last = cable.points().back();
  for (std::size_t i = 0; i < 4; ++i)
    if (last.nodes[i] >= 0) expected[3 * last.nodes[i]] -= last.weights[i];
  EXPECT_LT((H.row(0).transpose() - expected).cwiseAbs().maxCoeff(), 1e3 * kEps);
}

TEST(CableActuator, JacobianMatchesCentralDifferences) {
  const TetMesh mesh = small_box();
  const CableActuator with_pull = make_cable(mesh, 0, {Vec3(2, 5, 5), Vec3(7, 3, 4), Vec3(12, 6, 6), Vec3(18, 5, 5)},
                                             Vec3(-5, 5, 5), ActuatorLimits{});
  const CableActuator without = make_cable(mesh, 0, {Vec3(1, 1, 1), Vec3(19, 9, 9)}, std::nullopt, ActuatorLimits{});
  const Positions x{test::perturbed(test::flat_positions(mesh), 0.5, 41)};
  ConstraintRows rows({mesh.num_dofs()});
  with_pull.add_rows(x, rows);
  without.add_rows(x, rows);
  EXPECT_EQ(rows.delta(), Eigen::Vector2d(with_pull.value(x), without.value(x)));
  const auto delta = [&](const Positions& y) { return Eigen::Vector2d(with_pull.value(y), without.value(y)); };
  EXPECT_LT(test::max_fd_error(delta, x, rows, kStep), kCableFdTol);
}

TEST(CableActuator, BadInputNamesTheCause) {
  const TetMesh mesh = small_box();
  EXPECT_THAT([&] { make_cable(mesh, 0, {Vec3(2, 5, 5), Vec3(30, 5, 5)}, std::nullopt, ActuatorLimits{}); },
              ::testing::ThrowsMessage<InvalidArgument>(HasSubstr("make_cable: cable point 1: expected a point inside")));
  EXPECT_THROW(make_cable(mesh, 0, {Vec3(2, 5, 5)}, std::nullopt, ActuatorLimits{}), InvalidArgument);
  ActuatorLimits bad;
  bad.displacement_min = 1.0;
  bad.displacement_max = 0.0;
  EXPECT_THROW(make_cable(mesh, 0, {Vec3(2, 5, 5), Vec3(8, 5, 5)}, std::nullopt, bad), InvalidArgument);
}

/// Checks the published trunk cables on a mesh of the trunk.
void check_trunk_cables(const TetMesh& mesh) {
  const std::vector<CableActuator> cables = trunk_cables(mesh);
  ASSERT_EQ(cables.size(), 8u);
  const Positions rest{test::flat_positions(mesh)};
  const Vec3 d = Vec3(0, -8, 195).normalized();
  // Route 0: (0,10,0) → (0,10,21) → (0,10,27) → (0,10,21) + 17.5 d → ...: 21, then pairs 6 apart joined by
  // 17.5 d − 6 e_z.
  const double link = (17.5 * d - Vec3(0, 0, 6)).norm();
  const double long_length = 21.0 + 10 * 6.0 + 9 * link;
  const double short_length = 21.0 + 4 * 6.0 + 4 * link;  // 9 points: 5 pairs less the last point
  for (std::size_t k = 0; k < 8; ++k) {
    const bool is_long = k < 4;
    const CableActuator& c = cables[k];
    EXPECT_EQ(c.points().size(), is_long ? 20u : 9u) << "cable " << k;
    EXPECT_EQ(c.limits().force_min, 0.0);
    EXPECT_EQ(c.limits().displacement_max, is_long ? 70.0 : 40.0);
    EXPECT_EQ(c.limits().max_displacement_change, 1.0);
    EXPECT_NEAR(c.rest_length(), is_long ? long_length : short_length, 1e-9);
    EXPECT_NEAR(c.value(rest), 0.0, 1e-9) << "cable " << k;  // embedded points sit where the route says
    ASSERT_TRUE(c.pull_point().has_value());
    EXPECT_NEAR(c.pull_point()->head<2>().norm(), 10.0, 1e-12);
  }
  // Cable 1 is cable 0 turned by 90° about z: its first embedded point is at (−10, 0, 21).
  EXPECT_LT((point_position(cables[1].points()[0], rest) - Vec3(-10, 0, 21)).norm(), 1e-9);
  EXPECT_LT((point_position(cables[0].points()[2], rest) - (Vec3(0, 10, 21) + 17.5 * d)).norm(), 1e-9);
}

TEST(CableActuator, TrunkCablesOnTheGeneratedTrunk) {
  const TetMesh mesh = generate_trunk(TrunkParams{}, TrunkParams::default_size);
  check_trunk_cables(mesh);
  EXPECT_NO_THROW(trunk_cables(mesh, 0, 0.0));  // every route point lies inside the generated trunk
}

TEST(CableActuator, TrunkCablesOnTheReferenceTrunk) {
  const std::filesystem::path file = std::filesystem::path(SOFTINV_SHARED_DIR) / "meshes" / "trunk.vtk";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << "reference mesh absent: " << file;
  const TetMesh mesh = read_mesh(file);
  check_trunk_cables(mesh);
  // Some route points lie outside the coarse reference mesh (by < 0.8 mm): strict embedding names one.
  EXPECT_THAT([&] { trunk_cables(mesh, 0, 0.0); },
              ::testing::ThrowsMessage<InvalidArgument>(HasSubstr("make_cable: cable point")));
}

void check_wheel_cables(const TetMesh& mesh) {
  const std::vector<CableActuator> cables = wheel_cables(mesh);
  ASSERT_EQ(cables.size(), 4u);
  const Positions rest{test::flat_positions(mesh)};
  const double lengths[4] = {32.0, 32.0, 22.0 * std::numbers::sqrt2, 22.0 * std::numbers::sqrt2};
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(cables[k].points().size(), 2u);
    EXPECT_FALSE(cables[k].pull_point().has_value());
    EXPECT_NEAR(cables[k].rest_length(), lengths[k], 64 * kEps * 32.0);
    EXPECT_NEAR(cables[k].value(rest), 0.0, 1e-9);
    EXPECT_EQ(cables[k].limits().force_min, 0.0);
    EXPECT_EQ(cables[k].limits().displacement_max, 12.0);
    EXPECT_EQ(cables[k].limits().max_displacement_change, 1.5);
  }
}

TEST(CableActuator, WheelCablesOnTheGeneratedRing) { check_wheel_cables(generate_ring(RingParams{}, 2.55)); }

TEST(CableActuator, WheelCablesOnTheReferenceWheel) {
  const std::filesystem::path file = std::filesystem::path(SOFTINV_SHARED_DIR) / "meshes" / "wheel.vtk";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << "reference mesh absent: " << file;
  check_wheel_cables(read_mesh(file));
}

TEST(PressureActuator, VolumeOfAClosedBoxSurfaceAndItsScaling) {
  const TetMesh mesh = small_box();
  const Eigen::VectorXd rest = test::flat_positions(mesh);
  const PressureActuator p(0, mesh.surface, rest, ActuatorLimits{}, CavityOrientation::NormalsOutOfCavity);
  EXPECT_NEAR(p.rest_volume(), 2000.0, 1e3 * kEps * 2000.0);
  EXPECT_NEAR(p.value({1.1 * rest}), (1.331 - 1.0) * 2000.0, 1e3 * kEps * 2000.0);  // V scales as s³
  // The same triangles read as a cavity's boundary (normals inward) enclose a negative volume: rejected.
  EXPECT_THAT([&] { PressureActuator(0, mesh.surface, rest, ActuatorLimits{}); },
              ::testing::ThrowsMessage<InvalidArgument>(HasSubstr("expected a positive rest volume")));
}

TEST(PressureActuator, JacobianMatchesCentralDifferences) {
  const TetMesh mesh = small_box();
  const PressureActuator p(0, mesh.surface, test::flat_positions(mesh), ActuatorLimits{},
                           CavityOrientation::NormalsOutOfCavity);
  const Positions x{test::perturbed(test::flat_positions(mesh), 0.5, 51)};
  ConstraintRows rows({mesh.num_dofs()});
  p.add_rows(x, rows);
  EXPECT_EQ(rows.delta(0), p.value(x));
  const auto delta = [&](const Positions& y) { return Eigen::VectorXd::Constant(1, p.value(y)); };
  EXPECT_LT(test::max_fd_error(delta, x, rows, kStep), kPressureFdTol);
}

TEST(PressureActuator, IcosahedralCavityVolumeIsAnalytic) {
  IcosahedralBodyParams params;
  const TetMesh mesh = generate_icosahedral_body(params, 10.0);
  const PressureActuator p(0, cavity_surface(mesh, params), test::flat_positions(mesh), ActuatorLimits{});
  // Icosahedron of circumradius R: edge a = 4R / √(10 + 2√5), volume 5 (3 + √5) a³ / 12. Its faces are flat,
  // so the triangulated cavity is exact but for the mesher's node placement on them (~1e-12 relative).
  const double a = 4.0 * params.cavity_radius / std::sqrt(10.0 + 2.0 * std::sqrt(5.0));
  const double volume = 5.0 * (3.0 + std::sqrt(5.0)) * a * a * a / 12.0;
  EXPECT_NEAR(p.rest_volume(), volume, 1e-9 * volume);
}

TEST(PressureActuator, OpenCavityIsRejected) {
  const TetMesh mesh = small_box();
  const Eigen::MatrixX3i open = mesh.surface.topRows(mesh.surface.rows() - 1);
  EXPECT_THAT([&] { PressureActuator(0, open, test::flat_positions(mesh), ActuatorLimits{}); },
              ::testing::ThrowsMessage<InvalidArgument>(
                  HasSubstr("expected a closed, consistently oriented cavity surface")));
  Eigen::MatrixX3i flipped = mesh.surface;
  flipped.row(0) = mesh.surface.row(0).reverse();
  EXPECT_THROW(PressureActuator(0, flipped, test::flat_positions(mesh), ActuatorLimits{}), InvalidArgument);
}

/// Box with two regions: tets whose centroid has x < 10 are region 0, the others region 1.
TetMesh two_region_box() {
  TetMesh mesh = small_box();
  for (Index e = 0; e < mesh.num_tets(); ++e) {
    double cx = 0.0;
    for (int i = 0; i < 4; ++i) cx += 0.25 * mesh.V(mesh.T(e, i), 0);
    mesh.region[e] = cx < 10.0 ? 0 : 1;
  }
  return mesh;
}

TEST(StiffnessActuator, RowIsTheForceChangePerUnitModulus) {
  const TetMesh mesh = two_region_box();
  ElasticForce elastic(mesh, ElasticModel::Corotational, Eigen::VectorXd::Constant(mesh.num_tets(), 500.0),
                       Eigen::VectorXd::Constant(mesh.num_tets(), 0.3));
  const Positions x{test::perturbed(test::flat_positions(mesh), 0.8, 61)};
  elastic.update_rotations(x[0]);
  const StiffnessActuator act(0, elastic, 1, StiffnessLimits{});
  ConstraintRows rows({mesh.num_dofs()});
  act.add_rows(x, rows);
  EXPECT_EQ(rows.delta(0), 0.0);
  const Eigen::VectorXd H = Eigen::MatrixXd(rows.jacobian(0)).row(0).transpose();
  // f(x; E) is linear in the region's E (rotations fixed): the central difference is exact but for
  // round-off, ≲ 1e3 eps |f| E / ΔE.
  const double dE = 50.0;
  Eigen::VectorXd fp = Eigen::VectorXd::Zero(mesh.num_dofs()), fm = fp;
  elastic.set_region_young(1, 500.0 + dE);
  elastic.add_force(x[0], fp);
  elastic.set_region_young(1, 500.0 - dE);
  elastic.add_force(x[0], fm);
  elastic.set_region_young(1, 500.0);
  const Eigen::VectorXd fd = (fp - fm) / (2.0 * dE);
  EXPECT_GT(fd.norm(), 0.0);
  EXPECT_LT((H - fd).cwiseAbs().maxCoeff(), 1e3 * kEps * fp.cwiseAbs().maxCoeff() * 500.0 / dE);
  // Internal forces are translation invariant: the row sums to zero per axis.
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(H(Eigen::seqN(k, mesh.num_nodes(), 3)).sum(), 0.0, 1e3 * kEps * H.cwiseAbs().sum());
  // No entry on nodes outside region 1 (x ≤ 5 here: only region-0 tets touch them).
  for (Index i = 0; i < mesh.num_nodes(); ++i) {
    if (mesh.V(i, 0) < 5.0) {
      EXPECT_EQ(H.segment<3>(3 * i).norm(), 0.0) << "node " << i;
    }
  }
}

TEST(StiffnessActuator, RowIsARestoringForce) {
  // Stretch the box by 5 % along x: the region's elastic force opposes the stretch, so g·(x − X) < 0 and a
  // stiffening λ > 0 moves the body back toward rest through dx = A⁻¹ Hᵀ λ (A SPD).
  const TetMesh mesh = two_region_box();
  ElasticForce elastic(mesh, ElasticModel::Corotational, Eigen::VectorXd::Constant(mesh.num_tets(), 500.0),
                       Eigen::VectorXd::Constant(mesh.num_tets(), 0.3));
  const Eigen::VectorXd rest = test::flat_positions(mesh);
  Eigen::VectorXd x = rest;
  for (Index i = 0; i < mesh.num_nodes(); ++i) x[3 * i] *= 1.05;
  elastic.update_rotations(x);
  ConstraintRows rows({mesh.num_dofs()});
  StiffnessActuator(0, elastic, 1, StiffnessLimits{}).add_rows({x}, rows);
  const Eigen::VectorXd H = Eigen::MatrixXd(rows.jacobian(0)).row(0).transpose();
  EXPECT_LT(H.dot(x - rest), 0.0);
}

TEST(StiffnessActuator, BoundsFollowTheModulusLimitsAndApplyChangesIt) {
  const TetMesh mesh = two_region_box();
  ElasticForce elastic(mesh, ElasticModel::Corotational, Eigen::VectorXd::Constant(mesh.num_tets(), 500.0),
                       Eigen::VectorXd::Constant(mesh.num_tets(), 0.3));
  StiffnessLimits limits;
  limits.young_min = 100.0;
  limits.young_max = 520.0;
  limits.max_relative_change = 0.1;
  const StiffnessActuator act(0, elastic, 0, limits);
  ActuatorLimits l = act.limits();
  EXPECT_EQ(l.force_min, -50.0);  // −r E
  EXPECT_EQ(l.force_max, 20.0);   // E_max − E
  EXPECT_TRUE(std::isinf(l.displacement_min) && std::isinf(l.displacement_max));
  act.apply(20.0, elastic);
  EXPECT_EQ(act.young(), 520.0);
  EXPECT_EQ(elastic.young()[0] + 0.0, mesh.region[0] == 0 ? 520.0 : 500.0);
  l = act.limits();
  EXPECT_EQ(l.force_max, 0.0);
  EXPECT_THAT([&] { StiffnessActuator(0, elastic, 7, limits); },
              ::testing::ThrowsMessage<InvalidArgument>(HasSubstr("region 7): expected a region with tetrahedra")));
  limits.young_max = 510.0;  // current modulus 520 outside
  EXPECT_THROW(StiffnessActuator(0, elastic, 0, limits), InvalidArgument);
}

TEST(RigidForceActuator, RowsAreUnitVectorsAndValuesThePosition) {
  ActuatorLimits limits;
  limits.force_min = -100.0;
  limits.force_max = 100.0;
  const std::vector<RigidForceActuator> acts = rigid_force_actuators(1, limits);
  const Positions x{Eigen::VectorXd::Zero(6), Eigen::Vector3d(1.0, -2.0, 3.0)};
  ConstraintRows rows(test::dof_counts(x));
  for (const auto& a : acts) a.add_rows(x, rows);
  EXPECT_EQ(rows.delta(), Eigen::Vector3d(1.0, -2.0, 3.0));
  EXPECT_EQ(Eigen::MatrixXd(rows.jacobian(1)), Eigen::Matrix3d::Identity());
  EXPECT_EQ(rows.jacobian(0).nonZeros(), 0);
  const auto delta = [&](const Positions& y) {
    return Eigen::Vector3d(acts[0].value(y), acts[1].value(y), acts[2].value(y));
  };
  EXPECT_LT(test::max_fd_error(delta, x, rows, kStep), 1e3 * kEps * 3.0 / kStep);
  EXPECT_THROW(RigidForceActuator(0, 3, limits), InvalidArgument);
  EXPECT_THAT([&] { (void)acts[0].value({Eigen::VectorXd::Zero(6), Eigen::VectorXd::Zero(6)}); },
              ::testing::ThrowsMessage<InvalidArgument>(HasSubstr("expected a 3-DoF body 1, got 6 DoFs")));
}

}  // namespace
}  // namespace constraint_actuators_test
}  // namespace softinv
