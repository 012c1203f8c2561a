/// @file test_gpu_backends.cpp
/// gpu-sparse, gpu-dense, gpu-multifrontal and (when built with cuDSS) gpu-cudss against cpu-ref, W's
/// invariants, factor reuse, and bad input. Every test that needs a device skips where none is found (this is
/// the case in CI); the no-device path is tested there.

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "core/gpu_backends.hpp"
#include "tests/gpu/gpu_test_support.hpp"

namespace softinv::gpu_test {
namespace gpu_backends_test {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
/// Equivalence to cpu-ref: two different Cholesky factorisations (orderings, supernodes vs. simplicial LDLᵀ)
/// agree to about cond(A)·eps; the system matrices here have cond(A) up to ~1e5, so 4e6·eps ≈ 8.9e-10 leaves
/// room and stays under the bound of 1e-9 on W.
constexpr double kEquivalenceTol = 4.0e6 * kEps;
/// W = Yᵀ Y is PSD: its smallest eigenvalue may be negative only by rounding, ~m·eps·‖W‖ (m ≤ 128 here).
constexpr double kPsdTol = 1.0e3 * kEps;
/// A refactorisation of the same matrix on the same backend repeats the same operations: results agree to a
/// few ulps (cuSPARSE / cuBLAS kernels may reorder reductions between calls).
constexpr double kReuseTol = 1.0e3 * kEps;

constexpr Index kRows = 60;  // m > 32: the SpSM block is padded to 64 columns

#define SOFTINV_SKIP_WITHOUT_DEVICE()                      \
  do {                                                     \
    std::string why;                                       \
    if (!gpu::device_available(&why)) GTEST_SKIP() << why; \
  } while (false)

std::unique_ptr<ComplianceBackend> make_gpu(BackendKind kind) {
  switch (kind) {
    case BackendKind::GpuSparse: return gpu::make_sparse_backend();
    case BackendKind::GpuCudss: return gpu::make_cudss_backend();
    case BackendKind::GpuMultifrontal:
      return gpu::make_multifrontal_backend();
    default: return gpu::make_dense_backend();
  }
}

/// The GPU backends of this build: gpu-cudss only where cuDSS was found at configure time.
std::vector<BackendKind> gpu_kinds() {
  std::vector<BackendKind> kinds{BackendKind::GpuSparse, BackendKind::GpuDense, BackendKind::GpuMultifrontal};
  if (gpu::cudss_compiled()) kinds.push_back(BackendKind::GpuCudss);
  return kinds;
}

/// The test bodies: the shared meshes found, and three generated boxes (the last one's top front has 450
/// rows: gpu-multifrontal factorises it with cuSOLVER and cuBLAS, not in shared memory).
std::vector<Body> bodies() {
  std::vector<Body> all;
  for (const char* name : {"trunk", "wheel", "bar"})
    if (auto body = shared_body(name)) all.push_back(std::move(*body));
  all.push_back(box_body(8, 3, 3, 5.0));
  all.push_back(box_body(12, 5, 4, 4.0));
  all.push_back(box_body(20, 6, 6, 3.0));
  return all;
}

SparseRowMatrix rows_for(const Body& body, Index m, std::uint64_t seed) {
  return random_rows(body.mesh, m, seed, body.fixed);
}

void expect_equivalent_to_reference(const std::function<std::unique_ptr<ComplianceBackend>()>& make) {
  const std::vector<Body> all = bodies();
  ASSERT_GE(all.size(), 2U);
  std::uint64_t seed = 11;
  for (const Body& body : all) {
    SCOPED_TRACE(body.name + ", " + std::to_string(body.A.rows()) + " DoFs");
    const SparseRowMatrix H = rows_for(body, kRows, ++seed);
    auto reference = make_backend(BackendKind::CpuRef);
    auto backend = make();
    reference->analyze(body.A);
    backend->analyze(body.A);
    const Result expected = run_step(*reference, body.A, H, static_cast<unsigned>(seed));
    const Result got = run_step(*backend, body.A, H, static_cast<unsigned>(seed));
    ASSERT_EQ(got.W.rows(), kRows);
    ASSERT_EQ(got.W.cols(), kRows);
    EXPECT_LT(relative_error(got.W, expected.W), kEquivalenceTol);
    EXPECT_LT(relative_error(got.free_motion, expected.free_motion), kEquivalenceTol);
    EXPECT_LT(relative_error(got.correction, expected.correction), kEquivalenceTol);
  }
}

void expect_equivalent_to_reference(BackendKind kind) {
  expect_equivalent_to_reference([kind] { return make_gpu(kind); });
}

TEST(GpuBackends, SparseIsEquivalentToReference) {
  SOFTINV_SKIP_WITHOUT_DEVICE();
  expect_equivalent_to_reference(BackendKind::GpuSparse);
}

TEST(GpuBackends, DenseIsEquivalentToReference) {
  SOFTINV_SKIP_WITHOUT_DEVICE();
  expect_equivalent_to_reference(BackendKind::GpuDense);
}

TEST(GpuBackends, CudssIsEquivalentToReference) {
  SOFTINV_SKIP_WITHOUT_DEVICE();
  if (!gpu::cudss_compiled()) GTEST_SKIP() << "built without cuDSS (SOFTINV_CUDSS)";
  expect_equivalent_to_reference(BackendKind::GpuCudss);
}

TEST(GpuBackends, MultifrontalIsEquivalentToReference) {
  SOFTINV_SKIP_WITHOUT_DEVICE();
  expect_equivalent_to_reference(BackendKind::GpuMultifrontal);
}

/// Fronts above 24 rows (most of every body's fronts) go to the large fronts' path: factorised by panels
/// of 32 columns (the default), of 7 (a width that divides no front evenly, many panels a front) and of
/// 1, or by cuSOLVER potrf and cuBLAS trsm (0), or the two by width; then cuBLAS syrk, and in the solves the
/// large fronts' batched kernels.
TEST(GpuBackends, MultifrontalLibraryPathIsEquivalentToReference) {
  SOFTINV_SKIP_WITHOUT_DEVICE();
  for (const int panel : {32, 7, 1, 0}) {
    SCOPED_TRACE("panel_cols " + std::to_string(panel));
    gpu::MultifrontalOptions options;
    options.small_front_rows = 24;
    options.panel_cols = panel;
    options.panel_max_front_cols = 1 << 30;  // every large front
    expect_equivalent_to_reference([options] { return gpu::make_multifrontal_backend(options); });
  }
  SCOPED_TRACE("fronts of up to 40 columns by panels, wider ones by cuSOLVER, in one factorisation");
  gpu::MultifrontalOptions mixed;
  mixed.small_front_rows = 24;
  mixed.panel_max_front_cols = 40;
  expect_equivalent_to_reference([mixed] { return gpu::make_multifrontal_backend(mixed); });
}

/// The forward solves' diagonal blocks wider than 40 columns by cuBLAS trsm, the others by the batched
/// kernel (both on one level, the side streams forked), then every one by cuBLAS (0).
TEST(GpuBackends, MultifrontalWideFrontsAreEquivalentToReference) {
  SOFTINV_SKIP_WITHOUT_DEVICE();
  for (const int cols : {40, 0}) {
    SCOPED_TRACE("fused_solve_cols " + std::to_string(cols));
    gpu::MultifrontalOptions options;
    options.small_front_rows = 24;
    options.fused_solve_cols = cols;
    expect_equivalent_to_reference([options] { return gpu::make_multifrontal_backend(options); });
  }
}

/// The least-fill ordering (the default before 2026-12-22's device run): AMD's chain of single fronts on
/// the shared trunk where the default takes METIS's tree, the same kernels on another tree.
TEST(GpuBackends, MultifrontalLeastFillOrderingIsEquivalentToReference) {
  SOFTINV_SKIP_WITHOUT_DEVICE();
  gpu::MultifrontalOptions options;
  options.ordering = gpu::MultifrontalOrdering::LeastFill;
  expect_equivalent_to_reference([options] { return gpu::make_multifrontal_backend(options); });
}

/// Every forward launch with 16 right-hand sides a block (spread off), and every one with 4 (spread on
/// whatever the launch's size): the kernels' chunk is a parameter, and both ends of its range give W.
TEST(GpuBackends, MultifrontalRightHandSideChunksAreEquivalentToReference) {
  SOFTINV_SKIP_WITHOUT_DEVICE();
  for (const int spread : {0, 1 << 30}) {
    SCOPED_TRACE("spread_below_blocks " + std::to_string(spread));
    gpu::MultifrontalOptions options;
    options.spread_below_blocks = spread;
    expect_equivalent_to_reference([options] { return gpu::make_multifrontal_backend(options); });
  }
}

/// A box of 20,787 DoFs (the benchmark's 20k box is 19,404), whose top fronts reach hundreds of columns:
/// the size at which a racy first version of the panel kernel passed every smaller test but reported "not
/// positive definite" in some benchmark runs. Five factorisations on one backend, each checked against
/// cpu-ref, so that a race has several chances to show; and the same with every large front by panels.
TEST(GpuBackends, MultifrontalLargeBoxIsEquivalentToReference) {
  SOFTINV_SKIP_WITHOUT_DEVICE();
  const Body body = box_body(40, 12, 12, 3.0);
  ASSERT_GT(body.A.rows(), 20000);
  const SparseRowMatrix H = rows_for(body, 100, 77);
  auto reference = make_backend(BackendKind::CpuRef);
  reference->analyze(body.A);
  const Result expected = run_step(*reference, body.A, H, 77);
  gpu::MultifrontalOptions all_panels;
  all_panels.panel_max_front_cols = 1 << 30;
  for (const gpu::MultifrontalOptions& options : {gpu::MultifrontalOptions{}, all_panels}) {
    SCOPED_TRACE("panel_max_front_cols " + std::to_string(options.panel_max_front_cols));
    auto backend = gpu::make_multifrontal_backend(options);
    backend->analyze(body.A);
    for (int repeat = 0; repeat < 5; ++repeat) {
      SCOPED_TRACE("factorisation " + std::to_string(repeat));
      const Result got = run_step(*backend, body.A, H, 77);
      EXPECT_LT(relative_error(got.W, expected.W), kEquivalenceTol);
      EXPECT_LT(relative_error(got.free_motion, expected.free_motion), kEquivalenceTol);
      EXPECT_LT(relative_error(got.correction, expected.correction), kEquivalenceTol);
    }
  }
}

TEST(GpuBackends, MultifrontalOptionsOutOfRangeAreRefused) {
  if (!gpu::compiled()) GTEST_SKIP() << "built without CUDA: the stub refuses every option set alike";
  using Options = gpu::MultifrontalOptions;
  for (int Options::*field : {&Options::small_front_rows, &Options::fused_solve_cols, &Options::panel_cols,
                              &Options::panel_max_front_cols, &Options::spread_below_blocks}) {
    Options negative;
    negative.*field = -1;
    EXPECT_THROW(gpu::make_multifrontal_backend(negative), InvalidArgument);  // checked before the device
  }
  SOFTINV_SKIP_WITHOUT_DEVICE();
  gpu::MultifrontalOptions too_large;
  too_large.small_front_rows = 100000;  // no block's shared memory holds 100,000 rows
  try {
    gpu::make_multifrontal_backend(too_large);
    ADD_FAILURE() << "small_front_rows 100000 was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("got 100000"), std::string::npos) << e.what();
  }
  gpu::MultifrontalOptions too_wide;
  too_wide.fused_solve_cols = 100000;  // nor 16 right-hand sides of a 100,000-column block
  try {
    gpu::make_multifrontal_backend(too_wide);
    ADD_FAILURE() << "fused_solve_cols 100000 was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("fused_solve_cols: expected 0.."), std::string::npos) << e.what();
  }
}

TEST(GpuBackends, ComplianceIsSymmetricPositiveSemidefinite) {
  SOFTINV_SKIP_WITHOUT_DEVICE();
  const Body body = box_body(10, 4, 4, 4.0);
  for (const BackendKind kind : gpu_kinds()) {
    SCOPED_TRACE(std::string(backend_kind_name(kind)));
    auto backend = make_gpu(kind);
    backend->analyze(body.A);
    // 100 rows on 75 nodes' worth of effectors and contacts: rank-deficient W is allowed, negative is not.
    const Result r = run_step(*backend, body.A, rows_for(body, 100, 5), 5);
    EXPECT_EQ((r.W - r.W.transpose()).norm(), 0.0);  // one SYRK triangle, or (G + Gᵀ) / 2 for gpu-cudss
    const Eigen::VectorXd eig = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(r.W).eigenvalues();
    EXPECT_GE(eig.minCoeff(), -kPsdTol * eig.cwiseAbs().maxCoeff());
    EXPECT_GT(eig.maxCoeff(), 0.0);
  }
}

/// Several steps on one analysis: new values (another Young's modulus, same pattern) and a changing number of
/// rows (40, 70, 40: the padded SpSM block goes 64 → 96 → 64) give what a fresh backend gives.
TEST(GpuBackends, FactorReuseAcrossStepsMatchesFreshBackend) {
  SOFTINV_SKIP_WITHOUT_DEVICE();
  const Body body = box_body(10, 4, 3, 4.0);
  RestSystemParams stiffer;
  stiffer.young = 2000.0;
  const SparseMatrix A2 = rest_system_matrix(body.mesh, stiffer, body.fixed);
  ASSERT_EQ(A2.nonZeros(), body.A.nonZeros());
  const SparseMatrix* steps[] = {&body.A, &A2, &body.A};
  const Index rows[] = {40, 70, 40};
  for (const BackendKind kind : gpu_kinds()) {
    SCOPED_TRACE(std::string(backend_kind_name(kind)));
    auto reused = make_gpu(kind);
    reused->analyze(body.A);
    for (int step = 0; step < 3; ++step) {
      SCOPED_TRACE("step " + std::to_string(step));
      const SparseRowMatrix H = rows_for(body, rows[step], 100 + static_cast<std::uint64_t>(step));
      auto fresh = make_gpu(kind);
      fresh->analyze(*steps[step]);
      const Result expected = run_step(*fresh, *steps[step], H, 3);
      const Result got = run_step(*reused, *steps[step], H, 3);
      EXPECT_LT(relative_error(got.W, expected.W), kReuseTol);
      EXPECT_LT(relative_error(got.free_motion, expected.free_motion), kReuseTol);
      EXPECT_LT(relative_error(got.correction, expected.correction), kReuseTol);
    }
  }
}

TEST(GpuBackends, NoRowsGiveEmptyCompliance) {
  SOFTINV_SKIP_WITHOUT_DEVICE();
  const Body body = box_body(4, 2, 2, 5.0);
  for (const BackendKind kind : gpu_kinds()) {
    auto backend = make_gpu(kind);
    backend->analyze(body.A);
    backend->factorize(body.A);
    Eigen::MatrixXd W = Eigen::MatrixXd::Ones(3, 3);
    backend->compliance(SparseRowMatrix(0, body.A.rows()), W);
    EXPECT_EQ(W.size(), 0);
  }
}

TEST(GpuBackends, IndefiniteMatrixThrowsNumericalError) {
  SOFTINV_SKIP_WITHOUT_DEVICE();
  const Body body = box_body(4, 2, 2, 5.0);
  const SparseMatrix negated = -body.A;
  for (const BackendKind kind : gpu_kinds()) {
    auto backend = make_gpu(kind);
    backend->analyze(negated);
    EXPECT_THROW(backend->factorize(negated), NumericalError) << backend_kind_name(kind);
  }
}

TEST(GpuBackends, NonFiniteMatrixThrowsNumericalError) {
  SOFTINV_SKIP_WITHOUT_DEVICE();
  const Body body = box_body(4, 2, 2, 5.0);
  SparseMatrix bad = body.A;
  bad.valuePtr()[bad.nonZeros() / 2] = std::numeric_limits<double>::quiet_NaN();
  for (const BackendKind kind : gpu_kinds()) {
    auto backend = make_gpu(kind);
    backend->analyze(bad);
    EXPECT_THROW(backend->factorize(bad), NumericalError) << backend_kind_name(kind);
  }
}

/// Every front of more than one row on the large fronts' path (small_front_rows 1), so that the first bad
/// pivot is met by the panel kernels (32, 7) or by cuSOLVER potrf (0): each reports it, and the backend
/// then factorises a good matrix of the same pattern.
TEST(GpuBackends, MultifrontalLargeFrontsReportABadPivot) {
  SOFTINV_SKIP_WITHOUT_DEVICE();
  const Body body = box_body(6, 3, 3, 5.0);
  SparseMatrix bad_pivot = body.A;  // one DoF's stiffness negative: a pivot somewhere inside the elimination
  const Index mid = bad_pivot.rows() / 2;
  bad_pivot.coeffRef(mid, mid) = -1e6 * std::abs(bad_pivot.coeff(mid, mid));
  const SparseMatrix bad = bad_pivot;
  const SparseMatrix negated = -body.A;  // the first pivot
  for (const int panel : {32, 7, 0}) {
    SCOPED_TRACE("panel_cols " + std::to_string(panel));
    gpu::MultifrontalOptions options;
    options.small_front_rows = 1;
    options.panel_cols = panel;
    options.panel_max_front_cols = 1 << 30;
    for (const SparseMatrix* A : {&negated, &bad}) {
      auto backend = gpu::make_multifrontal_backend(options);
      backend->analyze(*A);
      EXPECT_THROW(backend->factorize(*A), NumericalError);
      backend->factorize(body.A);  // and then a good matrix of the same pattern factorises
    }
  }
}

TEST(GpuBackends, BadArgumentsThrowInvalidArgument) {
  SOFTINV_SKIP_WITHOUT_DEVICE();
  const Body body = box_body(4, 2, 2, 5.0);
  const Index n = body.A.rows();
  for (const BackendKind kind : gpu_kinds()) {
    SCOPED_TRACE(std::string(backend_kind_name(kind)));
    auto backend = make_gpu(kind);
    EXPECT_THROW(backend->factorize(body.A), InvalidArgument);  // before analyze
    EXPECT_THROW(backend->analyze(SparseMatrix(3, 4)), InvalidArgument);
    backend->analyze(body.A);
    Eigen::VectorXd x;
    EXPECT_THROW(backend->solve(Eigen::VectorXd::Ones(n), x), InvalidArgument);  // before factorize
    backend->factorize(body.A);
    EXPECT_THROW(backend->solve(Eigen::VectorXd::Ones(n + 1), x), InvalidArgument);
    Eigen::MatrixXd W;
    EXPECT_THROW(backend->compliance(SparseRowMatrix(5, n + 3), W), InvalidArgument);
    EXPECT_THROW(backend->correct(rows_for(body, 6, 1), Eigen::VectorXd::Ones(5), x), InvalidArgument);
    const SparseMatrix other = box_body(5, 2, 2, 5.0).A;
    EXPECT_THROW(backend->factorize(other), InvalidArgument);  // not the analysed pattern
  }
}

TEST(GpuBackends, DeviceQueriesAgree) {
  std::string why;
  if (!gpu::compiled()) {  // a build without CUDA (e.g. the sanitizer build): the stub's contract
    EXPECT_FALSE(gpu::device_available(&why));
    EXPECT_NE(why.find("SOFTINV_CUDA"), std::string::npos) << why;
    EXPECT_THROW(gpu::make_sparse_backend(), NotCompiledError);
    EXPECT_THROW(gpu::make_dense_backend(), NotCompiledError);
    EXPECT_FALSE(gpu::cudss_compiled());
    EXPECT_THROW(gpu::make_cudss_backend(), NotCompiledError);
    EXPECT_THROW(gpu::make_multifrontal_backend(), NotCompiledError);
    return;
  }
  const bool available = gpu::device_available(&why);
  EXPECT_FALSE(gpu::device_description().empty());
  if (available) {
    EXPECT_NO_THROW(gpu::make_sparse_backend());
  } else {
    EXPECT_FALSE(why.empty());
    EXPECT_THROW(gpu::make_sparse_backend(), NoDeviceError);
    EXPECT_THROW(gpu::make_dense_backend(), NoDeviceError);
    EXPECT_THROW(gpu::make_multifrontal_backend(), NoDeviceError);
  }
  if (!gpu::cudss_compiled()) {
    EXPECT_THROW(gpu::make_cudss_backend(), NotCompiledError);
  } else if (!available) {
    EXPECT_THROW(gpu::make_cudss_backend(), NoDeviceError);
  }
}

// Options out of cuDSS's ranges are refused before any device or library call, so with or without a GPU.
TEST(GpuBackends, CudssOptionsOutOfRangeAreRefused) {
  if (!gpu::compiled()) GTEST_SKIP() << "built without CUDA: the stub refuses every option set alike";
  gpu::CudssOptions bad_alg;
  bad_alg.factorization_alg = 7;
  try {
    gpu::make_cudss_backend(bad_alg);
    ADD_FAILURE() << "factorization_alg 7 was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("expected 0..5, got 7"), std::string::npos) << e.what();
  }
  gpu::CudssOptions bad_levels;
  bad_levels.nd_nlevels = -1;
  EXPECT_THROW(gpu::make_cudss_backend(bad_levels), InvalidArgument);
  gpu::CudssOptions negative;
  negative.reordering_alg = -1;
  EXPECT_THROW(gpu::make_cudss_backend(negative), InvalidArgument);
}

}  // namespace
}  // namespace gpu_backends_test
}  // namespace softinv::gpu_test
