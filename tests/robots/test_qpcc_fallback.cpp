// The loop's handling of a QPCC that fails (core/simulation.cpp, CorrectionSource): the failed point is
// never applied. A solver double returns `infeasible` with the kind of point such a solve leaves (large
// tangential forces with λn = 0, which launched a body before the fallback existed) on the spherical
// robot resting on the ground; the loop must fall back to the held actuation.
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>

#include "core/cable_actuator.hpp"
#include "core/compliance_backend.hpp"
#include "robots/robot_catalog.hpp"
#include "solvers/pivoting.hpp"

namespace softinv::robots {
namespace qpcc_fallback_test {
namespace {

/// Fails the full QPCC (some actuator free) with a launching point; with fail_all also the fallback's
/// (every actuator fixed); otherwise delegates the fixed-actuation QPCC to the pivoting solver.
class FailingSolver final : public qpcc::Solver {
 public:
  explicit FailingSolver(bool fail_all) : fail_all_(fail_all) {}
  void solve(const qpcc::Problem& p, const qpcc::Settings& s, qpcc::Workspace& ws, qpcc::Result& r) const override {
    const bool actuation_fixed = std::all_of(p.actuators.begin(), p.actuators.end(), [](const qpcc::ActuatorLimits& l) {
      return l.force_min && l.force_max && *l.force_min == *l.force_max;
    });
    if (actuation_fixed && !fail_all_) {
      qpcc::PivotingSolver().solve(p, s, ws, r);
      return;
    }
    r = qpcc::Result{};
    r.status = qpcc::Status::infeasible;
    r.lambda.setZero(p.n_variables());
    r.lambda.head(p.n_actuators).setConstant(0.5);
    for (Index i = 0; i < p.n_contacts; ++i) r.lambda[p.n_actuators + 3 * i + 1] = 2.0e4;  // 20 N tangential, λn = 0
    r.sticking.assign(static_cast<std::size_t>(p.n_contacts), 1);
  }
  [[nodiscard]] const char* name() const override { return "failing"; }

