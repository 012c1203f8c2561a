#pragma once
/// @file multifrontal_factor.hpp
/// The cpu backend's numeric supernodal Cholesky factorisation P A Pᵀ = L Lᵀ: multifrontal, on CHOLMOD's
/// symbolic analysis (its supernodes and row patterns), writing L into CHOLMOD's supernodal layout (L->x)
/// so that CHOLMOD's solves and SupernodalCompliance read it unchanged; the independent subtrees of the
/// supernodal elimination tree run as OpenMP tasks.
///
/// Why not cholmod_super_numeric: it visits the supernodes one after another on one thread (its BLAS
/// threads pay only on blocks of thousands of columns), so the trunk and cup factorised side by side on two
/// threads wait for the cup's factor while the thread that did the trunk idles. Here that thread takes
/// subtrees of the cup's. Each front costs three BLAS calls (potrf, trsm, syrk) and one extend-add per
/// child; a front of 256 columns or more factorises its diagonal block by tiles as tasks instead of one
/// potrf, so that the top fronts, where the tree leaves no other work, keep every thread busy. CHOLMOD's own
/// numeric factorisation is the reference it is tested against.
/// Internal to cpu/ (the header includes cholmod.h).

#include <atomic>
#include <exception>
#include <vector>

#include <cholmod.h>

#include "core/types.hpp"

namespace softinv::cpu {

class MultifrontalFactor {
 public:
  /// Precomputes the supernodal tree, each child's rows in its parent's front, and where each entry of
  /// tril(P A Pᵀ) goes in L->x. Throws InvalidArgument when L is not supernodal, and NumericalError when
  /// its patterns do not nest or miss an entry of A (not CHOLMOD's symbolic factor of this pattern).
  /// @param[in] L           supernodal symbolic factor from cholmod_analyze (CHOLMOD_SUPERNODAL, int indices)
  /// @param[in] col_start   (n + 1) column starts of tril(P A Pᵀ) (CSC, rows sorted, permuted indices)
  /// @param[in] row_index   (nnz) row of each entry, ≥ its column
  /// @param[in] source      (nnz) index in A.valuePtr() of each entry
  void analyze(const cholmod_factor& L, const int* col_start, const int* row_index, const int* source);

  /// Fills L.x (allocating it on the first call) with the factor of the analysed A whose values are
  /// `values`. Inside a parallel region of several threads the subtrees become tasks of that region's team;
  /// outside, a team of omp_get_max_threads() runs them when the factor is large enough to pay for it.
  /// @param[in]     values  A.valuePtr() of the analysed A
  /// @param[in,out] L       the factor given to analyze()
  /// @param[in]     common  for allocating L.x
  /// @return n when A is positive definite, else the first (permuted) column whose pivot is not positive;
  ///         L.minor is set to the same value
  Index factorize(const double* values, cholmod_factor& L, cholmod_common& common);

  /// Flops of the numeric factorisation: potrf, trsm and syrk of every front (c³/3 + b c² + b² c for c
  /// columns and b further rows).
  [[nodiscard]] double flops() const { return total_flops_; }

 private:
  struct Front {
    int first_col = 0, cols = 0, rows = 0;  // columns [first_col, first_col + cols), rows of its pattern
    Index x_offset = 0;                     // of its block (rows × cols, column-major) in L.x
    int parent = -1;
    double subtree_flops = 0.0;
  };

  void build_tree();  // children_, roots_, postorder_ from fronts_[·].parent
  void build_maps(const cholmod_factor& L, const int* col_start, const int* row_index);
  void factor_forest(bool spawn);
  void factor_subtree(int s, bool spawn);  // its children's subtrees (as tasks where `spawn`), then s
  void factor_range(int begin, int end);   // postorder positions [begin, end), in order
  void factor_front(int s);
  void extend_add(int child, int s, double* F, double* U) const;

  std::vector<Front> fronts_;
  std::vector<int> child_start_, children_;  // children of each supernode (CSR)
  std::vector<int> map_start_, map_;         // each child's update rows as rows of its parent's front
  std::vector<int> postorder_, subtree_begin_, position_;  // supernodes in postorder; each subtree's range
  std::vector<int> roots_;
  std::vector<int> entry_start_;              // entries of tril(P A Pᵀ) of each supernode's columns
  std::vector<Index> entry_offset_;           // offset in its front's block of each entry
  std::vector<int> entry_source_;             // index in A.valuePtr() of each entry
  std::vector<std::vector<double>>
      updates_;                // each front's update matrix (kept between steps if keep_updates_)
  bool keep_updates_ = false;  // all of them small enough to keep (kKeptUpdateBytes)
  double total_flops_ = 0.0;
  Index n_ = 0;

  // State of one factorize() call.
  const double* values_ = nullptr;
  double* x_ = nullptr;
  std::atomic<int> failed_column_{0};  // n_ while every pivot is positive
  std::exception_ptr error_;           // thrown inside a task
};

}  // namespace softinv::cpu
