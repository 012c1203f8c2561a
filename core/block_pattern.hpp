#pragma once
/// @file block_pattern.hpp
/// The sparsity pattern of a tetrahedral mesh's stiffness (3 × 3 blocks per pair of nodes sharing a tet),
/// computed once, with the scatter map that lets each step refill the values in place, in parallel.

#include <array>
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

  /// Fills `M`'s values (M must have this pattern) with Σₑ Kₑ.
  /// @param[in]     Ke  (#T) element matrices, 12 × 12, node-major (3 rows per node)
  /// @param[in,out] M   values overwritten
  void assemble(const std::vector<Eigen::Matrix<double, 12, 12>>& Ke, SparseMatrix& M) const {
    assemble_elements(
        [&Ke](Index e) -> const Eigen::Matrix<double, 12, 12>& { return Ke[static_cast<std::size_t>(e)]; },
        M);
  }

  /// Fills `M`'s values with Σₑ element_matrix(e), each element matrix computed where it is added (no #T
  /// matrices in memory: on the 16x trunk-cup they were 115 MB written and read back every step). The
  /// elements run colour by colour, in parallel within a colour, whose elements share no node: no races,
  /// and the same sums whatever the threads.
  /// @param[in]     element_matrix  e ↦ the 12 × 12 node-major matrix of tet e, called once per tet
  /// @param[in,out] M               values overwritten
  template <class F>
  void assemble_elements(const F& element_matrix, SparseMatrix& M) const {
    std::fill(M.valuePtr(), M.valuePtr() + M.nonZeros(), 0.0);
    for (const std::vector<int>& colour : colours_) {
      const auto count = static_cast<Index>(colour.size());
#pragma omp parallel for schedule(static)
      for (Index k = 0; k < count; ++k) {
        const int e = colour[static_cast<std::size_t>(k)];
        add_element(e, element_matrix(e), M);
      }
    }
  }

  /// The elements by colour: at least as many colours as the most tets around a node, at most one more than
  /// the most tets sharing a node with one tet (greedy colouring).
  [[nodiscard]] const std::vector<std::vector<int>>& colours() const { return colours_; }

  /// Value index of the diagonal entry of DoF d.
  [[nodiscard]] Index diagonal_index(Index dof) const { return diagonal_[static_cast<std::size_t>(dof)]; }

  /// Value indices (into M.valuePtr()) of the entries in the rows or columns of the given DoFs.
  [[nodiscard]] std::vector<Index> entries_touching(const std::vector<bool>& dof_mask) const;

 private:
  /// M's values += Kₑ at element e's 16 blocks.
  void add_element(int e, const Eigen::Matrix<double, 12, 12>& K, SparseMatrix& M) const;
  void colour_elements(const Eigen::MatrixX4i& T, Index num_nodes);

  SparseMatrix pattern_;
  std::vector<Index> diagonal_;
  Eigen::MatrixX4i T_;
  std::vector<std::array<int, 16>>
      block_offset_;                       // value index of block (a, b)'s column-0 entries, at 4b + a
  std::vector<std::vector<int>> colours_;  // elements by colour: within one, no two share a node
};

}  // namespace softinv
