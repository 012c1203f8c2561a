/// @file test_qp_cycling.cpp
/// A QP piece with a degenerate vertex, where choosing the most violated multiplier to drop cycles.

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "solvers/qp.hpp"
#include "solvers/qpcc_piece.hpp"
#include "solvers/random_qpcc.hpp"

namespace qp_cycling_test {
namespace {

using softinv::qpcc::Index;

// A seeded random QPCC (W of rank 37 for 74 rows, contacts penetrating by 0.3 mm on average) and one of
// its contact modes. Its piece (65 free variables, 66 rows) is infeasible; a cold solve's phase 1 reaches
// a vertex on more constraints than variables, where the most-violated-multiplier rule went round the
// same working sets until the safety cap (1,410 iterations, status iteration_limit), so the QPCC repair
// could not rank this mode. With Bland's rule at degenerate points it ends infeasible in 28 iterations.
TEST(QpCycling, DegenerateInfeasiblePieceEndsBeforeTheCap) {
  softinv::qpcc::RandomProblemShape shape;
  shape.n_effector_rows = 9;
  shape.n_actuators = 5;
  shape.n_contacts = 20;
  shape.contact_gap_mean = -0.3;
  shape.n_dofs = 37;
  const softinv::qpcc::Problem p = softinv::qpcc::random_problem(shape, 1003);
  softinv::qpcc::Workspace ws;
  softinv::qpcc::prepare_pieces(p, ws);
  std::vector<std::uint8_t> modes;
  for (const char c : std::string("10010001111000100100")) modes.push_back(c == '1' ? 1 : 0);
  softinv::qpcc::set_contact_modes(p, modes, ws);
  const Index n = ws.qp.H.rows(), m = ws.qp.C.rows();
  const int cap = static_cast<int>(10 * (n + m) + 100);

  softinv::qp::Result cold;
  softinv::qp::solve(ws.qp, {}, ws.qp_workspace, cold, false);
  EXPECT_EQ(cold.status, softinv::qp::Status::infeasible) << softinv::qp::to_string(cold.status);
  EXPECT_LT(cold.iterations, cap / 10);
  EXPECT_GT(cold.primal_residual, 1e-3);  // the least infeasible point stays clearly infeasible

  // Phase 1 is a linear programme: from any start it ends at t = 0 if the piece is feasible. Random
  // starts all agree that it is not, each well before the cap.
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int k = 0; k < 5; ++k) {
    softinv::qp::Result warm;
    warm.x = Eigen::VectorXd::NullaryExpr(n, [&] { return normal(rng); });
    softinv::qp::solve(ws.qp, {}, ws.qp_workspace, warm, true);
    EXPECT_EQ(warm.status, softinv::qp::Status::infeasible) << "start " << k << ": " << softinv::qp::to_string(warm.status);
    EXPECT_LT(warm.iterations, cap / 10) << "start " << k;
  }
}

}  // namespace
}  // namespace qp_cycling_test
