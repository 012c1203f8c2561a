#pragma once
/// @file host_supernodal_factor.hpp
/// The sparse Cholesky factor of gpu-sparse, computed on the host by CHOLMOD's supernodal LLᵀ, and the
/// fixed CSC / CSR patterns of L into which its supernodal values are copied on the device.
/// P A Pᵀ = L Lᵀ, with (P A Pᵀ)(i, j) = A(perm[i], perm[j]).

#include <cstdint>
#include <vector>

#include "core/types.hpp"

namespace softinv::gpu {

/// The patterns of L, fixed by the symbolic analysis. The supernodal value array of CHOLMOD (`Lx`)
/// maps onto them through `csc_source` and `csr_source` (indices into Lx).
struct FactorPattern {
  Index n = 0;
  std::vector<std::int32_t> perm;         ///< (n) fill-reducing permutation
  std::vector<std::int32_t> perm_inv;     ///< (n) perm_inv[perm[i]] = i
  std::vector<std::int32_t> csc_col_ptr;  ///< (n + 1) L by columns (equivalently Lᵀ by rows)
  std::vector<std::int32_t> csc_row;      ///< (nnz) row of each entry of L in column order
  std::vector<std::int32_t> csc_source;   ///< (nnz) index into Lx of each entry in column order
  std::vector<std::int32_t> csr_row_ptr;  ///< (n + 1) L by rows
  std::vector<std::int32_t> csr_col;      ///< (nnz) column of each entry of L in row order
  std::vector<std::int32_t> csr_source;   ///< (nnz) index into Lx of each entry in row order
  std::size_t supernodal_size = 0;        ///< length of Lx
};

/// CHOLMOD supernodal Cholesky of an SPD matrix, on the host.
class HostSupernodalFactor {
 public:
  HostSupernodalFactor();
  ~HostSupernodalFactor();
  HostSupernodalFactor(const HostSupernodalFactor&) = delete;
  HostSupernodalFactor& operator=(const HostSupernodalFactor&) = delete;

  /// Ordering and supernodal symbolic factorisation of A's pattern (upper triangle read).
  /// @param[in] A  (n × n) SPD matrix, both triangles stored
  /// @return the patterns of L
  FactorPattern analyze(const SparseMatrix& A);

  /// Numeric factorisation; A must have the analysed pattern. Throws NumericalError if A is not SPD.
  void factorize(const SparseMatrix& A);

  /// CHOLMOD's supernodal values Lx (length FactorPattern::supernodal_size), valid after factorize().
  [[nodiscard]] const double* supernodal_values() const;

 private:
  struct Impl;
  Impl* impl_;
};

}  // namespace softinv::gpu
