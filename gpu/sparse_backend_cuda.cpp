/// @file sparse_backend_cuda.cpp
/// gpu-sparse: the sparse Cholesky factor L of P A Pᵀ (CHOLMOD supernodal, on the host) is copied to the
/// device once per step as its raw supernodal values and spread there into a lower CSR (L) and an upper CSR
/// (Lᵀ); cuSPARSE SpSM then solves L Y = P Hᵀ for all rows of H at once and cuBLAS SYRK gives W = Yᵀ Y.
/// Only the factor's values, H, W (m × m) and the vectors cross the bus; SpSM is analysed once per pattern
/// (and per padded column count) and refreshed by cusparseSpSM_updateMatrix.

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "core/compliance_backend.hpp"
#include "core/errors.hpp"
#include "core/gpu_backends.hpp"
#include "gpu/backend_support.hpp"
#include "gpu/host_supernodal_factor.hpp"
#include "gpu/kernels.hpp"
#include "gpu/triangular_solve.hpp"

namespace softinv::gpu {

namespace {

constexpr const char* kSparseName = "gpu-sparse";
/// The right-hand sides of SpSM are padded to a multiple of this many columns, so that a changing number of
/// constraint rows re-runs the (costly) analysis only when it crosses a multiple.
constexpr Index kColumnGranularity = 32;

class SparseBackend final : public ComplianceBackend {
 public:
  [[nodiscard]] std::string name() const override { return kSparseName; }
  void analyze(const SparseMatrix& A) override;
  void factorize(const SparseMatrix& A) override;
  void solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) override;
  void compliance(const SparseRowMatrix& H, Eigen::MatrixXd& W) override;
  void correct(const SparseRowMatrix& H, const Eigen::VectorXd& lambda, Eigen::VectorXd& dx) override;

 private:
  void spread_factor_values();
  void prepare_compliance_solve(Index columns);

  GpuContext ctx_;
  HostSupernodalFactor host_factor_;
  Index n_ = 0;
  Index nnz_A_ = 0;
  Index nnz_L_ = 0;
  bool factorized_ = false;
  std::vector<std::int32_t> perm_;
  // The factor on the device: CHOLMOD's supernodal values, the maps from them to CSC / CSR order, and both.
  DeviceBuffer<double> supernodal_;
  DeviceBuffer<std::int32_t> csc_source_, csr_source_;
  DeviceBuffer<std::int32_t> lower_row_ptr_, lower_col_, upper_row_ptr_, upper_col_;
  DeviceBuffer<double> lower_values_, upper_values_;
  DeviceBuffer<std::int32_t> perm_inv_;
  std::unique_ptr<TriangularCsr> lower_, upper_;
  // Solves: one column (free motion, correction) and the padded block of Hᵀ (compliance).
  DeviceBuffer<double> vec_a_, vec_b_, rhs_, Y_;
  PinnedBuffer<double> vec_host_;
  std::unique_ptr<TriangularSolve> solve_lower_, solve_upper_, solve_block_;
  DeviceCsr H_;
  DeviceBuffer<double> W_device_;
  PinnedBuffer<double> W_host_;
};

void SparseBackend::analyze(const SparseMatrix& A) {
  const auto start = std::chrono::steady_clock::now();
  check_system_matrix(A, kSparseName);
  n_ = 0;
  factorized_ = false;
  solve_block_.reset();
  solve_lower_.reset();
  solve_upper_.reset();
  lower_.reset();
  upper_.reset();
  const FactorPattern f = host_factor_.analyze(A);
  const cudaStream_t s = ctx_.stream();
  nnz_L_ = static_cast<Index>(f.csc_row.size());
  csc_source_.upload(f.csc_source, s);
  csr_source_.upload(f.csr_source, s);
  lower_row_ptr_.upload(f.csr_row_ptr, s);
  lower_col_.upload(f.csr_col, s);
  upper_row_ptr_.upload(f.csc_col_ptr, s);
  upper_col_.upload(f.csc_row, s);
  perm_inv_.upload(f.perm_inv, s);
  supernodal_.reserve(f.supernodal_size);
  lower_values_.reserve(static_cast<std::size_t>(nnz_L_));
  upper_values_.reserve(static_cast<std::size_t>(nnz_L_));
  vec_a_.reserve(static_cast<std::size_t>(f.n));
  vec_b_.reserve(static_cast<std::size_t>(f.n));
  vec_host_.reserve(static_cast<std::size_t>(f.n));
  lower_ = std::make_unique<TriangularCsr>(f.n, nnz_L_, lower_row_ptr_.data(), lower_col_.data(),
                                           lower_values_.data(), true);
  upper_ = std::make_unique<TriangularCsr>(f.n, nnz_L_, upper_row_ptr_.data(), upper_col_.data(),
                                           upper_values_.data(), false);
  ctx_.synchronize();  // the pattern vectors must outlive their copies
  perm_ = f.perm;
  n_ = A.rows();
  nnz_A_ = A.nonZeros();
  timings_.analyze_ms = elapsed_ms(start);
}

void SparseBackend::spread_factor_values() {
  const cudaStream_t s = ctx_.stream();
  supernodal_.upload(host_factor_.supernodal_values(), supernodal_.capacity(), s);
  gather_values(supernodal_.data(), csc_source_.data(), nnz_L_, upper_values_.data(), s);
  gather_values(supernodal_.data(), csr_source_.data(), nnz_L_, lower_values_.data(), s);
}

void SparseBackend::factorize(const SparseMatrix& A) {
  const auto start = std::chrono::steady_clock::now();
  check_same_pattern(A, n_, nnz_A_, kSparseName);
  check_finite(A.valuePtr(), A.nonZeros(), "the system matrix", kSparseName);
  factorized_ = false;
  host_factor_.factorize(A);
  spread_factor_values();
  if (solve_lower_ == nullptr) {  // first factor of this pattern: analyse with real values
    solve_lower_ =
        std::make_unique<TriangularSolve>(ctx_.cusparse(), *lower_, 1, vec_a_.data(), vec_b_.data());
    solve_upper_ =
        std::make_unique<TriangularSolve>(ctx_.cusparse(), *upper_, 1, vec_b_.data(), vec_a_.data());
  } else {
    solve_lower_->update_values();
    solve_upper_->update_values();
    if (solve_block_ != nullptr) solve_block_->update_values();
  }
  ctx_.synchronize();
  factorized_ = true;
  timings_.factorize_ms = elapsed_ms(start);
}

void SparseBackend::solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) {
  const auto start = std::chrono::steady_clock::now();
  if (!factorized_)
    throw InvalidArgument(std::string(kSparseName) + ": expected factorize() before solve(), got none");
  check_size("a right-hand side", b.size(), n_, kSparseName);
  double* staged = vec_host_.data();
  for (Index i = 0; i < n_; ++i) staged[i] = b[perm_[static_cast<std::size_t>(i)]];  // P b
  const auto bytes = sizeof(double) * static_cast<std::size_t>(n_);
  SOFTINV_GPU_CHECK(cudaMemcpyAsync(vec_a_.data(), staged, bytes, cudaMemcpyHostToDevice, ctx_.stream()));
  solve_lower_->solve();  // vec_b = L⁻¹ P b
  solve_upper_->solve();  // vec_a = L⁻ᵀ L⁻¹ P b
  SOFTINV_GPU_CHECK(cudaMemcpyAsync(staged, vec_a_.data(), bytes, cudaMemcpyDeviceToHost, ctx_.stream()));
  ctx_.synchronize();
  x.resize(n_);
  for (Index i = 0; i < n_; ++i) x[perm_[static_cast<std::size_t>(i)]] = staged[i];  // Pᵀ
  timings_.solve_ms = elapsed_ms(start);
}

