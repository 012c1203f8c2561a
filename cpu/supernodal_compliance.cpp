/// @file supernodal_compliance.cpp
#include "cpu/supernodal_compliance.hpp"

#include <algorithm>
#include <cstddef>
#include <numeric>

#include <omp.h>

#include "core/errors.hpp"
#include "core/omp_team.hpp"
#include "cpu/dense_blas.hpp"

namespace softinv::cpu {

void SupernodalCompliance::analyze(const cholmod_factor& L) {
  if (!L.is_super) throw InvalidArgument("cpu: expected a supernodal CHOLMOD factor, got a simplicial one");
  n_ = static_cast<Index>(L.n);
  nsuper_ = static_cast<Index>(L.nsuper);
  const int* super = static_cast<const int*>(L.super);
  const int* pi = static_cast<const int*>(L.pi);
  const int* rows = static_cast<const int*>(L.s);
  super_.assign(super, super + nsuper_ + 1);
  col_super_.resize(static_cast<std::size_t>(n_));
  parent_.assign(static_cast<std::size_t>(nsuper_), -1);
  for (Index s = 0; s < nsuper_; ++s) {
    for (int k = super[s]; k < super[s + 1]; ++k) col_super_[static_cast<std::size_t>(k)] = static_cast<int>(s);
  }
  for (Index s = 0; s < nsuper_; ++s) {
    const int ncols = super[s + 1] - super[s];
    if (pi[s + 1] - pi[s] > ncols) parent_[static_cast<std::size_t>(s)] = col_super_[static_cast<std::size_t>(rows[pi[s] + ncols])];
  }
  const int* perm = static_cast<const int*>(L.Perm);
  iperm_.resize(static_cast<std::size_t>(n_));
  for (Index k = 0; k < n_; ++k) iperm_[static_cast<std::size_t>(perm[k])] = static_cast<int>(k);
}

/// Z = P Hᵀ with the rows of H sorted by their deepest (first) pivot, on each block's reach only: marks the
/// supernodes its rows touch and their ancestors (children before parents), zeroes Z there (the rest of Z
/// is never read), then scatters H.
void SupernodalCompliance::scatter_sorted_rows(const SparseRowMatrix& H) {
  std::vector<int> key(static_cast<std::size_t>(m_), static_cast<int>(n_));
  for (Index i = 0; i < m_; ++i)
    for (SparseRowMatrix::InnerIterator it(H, i); it; ++it)
      key[static_cast<std::size_t>(i)] = std::min(key[static_cast<std::size_t>(i)], iperm_[static_cast<std::size_t>(it.col())]);
  order_.resize(static_cast<std::size_t>(m_));
  std::iota(order_.begin(), order_.end(), Index{0});
  std::stable_sort(order_.begin(), order_.end(), [&key](Index a, Index b) {
    return key[static_cast<std::size_t>(a)] < key[static_cast<std::size_t>(b)];
  });
  if (Z_.rows() != n_ || Z_.cols() != m_) Z_.resize(n_, m_);
  active_.assign(static_cast<std::size_t>(blocks_ * nsuper_), 0);
  for (Index a = 0; a < m_; ++a) {
    char* active = active_.data() + (a / kBlockRows) * nsuper_;
    for (SparseRowMatrix::InnerIterator it(H, order_[static_cast<std::size_t>(a)]); it; ++it)
      active[col_super_[static_cast<std::size_t>(iperm_[static_cast<std::size_t>(it.col())])]] = 1;
  }
  for (Index b = 0; b < blocks_; ++b) {
    char* active = active_.data() + b * nsuper_;
    const Index c0 = block_begin(b), w = block_begin(b + 1) - c0;
    for (Index s = 0; s < nsuper_; ++s) {
      if (!active[s]) continue;
      const int parent = parent_[static_cast<std::size_t>(s)];
      if (parent >= 0) active[parent] = 1;  // a parent comes after its children
      const Index k1 = super_[static_cast<std::size_t>(s)],
                  ncols = super_[static_cast<std::size_t>(s) + 1] - k1;
      Z_.block(k1, c0, ncols, w).setZero();
    }
  }
  for (Index a = 0; a < m_; ++a)
    for (SparseRowMatrix::InnerIterator it(H, order_[static_cast<std::size_t>(a)]); it; ++it)
      Z_(iperm_[static_cast<std::size_t>(it.col())], a) += it.value();
}

/// Z_b ← L⁻¹ Z_b for the columns of block b, over the supernodes of its reach (children before parents).
void SupernodalCompliance::forward_solve_block(const cholmod_factor& L, Index block, Eigen::MatrixXd& tmp) {
  const int* super = static_cast<const int*>(L.super);
  const int* pi = static_cast<const int*>(L.pi);
  const int* px = static_cast<const int*>(L.px);
  const int* rows = static_cast<const int*>(L.s);
  const double* x = static_cast<const double*>(L.x);
  const Index c0 = block_begin(block), w = block_begin(block + 1) - c0;
  const char* active = active_.data() + block * nsuper_;
  for (Index s = 0; s < nsuper_; ++s) {
    if (!active[s]) continue;
    const Index k1 = super[s], ncols = super[s + 1] - super[s], nrows = pi[s + 1] - pi[s];
    const double* Ls = x + px[s];  // nrows × ncols, column-major: the diagonal block, then the rows below
    double* Zs = Z_.data() + c0 * n_ + k1;  // Z(k1 : k1 + ncols, c0 : c0 + w), leading dimension n
    blas::solve_lower(ncols, w, Ls, nrows, Zs, n_);
    const Index below = nrows - ncols;
    if (below == 0) continue;
    tmp.resize(below, w);
    blas::gemm(false, false, below, w, ncols, 1.0, Ls + ncols, nrows, Zs, n_, 0.0, tmp.data(), below);
    const int* r = rows + pi[s] + ncols;
    for (Index i = 0; i < below; ++i) Z_.row(r[i]).segment(c0, w) -= tmp.row(i);
  }
}

/// W_sorted(I, J) = Σ Z(rows, I)ᵀ Z(rows, J) over the runs of supernode rows reached by both blocks.
void SupernodalCompliance::multiply_block_pair(Index bi, Index bj) {
  const Index ci = block_begin(bi), wi = block_begin(bi + 1) - ci;
  const Index cj = block_begin(bj), wj = block_begin(bj + 1) - cj;
  const char* ai = active_.data() + bi * nsuper_;
  const char* aj = active_.data() + bj * nsuper_;
  auto out = W_sorted_.block(ci, cj, wi, wj);
  out.setZero();
  Index run_begin = -1;
  for (Index s = 0; s <= nsuper_; ++s) {
    const bool both = s < nsuper_ && ai[s] && aj[s];
    if (both && run_begin < 0) run_begin = s;
    if (!both && run_begin >= 0) {
      const Index r0 = super_[static_cast<std::size_t>(run_begin)], r1 = super_[static_cast<std::size_t>(s)];
      // out += Z(r0 : r1, I)ᵀ Z(r0 : r1, J)
      blas::gemm(true, false, wi, wj, r1 - r0, 1.0, Z_.data() + ci * n_ + r0, n_, Z_.data() + cj * n_ + r0,
                 n_, 1.0, out.data(), W_sorted_.rows());
      run_begin = -1;
    }
  }
}

namespace {

/// Runs f(b) for b < count on `num_threads` threads. Inside a parallel region (the bodies side by side,
/// core/simulation.cpp) the blocks become tasks of the enclosing team instead, so that a thread whose body is
/// done takes blocks of a larger body's product rather than waiting at the region's barrier.
template <class F>
void for_each_block(Index count, int num_threads, const F& f) {
  if (num_threads > 1 && in_parallel_team()) {
    // An unsigned counter: clang 14 compares a signed one with the taskloop's unsigned trip count
    // (-Wsign-compare).
    const auto n = static_cast<std::size_t>(count);
#pragma omp taskloop grainsize(1)
    for (std::size_t b = 0; b < n; ++b) f(static_cast<Index>(b));
  } else {
#pragma omp parallel for num_threads(num_threads) schedule(dynamic) if (num_threads > 1)
    for (Index b = 0; b < count; ++b) f(b);
  }
}

}  // namespace

void SupernodalCompliance::compute(const cholmod_factor& L, const SparseRowMatrix& H, Eigen::MatrixXd& W,
                                   int num_threads) {
  if (static_cast<Index>(L.n) != n_ || static_cast<Index>(L.nsuper) != nsuper_ || !L.is_super || !L.is_ll)
    throw InvalidArgument("cpu: expected the analysed supernodal LL' factor, got another one");
  m_ = H.rows();
  blocks_ = (m_ + kBlockRows - 1) / kBlockRows;
  scatter_sorted_rows(H);
  tmp_.resize(static_cast<std::size_t>(std::max({num_threads, omp_get_num_threads(), 1})));
  for_each_block(blocks_, num_threads, [&](Index b) {
    forward_solve_block(L, b, tmp_[static_cast<std::size_t>(omp_get_thread_num())]);
  });
  const auto visited = std::count(active_.begin(), active_.end(), char{1});
  visited_fraction_ = active_.empty() ? 0.0 : static_cast<double>(visited) / static_cast<double>(active_.size());
  if (W_sorted_.rows() != m_) W_sorted_.resize(m_, m_);
  for_each_block(blocks_ * (blocks_ + 1) / 2, num_threads, [&](Index p) {
    Index bi = 0;  // pair p = (bi, bj) with bj ≤ bi, row by row
    while ((bi + 1) * (bi + 2) / 2 <= p) ++bi;
    multiply_block_pair(bi, p - bi * (bi + 1) / 2);
  });
  if (W.rows() != m_ || W.cols() != m_) W.resize(m_, m_);
  for (Index b = 0; b < m_; ++b)
    for (Index a = b; a < m_; ++a)
      W(order_[static_cast<std::size_t>(a)], order_[static_cast<std::size_t>(b)]) =
          W(order_[static_cast<std::size_t>(b)], order_[static_cast<std::size_t>(a)]) = W_sorted_(a, b);
}

}  // namespace softinv::cpu
