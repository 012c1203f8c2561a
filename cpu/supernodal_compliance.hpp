#pragma once
/// @file supernodal_compliance.hpp
/// W = Zᵀ Z with Z = L⁻¹ P Hᵀ on a CHOLMOD supernodal factor P A Pᵀ = L Lᵀ, exploiting the sparsity of H.
///
/// Column j of Z is nonzero only on the elimination-tree reach of the pivots of row j of H (the supernodes
/// on the paths from them to the root). The rows of H are sorted by their deepest pivot, so that
/// neighbouring rows share most of their paths, and cut into blocks of kBlockRows; each block's forward
/// solve visits only the supernodes in its reach (dense TRSM and GEMM per supernode, blocks in parallel),
/// and each block pair (I, J) of W sums Z_Iᵀ Z_J over the supernode rows reached by both.
/// Internal to cpu/ (the header includes cholmod.h).

#include <algorithm>
#include <vector>

#include <cholmod.h>

#include "core/types.hpp"

namespace softinv::cpu {

class SupernodalCompliance {
 public:
  /// Rows of H per block of the solve and of the product.
  static constexpr Index kBlockRows = 16;

  /// Supernode of each pivot and supernodal elimination tree; once per symbolic analysis.
  /// @param[in] L  a supernodal factor (cholmod_analyze with CHOLMOD_SUPERNODAL)
  void analyze(const cholmod_factor& L);

  /// @param[in]  L  the analysed factor, numerically factorised (LLᵀ)
  /// @param[in]  H  (m × n) CSR rows, n = L.n
  /// @param[out] W  (m × m) both triangles
  /// @param[in]  num_threads  OpenMP threads for the blocks
  void compute(const cholmod_factor& L, const SparseRowMatrix& H, Eigen::MatrixXd& W, int num_threads);

  /// Fraction of (supernode, block) pairs visited by the last compute(): the measure of sparsity exploited.
  [[nodiscard]] double visited_fraction() const { return visited_fraction_; }

 private:
  void scatter_sorted_rows(const SparseRowMatrix& H);
  void forward_solve_block(const cholmod_factor& L, Index block, Eigen::MatrixXd& tmp);
  void multiply_block_pair(Index bi, Index bj);
  [[nodiscard]] Index block_begin(Index b) const { return std::min(b * kBlockRows, m_); }

  Index n_ = 0, nsuper_ = 0, m_ = 0, blocks_ = 0;
  std::vector<int> super_;      // first pivot of each supernode, nsuper + 1 entries
  std::vector<int> col_super_;  // supernode of each pivot
  std::vector<int> parent_;     // supernodal elimination tree, −1 at roots
  std::vector<int> iperm_;      // pivot position of each original DoF
  std::vector<Index> order_;    // rows of H sorted by their deepest pivot
  std::vector<char> active_;    // (blocks × nsuper): supernode in the block's reach
  Eigen::MatrixXd Z_;           // (n × m) P Hᵀ, then Z, columns in order_
  Eigen::MatrixXd W_sorted_;    // (m × m) lower blocks, rows and columns in order_
  std::vector<Eigen::MatrixXd> tmp_;  // per-thread GEMM buffers
  double visited_fraction_ = 0.0;
};

}  // namespace softinv::cpu