void SparseBackend::prepare_compliance_solve(Index columns) {
  if (solve_block_ != nullptr && solve_block_->columns() == columns) return;
  solve_block_.reset();
  const auto count = static_cast<std::size_t>(n_) * static_cast<std::size_t>(columns);
  rhs_.reserve(count);
  Y_.reserve(count);
  SOFTINV_GPU_CHECK(cudaMemsetAsync(rhs_.data(), 0, sizeof(double) * count, ctx_.stream()));
  solve_block_ = std::make_unique<TriangularSolve>(ctx_.cusparse(), *lower_, columns, rhs_.data(), Y_.data());
}

void SparseBackend::compliance(const SparseRowMatrix& H, Eigen::MatrixXd& W) {
  const auto start = std::chrono::steady_clock::now();
  if (!factorized_)
    throw InvalidArgument(std::string(kSparseName) + ": expected factorize() before compliance(), got none");
  check_size("a Jacobian with a number of columns", H.cols(), n_, kSparseName);
  const Index m = H.rows();
  if (m == 0) {
    W.resize(0, 0);
    return;
  }
  const Index columns = (m + kColumnGranularity - 1) / kColumnGranularity * kColumnGranularity;
  prepare_compliance_solve(columns);
  H_.upload(H, ctx_.stream());
  const auto count = static_cast<std::size_t>(n_) * static_cast<std::size_t>(columns);
  SOFTINV_GPU_CHECK(cudaMemsetAsync(rhs_.data(), 0, sizeof(double) * count, ctx_.stream()));
  scatter_transposed_rows(H_.rows(), H_.row_ptr(), H_.col_index(), H_.values(), perm_inv_.data(), rhs_.data(),
                          n_,
                          ctx_.stream());  // rhs = P Hᵀ, padded with zero columns
  solve_block_->solve();                   // Y = L⁻¹ P Hᵀ
  syrk_to_host(ctx_, Y_.data(), n_, m, n_, W_device_, W_host_, W);
  timings_.compliance_ms = elapsed_ms(start);
}

void SparseBackend::correct(const SparseRowMatrix& H, const Eigen::VectorXd& lambda, Eigen::VectorXd& dx) {
  timings_.correct_ms = correct_by_solve(*this, n_, H, lambda, dx, kSparseName);
}

}  // namespace

std::unique_ptr<ComplianceBackend> make_sparse_backend() { return std::make_unique<SparseBackend>(); }

}  // namespace softinv::gpu
