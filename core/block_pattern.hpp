#pragma once
/// @file block_pattern.hpp
/// The sparsity pattern of a tetrahedral mesh's stiffness (3 × 3 blocks per pair of nodes sharing a tet),
/// computed once, with the scatter map that lets each step refill the values in place, in parallel.

#include <vector>

#include "core/types.hpp"

namespace softinv {

/// CSC pattern (both triangles) of the node-adjacency of a tet mesh, and where each element block goes.
class BlockPattern {
 public:
  /// @param[in] T          (#T × 4) tetrahedra
  /// @param[in] num_nodes  #V
  BlockPattern(const Eigen::MatrixX4i& T, Index num_nodes);

  /// A matrix with this pattern and zero values.
  [[nodiscard]] const SparseMatrix& zero_matrix() const { return pattern_; }

  /// Fills `M`'s values (M must have this pattern) with Σₑ Kₑ, in parallel over node columns (no races).
  /// @param[in]     Ke  (#T) element matrices, 12 × 12, node-major (3 rows per node)
  /// @param[in,out] M   values overwritten
  void assemble(const std::vector<Eigen::Matrix<double, 12, 12>>& Ke, SparseMatrix& M) const;

  /// Value index of the diagonal entry of DoF d.
  [[nodiscard]] Index diagonal_index(Index dof) const { return diagonal_[static_cast<std::size_t>(dof)]; }

  /// Value indices (into M.valuePtr()) of the entries in the rows or columns of the given DoFs.
  [[nodiscard]] std::vector<Index> entries_touching(const std::vector<bool>& dof_mask) const;

 private:
  struct Contribution {
    int element;   ///< tet index
    int local_a;   ///< local row node (0..3)
    int local_b;   ///< local column node (0..3)
    Index offset;  ///< value index of the block's (row 0, col q) entry for q = 0; column q adds col_stride
  };
  SparseMatrix pattern_;
  std::vector<Index> diagonal_;
  std::vector<std::vector<Contribution>> by_column_node_;  // contributions to columns 3j..3j+2
};

}  // namespace softinv