 private:
  bool fail_all_;
};

/// Runs `steps` steps with the solver; returns the records and the displacement of the barycentre, mm.
/// With `refused` (if not null): the largest contact displacement |δ| that the launching point would
/// have made in the last step's QPCC (δ = W λ + δ_free), mm.
std::vector<StepRecord> run(const qpcc::Solver& solver, int steps, double& max_move, double* refused = nullptr) {
  const auto robot = make_spherical_robot({});
  Scene& s = robot->scene();
  const Eigen::VectorXd x0 = s.deformables.front()->x;
  Simulation sim(s, [](Index n) { return make_backend(BackendKind::Cpu, n); }, solver);
  std::vector<StepRecord> records;
  for (int k = 1; k <= steps; ++k) {
    robot->update_targets(k, k * s.dt);
    records.push_back(sim.step());
  }
  const Eigen::VectorXd d = s.deformables.front()->x - x0;
  Vec3 mean = Vec3::Zero();
  for (Index i = 0; i < d.size() / 3; ++i) mean += d.segment<3>(3 * i);
  max_move = (mean / (static_cast<double>(d.size()) / 3.0)).norm();
  if (refused) {
    const qpcc::Problem& p = sim.last_problem();
    qpcc::Result r;
    solver.solve(p, {}, *std::make_unique<qpcc::Workspace>(), r);
    const Index c0 = p.n_effector_rows + p.n_actuators;
    const Eigen::VectorXd delta = p.delta_free + p.W.middleCols(p.n_effector_rows, p.n_variables()) * r.lambda;
    *refused = delta.segment(c0, 3 * p.n_contacts).lpNorm<Eigen::Infinity>();
  }
  return records;
}

// The first 3 steps of 0.01 s: with no contact force the barycentre falls as implicit Euler's free fall,
// h² g (1 + 2 + 3) = 5.886 mm; with the ground carrying the body it moves less (measured: 1.89 mm with
// the pivoting QPCC, 2.04 mm with the fallback). The refused point's λ would have moved a contact by
// ~866 mm in one step (δ = W λ + δ_free).
constexpr double kFreeFall = 6.0 * 0.01 * 0.01 * 9810.0;  // mm
constexpr double kLaunch = 100.0;                        // mm, far below the refused point's 866 mm
// Σ λn of the sticking contacts at steps 2 and 3, mN (measured: 961 and 1922 with the held actuation's
// fallback, 1019 and 1955 with the QPCC without its grasp objective). At step 1 the solution puts no force
// on the ground (the softinv run's pivoting QPCC: no sticking contact with cpu, one of 3e-10 mN with
// cpu-ref), so step 1 is not checked: the sign of its force is round-off.
constexpr double kCarried = 100.0;

TEST(QpccFallback, FailedQpccIsReplacedByTheContactsOnlySolveWithHeldActuation) {
  const FailingSolver solver(false);
  double max_move = 0.0;
  double refused = 0.0;
  const auto records = run(solver, 3, max_move, &refused);
  EXPECT_GT(refused, kLaunch);
  for (const StepRecord& r : records) {
    ASSERT_GT(r.contacts, 0) << "step " << r.step;
    EXPECT_EQ(r.status, qpcc::Status::infeasible) << "step " << r.step;  // the QPCC's own status is kept
    EXPECT_EQ(r.correction, CorrectionSource::held_actuation_contacts) << "step " << r.step;
    EXPECT_EQ(r.fallback_status, qpcc::Status::solved) << "step " << r.step;
    // Held: no stiffness change, and the cavity's pressure stays at its previous (zero) value.
    EXPECT_EQ(r.actuation.lpNorm<Eigen::Infinity>(), 0.0) << "step " << r.step;
    if (r.step >= 2) {
      EXPECT_GT(r.normal_force_sum, kCarried) << "step " << r.step;  // the ground carries the body
    }
  }
  EXPECT_LT(max_move, 0.5 * kFreeFall);
}

TEST(QpccFallback, WhenTheFallbackFailsTooNoContactForceIsApplied) {
  const FailingSolver solver(true);
  double max_move = 0.0;
  const auto records = run(solver, 3, max_move);
  for (const StepRecord& r : records) {
    EXPECT_EQ(r.status, qpcc::Status::infeasible) << "step " << r.step;
    EXPECT_EQ(r.correction, CorrectionSource::held_actuation_free) << "step " << r.step;
    EXPECT_EQ(r.fallback_status, qpcc::Status::infeasible) << "step " << r.step;
    EXPECT_EQ(r.actuation.lpNorm<Eigen::Infinity>(), 0.0) << "step " << r.step;
    EXPECT_EQ(r.sticking, 0) << "step " << r.step;
    EXPECT_EQ(r.normal_force_sum, 0.0) << "step " << r.step;
  }
  // Free fall to 2 % (measured 5.876 mm, 0.2 % below it: the body's elastic response).
  EXPECT_NEAR(max_move, kFreeFall, 0.02 * kFreeFall);
}

/// Fails every problem with friction (as the pyramid's linearisation can leave a contacts-only problem
/// without a feasible mode); solves the others with the pivoting solver.
class FailsWithFriction final : public qpcc::Solver {
 public:
  void solve(const qpcc::Problem& p, const qpcc::Settings& s, qpcc::Workspace& ws,
             qpcc::Result& r) const override {
    if (!p.has_friction()) {
      qpcc::PivotingSolver().solve(p, s, ws, r);
      return;
    }
    r = qpcc::Result{};
    r.status = qpcc::Status::infeasible;
    r.lambda.setZero(p.n_variables());
    r.sticking.assign(static_cast<std::size_t>(p.n_contacts), qpcc::kInactive);
  }
  [[nodiscard]] const char* name() const override { return "fails-with-friction"; }
};

// With friction, where the held actuation's contacts-only solve fails too, the contacts are solved once more
// with the paper's sticking contacts before the last resort of no contact force: the ground still carries the
// spherical robot.
TEST(QpccFallback, WithFrictionTheContactsFallBackToStickingBeforeNoForce) {
  const auto robot = make_spherical_robot({});
  Scene& s = robot->scene();
  s.control.friction_coefficient = 1.0;
  const FailsWithFriction solver;
  Simulation sim(
      s, [](Index n) { return make_backend(BackendKind::Cpu, n); }, solver);
  for (int k = 1; k <= 3; ++k) {
    robot->update_targets(k, k * s.dt);
    const StepRecord r = sim.step();
    ASSERT_GT(r.contacts, 0) << "step " << k;
    EXPECT_EQ(r.status, qpcc::Status::infeasible) << "step " << k;
    EXPECT_EQ(r.correction, CorrectionSource::held_actuation_sticking) << "step " << k;
    EXPECT_EQ(r.fallback_status, qpcc::Status::solved) << "step " << k;
    EXPECT_EQ(r.sliding, 0) << "step " << k;
    if (k >= 2) {
      EXPECT_GT(r.normal_force_sum, kCarried) << "step " << k;
    }
  }
}

// An unreachable grasp objective (Σ λn ≥ 1000 N on a 0.1 N body resting on the ground) makes the real
// pivoting QPCC infeasible; the fallback drops that objective (it is not physics) and solves the same QPCC
// again, actuation still free, so the ground still carries the body instead of it falling freely.
TEST(QpccFallback, UnreachableMinimumNormalForceStillLeavesTheContactsSolved) {
  const auto robot = make_spherical_robot({});
  Scene& s = robot->scene();
  s.control.min_total_normal_force = 1.0e6;  // mN
  const qpcc::PivotingSolver solver;
  // No wall-time budget: the outcome must not depend on the machine's speed (under ASan + UBSan on a 2-core
  // 2.0 GHz Xeon the infeasibility proof took over the default 3 s and ended in Status::time_limit).
  qpcc::Settings settings;
  settings.max_time_ms = 0.0;
  Simulation sim(s, [](Index n) { return make_backend(BackendKind::Cpu, n); }, solver, settings);
  for (int k = 1; k <= 3; ++k) {
    robot->update_targets(k, k * s.dt);
    const StepRecord r = sim.step();
    ASSERT_GT(r.contacts, 0) << "step " << k;
    EXPECT_EQ(r.status, qpcc::Status::infeasible) << "step " << k;
    EXPECT_EQ(r.correction, CorrectionSource::qpcc_without_min_normal_force) << "step " << k;
    EXPECT_EQ(r.fallback_status, qpcc::Status::solved) << "step " << k;
    if (k >= 2) {
      EXPECT_GT(r.normal_force_sum, kCarried) << "step " << k;
    }
    EXPECT_LT(r.normal_force_sum, 1.0e6) << "step " << k;
  }
}

// An actuator outside its displacement course by more than its change per step (here the trunk's first
// cable at rest, 0 mm, under a course starting at 5 mm, 1 mm a step): the step's bounds
// [max(δ_min, δ_prev − Δ), min(δ_max, δ_prev + Δ)] = [5, 1] would be empty. Without contacts the QPCC
// solver then releases the bound for the step (the cable keeps its force, Result::releases); with contacts
// the held wrap grasp of robots/experiments showed every later QPCC infeasible, relaxation included. The
// course limit is relaxed instead: the cable may not lengthen beyond where it is and comes back by at most
// Δ a step, so the QPCC solves with no release.
TEST(QpccFallback, AnActuatorOutsideItsCourseIsLetBackInsteadOfMakingTheQpccInfeasible) {
  const auto robot = make_robot(RobotKind::Trunk, {});
  Scene& s = robot->scene();
  auto& cable = std::get<CableActuator>(s.actuators.front());
  ActuatorLimits limits = cable.limits();
  limits.displacement_min = 5.0;
  limits.max_displacement_change = 1.0;
  cable.set_limits(limits);
  const qpcc::PivotingSolver solver;
  Simulation sim(
      s, [](Index n) { return make_backend(BackendKind::Cpu, n); }, solver);
  double previous = 0.0;
  for (int k = 1; k <= 3; ++k) {
    robot->update_targets(k, k * s.dt);
    const StepRecord r = sim.step();
    EXPECT_EQ(r.course_recoveries, 1) << "step " << k;
    EXPECT_EQ(r.status, qpcc::Status::solved) << "step " << k;
    EXPECT_EQ(r.correction, CorrectionSource::qpcc) << "step " << k;
    EXPECT_TRUE(r.releases.empty()) << "step "
                                    << k;  // (the solver's release of a bound: the empty interval's fate)
    // δ within [δ_prev, δ_prev + Δ] up to the linearisation's error over one step (measured below 0.05 mm).
    const double delta = r.actuator_values[0];
    EXPECT_GE(delta, previous - 0.05) << "step " << k;
    EXPECT_LE(delta, previous + 1.0 + 0.05) << "step " << k;
    previous = delta;
  }
}

}  // namespace
}  // namespace qpcc_fallback_test
}  // namespace softinv::robots
