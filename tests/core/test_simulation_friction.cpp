/// @file test_simulation_friction.cpp
/// The loop with the QPCC's friction variant (ControlSettings::friction_coefficient): a soft block on a 20°
/// slope under gravity, no actuator and no effector, so the contacts alone decide its motion. Coulomb's law
/// says it stays where μ > tan 20° = 0.364 and slides with the acceleration g (sin θ − μ cos θ) where μ is
/// smaller; the paper's contacts (sticking or inactive, no cone) hold it at any slope.

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "core/compliance_backend.hpp"
#include "core/mesh_generation.hpp"
#include "core/simulation.hpp"
#include "solvers/pivoting.hpp"

namespace softinv {
namespace simulation_friction_test {
namespace {

constexpr double kSlope = 20.0 * std::numbers::pi / 180.0;
constexpr double kGravity = 9810.0;  // mm/s²
constexpr int kSteps = 30;           // of dt = 0.01 s
constexpr double kDt = 0.01;

struct Outcome {
  double downhill = 0.0;   ///< the barycentre's displacement down the slope after kSteps, mm
  int sliding_steps = 0;   ///< steps with a sliding contact
  bool all_solved = true;  ///< every step's QPCC solved (no fallback)
};

/// A 20 × 10 × 20 mm block (E = 200 kPa, ν = 0.3, 10 g) resting on its bottom face on the slope, its bottom
/// nodes against the plane, run for kSteps steps.
Outcome run_block(std::optional<double> mu) {
  TetMesh mesh = generate_box(BoxParams{20.0, 10.0, 20.0}, 5.0);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(kSlope, Vec3::UnitZ()).toRotationMatrix();
  std::vector<Index> bottom;
  for (Index i = 0; i < mesh.V.rows(); ++i) {
    if (mesh.V(i, 1) == 0.0) bottom.push_back(i);
  }
  mesh.V = (mesh.V * R.transpose()).eval();
  BodySettings settings;
  settings.total_mass = 0.01;
  settings.rayleigh_mass = settings.rayleigh_stiffness = 0.1;
  settings.gravity = Vec3(0.0, -kGravity, 0.0);
  Scene scene;
  scene.deformables.push_back(std::make_unique<DeformableBody>(mesh, 200.0, 0.3, settings));
  PlaneObstacle plane = tilted_plane(Vec3::Zero(), Vec3::UnitY(), Vec3::UnitZ(), kSlope);
  plane.point = (mesh.V.row(bottom.front()) * plane.normal.normalized()).value() * plane.normal.normalized();
  scene.plane_contacts.push_back({0, bottom, plane});
  scene.proximity = {1.0, 0.0};
  scene.dt = kDt;
  scene.control.friction_coefficient = mu;
  const Vec3 downhill = R * Vec3(-1.0, 0.0, 0.0);
  const Vec3 start = mesh.V.colwise().mean().transpose();

  const qpcc::PivotingSolver solver;
  Simulation sim(
      scene, [](Index n) { return make_backend(BackendKind::Cpu, n); }, solver);
  Outcome out;
  for (int k = 0; k < kSteps; ++k) {
    const StepRecord r = sim.step();
    out.all_solved = out.all_solved && r.correction == CorrectionSource::qpcc;
    if (r.sliding > 0) ++out.sliding_steps;
  }
  const Eigen::VectorXd& x = scene.deformables.front()->x;
  Vec3 mean = Vec3::Zero();
  for (Index i = 0; i < x.size() / 3; ++i) mean += x.segment<3>(3 * i);
  out.downhill = (mean / static_cast<double>(x.size() / 3) - start).dot(downhill);
  return out;
}

// Implicit Euler under a constant acceleration a moves h² a n (n + 1) / 2 in n steps (91.7 mm for μ = 0.15);
// the block's own elastic settling is below 1 mm. Measured: 0.0037 mm with μ = 0.7 and without friction,
// 90.75 mm with μ = 0.15 (1.1 % short: the first steps' elastic transient), sliding in all 30 steps. 5 %
// leaves room for that transient and fails where the friction force is off by about 6 % of μ λn or more.
TEST(SimulationFriction, BlockStaysOnTheSlopeAboveTheFrictionAngleAndSlidesBelowIt) {
  const Outcome paper = run_block(std::nullopt);
  EXPECT_TRUE(paper.all_solved);
  EXPECT_EQ(paper.sliding_steps, 0);
  EXPECT_LT(std::abs(paper.downhill), 1.0) << "the paper's sticking contacts hold it";

  const Outcome held = run_block(0.7);
  EXPECT_TRUE(held.all_solved);
  EXPECT_EQ(held.sliding_steps, 0);
  EXPECT_LT(std::abs(held.downhill), 1.0) << "μ = 0.7 > tan 20°";

  constexpr double mu = 0.15;
  const Outcome slid = run_block(mu);
  const double a = kGravity * (std::sin(kSlope) - mu * std::cos(kSlope));
  const double expected = kDt * kDt * a * kSteps * (kSteps + 1) / 2.0;
  EXPECT_TRUE(slid.all_solved);
  EXPECT_GE(slid.sliding_steps, kSteps - 2);
  EXPECT_NEAR(slid.downhill, expected, 0.05 * expected) << "μ = 0.15 < tan 20°";
}

}  // namespace
}  // namespace simulation_friction_test
}  // namespace softinv
