#pragma once
/// @file backend_support.hpp
/// What the two GPU backends share: argument checks, the Jacobian on the device, and W = Yᵀ Y by SYRK.

#include <chrono>
#include <cstdint>

#include "core/compliance_backend.hpp"
#include "core/types.hpp"
#include "gpu/device_buffer.hpp"
#include "gpu/gpu_context.hpp"

namespace softinv::gpu {

/// Throws InvalidArgument unless A is square and non-empty ("expected a square matrix, got r × c").
void check_system_matrix(const SparseMatrix& A, const char* backend);

/// Throws InvalidArgument unless A has the analysed size n and number of stored entries nnz.
void check_same_pattern(const SparseMatrix& A, Index n, Index nnz, const char* backend);

/// Throws InvalidArgument unless `size` equals `expected` ("expected ... got ...").
void check_size(const char* what, Index size, Index expected, const char* backend);

/// Throws NumericalError naming the first non-finite entry of `values`.
void check_finite(const double* values, Index count, const char* what, const char* backend);

/// A CSR Jacobian H (m × n) copied to the device; buffers grow only when H does.
class DeviceCsr {
 public:
  /// Queues the copy of H on `stream`. H must stay alive until the stream has run it.
  void upload(const SparseRowMatrix& H, cudaStream_t stream);
  [[nodiscard]] std::int32_t rows() const { return rows_; }
  [[nodiscard]] const std::int32_t* row_ptr() const { return row_ptr_.data(); }
  [[nodiscard]] const std::int32_t* col_index() const { return col_index_.data(); }
  [[nodiscard]] const double* values() const { return values_.data(); }

 private:
  std::int32_t rows_ = 0;
  DeviceBuffer<std::int32_t> row_ptr_;
  DeviceBuffer<std::int32_t> col_index_;
  DeviceBuffer<double> values_;
};

/// W = Yᵀ Y (m × m) by cuBLAS SYRK, copied to the host with both triangles filled.
/// @param[in]  Y        (n × m) device matrix, column-major, leading dimension ld
/// @param[out] W        (m × m) resized
/// @param      W_device, W_host  workspaces (grow as needed)
void syrk_to_host(const GpuContext& ctx, const double* Y, Index n, Index m, Index ld,
                  DeviceBuffer<double>& W_device, PinnedBuffer<double>& W_host, Eigen::MatrixXd& W);

/// The correction dx = A⁻¹ Hᵀ λ through `backend.solve()`: checks the sizes ("expected ..., got ..."), forms
/// Hᵀ λ on the host (m ≪ n, cheaper than a device round trip for H) and solves. Every GPU backend's correct().
/// @param[in]  n       the backend's analysed size
/// @param[in]  H       (m × n) Jacobian
/// @param[in]  lambda  (m) constraint forces
/// @param[out] dx      (n)
/// @return the elapsed time, ms
double correct_by_solve(ComplianceBackend& backend, Index n, const SparseRowMatrix& H,
                        const Eigen::VectorXd& lambda, Eigen::VectorXd& dx, const char* name);

/// Milliseconds elapsed since `start` on the steady clock.
inline double elapsed_ms(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace softinv::gpu
