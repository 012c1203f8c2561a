/// @file test_cholmod_backend.cpp
/// The `cpu` backend (CHOLMOD) against the `cpu-ref` reference on generated box bodies.

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "core/blas_threads.hpp"
#include "core/errors.hpp"
#include "core/random_rows.hpp"
#include "cpu/cholmod_backend.hpp"
#include "cpu/cpu_ref_backend.hpp"
#include "tests/cpu/cpu_test_support.hpp"

namespace softinv {
namespace cholmod_backend_test {
namespace {

using test::box_body;
using test::relative_error;
using test::run_backend;

constexpr double kEps = 2.220446049250313e-16;
// Both backends are backward stable; W = H A⁻¹ Hᵀ then carries an error of about cond(A)·eps relative to
// ‖W‖. The rest system matrices here have cond(A) ≲ 1e5 (mass-dominated implicit Euler), so 1e-9 is the
// issue's bound with room to spare; it still catches a wrong permutation or a dropped block (errors of O(1)).
constexpr double kEquivalenceTol = 1e-9;
// Refactorising with the same analysis must reproduce a fresh backend to rounding: same ordering, same
// arithmetic, possibly another summation order in the threaded blocks.
constexpr double kReuseTol = 1e3 * kEps;

TEST(CholmodBackend, MatchesReferenceOnBoxesWithMixedRows) {
  for (const auto& body : {box_body(60, 12, 12, 3), box_body(30, 30, 10, 2.5)}) {
    const SparseRowMatrix H = random_rows(body.mesh, 60, 11, body.fixed);
    auto ref = cpu::make_reference_backend();
    auto cpu = cpu::make_cholmod_backend();
    const auto expected = run_backend(*ref, body.A, H);
    const auto got = run_backend(*cpu, body.A, H);
    EXPECT_LT(relative_error(got.W, expected.W), kEquivalenceTol) << body.name;
    EXPECT_LT(relative_error(got.free_motion, expected.free_motion), kEquivalenceTol) << body.name;
    EXPECT_LT(relative_error(got.correction, expected.correction), kEquivalenceTol) << body.name;
  }
}

// Both numeric factorisations on CHOLMOD's analysis: the multifrontal default and cholmod_super_numeric
// (CholmodNumeric::Cholmod, kept for comparison: bench_compliance's cpu-cholmod-numeric). Each must match
// cpu-ref, and each must name the column where A stops being positive definite.
TEST(CholmodBackend, BothNumericFactorisationsMatchReference) {
  const auto body = box_body(50, 12, 10, 2.5);
  const SparseRowMatrix H = random_rows(body.mesh, 40, 13, body.fixed);
  auto ref = cpu::make_reference_backend();
  const auto expected = run_backend(*ref, body.A, H);
  for (cpu::CholmodNumeric numeric : {cpu::CholmodNumeric::Multifrontal, cpu::CholmodNumeric::Cholmod}) {
    cpu::CholmodOptions options;
    options.numeric = numeric;
    auto cpu = cpu::make_cholmod_backend(options);
    const auto got = run_backend(*cpu, body.A, H);
    const char* name = numeric == cpu::CholmodNumeric::Cholmod ? "cholmod numeric" : "multifrontal";
    EXPECT_LT(relative_error(got.W, expected.W), kEquivalenceTol) << name;
    EXPECT_LT(relative_error(got.free_motion, expected.free_motion), kEquivalenceTol) << name;
    EXPECT_LT(relative_error(got.correction, expected.correction), kEquivalenceTol) << name;
    const SparseMatrix negative_A = -body.A;
    EXPECT_THROW(cpu->factorize(negative_A), NumericalError) << name;
    Eigen::MatrixXd W;
    EXPECT_THROW(cpu->compliance(H, W), InvalidArgument) << name << ": no factor after a failed one";
  }
}

TEST(CholmodBackend, MatchesReferenceForEachRowType) {
  const auto body = box_body(40, 10, 10, 2.5);
  for (RandomRowType type : kAllRandomRowTypes) {
    const RandomRowType types[] = {type};
    const SparseRowMatrix H = random_rows(body.mesh, 30, 5, body.fixed, types);
    auto ref = cpu::make_reference_backend();
    auto cpu = cpu::make_cholmod_backend();
    EXPECT_LT(relative_error(run_backend(*cpu, body.A, H).W, run_backend(*ref, body.A, H).W), kEquivalenceTol)
        << "row type " << static_cast<int>(type);
  }
}

TEST(CholmodBackend, OrderingsAndThreadCountsAgree) {
  const auto body = box_body(50, 10, 10, 2.5);
  const SparseRowMatrix H = random_rows(body.mesh, 45, 3, body.fixed);
  auto metis = cpu::make_cholmod_backend({cpu::CholmodOrdering::Metis, 2});
  const auto expected = run_backend(*metis, body.A, H);
  for (const cpu::CholmodOptions options : {cpu::CholmodOptions{cpu::CholmodOrdering::Amd, 2},
                                            cpu::CholmodOptions{cpu::CholmodOrdering::Best, 2},
                                            cpu::CholmodOptions{cpu::CholmodOrdering::Metis, 1}}) {
    auto other = cpu::make_cholmod_backend(options);
    EXPECT_LT(relative_error(run_backend(*other, body.A, H).W, expected.W), kEquivalenceTol);
  }
}

TEST(CholmodBackend, ComplianceIsSymmetricPositiveSemiDefinite) {
  const auto body = box_body(40, 10, 10, 2.5);
  const SparseRowMatrix H = random_rows(body.mesh, 80, 21, body.fixed);
  auto cpu = cpu::make_cholmod_backend();
  const Eigen::MatrixXd W = run_backend(*cpu, body.A, H).W;
  EXPECT_EQ((W - W.transpose()).cwiseAbs().maxCoeff(), 0.0);  // both triangles come from one SYRK
  const Eigen::VectorXd eigenvalues = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(W).eigenvalues();
  // Eigenvalues of a PSD matrix computed in floating point may dip to −m·eps·‖W‖.
  EXPECT_GE(eigenvalues.minCoeff(), -static_cast<double>(W.rows()) * kEps * eigenvalues.maxCoeff());
}

TEST(CholmodBackend, ReusedFactorMatchesFreshBackend) {
  const auto body = box_body(40, 10, 10, 2.5);
  RestSystemParams stiffer;
  stiffer.young = 2000.0;
  const SparseMatrix A2 = rest_system_matrix(body.mesh, stiffer, body.fixed);
  const SparseRowMatrix H = random_rows(body.mesh, 40, 9, body.fixed);
  auto reused = cpu::make_cholmod_backend();
  run_backend(*reused, body.A, H);
  Eigen::MatrixXd W_step2, W_fresh;
  reused->factorize(A2);  // same pattern, new values: no new analysis
  reused->compliance(H, W_step2);
  auto fresh = cpu::make_cholmod_backend();
  fresh->analyze(A2);
  fresh->factorize(A2);
  fresh->compliance(H, W_fresh);
  EXPECT_LT(relative_error(W_step2, W_fresh), kReuseTol);
  EXPECT_GT(relative_error(W_step2, run_backend(*fresh, body.A, H).W), 1e-3);  // the values did change W
}

TEST(CholmodBackend, EmptyRowsGiveEmptyCompliance) {
  const auto body = box_body(20, 10, 10, 5);
  auto cpu = cpu::make_cholmod_backend();
  const auto r = run_backend(*cpu, body.A, SparseRowMatrix(0, body.A.cols()));
  EXPECT_EQ(r.W.rows(), 0);
  EXPECT_EQ(r.correction.size(), body.A.rows());
}

/// Runs `call` and checks that it throws E with every fragment in its message.
template <typename E, typename F>
void expect_error(F call, std::initializer_list<const char*> fragments) {
  try {
    call();
    ADD_FAILURE() << "no exception";
  } catch (const E& e) {
    for (const char* f : fragments) EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what();
  }
}

class BadInput : public ::testing::TestWithParam<BackendKind> {};

TEST_P(BadInput, GivesTypedErrors) {
  const auto body = box_body(20, 10, 10, 5);
  const Index n = body.A.rows();
  auto backend = make_backend(GetParam(), n);
  Eigen::VectorXd x;
  Eigen::MatrixXd W;
  expect_error<InvalidArgument>([&] { backend->factorize(body.A); }, {"expected analyze()"});
  expect_error<InvalidArgument>([&] { backend->solve(Eigen::VectorXd::Zero(n), x); }, {"expected a factorised"});
  backend->analyze(body.A);
  backend->factorize(body.A);
  expect_error<InvalidArgument>([&] { backend->solve(Eigen::VectorXd::Zero(n + 1), x); },
                                {"expected b of size", std::to_string(n).c_str()});
  expect_error<InvalidArgument>([&] { backend->compliance(SparseRowMatrix(3, n - 3), W); },
                                {"expected H with", "columns"});
  const SparseRowMatrix H = random_rows(body.mesh, 6, 1, body.fixed);
  expect_error<InvalidArgument>([&] { backend->correct(H, Eigen::VectorXd::Zero(5), x); },
                                {"expected lambda of size 6, got 5"});
  SparseMatrix nan_A = body.A;
  nan_A.valuePtr()[nan_A.nonZeros() / 2] = std::numeric_limits<double>::quiet_NaN();
  expect_error<NumericalError>([&] { backend->factorize(nan_A); }, {"finite", "nan"});
  const SparseMatrix negative_A = -body.A;
  expect_error<NumericalError>([&] { backend->factorize(negative_A); }, {"not positive definite", "column"});
  expect_error<InvalidArgument>([&] { backend->compliance(H, W); }, {"expected a factorised"});
}

INSTANTIATE_TEST_SUITE_P(CpuBackends, BadInput, ::testing::Values(BackendKind::CpuRef, BackendKind::Cpu),
                         [](const auto& param_info) { return param_info.param == BackendKind::Cpu ? "cpu" : "cpu_ref"; });

/// BLAS gets every thread only for a large factorisation outside a parallel region (inside one, the bodies
/// already take the cores).
// Two bodies side by side, one OpenMP thread each (as core/simulation.cpp runs them): the blocked solve's
// blocks are then tasks of the two-thread team, taken by whichever thread is free. Every block is computed
// by the same operations wherever it runs, so W must be bitwise the W of the same backend called alone
// (a block buffer shared by two threads, or a lost block, breaks that), and equivalent to cpu-ref.
TEST(CholmodBackend, BodiesSideBySideGiveTheSameComplianceAsAlone) {
  const test::TestBody bodies[2] = {box_body(60, 12, 12, 3), box_body(40, 20, 10, 2.5)};
  SparseRowMatrix H[2];
  std::unique_ptr<ComplianceBackend> backends[2];
  Eigen::MatrixXd alone[2], side_by_side[2];
  for (int b = 0; b < 2; ++b) {
    H[b] = random_rows(bodies[b].mesh, 150, 17 + b, bodies[b].fixed);
    ASSERT_GE(bodies[b].A.rows() * H[b].rows(), 200'000) << "too small for the threaded blocks";
    backends[b] = cpu::make_cholmod_backend({cpu::CholmodOrdering::Best, 2});
    backends[b]->analyze(bodies[b].A);
    backends[b]->factorize(bodies[b].A);
    backends[b]->compliance(H[b], alone[b]);
    auto ref = cpu::make_reference_backend();
    EXPECT_LT(relative_error(alone[b], run_backend(*ref, bodies[b].A, H[b]).W), kEquivalenceTol);
  }
  for (int repeat = 0; repeat < 5; ++repeat) {
#pragma omp parallel for num_threads(2) schedule(dynamic, 1)
    for (int b = 0; b < 2; ++b) {
      backends[b]->factorize(bodies[b].A);
      backends[b]->compliance(H[b], side_by_side[b]);
    }
    for (int b = 0; b < 2; ++b)
      EXPECT_EQ((side_by_side[b] - alone[b]).norm(), 0.0) << "body " << b << ", repeat " << repeat;
  }
}

TEST(BlasThreads, AllThreadsOnlyForLargeFactorisationsOutsideParallelRegions) {
  EXPECT_EQ(blas_threads_for(2.0 * kThreadedBlasFlops, 4, false), 4);
  EXPECT_EQ(blas_threads_for(2.0 * kThreadedBlasFlops, 4, true), 1);
  EXPECT_EQ(blas_threads_for(0.5 * kThreadedBlasFlops, 4, false), 1);
}

TEST(CholmodBackend, PatternChangeNeedsNewAnalysis) {
  const auto small = box_body(20, 10, 10, 5);
  const auto other = box_body(20, 10, 10, 2.5);
  auto cpu = cpu::make_cholmod_backend();
  cpu->analyze(small.A);
  expect_error<InvalidArgument>([&] { cpu->factorize(other.A); }, {"expected A with the analysed pattern"});
}

}  // namespace
}  // namespace cholmod_backend_test
}  // namespace softinv
