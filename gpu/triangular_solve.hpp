#pragma once
/// @file triangular_solve.hpp
/// cuSPARSE's generic triangular solve with several right-hand sides (SpSM), analysed once per pattern and
/// per column count; a new factor's values are passed in with cusparseSpSM_updateMatrix, not re-analysed.

#include <cstdint>

#include <cusparse.h>

#include "gpu/device_buffer.hpp"

namespace softinv::gpu {

/// A triangular CSR matrix on the device (its arrays are not owned).
class TriangularCsr {
 public:
  /// @param[in] n        order
  /// @param[in] nnz      stored entries
  /// @param[in] row_ptr, col_index, values  device arrays, (n + 1), (nnz), (nnz)
  /// @param[in] lower    lower (true) or upper (false) triangle; the diagonal is stored, not unit
  TriangularCsr(std::int64_t n, std::int64_t nnz, std::int32_t* row_ptr, std::int32_t* col_index,
                double* values, bool lower);
  ~TriangularCsr();
  TriangularCsr(const TriangularCsr&) = delete;
  TriangularCsr& operator=(const TriangularCsr&) = delete;

  [[nodiscard]] cusparseSpMatDescr_t descriptor() const { return descr_; }
  [[nodiscard]] std::int64_t order() const { return n_; }
  [[nodiscard]] double* values() const { return values_; }

 private:
  cusparseSpMatDescr_t descr_ = nullptr;
  std::int64_t n_;
  double* values_;
};

/// Solves T C = B for dense column-major B, C (n × columns, leading dimension n) with a fixed T.
class TriangularSolve {
 public:
  /// Runs cuSPARSE's analysis for T with these buffers; T's values must be the factor's.
  TriangularSolve(cusparseHandle_t handle, const TriangularCsr& T, std::int64_t columns, double* B,
                  double* C);
  ~TriangularSolve();
  TriangularSolve(const TriangularSolve&) = delete;
  TriangularSolve& operator=(const TriangularSolve&) = delete;

  /// Takes T's current values (a refactorisation with the same pattern) without a new analysis.
  void update_values();
  /// Queues the solve on the handle's stream.
  void solve();
  [[nodiscard]] std::int64_t columns() const { return columns_; }

 private:
  void release() noexcept;
  cusparseHandle_t handle_;
  const TriangularCsr& T_;
  std::int64_t columns_;
  cusparseDnMatDescr_t B_ = nullptr;
  cusparseDnMatDescr_t C_ = nullptr;
  cusparseSpSMDescr_t spsm_ = nullptr;
  DeviceBuffer<char> buffer_;
};

}  // namespace softinv::gpu
