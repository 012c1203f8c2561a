/// @file dense_backend_cuda.cpp
/// gpu-dense: the body's system matrix as a dense matrix on the device, Cholesky by cuSOLVER potrf, then
/// Y = L⁻¹ Hᵀ by cuBLAS TRSM and W = Yᵀ Y by SYRK. O(n²) memory and O(n³) work: for small and medium bodies.

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/compliance_backend.hpp"
#include "core/errors.hpp"
#include "core/gpu_backends.hpp"
#include "gpu/backend_support.hpp"
#include "gpu/kernels.hpp"

namespace softinv::gpu {

namespace {

constexpr const char* kDenseName = "gpu-dense";

class DenseBackend final : public ComplianceBackend {
 public:
  [[nodiscard]] std::string name() const override { return kDenseName; }
  void analyze(const SparseMatrix& A) override;
  void factorize(const SparseMatrix& A) override;
  void solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) override;
  void compliance(const SparseRowMatrix& H, Eigen::MatrixXd& W) override;
  void correct(const SparseRowMatrix& H, const Eigen::VectorXd& lambda, Eigen::VectorXd& dx) override;

 private:
  void check_factorized() const;

  GpuContext ctx_;
  Index n_ = 0;
  Index nnz_ = 0;
  bool factorized_ = false;
  DeviceBuffer<std::int64_t> dense_index_;  // (nnz) position of each stored entry of A in the dense matrix
  DeviceBuffer<double> values_;             // (nnz) A's values
  DeviceBuffer<double> L_;                  // (n × n) A, then its Cholesky factor in the lower triangle
  DeviceBuffer<double> work_;               // potrf workspace
  DeviceBuffer<int> info_;
  DeviceBuffer<double> rhs_;  // (n × m) Hᵀ, then L⁻¹ Hᵀ
  DeviceBuffer<double> W_device_;
  PinnedBuffer<double> W_host_;
  DeviceCsr H_;
};

void DenseBackend::analyze(const SparseMatrix& A) {
  const auto start = std::chrono::steady_clock::now();
  check_system_matrix(A, kDenseName);
  n_ = 0;
  factorized_ = false;
  const Index n = A.rows();
  std::size_t free_bytes = 0;
  std::size_t total_bytes = 0;
  SOFTINV_GPU_CHECK(cudaMemGetInfo(&free_bytes, &total_bytes));
  const double need = 8.0 * static_cast<double>(n) * static_cast<double>(n);
  if (need > 0.8 * static_cast<double>(free_bytes))
    throw InvalidArgument(std::string(kDenseName) + ": expected a body whose dense matrix fits the device (" +
                          std::to_string(free_bytes >> 20) + " MiB free), got n = " + std::to_string(n) +
                          " (" + std::to_string(static_cast<long long>(need / 1048576.0)) +
                          " MiB); use gpu-sparse");
  std::vector<std::int64_t> index(static_cast<std::size_t>(A.nonZeros()));
  for (Index j = 0; j < n; ++j)
    for (Index k = A.outerIndexPtr()[j]; k < A.outerIndexPtr()[j + 1]; ++k)
      index[static_cast<std::size_t>(k)] = A.innerIndexPtr()[k] + j * n;
  dense_index_.upload(index.data(), index.size(), ctx_.stream());
  values_.reserve(index.size());
  L_.reserve(static_cast<std::size_t>(n) * static_cast<std::size_t>(n));
  int lwork = 0;
  SOFTINV_GPU_CHECK(cusolverDnDpotrf_bufferSize(ctx_.cusolver(), CUBLAS_FILL_MODE_LOWER, static_cast<int>(n),
                                                L_.data(), static_cast<int>(n), &lwork));
  work_.reserve(static_cast<std::size_t>(lwork));
  info_.reserve(1);
  ctx_.synchronize();  // `index` must outlive its copy
  n_ = n;
  nnz_ = A.nonZeros();
  timings_.analyze_ms = elapsed_ms(start);
}

void DenseBackend::factorize(const SparseMatrix& A) {
  const auto start = std::chrono::steady_clock::now();
  check_same_pattern(A, n_, nnz_, kDenseName);
  check_finite(A.valuePtr(), A.nonZeros(), "the system matrix", kDenseName);
  factorized_ = false;
  const auto n = static_cast<int>(n_);
  values_.upload(A.valuePtr(), static_cast<std::size_t>(nnz_), ctx_.stream());
  SOFTINV_GPU_CHECK(
      cudaMemsetAsync(L_.data(), 0, sizeof(double) * static_cast<std::size_t>(n_ * n_), ctx_.stream()));
  scatter_values(values_.data(), dense_index_.data(), nnz_, L_.data(), ctx_.stream());
  SOFTINV_GPU_CHECK(cusolverDnDpotrf(ctx_.cusolver(), CUBLAS_FILL_MODE_LOWER, n, L_.data(), n, work_.data(),
                                     static_cast<int>(work_.capacity()), info_.data()));
  int info = 0;
  SOFTINV_GPU_CHECK(cudaMemcpyAsync(&info, info_.data(), sizeof(int), cudaMemcpyDeviceToHost, ctx_.stream()));
  ctx_.synchronize();
  if (info != 0)
    throw NumericalError(std::string(kDenseName) +
                         ": the system matrix is not positive definite (cuSOLVER potrf: "
                         "leading minor " +
                         std::to_string(info) + " of " + std::to_string(n_) + " is not positive)");
  factorized_ = true;
  timings_.factorize_ms = elapsed_ms(start);
}

void DenseBackend::check_factorized() const {
  if (!factorized_)
    throw InvalidArgument(std::string(kDenseName) + ": expected factorize() before solving, got none");
}

void DenseBackend::solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) {
  const auto start = std::chrono::steady_clock::now();
  check_factorized();
  check_size("a right-hand side", b.size(), n_, kDenseName);
  const auto n = static_cast<int>(n_);
  rhs_.upload(b.data(), static_cast<std::size_t>(n_), ctx_.stream());
  SOFTINV_GPU_CHECK(cusolverDnDpotrs(ctx_.cusolver(), CUBLAS_FILL_MODE_LOWER, n, 1, L_.data(), n, rhs_.data(),
                                     n, info_.data()));
  x.resize(n_);
  SOFTINV_GPU_CHECK(cudaMemcpyAsync(x.data(), rhs_.data(), sizeof(double) * static_cast<std::size_t>(n_),
                                    cudaMemcpyDeviceToHost, ctx_.stream()));
  ctx_.synchronize();
  timings_.solve_ms = elapsed_ms(start);
}

