/// @file test_qpcc_degenerate.cpp
/// Degenerate QPCC instances: no contacts, all contacts inactive, a rank-deficient W, infeasible bounds,
/// an infeasible displacement bound (released), an indefinite Hessian, the minimum total normal force,
/// the pivot limit, the ε scaling, and bad input.

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/errors.hpp"
#include "solvers/enumerate.hpp"
#include "solvers/pivoting.hpp"
#include "solvers/random_qpcc.hpp"

namespace qpcc_degenerate_test {
namespace {

using softinv::qpcc::Index;
using softinv::qpcc::Problem;
using softinv::qpcc::Result;
using softinv::qpcc::Status;

// 1e-9 relative QP tolerances on O(1) data, with margin for the conditioning of W.
constexpr double kTol = 1e-6;

Result solve(const Problem& p, const softinv::qpcc::Settings& s = {}) {
  softinv::qpcc::Workspace ws;
  Result r;
  softinv::qpcc::PivotingSolver().solve(p, s, ws, r);
  return r;
}

softinv::qpcc::RandomProblemShape shape(Index nc) {
  softinv::qpcc::RandomProblemShape s;
  s.n_effector_rows = 4;
  s.n_actuators = 3;
  s.n_contacts = nc;
  s.contact_gap_mean = 0.3;
  return s;
}

TEST(QpccDegenerate, NoContactsIsOneQp) {
  const Problem p = softinv::qpcc::random_problem(shape(0), 5);
  const Result r = solve(p);
  ASSERT_EQ(r.status, Status::solved);
  EXPECT_EQ(r.pivots, 0);
  EXPECT_EQ(r.qp_solves, 1);
  EXPECT_TRUE(r.sticking.empty());
  EXPECT_LT(r.dual_residual, kTol);
  softinv::qpcc::Workspace ws;
  Result re;
  softinv::qpcc::EnumerateSolver().solve(p, {}, ws, re);
  EXPECT_NEAR(r.objective, re.objective, kTol * (1 + re.objective));
}

TEST(QpccDegenerate, ContactsFarAwayStayInactive) {
  auto s = shape(6);
  s.contact_gap_mean = 50.0;  // every free gap is open by far more than any reachable motion
  s.scale_energy_weight = false;  // the scaled ε would depend on the contact columns of Q
  const Problem p = softinv::qpcc::random_problem(s, 6);
  const Result r = solve(p);
  ASSERT_EQ(r.status, Status::solved);
  for (auto b : r.sticking) EXPECT_EQ(b, 0);
  EXPECT_EQ(r.lambda.tail(18).lpNorm<Eigen::Infinity>(), 0.0);
  // Same actuation as the problem without its contacts.
  Problem q = p;
  q.n_contacts = 0;
  q.W = p.W.topLeftCorner(7, 7);
  q.delta_free = p.delta_free.head(7);
  const Result rq = solve(q);
  ASSERT_EQ(rq.status, Status::solved);
  EXPECT_LT((r.lambda.head(3) - rq.lambda).lpNorm<Eigen::Infinity>(), kTol);
}

TEST(QpccDegenerate, RankDeficientWHasNoNaN) {
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    auto s = shape(5);
    s.n_dofs = 8;  // m = 22 rows on 8 DoFs: W has rank 8, the sticking rows are dependent
    const Problem p = softinv::qpcc::random_problem(s, 300 + seed);
    const Result r = solve(p);
    EXPECT_TRUE(r.lambda.allFinite()) << seed;
    EXPECT_TRUE(std::isfinite(r.objective)) << seed;
    ASSERT_NE(r.status, Status::numerical_failure) << seed;
    if (r.status != Status::solved) continue;
    for (Index i = 0; i < p.n_contacts; ++i) {
      const double dn = r.delta[7 + 3 * i];
      if (!r.sticking[static_cast<std::size_t>(i)]) {
        EXPECT_GT(dn, -kTol) << seed;
      } else {
        EXPECT_LT(r.delta.segment<3>(7 + 3 * i).lpNorm<Eigen::Infinity>(), kTol) << seed;
      }
    }
  }
}

TEST(QpccDegenerate, InconsistentForceBoundsAreInfeasible) {
  Problem p = softinv::qpcc::random_problem(shape(2), 7);
  p.actuators[1].force_min = 1.0;
  p.actuators[1].force_max = 0.5;
  const Result r = solve(p);
  EXPECT_EQ(r.status, Status::infeasible);
  EXPECT_TRUE(r.lambda.allFinite());
}

TEST(QpccDegenerate, UnreachableDisplacementIsReleased) {
  Problem p = softinv::qpcc::random_problem(shape(0), 8);
  p.actuators[0].force_min = 0.0;
  p.actuators[0].force_max = 1e-3;
  p.actuators[0].disp_min = 100.0;  // 100 mm: out of reach with 1e-3 of force
  p.actuators[0].disp_max = 200.0;
  const Result r = solve(p);
  ASSERT_EQ(r.status, Status::solved);
  ASSERT_EQ(r.releases.size(), 1U);
  EXPECT_EQ(r.releases[0].actuator, 0);
  EXPECT_EQ(r.lambda[0], r.releases[0].held_force);  // it keeps its current force (zero: no previous step)
  EXPECT_EQ(r.lambda[0], 0.0);
  softinv::qpcc::Settings strict;
  strict.release_infeasible_displacement = false;
  EXPECT_EQ(solve(p, strict).status, Status::infeasible);
}

TEST(QpccDegenerate, IndefiniteHessianGivesStatus) {
  Problem p;
  p.n_effector_rows = 1;
  p.n_actuators = 1;
  p.W = Eigen::Matrix2d(Eigen::Vector2d(1.0, -1.0).asDiagonal());  // Waa < 0: not a compliance
  p.delta_free = Eigen::Vector2d(1.0, 0.0);
  p.energy_weight = 1.0;
  p.scale_energy_weight = false;  // ε = 1 as given (scaled by ‖Q‖∞ = 0 it would vanish)
  const Result r = solve(p);
  EXPECT_EQ(r.status, Status::indefinite);
  EXPECT_TRUE(r.lambda.allFinite());
}

TEST(QpccDegenerate, MinimumTotalNormalForceIsMet) {
  auto s = shape(4);
  s.contact_gap_mean = 0.0;
  s.force_bounds = s.displacement_bounds = false;  // free actuation: the squeeze is reachable
  Problem p = softinv::qpcc::random_problem(s, 9);
  const Result free = solve(p);
  ASSERT_EQ(free.status, Status::solved);
  double total = 0;
  for (Index i = 0; i < p.n_contacts; ++i) total += free.lambda[3 + 3 * i];
  p.min_total_normal_force = total + 0.05;  // more squeeze than the unconstrained optimum gives
  softinv::qpcc::Workspace ws;
  Result re;
  softinv::qpcc::EnumerateSolver().solve(p, {}, ws, re);
  ASSERT_EQ(re.status, Status::solved) << "the generator must give a feasible instance";
  const Result r = solve(p);
  ASSERT_EQ(r.status, Status::solved);
  total = 0;
  for (Index i = 0; i < p.n_contacts; ++i) total += r.lambda[3 + 3 * i];
  EXPECT_GT(total, *p.min_total_normal_force - kTol);
  EXPECT_GE(r.objective, re.objective - kTol);
}

TEST(QpccDegenerate, PivotLimitIsReported) {
  int limited = 0;
  for (std::uint64_t seed = 0; seed < 30 && limited == 0; ++seed) {
    const Problem p = softinv::qpcc::random_problem(shape(6), 500 + seed);
    if (solve(p).pivots == 0) continue;
    softinv::qpcc::Settings s;
    s.max_pivots = 0;
    const Result r = solve(p, s);
    EXPECT_EQ(r.status, Status::local_optimum_at_pivot_limit);
    EXPECT_EQ(r.pivots, 0);
    EXPECT_TRUE(r.lambda.allFinite());
    ++limited;
  }
  EXPECT_EQ(limited, 1);  // some problem of the set needs a pivot
}

TEST(QpccDegenerate, EnergyWeightScalingIsReported) {
  Problem p = softinv::qpcc::random_problem(shape(2), 10);
  p.energy_weight = 1e-3;
  p.scale_energy_weight = false;
  EXPECT_EQ(solve(p).effective_energy_weight, 1e-3);
  p.scale_energy_weight = true;
  const auto E = p.W.block(0, 4, 4, p.n_variables());
  const double q = (E.transpose() * E).lpNorm<Eigen::Infinity>();
  const double waa = p.W.block(4, 4, 3, 3).lpNorm<Eigen::Infinity>();
  EXPECT_NEAR(solve(p).effective_energy_weight, 1e-3 * q / waa, 1e-15 * q / waa);
}

TEST(QpccDegenerate, BadInputNamesTheField) {
  Problem p = softinv::qpcc::random_problem(shape(2), 11);
  p.delta_free.resize(3);
  try {
    solve(p);
    FAIL() << "expected an InvalidArgument";
  } catch (const softinv::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("delta_free"), std::string::npos) << e.what();
  }
  Problem q = softinv::qpcc::random_problem(shape(2), 11);
  q.W(0, 1) += 1.0;
  EXPECT_THROW(solve(q), softinv::InvalidArgument);
  softinv::qpcc::Settings s;
  s.initial_actuation = softinv::qpcc::InitialActuation::given;  // without given_actuation
  EXPECT_THROW(solve(softinv::qpcc::random_problem(shape(2), 11), s), softinv::InvalidArgument);
}

}  // namespace
}  // namespace qpcc_degenerate_test
