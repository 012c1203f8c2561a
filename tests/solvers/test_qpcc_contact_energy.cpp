/// @file test_qpcc_contact_energy.cpp
/// The contact-work variant (Problem::contact_energy_weight, ½ ε_c λcᵀ Wcc λc): at the global optimum
/// (EnumerateSolver) the contact work never grows with ε_c, the reported objective includes the term, and the
/// pivoting solver stays feasible with it; bad ε_c is rejected.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "core/errors.hpp"
#include "solvers/enumerate.hpp"
#include "solvers/pivoting.hpp"
#include "solvers/random_qpcc.hpp"

namespace qpcc_contact_energy_test {
namespace {

using softinv::qpcc::Index;
using softinv::qpcc::Problem;
using softinv::qpcc::Result;
using softinv::qpcc::Status;

/// λcᵀ Wcc λc, the contact work (twice it), mN·mm.
double contact_work(const Problem& p, const Result& r) {
  const Index ne = p.n_effector_rows, na = p.n_actuators, nc3 = 3 * p.n_contacts;
  const auto lc = r.lambda.tail(nc3);
  return lc.dot(p.W.block(ne + na, ne + na, nc3, nc3) * lc);
}

/// f recomputed from λ: ½ Σ δe² + ½ ε λaᵀ Waa λa + ½ ε_c λcᵀ Wcc λc, with the weights as used.
double objective(const Problem& p, const Result& r) {
  const Index ne = p.n_effector_rows, na = p.n_actuators;
  const auto la = r.lambda.head(na);
  return 0.5 * r.delta.head(ne).squaredNorm() +
         0.5 * r.effective_energy_weight * la.dot(p.W.block(ne, ne, na, na) * la) +
         0.5 * softinv::qpcc::effective_contact_energy_weight(p) * contact_work(p, r);
}

Problem random_problem(Index nc, std::uint64_t seed) {
  softinv::qpcc::RandomProblemShape s;
  s.n_effector_rows = 3 + static_cast<Index>(seed % 4);
  s.n_actuators = 1 + static_cast<Index>(seed % 3);
  s.n_contacts = nc;
  s.contact_gap_mean = 0.1;  // some penetrating: contacts must push
  return softinv::qpcc::random_problem(s, 9100 + 100 * static_cast<std::uint64_t>(nc) + seed);
}

// For global minimisers x1, x2 of f + ε1 g and f + ε2 g (ε2 > ε1) over one feasible set, adding the two
// optimality inequalities gives (ε2 − ε1)(g(x2) − g(x1)) ≤ 0. Enumerate solves every mode's QP to about 1e-9
// relative: the comparison allows 1e-6 relative.
TEST(QpccContactEnergy, ContactWorkNeverGrowsWithTheWeightAtTheGlobalOptimum) {
  const softinv::qpcc::EnumerateSolver enumerate;
  int strictly_smaller = 0;
  for (Index nc = 1; nc <= 5; ++nc) {
    for (std::uint64_t seed = 0; seed < 6; ++seed) {
      Problem p = random_problem(nc, seed);
      double previous = std::numeric_limits<double>::infinity();
      for (const double eps_c : {0.0, 1e-3, 1e-2, 1e-1, 1.0}) {
        p.contact_energy_weight = eps_c;
        softinv::qpcc::Workspace ws;
        Result r;
        enumerate.solve(p, {}, ws, r);
        const std::string where =
            "nc " + std::to_string(nc) + " seed " + std::to_string(seed) + " eps_c " + std::to_string(eps_c);
        ASSERT_EQ(r.status, Status::solved) << where;
        EXPECT_NEAR(r.objective, objective(p, r), 1e-9 * (1.0 + std::abs(r.objective))) << where;
        const double work = contact_work(p, r);
        EXPECT_LE(work, previous + 1e-6 * (1.0 + previous)) << where;
        if (work < previous * (1.0 - 1e-3)) ++strictly_smaller;
        previous = work;
      }
    }
  }
  EXPECT_GT(strictly_smaller, 10);  // the term does act on most problems (not a check that holds vacuously)
}

TEST(QpccContactEnergy, PivotingStaysFeasibleAndStationaryWithTheTerm) {
  const softinv::qpcc::PivotingSolver pivoting;
  for (Index nc = 1; nc <= 8; ++nc) {
    for (std::uint64_t seed = 0; seed < 6; ++seed) {
      Problem p = random_problem(nc, seed);
      p.contact_energy_weight = 1e-2;
      softinv::qpcc::Workspace ws;
      Result r;
      pivoting.solve(p, {}, ws, r);
      const std::string where = "nc " + std::to_string(nc) + " seed " + std::to_string(seed);
      ASSERT_EQ(r.status, Status::solved) << where;
      EXPECT_LT(r.primal_residual, 1e-8 * (1.0 + r.lambda.lpNorm<Eigen::Infinity>())) << where;
      EXPECT_LT(r.dual_residual, 1e-8 * (1.0 + std::abs(r.objective))) << where;
      EXPECT_NEAR(r.objective, objective(p, r), 1e-9 * (1.0 + std::abs(r.objective))) << where;
    }
  }
}

TEST(QpccContactEnergy, NegativeOrNonFiniteWeightIsRejected) {
  Problem p = random_problem(2, 0);
  for (const double bad :
       {-1e-3, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    p.contact_energy_weight = bad;
    EXPECT_THROW(softinv::qpcc::validate(p), softinv::InvalidArgument) << bad;
  }
}

}  // namespace
}  // namespace qpcc_contact_energy_test
