#pragma once
/// @file block_pattern.hpp
/// The sparsity pattern of a tetrahedral mesh's stiffness (3 × 3 blocks per pair of nodes sharing a tet),
/// computed once, with the scatter map that lets each step refill the values in place, in parallel.

#include <array>
#include <span>
#include <vector>

#include "core/types.hpp"

namespace softinv {

/// CSC pattern (both triangles) of the node-adjacency of a tet mesh, and where each element block goes.
class BlockPattern {
 public:
  /// The element blocks are taken in the Morton order of the tets' centroids, so that a block is a compact
  /// piece of the body whatever the node numbering (gmsh's is not spatial: blocks in the order of the tets'
  /// smallest node gave the 32x trunk 73 colours, these 16).
  /// @param[in] T  (#T × 4) tetrahedra
  /// @param[in] V  (#V × 3) node positions, mm
  BlockPattern(const Eigen::MatrixX4i& T, const Eigen::MatrixX3d& V);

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
  /// matrices in memory: on the 16x trunk-cup they were 115 MB written and read back every step), by
  /// for_each_element_by_colour: no races, and the same sums whatever the threads.
  /// @param[in]     element_matrix  e ↦ the 12 × 12 node-major matrix of tet e, called once per tet
  /// @param[in,out] M               values overwritten
  template <class F>
  void assemble_elements(const F& element_matrix, SparseMatrix& M) const {
    zero_values(M);
    for_each_element_by_colour([&](int e) { add_element(e, element_matrix(e), M); });
  }

  /// Calls visit(e) once for every element: block colour by block colour, the blocks of a colour in
  /// parallel, each block's elements in order. Blocks of one colour share no node, so calls running at once
  /// touch disjoint nodes' entries (of M, or of a per-node vector), and the sums do not depend on the
  /// threads.
  template <class F>
  void for_each_element_by_colour(const F& visit) const {
    for (const std::vector<int>& colour : colours_) {
      const auto count = static_cast<Index>(colour.size());
#pragma omp parallel for schedule(dynamic, 1)
      for (Index k = 0; k < count; ++k)
        for (int e : block(colour[static_cast<std::size_t>(k)])) visit(e);
    }
  }

  /// M's values (M with this pattern) set to zero, in parallel.
  void zero_values(SparseMatrix& M) const;

  /// M's values += Kₑ at element e's 16 blocks (M with this pattern). Safe to call for elements that share
  /// no node at the same time (for_each_element_by_colour).
  void add_element(int e, const Eigen::Matrix<double, 12, 12>& K, SparseMatrix& M) const;

  /// The element blocks by colour (block indices): no two blocks of one colour share a node.
  [[nodiscard]] const std::vector<std::vector<int>>& colours() const { return colours_; }
  /// Block b's elements: up to kBlockTets consecutive tets in the Morton order of their centroids, so that a
  /// block's nodes lie near one another.
  [[nodiscard]] std::span<const int> block(int b) const {
    const auto begin = static_cast<std::size_t>(block_begin_[static_cast<std::size_t>(b)]);
    const auto end = static_cast<std::size_t>(block_begin_[static_cast<std::size_t>(b) + 1]);
    return {block_elements_.data() + begin, end - begin};
  }
  /// Tets per block. Elements coloured one by one (the earlier way) made every colour a sweep over the whole
  /// matrix, a few of its entries per cache line: on the 2-core EPYC, BM_AssemblyTrunkGenerated/8 took 19.5
  /// ms on one thread (bench_fem, 2026-12-22).
  static constexpr int kBlockTets = 64;

  /// Value index of the diagonal entry of DoF d.
  [[nodiscard]] Index diagonal_index(Index dof) const { return diagonal_[static_cast<std::size_t>(dof)]; }

  /// Value indices (into M.valuePtr()) of the entries in the rows or columns of the given DoFs.
  [[nodiscard]] std::vector<Index> entries_touching(const std::vector<bool>& dof_mask) const;

 private:
  /// Builds the pattern; the blocks are then made from `order` (every tet once) by colour_blocks.
  void build(const Eigen::MatrixX4i& T, Index num_nodes);
  void colour_blocks(const Eigen::MatrixX4i& T, Index num_nodes, std::vector<int> order);

  SparseMatrix pattern_;
  std::vector<Index> diagonal_;
  Eigen::MatrixX4i T_;
  std::vector<std::array<int, 16>>
      block_offset_;                       // value index of block (a, b)'s column-0 entries, at 4b + a
  std::vector<int> block_elements_;        // the elements, block after block
  std::vector<int> block_begin_;           // block b is block_elements_[block_begin_[b], block_begin_[b + 1])
  std::vector<std::vector<int>> colours_;  // blocks by colour: within one, no two share a node
};

}  // namespace softinv
