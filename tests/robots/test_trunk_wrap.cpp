// The wrap grasp (trunk-cup-wrap): the static solver's extra field, the cable-tension and penalty fields
// against finite differences, the gripper trunk and its cables, and the scenario holding its cup.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/compliance_backend.hpp"
#include "core/errors.hpp"
#include "core/mesh_generation.hpp"
#include "core/static_solver.hpp"
#include "tests/robots/run_on_cpu.hpp"
#include "robots/gripper_trunk.hpp"
#include "robots/robot_catalog.hpp"
#include "robots/trunk_cup.hpp"
#include "robots/trunk_wrap.hpp"
#include "solvers/pivoting.hpp"
#include "tests/sanitizer_build.hpp"

namespace softinv::robots {
namespace trunk_wrap_test {
namespace {

// Central differences with step h on fields of size O(1e3) (mN, mm): truncation O(h²) ≈ 1e-6 relative,
// rounding O(eps / h) ≈ 1e-11; 1e-5 leaves a margin for the cable's curvature.
constexpr double kFdStep = 1e-3;  // mm
constexpr double kFdTolerance = 1e-5;

/// A 60 × 10 × 10 mm box clamped at x = 0 with a cable along its +y face, pulled from a point at x = −5.
struct CableBox {
  TetMesh mesh;
  std::unique_ptr<DeformableBody> body;
  std::unique_ptr<CableActuator> cable;
  CableBox() {
    BoxParams p;
    p.lx = 60.0;
    p.ly = 10.0;
    p.lz = 10.0;
    mesh = generate_box(p, 5.0);
    BodySettings s;
    s.model = ElasticModel::Corotational;
    s.gravity = Vec3::Zero();
    body = std::make_unique<DeformableBody>(mesh, 500.0, 0.3, s);
    body->fix_nodes(nodes_in_box(mesh.V, Vec3(-1, -1, -1), Vec3(1e-6, 11, 11)));
    std::vector<Vec3> points;
    for (int k = 0; k < 5; ++k) points.emplace_back(10.0 + 12.0 * k, 8.0, 5.0);
    cable =
        std::make_unique<CableActuator>(make_cable(mesh, 0, points, Vec3(-5.0, 8.0, 5.0), ActuatorLimits{}));
  }
};

/// The (3 #V) rest positions of a mesh.
Eigen::VectorXd rest_of(const TetMesh& mesh) { return mesh.V.transpose().reshaped(); }

/// rest + seeded noise of amplitude a, mm.
Eigen::VectorXd perturbed(const Eigen::VectorXd& rest, double a, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-a, a);
  Eigen::VectorXd x = rest;
  for (Index i = 0; i < x.size(); ++i) x[i] += u(gen);
  return x;
}

/// Over 4 seeded unit directions d: d·f = −dE/dd, and K d = −df/dd (exact stiffness) or, with `radial`
/// (a penalty's Gauss-Newton stiffness, which leaves out the tangential curvature term), (K d + df/dd)_i ⟂
/// radial_i per node, radial_i the unit outward direction (zero for nodes outside).
void expect_consistent(const ExtraField& field, const Eigen::VectorXd& x, double load,
                       const Eigen::MatrixX3d* radial = nullptr) {
  std::mt19937 gen(7);
  std::normal_distribution<double> n(0.0, 1.0);
  const Index dofs = x.size();
  Eigen::VectorXd f = Eigen::VectorXd::Zero(dofs);
  field.add_force(x, load, f);
  SparseMatrix K(dofs, dofs);
  field.add_stiffness(x, load, K);
  ASSERT_GT(f.norm(), 0.0);
  for (int trial = 0; trial < 4; ++trial) {
    Eigen::VectorXd d(dofs);
    for (Index i = 0; i < dofs; ++i) d[i] = n(gen);
    d.normalize();
    const Eigen::VectorXd xp = x + kFdStep * d, xm = x - kFdStep * d;
    const double dE = (field.energy(xp, load) - field.energy(xm, load)) / (2 * kFdStep);
    EXPECT_NEAR(d.dot(f), -dE, kFdTolerance * f.norm());
    Eigen::VectorXd fp = Eigen::VectorXd::Zero(dofs), fm = Eigen::VectorXd::Zero(dofs);
    field.add_force(xp, load, fp);
    field.add_force(xm, load, fm);
    const Eigen::VectorXd df = (fp - fm) / (2 * kFdStep);
    const Eigen::VectorXd e = K * d + df;
    const double bar = kFdTolerance * std::max(1.0, df.norm());
    if (radial == nullptr) {
      EXPECT_LT(e.norm(), bar);
      continue;
    }
    for (Index i = 0; i < radial->rows(); ++i)
      EXPECT_LT(std::abs(radial->row(i).dot(e.segment<3>(3 * i))), bar) << i;
  }
}

TEST(TrunkWrap, CableTensionFieldMatchesFiniteDifferences) {
  CableBox box;
  const ExtraField field = cable_tension_field(*box.cable, box.body->num_dofs(), 3000.0);
  expect_consistent(field, perturbed(box.body->x, 0.5, 11), 0.7);
}

TEST(TrunkWrap, CablePullsWithItsTension) {
  // The force's component along the cable's shortening gradient: ‖f‖ = s T ‖∂δ/∂x‖.
  CableBox box;
  const double T = 2000.0;
  const ExtraField field = cable_tension_field(*box.cable, box.body->num_dofs(), T);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(box.body->num_dofs());
  field.add_force(box.body->x, 0.5, f);
  ConstraintRows rows({box.body->num_dofs()});
  box.cable->add_rows({box.body->x}, rows);
  const Eigen::VectorXd g = rows.jacobian(0).row(0).transpose();
  EXPECT_NEAR((f - 0.5 * T * g).norm(), 0.0, 1e-12 * T * g.norm());
  EXPECT_THROW((void)cable_tension_field(*box.cable, box.body->num_dofs(), -1.0), InvalidArgument);
}

TEST(TrunkWrap, CylinderPenaltyFieldMatchesFiniteDifferences) {
  CableBox box;
  // A cylinder parallel to y through (x, z) = (30, 14), radius 6: it overlaps the box's top face (z = 10)
  // by up to 2 mm.
  const Eigen::Vector2d centre(30.0, 14.0);
  const double radius = 6.0;
  const ExtraField field = cylinder_penalty_field(CurlPlane::XZ, centre, radius, 500.0);
  const Eigen::VectorXd x = perturbed(box.body->x, 0.2, 5);
  Eigen::MatrixX3d radial = Eigen::MatrixX3d::Zero(x.size() / 3, 3);
  Index inside = 0;
  for (Index i = 0; i < radial.rows(); ++i) {
    const Eigen::Vector2d r(x[3 * i] - centre.x(), x[3 * i + 2] - centre.y());
    if (r.norm() >= radius) continue;
    radial.row(i) << r.x() / r.norm(), 0.0, r.y() / r.norm();
    ++inside;
  }
  ASSERT_GT(inside, 0);
  expect_consistent(field, x, 1.0, &radial);
  EXPECT_THROW((void)cylinder_penalty_field(CurlPlane::XZ, Eigen::Vector2d::Zero(), 0.0, 1.0),
               InvalidArgument);
}

TEST(TrunkWrap, StaticSolveWithAConstantFieldMatchesAPointLoad) {
  // The same constant force, given as a load or as an extra field, gives the same equilibrium.
  const Vec3 force(0.0, 0.0, -40.0);  // mN on the free end's corner node
  CableBox a, b;
  const Index node = nearest_node(a.mesh.V, Vec3(60, 10, 10));
  a.body->add_point_load(node, force);
  ASSERT_EQ(solve_static(*a.body).status, StaticStatus::Converged);
  ExtraField field;
  field.energy = [&](const Eigen::VectorXd& x, double s) { return -s * force.dot(x.segment<3>(3 * node)); };
  field.add_force = [&](const Eigen::VectorXd&, double s, Eigen::VectorXd& f) {
    f.segment<3>(3 * node) += s * force;
  };
  field.add_stiffness = [](const Eigen::VectorXd&, double, SparseMatrix&) {};
  ASSERT_EQ(solve_static(*b.body, field).status, StaticStatus::Converged);
  const double u = (a.body->x - rest_of(a.mesh)).norm();
  ASSERT_GT(u, 0.1);
  // Both stop at a relative force residual of 1e-8 (StaticSettings): the displacements agree to far better
  // than 1e-6.
  EXPECT_LT((a.body->x - b.body->x).norm(), 1e-6 * u);
  EXPECT_THROW((void)solve_static(*b.body, ExtraField{}), InvalidArgument);
}

TEST(GripperTrunk, CablesRunInsideTheGripper) {
  const TrunkParams p = gripper_trunk_params();
  const TetMesh mesh = generate_mesh_scaled(p, 1.0).mesh;
  // Within 15 % of the tutorial trunk's 709 nodes.
  EXPECT_NEAR(static_cast<double>(mesh.num_nodes()), 709.0, 0.15 * 709.0);
  const std::vector<CableActuator> cables = gripper_cables(mesh, p);  // throws on a point outside the mesh
  ASSERT_EQ(cables.size(), 8U);
  for (std::size_t k = 0; k < 8; ++k) {
    EXPECT_NEAR(cables[k].value({rest_of(mesh)}), 0.0, 1e-9) << k;
    // The long cables reach the tip's last ring, the short ones end at mid-length.
    const double reach = k < 4 ? p.length - 2.0 : 0.5 * (p.first_notch + p.length);
    EXPECT_NEAR(cables[k].rest_length(), reach, 2.0) << k;
  }
}

nlohmann::json run(Robot& robot, int steps) { return testing::run_on_cpu(robot, steps); }

TEST(TrunkCupWrapRobot, RefusesAMeshFile) {
  RobotOptions with_mesh;
  with_mesh.mesh = "trunk.vtk";
  EXPECT_THROW((void)make_robot(RobotKind::TrunkCupWrap, with_mesh), InvalidArgument);
}

// The pre-grasp (~13 s in Release) and the settle phase (~2 s): the cup lying in the curl is held against
// gravity under SOFA's proximity contacts, but by an overlap they do not see (robots/trunk_cup.hpp): the
// placement puts 71 of the cup's surface nodes inside the trunk's stem, 6.2 mm deep. The penetration
// measures must report it; when a placement clears the stem, these two expectations fail, and the robot's
// documentation (trunk_cup.hpp, paper/README.md, README.md) must change with them.
TEST(TrunkCupWrapRobot, StartsWrappedAndHoldsTheCupInTheCurl) {
  if (softinv::testing::kAddressSanitizer)
    GTEST_SKIP() << "skipped under AddressSanitizer (the pre-grasp's Newton solves)";
  const auto robot = make_robot(RobotKind::TrunkCupWrap, {});
  EXPECT_EQ(robot->name(), "trunk-cup-wrap");
  // The pre-grasp has curled the trunk: the +y long cable is shortened and held (a curl of about 250°
  // around a 25 mm cup shortens it by tens of mm), and the trunk's tip has come back over the cup.
  const auto& cable = std::get<CableActuator>(robot->scene().actuators[0]);
  const double shortening = cable.value({robot->scene().deformables[0]->x});
  EXPECT_GT(shortening, 20.0);
  EXPECT_NEAR(cable.limits().displacement_min, shortening - TrunkCupScenario::cradle().wrap_hold, 1e-9);
  const nlohmann::json m = run(*robot, TrunkCupScenario::cradle().settle_steps);
  RecordProperty("measures", m.dump());
  EXPECT_FALSE(m["cup_dropped"].get<bool>());
  // Measured 28-33 contacts on average over the full scenario; fewer than 10 is no longer a wrap.
  EXPECT_GT(m["mean_contacts"].get<double>(), 10.0);
  EXPECT_GT(m["min_contacts"].get<double>(), 0.0);
  EXPECT_GT(m["initial_penetrating_nodes"].get<int>(), 20);
  EXPECT_GT(m["initial_penetration_depth"].get<double>(), 3.0);  // deeper than the cup's wall is thick
}

}  // namespace
}  // namespace trunk_wrap_test
}  // namespace softinv::robots