void DenseBackend::compliance(const SparseRowMatrix& H, Eigen::MatrixXd& W) {
  const auto start = std::chrono::steady_clock::now();
  check_factorized();
  check_size("a Jacobian with a number of columns", H.cols(), n_, kDenseName);
  const Index m = H.rows();
  const auto count = static_cast<std::size_t>(n_) * static_cast<std::size_t>(m);
  rhs_.reserve(count);
  H_.upload(H, ctx_.stream());
  SOFTINV_GPU_CHECK(cudaMemsetAsync(rhs_.data(), 0, sizeof(double) * count, ctx_.stream()));
  scatter_transposed_rows(H_.rows(), H_.row_ptr(), H_.col_index(), H_.values(), nullptr, rhs_.data(), n_,
                          ctx_.stream());
  if (m > 0) {
    const double one = 1.0;
    SOFTINV_GPU_CHECK(cublasDtrsm(ctx_.cublas(), CUBLAS_SIDE_LEFT, CUBLAS_FILL_MODE_LOWER, CUBLAS_OP_N,
                                  CUBLAS_DIAG_NON_UNIT, static_cast<int>(n_), static_cast<int>(m), &one,
                                  L_.data(), static_cast<int>(n_), rhs_.data(), static_cast<int>(n_)));
  }
  syrk_to_host(ctx_, rhs_.data(), n_, m, n_, W_device_, W_host_, W);
  timings_.compliance_ms = elapsed_ms(start);
}

void DenseBackend::correct(const SparseRowMatrix& H, const Eigen::VectorXd& lambda, Eigen::VectorXd& dx) {
  timings_.correct_ms = correct_by_solve(*this, n_, H, lambda, dx, kDenseName);
}

}  // namespace

std::unique_ptr<ComplianceBackend> make_dense_backend() { return std::make_unique<DenseBackend>(); }

}  // namespace softinv::gpu
