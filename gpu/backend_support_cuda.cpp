/// @file backend_support_cuda.cpp
/// Shared pieces of the GPU backends; see backend_support.hpp.

#include "gpu/backend_support.hpp"

#include <cmath>
#include <string>

#include "core/errors.hpp"

namespace softinv::gpu {

void check_system_matrix(const SparseMatrix& A, const char* backend) {
  if (A.rows() != A.cols() || A.rows() == 0)
    throw InvalidArgument(std::string(backend) + ": expected a non-empty square system matrix, got " +
                          std::to_string(A.rows()) + " × " + std::to_string(A.cols()));
  if (!A.isCompressed())
    throw InvalidArgument(std::string(backend) +
                          ": expected a compressed system matrix (call makeCompressed())");
}

void check_same_pattern(const SparseMatrix& A, Index n, Index nnz, const char* backend) {
  if (n == 0) throw InvalidArgument(std::string(backend) + ": expected analyze() before factorize()");
  if (A.rows() != n || A.cols() != n || A.nonZeros() != nnz)
    throw InvalidArgument(std::string(backend) + ": expected the analysed pattern (" + std::to_string(n) +
                          " × " + std::to_string(n) + ", " + std::to_string(nnz) + " entries), got " +
                          std::to_string(A.rows()) + " × " + std::to_string(A.cols()) + ", " +
                          std::to_string(A.nonZeros()) + " entries");
}

void check_size(const char* what, Index size, Index expected, const char* backend) {
  if (size != expected)
    throw InvalidArgument(std::string(backend) + ": expected " + what + " of size " +
                          std::to_string(expected) + ", got " + std::to_string(size));
}

void check_finite(const double* values, Index count, const char* what, const char* backend) {
  for (Index k = 0; k < count; ++k)
    if (!std::isfinite(values[k]))
      throw NumericalError(std::string(backend) + ": non-finite entry " + std::to_string(k) + " in " + what);
}

void DeviceCsr::upload(const SparseRowMatrix& H, cudaStream_t stream) {
  if (!H.isCompressed()) throw InvalidArgument("expected a compressed Jacobian H (call makeCompressed())");
  rows_ = static_cast<std::int32_t>(H.rows());
  const auto nnz = static_cast<std::size_t>(H.nonZeros());
  row_ptr_.upload(H.outerIndexPtr(), static_cast<std::size_t>(H.rows()) + 1, stream);
  if (nnz == 0) return;
  col_index_.upload(H.innerIndexPtr(), nnz, stream);
  values_.upload(H.valuePtr(), nnz, stream);
}

void syrk_to_host(const GpuContext& ctx, const double* Y, Index n, Index m, Index ld,
                  DeviceBuffer<double>& W_device, PinnedBuffer<double>& W_host, Eigen::MatrixXd& W) {
  W.resize(m, m);
  if (m == 0) return;
  const auto count = static_cast<std::size_t>(m) * static_cast<std::size_t>(m);
  W_device.reserve(count);
  W_host.reserve(count);
  const double one = 1.0;
  const double zero = 0.0;
  SOFTINV_GPU_CHECK(cublasDsyrk(ctx.cublas(), CUBLAS_FILL_MODE_LOWER, CUBLAS_OP_T, static_cast<int>(m),
                                static_cast<int>(n), &one, Y, static_cast<int>(ld), &zero, W_device.data(),
                                static_cast<int>(m)));
  SOFTINV_GPU_CHECK(cudaMemcpyAsync(W_host.data(), W_device.data(), count * sizeof(double),
                                    cudaMemcpyDeviceToHost, ctx.stream()));
  ctx.synchronize();
  W = Eigen::Map<const Eigen::MatrixXd>(W_host.data(), m, m);
  for (Index j = 1; j < m; ++j)  // SYRK filled the lower triangle
    for (Index i = 0; i < j; ++i) W(i, j) = W(j, i);
}

double correct_by_solve(ComplianceBackend& backend, Index n, const SparseRowMatrix& H,
                        const Eigen::VectorXd& lambda, Eigen::VectorXd& dx, const char* name) {
  const auto start = std::chrono::steady_clock::now();
  check_size("a Jacobian with a number of columns", H.cols(), n, name);
  check_size("a force vector", lambda.size(), H.rows(), name);
  const Eigen::VectorXd rhs = H.transpose() * lambda;
  backend.solve(rhs, dx);
  return elapsed_ms(start);
}

}  // namespace softinv::gpu
