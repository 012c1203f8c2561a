#pragma once
/// @file permuted_lower_triangle.hpp
/// tril(P A Pᵀ) as a CHOLMOD matrix that is refilled from A's values by a gather, for
/// cholmod_super_numeric. cholmod_factorize would build it at every step by two permuted transposes of A
/// (allocated and freed each time: 7% of the trunk-and-cup factor + W time in a profile); the pattern and
/// the position in A of each entry are computed once per symbolic analysis instead.
/// Internal to cpu/ (the header includes cholmod.h).

#include <vector>

#include <cholmod.h>

#include "core/types.hpp"

namespace softinv::cpu {

class PermutedLowerTriangle {
 public:
  /// Pattern of tril(P A Pᵀ), columns sorted.
  /// @param[in] A     (n × n) symmetric, both triangles stored, compressed CSC
  /// @param[in] perm  (n) CHOLMOD's L->Perm: perm[k] is the DoF eliminated k-th
  void analyze(const SparseMatrix& A, const int* perm);

  /// Copies A's values into the matrix; A must have the analysed pattern (not checked here).
  void gather(const SparseMatrix& A);

  /// The pattern: column starts (n + 1), row indices and each entry's index in A.valuePtr() (nnz each).
  [[nodiscard]] const int* col_start() const { return p_.data(); }
  [[nodiscard]] const int* row_index() const { return i_.data(); }
  [[nodiscard]] const int* source() const { return source_.data(); }

  /// The matrix (stype −1, sorted, packed), a view of this object's arrays: valid while it lives.
  [[nodiscard]] cholmod_sparse* get() { return &view_; }

 private:
  std::vector<int> p_, i_;       // CSC pattern of tril(P A Pᵀ): n + 1 column starts, row indices
  std::vector<int> source_;      // index in A.valuePtr() of each entry
  std::vector<double> x_;        // values
  cholmod_sparse view_{};
};

}  // namespace softinv::cpu
