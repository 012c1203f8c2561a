/// @file test_qp.cpp
/// The dense active-set QP against a brute-force enumeration of active sets on small seeded problems,
/// KKT conditions on larger semi-definite ones, warm start, and the statuses of degenerate problems.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include <Eigen/LU>

#include "core/errors.hpp"
#include "solvers/qp.hpp"

namespace qp_test {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using softinv::qp::Active;
using softinv::qp::Status;
constexpr double kInf = std::numeric_limits<double>::infinity();
// The solver works to 1e-9 relative tolerances; problems here are O(1), so results agree to ~1e-7.
constexpr double kAgreeTol = 1e-7;

/// Random problem: H = Lᵀ L + shift I (rank `rank` + shift), bounds and rows with random finite sides.
softinv::qp::Problem random_problem(std::mt19937& rng, Index n, Index m, Index rank, double shift) {
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  softinv::qp::Problem p;
  const MatrixXd L = MatrixXd::NullaryExpr(rank, n, [&] { return N(rng); });
  p.H = L.transpose() * L + shift * MatrixXd::Identity(n, n);
  p.g = VectorXd::NullaryExpr(n, [&] { return 3.0 * N(rng); });
  p.x_lower.resize(n);
  p.x_upper.resize(n);
  for (Index j = 0; j < n; ++j) {
    p.x_lower[j] = U(rng) < 0.7 ? -U(rng) : -kInf;
    p.x_upper[j] = U(rng) < 0.7 ? U(rng) : kInf;
  }
  p.C = MatrixXd::NullaryExpr(m, n, [&] { return N(rng); });
  p.c_lower.resize(m);
  p.c_upper.resize(m);
  for (Index i = 0; i < m; ++i) {  // x = 0 is feasible only sometimes: phase 1 is exercised
    const double c = 0.3 * N(rng);
    p.c_lower[i] = U(rng) < 0.6 ? c - U(rng) : -kInf;
    p.c_upper[i] = U(rng) < 0.6 ? c + U(rng) : kInf;
    if (U(rng) < 0.15) p.c_lower[i] = p.c_upper[i] = c;
  }
  return p;
}

double violation(const softinv::qp::Problem& p, const VectorXd& x) {
  double v = 0;
  for (Index j = 0; j < x.size(); ++j) v = std::max({v, p.x_lower[j] - x[j], x[j] - p.x_upper[j]});
  const VectorXd cx = p.C * x;
  for (Index i = 0; i < cx.size(); ++i) v = std::max({v, p.c_lower[i] - cx[i], cx[i] - p.c_upper[i]});
  return v;
}

/// Global minimum by enumeration: every choice of active sides, its equality-constrained minimiser,
/// the best feasible one. Exact for positive definite H. Returns +inf when none is feasible.
double brute_force(const softinv::qp::Problem& p, VectorXd& best_x) {
  const Index n = p.H.rows(), m = p.C.rows(), total = n + m;
  MatrixXd A(total, n);
  A << MatrixXd::Identity(n, n), p.C;
  VectorXd lo(total), hi(total);
  lo << p.x_lower, p.c_lower;
  hi << p.x_upper, p.c_upper;
  double best = kInf;
  Index combos = 1;
  for (Index i = 0; i < total; ++i) combos *= 3;
  for (Index code = 0; code < combos; ++code) {
    std::vector<Index> rows;
    std::vector<double> rhs;
    bool ok = true;
    for (Index i = 0, c = code; i < total; ++i, c /= 3) {
      const double b = c % 3 == 1 ? lo[i] : (c % 3 == 2 ? hi[i] : 0.0);
      if (c % 3 == 0) continue;
      if (!std::isfinite(b) || (c % 3 == 2 && lo[i] == hi[i])) ok = false;
      rows.push_back(i);
      rhs.push_back(b);
    }
    if (!ok || static_cast<Index>(rows.size()) > n) continue;
    const auto k = static_cast<Index>(rows.size());
    MatrixXd K = MatrixXd::Zero(n + k, n + k);
    VectorXd r(n + k);
    K.topLeftCorner(n, n) = p.H;
    r.head(n) = -p.g;
    for (Index a = 0; a < k; ++a) {
      K.block(0, n + a, n, 1) = A.row(rows[a]).transpose();
      K.block(n + a, 0, 1, n) = A.row(rows[a]);
      r[n + a] = rhs[a];
    }
    Eigen::FullPivLU<MatrixXd> lu(K);
    if (lu.rank() < n + k) continue;
    const VectorXd x = lu.solve(r).head(n);
    if (violation(p, x) > 1e-10) continue;
    const double f = 0.5 * x.dot(p.H * x) + p.g.dot(x);
    if (f < best) best = f, best_x = x;
  }
  return best;
}

TEST(Qp, MatchesBruteForceOnSmallPositiveDefiniteProblems) {
  std::mt19937 rng(20190417);
  softinv::qp::Settings settings;
  softinv::qp::Workspace ws;
  int feasible = 0;
  for (int trial = 0; trial < 120; ++trial) {
    const Index n = 1 + trial % 4, m = trial % 5;
    const auto p = random_problem(rng, n, m, n, 0.1);
    VectorXd x_ref;
    const double f_ref = brute_force(p, x_ref);
    softinv::qp::Result r;
    softinv::qp::solve(p, settings, ws, r);
    if (!std::isfinite(f_ref)) {
      EXPECT_EQ(r.status, Status::infeasible) << "trial " << trial;
      continue;
    }
    ++feasible;
    ASSERT_EQ(r.status, Status::solved) << "trial " << trial;
    EXPECT_NEAR(r.objective, f_ref, kAgreeTol * (1 + std::abs(f_ref))) << "trial " << trial;
    EXPECT_LT((r.x - x_ref).lpNorm<Eigen::Infinity>(), 1e-6) << "trial " << trial;
  }
  EXPECT_GT(feasible, 60);  // the generator must exercise both outcomes
}

/// KKT: stationarity, feasibility, multiplier signs and complementarity.
void expect_kkt(const softinv::qp::Problem& p, const softinv::qp::Result& r, double tol) {
  const VectorXd res = p.H * r.x + p.g - p.C.transpose() * r.y - r.z;
  EXPECT_LT(res.lpNorm<Eigen::Infinity>(), tol * (1 + p.g.lpNorm<Eigen::Infinity>()));
  EXPECT_LT(violation(p, r.x), tol);
  const VectorXd cx = p.C * r.x;
  for (Index i = 0; i < cx.size(); ++i) {
    if (p.c_lower[i] == p.c_upper[i]) continue;
    // y > 0 only on the lower side, y < 0 only on the upper side (sign and complementarity in one)
    if (r.y[i] > tol) {
      EXPECT_NEAR(cx[i], p.c_lower[i], tol);
    }
    if (r.y[i] < -tol) {
      EXPECT_NEAR(cx[i], p.c_upper[i], tol);
    }
  }
  for (Index j = 0; j < r.x.size(); ++j) {
    if (r.z[j] > tol) {
      EXPECT_NEAR(r.x[j], p.x_lower[j], tol);
    }
    if (r.z[j] < -tol) {
      EXPECT_NEAR(r.x[j], p.x_upper[j], tol);
    }
  }
}

TEST(Qp, KktHoldsOnSemiDefiniteProblems) {
  std::mt19937 rng(7);
  softinv::qp::Workspace ws;
  int solved = 0;
  for (int trial = 0; trial < 30; ++trial) {
    auto p = random_problem(rng, 30, 20, 8, 0.0);  // rank 8 of 30: a large null space
    p.x_lower.setConstant(-2.0);                   // bounded, so no ray escapes
    p.x_upper.setConstant(2.0);
    softinv::qp::Result r;
    softinv::qp::solve(p, {}, ws, r);
    ASSERT_TRUE(r.status == Status::solved || r.status == Status::infeasible) << softinv::qp::to_string(r.status);
    EXPECT_TRUE(r.x.allFinite());
    if (r.status != Status::solved) continue;
    ++solved;
    expect_kkt(p, r, 1e-7);  // 1e-9 relative tolerances × O(10) problem scale, with margin
  }
  EXPECT_GT(solved, 5);
}

TEST(Qp, WarmStartCutsIterations) {
  std::mt19937 rng(11);
  auto p = random_problem(rng, 40, 30, 40, 0.1);
  p.c_lower = (p.c_lower.array().isFinite()).select(p.c_lower.array() - 5.0, p.c_lower);  // feasible at 0
  p.c_upper = (p.c_upper.array().isFinite()).select(p.c_upper.array() + 5.0, p.c_upper);
  p.x_lower.setConstant(-0.2);
  p.x_upper.setConstant(0.2);
  softinv::qp::Workspace ws;
  softinv::qp::Result cold;
  softinv::qp::solve(p, {}, ws, cold);
  ASSERT_EQ(cold.status, Status::solved);
  ASSERT_GT(cold.iterations, 5);
  p.g *= 1.01;  // a nearby problem, as between time steps
  softinv::qp::Result warm = cold, cold2;
  softinv::qp::solve(p, {}, ws, warm, true);
  softinv::qp::solve(p, {}, ws, cold2);
  ASSERT_EQ(warm.status, Status::solved);
  EXPECT_NEAR(warm.objective, cold2.objective, 1e-9 * std::abs(cold2.objective));
  EXPECT_LT(warm.iterations, cold2.iterations / 2);
}

// The caller's norms (row_norms, h_norm: what the QPCC keeps for all its pieces) are the ones solve()
// computes, so the iteration and the result are bitwise the same, on problems through phase 1 and not.
TEST(Qp, GivenNormsGiveTheSameIterationAsComputedOnes) {
  std::mt19937 rng(13);
  int through_phase1 = 0;
  for (int trial = 0; trial < 20; ++trial) {
    auto p = random_problem(rng, 40, 30, 40, 0.1);
    softinv::qp::Workspace ws_computed, ws_given;
    softinv::qp::Result computed, given;
    softinv::qp::solve(p, {}, ws_computed, computed);
    if (violation(p, VectorXd::Zero(40)) > 0.0) ++through_phase1;
    softinv::qp::row_inf_norms(p.C, p.row_norms);
    p.h_norm = p.H.lpNorm<Eigen::Infinity>();
    EXPECT_EQ(p.row_norms, p.C.rowwise().lpNorm<Eigen::Infinity>());
    softinv::qp::solve(p, {}, ws_given, given);
    EXPECT_EQ(given.status, computed.status);
    EXPECT_EQ(given.iterations, computed.iterations);
    EXPECT_EQ(given.x, computed.x);
  }
  EXPECT_GT(through_phase1, 5);
}

TEST(Qp, InfeasibleRowsGiveStatus) {
  softinv::qp::Problem p;
  p.H = MatrixXd::Identity(2, 2);
  p.g = VectorXd::Zero(2);
  p.x_lower = VectorXd::Constant(2, -kInf);
  p.x_upper = VectorXd::Constant(2, kInf);
  p.C.resize(2, 2);
  p.C << 1, 1, 1, 1;
  p.c_lower = Eigen::Vector2d(1, -kInf);
  p.c_upper = Eigen::Vector2d(kInf, 0);  // x0 + x1 ≥ 1 and x0 + x1 ≤ 0
  softinv::qp::Workspace ws;
  softinv::qp::Result r;
  softinv::qp::solve(p, {}, ws, r);
  EXPECT_EQ(r.status, Status::infeasible);
  EXPECT_TRUE(r.x.allFinite());
}

TEST(Qp, IndefiniteAndUnboundedGiveStatus) {
  softinv::qp::Problem p;
  p.H = Eigen::Vector2d(1.0, -1.0).asDiagonal();
  p.g = Eigen::Vector2d(0.5, 0.5);
  p.x_lower = VectorXd::Constant(2, -kInf);
  p.x_upper = VectorXd::Constant(2, kInf);
  p.C.resize(0, 2);
  p.c_lower.resize(0);
  p.c_upper.resize(0);
  softinv::qp::Workspace ws;
  softinv::qp::Result r;
  softinv::qp::solve(p, {}, ws, r);
  EXPECT_EQ(r.status, Status::indefinite);
  p.H = Eigen::Vector2d(1.0, 0.0).asDiagonal();  // semi-definite, g has a part in its null space
  softinv::qp::solve(p, {}, ws, r);
  EXPECT_EQ(r.status, Status::unbounded);
  p.x_lower[1] = -3.0;  // the ray now stops on a bound
  softinv::qp::solve(p, {}, ws, r);
  ASSERT_EQ(r.status, Status::solved);
  EXPECT_NEAR(r.x[1], -3.0, 1e-12);
  EXPECT_NEAR(r.x[0], -0.5, 1e-12);
}

TEST(Qp, DependentEqualityRowsAreSolved) {
  softinv::qp::Problem p;
  p.H = MatrixXd::Identity(3, 3);
  p.g = VectorXd::Zero(3);
  p.x_lower = VectorXd::Constant(3, -kInf);
  p.x_upper = VectorXd::Constant(3, kInf);
  p.C.resize(3, 3);
  p.C << 1, 1, 0, 2, 2, 0, 0, 0, 1;  // rows 0 and 1 are the same constraint
  p.c_lower = Eigen::Vector3d(1, 2, 1);
  p.c_upper = p.c_lower;
  softinv::qp::Workspace ws;
  softinv::qp::Result r;
  softinv::qp::solve(p, {}, ws, r);
  ASSERT_EQ(r.status, Status::solved);
  EXPECT_NEAR(r.x[0], 0.5, 1e-12);
  EXPECT_NEAR(r.x[1], 0.5, 1e-12);
  EXPECT_NEAR(r.x[2], 1.0, 1e-12);
  expect_kkt(p, r, 1e-10);
}

TEST(Qp, WrongSizesThrow) {
  softinv::qp::Problem p;
  p.H = MatrixXd::Identity(2, 2);
  p.g = VectorXd::Zero(3);
  softinv::qp::Workspace ws;
  softinv::qp::Result r;
  EXPECT_THROW(softinv::qp::solve(p, {}, ws, r), softinv::InvalidArgument);
}

}  // namespace
}  // namespace qp_test
