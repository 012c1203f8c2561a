/// @file test_qpcc_warm.cpp
/// Warm-started sequences of QPCCs (the time steps of a simulation): a warm start may change the path
/// of the solve, never lose a solution that a cold solve finds.

#include <gtest/gtest.h>

#include <iostream>
#include <random>
#include <string>

#include "solvers/pivoting.hpp"
#include "solvers/random_qpcc.hpp"

namespace qpcc_warm_test {
namespace {

using softinv::qpcc::Index;
using softinv::qpcc::Problem;
using softinv::qpcc::Result;
using softinv::qpcc::Status;

bool usable(Status s) { return s == Status::solved || s == Status::local_optimum_at_pivot_limit; }

/// Two time steps of a stiff, crowded contact set: a seeded QPCC with W of rank m / 2 and penetrating
/// contacts, then the same with δ_free moved by 0.05 mm (N(0, 1) × 0.05 on every row).
struct Sequence {
  Problem first, second;
};

Sequence sequence(std::uint64_t seed) {
  softinv::qpcc::RandomProblemShape s;
  s.n_effector_rows = 6 + static_cast<Index>(seed % 7);
  s.n_actuators = 2 + static_cast<Index>(seed % 7);
  s.n_contacts = 20;
  s.contact_gap_mean = -0.3;
  s.n_dofs = (s.n_effector_rows + s.n_actuators + 3 * s.n_contacts) / 2;
  Sequence q;
  q.first = softinv::qpcc::random_problem(s, 1000 + seed);
  q.second = q.first;
  std::mt19937_64 rng(77 + seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (Index i = 0; i < q.second.delta_free.size(); ++i) q.second.delta_free[i] += 0.05 * normal(rng);
  return q;
}

// Before the fix, sequences 32 and 52 (of these 60) ended `infeasible` warm though a cold solve of the
// second problem is solved: the previous step's QP working set made the first piece's phase 1 cycle at
// a degenerate vertex (52) or steered the mode repair to a least infeasible point from which it found no
// feasible mode (32). The trunk-cup robot at --size 8 (564 contact variables) failed so at steps 3 and 6.
TEST(QpccWarm, WarmStartNeverLosesWhatAColdSolveFinds) {
  const softinv::qpcc::PivotingSolver solver;
  // No wall-time budget: the outcome must not depend on the machine's speed (under ASan + UBSan on a loaded
  // 2-core Xeon, sequence 43's warm solve ran past the default 3 s and ended in Status::time_limit).
  softinv::qpcc::Settings settings;
  settings.max_time_ms = 0.0;
  int solved_cold = 0, restarts = 0;
  for (std::uint64_t seed = 0; seed < 60; ++seed) {
    const Sequence q = sequence(seed);
    softinv::qpcc::Workspace ws, fresh;
    Result previous, warm, cold;
    solver.solve(q.first, settings, ws, previous);
    solver.solve(q.second, settings, ws, warm);
    solver.solve(q.second, settings, fresh, cold);
    const std::string where = "sequence " + std::to_string(seed);
    EXPECT_EQ(cold.cold_restarts, 0) << where;
    if (usable(cold.status)) {
      ++solved_cold;
      EXPECT_TRUE(usable(warm.status)) << where << ": warm " << softinv::qpcc::to_string(warm.status);
    }
    if (warm.cold_restarts == 0) continue;
    // The restart is the cold solve itself, in the warm workspace: the same point.
    ++restarts;
    EXPECT_EQ(warm.cold_restarts, 1) << where;
    EXPECT_EQ(warm.status, cold.status) << where;
    EXPECT_EQ(warm.objective, cold.objective) << where;
    EXPECT_EQ(warm.lambda, cold.lambda) << where;
    EXPECT_EQ(warm.pivots, cold.pivots) << where;
    EXPECT_GT(warm.qp_solves, cold.qp_solves) << where;  // both attempts are counted
  }
  std::cout << "[ " << solved_cold << " of 60 second steps solved cold; " << restarts << " warm solves restarted cold ]\n";
  EXPECT_GT(solved_cold, 25);
  EXPECT_GT(restarts, 0);  // the restart path is exercised (by sequences whose second step is infeasible)
}

}  // namespace
}  // namespace qpcc_warm_test
