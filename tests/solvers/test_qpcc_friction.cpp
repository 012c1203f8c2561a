/// @file test_qpcc_friction.cpp
/// The friction variant (Problem::friction_coefficient): a contact sticks within the friction pyramid or
/// slides along ±d (its reference slip's direction) with λd = ∓μ λn. One contact by hand, where exactly one
/// mode is feasible for each μ, whichever way the reference slip points; seeded random problems, where the
/// pivoting solver's point satisfies every mode's conditions and is never below the global optimum of the
/// 4^nc pieces (EnumerateSolver); bad μ and the variants that cannot take it are refused.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "core/errors.hpp"
#include "solvers/branch_and_bound.hpp"
#include "solvers/enumerate.hpp"
#include "solvers/pivoting.hpp"
#include "solvers/random_qpcc.hpp"
#include "tests/solvers/qpcc_checks.hpp"

namespace qpcc_friction_test {
namespace {

using softinv::qpcc::Index;
using softinv::qpcc::kInactive;
using softinv::qpcc::kSliding;
using softinv::qpcc::kSlidingBack;
using softinv::qpcc::kSticking;
using softinv::qpcc::Problem;
using softinv::qpcc::Result;
using softinv::qpcc::Status;
using softinv::qpcc::Workspace;

/// One contact and one effector row on its normal: W = c I (mm/mN), the free motion penetrating by 0.5 mm
/// and slipping 1 mm along t1. Sticking needs λ = (0.5, −1, 0) / c, inside the pyramid only when μ ≥ 2.
/// Sliding has λn = 0.5 / c, λt1 = −μ λn and a slip δt1 = 1 − μ / 2, which is ≥ 0 only when μ ≤ 2. Inactive
/// leaves δn = −0.5 < 0. So for μ ≠ 2 exactly one mode is feasible, and the effector cannot change that.
Problem one_contact(std::optional<double> mu) {
  constexpr double c = 0.01;
  Problem p;
  p.n_effector_rows = 1;
  p.n_contacts = 1;
  p.W = c * Eigen::MatrixXd::Identity(4, 4);
  p.W(0, 1) = p.W(1, 0) = 0.5 * c;  // the effector row moves with the contact's normal
  p.delta_free = Eigen::Vector4d(0.0, -0.5, 1.0, 0.0);
  p.friction_coefficient = mu;
  return p;
}

Result solve(const softinv::qpcc::Solver& solver, const Problem& p) {
  Workspace ws;
  Result r;
  solver.solve(p, {}, ws, r);
  return r;
}

TEST(QpccFriction, OneContactSticksInsideThePyramidAndSlidesOutsideIt) {
  const softinv::qpcc::PivotingSolver pivoting;
  const softinv::qpcc::EnumerateSolver enumerate;
  constexpr double c = 0.01, tol = 1e-9 / c;  // λ ~ 1 / c = 100 mN; the QPs' 1e-9 relative
  for (const softinv::qpcc::Solver* solver : {static_cast<const softinv::qpcc::Solver*>(&pivoting),
                                              static_cast<const softinv::qpcc::Solver*>(&enumerate)}) {
    const std::string who = solver->name();
    // Without friction (the paper's contacts): sticking, whatever the tangential force.
    Result r = solve(*solver, one_contact(std::nullopt));
    ASSERT_EQ(r.status, Status::solved) << who;
    EXPECT_EQ(r.sticking[0], kSticking) << who;
    EXPECT_NEAR(r.lambda[1], -1.0 / c, tol) << who;
    for (const double mu : {3.0, 2.5}) {
      r = solve(*solver, one_contact(mu));
      ASSERT_EQ(r.status, Status::solved) << who << " μ " << mu;
      EXPECT_EQ(r.sticking[0], kSticking) << who << " μ " << mu;
      EXPECT_NEAR(r.lambda[0], 0.5 / c, tol) << who << " μ " << mu;
      EXPECT_NEAR(r.lambda[1], -1.0 / c, tol) << who << " μ " << mu;
      softinv::qpcc::testing::expect_feasible(one_contact(mu), r, who);
    }
    for (const double mu : {1.5, 1.0, 0.2}) {
      r = solve(*solver, one_contact(mu));
      ASSERT_EQ(r.status, Status::solved) << who << " μ " << mu;
      EXPECT_EQ(r.sticking[0], kSliding) << who << " μ " << mu;
      EXPECT_NEAR(r.lambda[0], 0.5 / c, tol) << who << " μ " << mu;
      EXPECT_NEAR(r.lambda[1], -mu * 0.5 / c, tol) << who << " μ " << mu;
      EXPECT_NEAR(r.lambda[2], 0.0, tol) << who << " μ " << mu;
      EXPECT_NEAR(r.delta[2], 1.0 - mu / 2.0, 1e-9) << who << " μ " << mu << ": the slip";
      softinv::qpcc::testing::expect_feasible(one_contact(mu), r, who);
      // The same with a reference slip against the real one: the contact slides back along d = −t1, with
      // the same forces and slip.
      Problem reversed = one_contact(mu);
      reversed.friction_slip = Eigen::Vector2d(-1.0, 0.0);
      const Result back = solve(*solver, reversed);
      ASSERT_EQ(back.status, Status::solved) << who << " μ " << mu << " reversed";
      EXPECT_EQ(back.sticking[0], kSlidingBack) << who << " μ " << mu << " reversed";
      EXPECT_NEAR(back.lambda[1], -mu * 0.5 / c, tol) << who << " μ " << mu << " reversed";
      EXPECT_NEAR(back.delta[2], 1.0 - mu / 2.0, 1e-9) << who << " μ " << mu << " reversed";
      softinv::qpcc::testing::expect_feasible(reversed, back, who + " reversed");
    }
  }
}

Problem random_problem(Index nc, std::uint64_t seed, double mu) {
  softinv::qpcc::RandomProblemShape s;
  s.n_effector_rows = 3 + static_cast<Index>(seed % 4);
  s.n_actuators = 1 + static_cast<Index>(seed % 3);
  s.n_contacts = nc;
  s.contact_gap_mean = 0.1;  // some penetrating: contacts must push
  s.tangential_scale = 0.5;  // free slips that a narrow pyramid cannot stop
  Problem p = softinv::qpcc::random_problem(s, 7300 + 100 * static_cast<std::uint64_t>(nc) + seed);
  p.friction_coefficient = mu;
  return p;
}

// The pivoting solver's point is a point of one mode's piece, so never below the global optimum over all
// 4^nc pieces (enumerate); the comparison allows the QPs' 1e-6 relative. Both are checked against every
// mode's conditions. That the pivoting solver also finds the global optimum on most instances, and uses the
// sliding mode on some, is counted so that the test fails if the variant never slides or is mostly
// suboptimal (measured: 95 of the 96 instances feasible, 88 of them solved to the global optimum, 54 with a
// sliding contact).
TEST(QpccFriction, PivotingIsFeasibleAndNeverBelowTheGlobalOptimumOnRandomProblems) {
  const softinv::qpcc::PivotingSolver pivoting;
  const softinv::qpcc::EnumerateSolver enumerate;
  int optimal = 0, with_sliding = 0, instances = 0;
  for (const double mu : {0.2, 0.6, 1.5}) {
    for (Index nc = 1; nc <= 4; ++nc) {
      for (std::uint64_t seed = 0; seed < 8; ++seed) {
        const Problem p = random_problem(nc, seed, mu);
        const std::string where =
            "μ " + std::to_string(mu) + " nc " + std::to_string(nc) + " seed " + std::to_string(seed);
        const Result best = solve(enumerate, p);
        const Result r = solve(pivoting, p);
        if (best.status != Status::solved) {
          EXPECT_NE(r.status, Status::solved) << where << ": enumerate proves no piece feasible";
          continue;
        }
        ++instances;
        softinv::qpcc::testing::expect_feasible(p, best, where + " (enumerate)");
        ASSERT_EQ(r.status, Status::solved) << where;
        softinv::qpcc::testing::expect_feasible(p, r, where + " (pivoting)");
        const double scale = std::max(1.0, std::abs(best.objective));
        EXPECT_GE(r.objective, best.objective - 1e-6 * scale) << where;
        if (r.objective <= best.objective + 1e-6 * scale) ++optimal;
        for (const auto m : r.sticking) {
          if (m == kSliding || m == kSlidingBack) {
            ++with_sliding;
            break;
          }
        }
      }
    }
  }
  EXPECT_GE(instances, 80);
  EXPECT_GE(optimal, instances * 3 / 4);
  EXPECT_GE(with_sliding, instances / 4);
}

TEST(QpccFriction, WarmStartAcrossStepsKeepsTheModesFeasible) {
  // The same problem solved twice in one workspace: the second, warm, solve starts from the first's modes
  // (sliding ones included) and ends where a cold one does.
  const softinv::qpcc::PivotingSolver pivoting;
  for (std::uint64_t seed = 0; seed < 6; ++seed) {
    const Problem p = random_problem(4, seed, 0.4);
    Workspace ws;
    Result first, second;
    pivoting.solve(p, {}, ws, first);
    if (first.status != Status::solved) continue;
    pivoting.solve(p, {}, ws, second);
    ASSERT_EQ(second.status, Status::solved) << "seed " << seed;
    softinv::qpcc::testing::expect_feasible(p, second, "warm seed " + std::to_string(seed));
    EXPECT_LE(second.objective, first.objective + 1e-6 * std::max(1.0, std::abs(first.objective)))
        << "seed " << seed;
  }
}

// Without the sliding modes (Problem::friction_sliding = false) a contact sticks within the pyramid or is
// inactive: the one contact above is then infeasible for μ < 2 (proved by enumerate and branch and bound) and
// sticks for μ > 2; on random problems branch and bound's optimum equals enumerate's, and the pivoting point
// is never below it (measured: 13 of the 24 feasible).
TEST(QpccFriction, WithoutSlidingAContactSticksInsideThePyramidOrNot) {
  const softinv::qpcc::PivotingSolver pivoting;
  const softinv::qpcc::EnumerateSolver enumerate;
  const softinv::qpcc::BranchAndBoundSolver bnb;
  for (const double mu : {1.0, 3.0}) {
    Problem p = one_contact(mu);
    p.friction_sliding = false;
    for (const softinv::qpcc::Solver* solver : {static_cast<const softinv::qpcc::Solver*>(&pivoting),
                                                static_cast<const softinv::qpcc::Solver*>(&enumerate),
                                                static_cast<const softinv::qpcc::Solver*>(&bnb)}) {
      const Result r = solve(*solver, p);
      if (mu < 2.0) {
        EXPECT_EQ(r.status, Status::infeasible) << solver->name() << " μ " << mu;
      } else {
        ASSERT_EQ(r.status, Status::solved) << solver->name() << " μ " << mu;
        EXPECT_EQ(r.sticking[0], kSticking) << solver->name();
      }
    }
  }
  int compared = 0;
  for (Index nc = 1; nc <= 4; ++nc) {
    for (std::uint64_t seed = 0; seed < 6; ++seed) {
      Problem p = random_problem(nc, seed, 0.6);
      p.friction_sliding = false;
      const std::string where = "nc " + std::to_string(nc) + " seed " + std::to_string(seed);
      const Result best = solve(enumerate, p);
      const Result proof = solve(bnb, p);
      const Result r = solve(pivoting, p);
      EXPECT_EQ(proof.status == Status::solved, best.status == Status::solved) << where;
      if (best.status != Status::solved || proof.status != Status::solved) continue;
      ++compared;
      softinv::qpcc::testing::expect_feasible(p, best, where + " (enumerate)");
      softinv::qpcc::testing::expect_feasible(p, proof, where + " (branch and bound)");
      const double scale = std::max(1.0, std::abs(best.objective));
      EXPECT_NEAR(proof.objective, best.objective, 1e-6 * scale) << where;
      if (r.status == Status::solved) {
        softinv::qpcc::testing::expect_feasible(p, r, where + " (pivoting)");
        EXPECT_GE(r.objective, best.objective - 1e-6 * scale) << where;
      }
    }
  }
  EXPECT_GE(compared, 12);
}

TEST(QpccFriction, BadCoefficientsAndUnsupportedVariantsAreRefused) {
  const softinv::qpcc::PivotingSolver pivoting;
  for (const double mu :
       {0.0, -0.5, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    Workspace ws;
    Result r;
    try {
      pivoting.solve(one_contact(mu), {}, ws, r);
      ADD_FAILURE() << "μ " << mu << " accepted";
    } catch (const softinv::InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find("friction_coefficient: expected a finite μ > 0"),
                std::string::npos)
          << e.what();
    }
  }
  Workspace ws;
  Result r;
  try {
    softinv::qpcc::BranchAndBoundSolver().solve(one_contact(1.0), {}, ws, r);
    ADD_FAILURE() << "branch and bound accepted friction";
  } catch (const softinv::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("friction_sliding: expected false"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace qpcc_friction_test
