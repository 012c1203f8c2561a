/// @file multifrontal_factor.cpp
#include "cpu/multifrontal_factor.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <string>
#include <utility>

#include "core/errors.hpp"
#include "core/omp_team.hpp"
#include "cpu/dense_blas.hpp"

namespace softinv::cpu {

namespace {

/// Subtrees of at least this many flops become tasks (about 20 µs of one core; a task costs a few µs).
constexpr double kTaskFlops = 2e5;
/// Outside a parallel region, factors of at least this many flops open a team (about 1 ms of one core).
constexpr double kTeamFlops = 5e6;
/// The update matrices are kept from one factorisation to the next when they take at most this much
/// memory in all (they are the same sizes every step), so that a step allocates none. Freed after their
/// parent's assembly, as for larger factors, each step allocates them again. Where the allocator then
/// returns their pages to the system, each step faults them in again. In `softinv compliance` on the cup
/// (6.4 MB of update matrices; 2-core AMD EPYC, 101 factorisations, `perf stat`) that was 695 page faults
/// a factorisation, and it took 4.47 ms against 3.17 ms with none. In `softinv run trunk-cup` and
/// bench_compliance, glibc kept the pages, and both took the same time. A 60k-DoF box's update matrices
/// would take 561 MB, twice its L: freed there.
constexpr double kKeptUpdateBytes = 256e6;

/// Fronts of at least this many columns factorise their diagonal block by tiles of kTile columns as tasks
/// (tiled_cholesky_lower), so that the top fronts, where the tree leaves no other work, keep both threads
/// busy; smaller ones by one potrf.
constexpr int kTiledCols = 256;
constexpr int kTile = 96;

/// Cholesky of the lower triangle of A (n × n, lda) in place by tiles of kTile columns, right-looking, each
/// tile's potrf, trsm, syrk or gemm a task of the current team (dependences on the tiles' first entries),
/// all done on return. The same operations in the same order per tile whatever the team: the same bits on
/// one thread as on several.
/// @return 0, or k > 0 when the leading minor of order k is not positive definite (LAPACK's info)
int tiled_cholesky_lower(int n, double* A, int lda) {
  const int nt = (n + kTile - 1) / kTile;
  const auto tile = [A, lda](int i, int j) {
    return A + static_cast<Index>(i) * kTile + static_cast<Index>(j) * kTile * lda;
  };
  const auto size = [n](int i) { return std::min(kTile, n - i * kTile); };
  std::atomic<int> info{0};
#pragma omp taskgroup
  for (int k = 0; k < nt; ++k) {
    double* akk = tile(k, k);
#pragma omp task default(shared) firstprivate(k, akk) depend(inout : akk[0])
    if (info.load() == 0) {
      const int i = blas::cholesky_lower(size(k), akk, lda);
      if (i != 0) info.store(k * kTile + i);
    }
    for (int i = k + 1; i < nt; ++i) {
      double* aik = tile(i, k);
#pragma omp task default(shared) firstprivate(i, k, akk, aik) depend(in : akk[0]) depend(inout : aik[0])
      blas::solve_lower_transposed_right(size(i), size(k), akk, lda, aik, lda);
    }
    for (int j = k + 1; j < nt; ++j) {
      const double* ajk = tile(j, k);
      double* ajj = tile(j, j);
#pragma omp task default(shared) firstprivate(j, k, ajk, ajj) depend(in : ajk[0]) depend(inout : ajj[0])
      blas::subtract_lower_gram(size(j), size(k), ajk, lda, ajj, lda);
      for (int i = j + 1; i < nt; ++i) {
        const double* aik = tile(i, k);
        double* aij = tile(i, j);
        // clang-format off
#pragma omp task default(shared) firstprivate(i, j, k, aik, ajk, aij) depend(in : aik[0], ajk[0]) depend(inout : aij[0])
        // clang-format on
        blas::gemm(false, true, size(i), size(j), size(k), -1.0, aik, lda, ajk, lda, 1.0, aij, lda);
      }
    }
  }
  return info.load();
}

/// Flops of one front: potrf of its `cols` columns, trsm and syrk of its `below` further rows.
double front_flops(double cols, double below) {
  return cols * cols * cols / 3.0 + below * cols * cols + below * below * cols;
}

}  // namespace

void MultifrontalFactor::analyze(const cholmod_factor& L, const int* col_start, const int* row_index,
                                 const int* source) {
  if (L.is_super == 0 || L.itype != CHOLMOD_INT)
    throw InvalidArgument(
        std::string("multifrontal analyze: expected CHOLMOD's supernodal symbolic factor with "
                    "int indices, got ") +
        (L.is_super == 0 ? "a simplicial one" : "long indices"));
  n_ = static_cast<Index>(L.n);
  const int ns = static_cast<int>(L.nsuper);
  const int* super = static_cast<const int*>(L.super);
  const int* pi = static_cast<const int*>(L.pi);
  const int* px = static_cast<const int*>(L.px);
  const int* Ls = static_cast<const int*>(L.s);
  fronts_.assign(static_cast<std::size_t>(ns), Front{});
  std::vector<int> col_front(static_cast<std::size_t>(n_));
  for (int s = 0; s < ns; ++s) {
    Front& f = fronts_[static_cast<std::size_t>(s)];
    f.first_col = super[s];
    f.cols = super[s + 1] - super[s];
    f.rows = pi[s + 1] - pi[s];
    f.x_offset = px[s];
    std::fill(col_front.begin() + super[s], col_front.begin() + super[s + 1], s);
  }
  total_flops_ = 0.0;
  for (int s = 0; s < ns; ++s) {
    Front& f = fronts_[static_cast<std::size_t>(s)];
    if (f.rows < f.cols || f.cols <= 0)
      throw NumericalError("multifrontal analyze: supernode " + std::to_string(s) + " has " +
                           std::to_string(f.rows) + " rows for " + std::to_string(f.cols) + " columns");
    if (f.rows > f.cols) f.parent = col_front[static_cast<std::size_t>(Ls[pi[s] + f.cols])];
    if (f.rows > f.cols && f.parent <= s)
      throw NumericalError("multifrontal analyze: supernode " + std::to_string(s) + " updates supernode " +
                           std::to_string(f.parent) + ", expected a later one");
    const double own = front_flops(f.cols, f.rows - f.cols);
    total_flops_ += own;
    f.subtree_flops += own;  // the children (earlier supernodes) have added theirs
    if (f.parent >= 0) fronts_[static_cast<std::size_t>(f.parent)].subtree_flops += f.subtree_flops;
  }
  build_tree();
  build_maps(L, col_start, row_index);
  entry_source_.assign(source, source + col_start[n_]);
  updates_.assign(static_cast<std::size_t>(ns), {});
  double update_bytes = 0.0;
  for (const Front& f : fronts_)
    update_bytes += 8.0 * static_cast<double>(f.rows - f.cols) * (f.rows - f.cols);
  keep_updates_ = update_bytes <= kKeptUpdateBytes;
}

void MultifrontalFactor::build_tree() {
  const int ns = static_cast<int>(fronts_.size());
  child_start_.assign(static_cast<std::size_t>(ns) + 1, 0);
  roots_.clear();
  for (int s = 0; s < ns; ++s) {
    const int p = fronts_[static_cast<std::size_t>(s)].parent;
    if (p < 0)
      roots_.push_back(s);
    else
      ++child_start_[static_cast<std::size_t>(p) + 1];
  }
  for (int s = 0; s < ns; ++s)
    child_start_[static_cast<std::size_t>(s) + 1] += child_start_[static_cast<std::size_t>(s)];
  children_.assign(static_cast<std::size_t>(child_start_.back()), 0);
  std::vector<int> next(child_start_.begin(), child_start_.end() - 1);
  for (int s = 0; s < ns; ++s) {
    const int p = fronts_[static_cast<std::size_t>(s)].parent;
    if (p >= 0) children_[static_cast<std::size_t>(next[static_cast<std::size_t>(p)]++)] = s;
  }
  // Postorder (depth first, children in increasing order), each subtree a contiguous range of it.
  postorder_.clear();
  subtree_begin_.assign(static_cast<std::size_t>(ns), 0);
  position_.assign(static_cast<std::size_t>(ns), 0);
  std::vector<std::pair<int, int>> stack;  // (supernode, its next child's index in children_)
  for (const int root : roots_) {
    subtree_begin_[static_cast<std::size_t>(root)] = static_cast<int>(postorder_.size());
    stack.emplace_back(root, child_start_[static_cast<std::size_t>(root)]);
    while (!stack.empty()) {
      const int s = stack.back().first;
      const int k = stack.back().second;
      if (k < child_start_[static_cast<std::size_t>(s) + 1]) {
        ++stack.back().second;
        const int c = children_[static_cast<std::size_t>(k)];
        subtree_begin_[static_cast<std::size_t>(c)] = static_cast<int>(postorder_.size());
        stack.emplace_back(c, child_start_[static_cast<std::size_t>(c)]);
      } else {
        position_[static_cast<std::size_t>(s)] = static_cast<int>(postorder_.size());
        postorder_.push_back(s);
        stack.pop_back();
      }
    }
  }
}

void MultifrontalFactor::build_maps(const cholmod_factor& L, const int* col_start, const int* row_index) {
  const int ns = static_cast<int>(fronts_.size());
  const int* pi = static_cast<const int*>(L.pi);
  const int* Ls = static_cast<const int*>(L.s);
  map_start_.assign(static_cast<std::size_t>(ns) + 1, 0);
  for (int s = 0; s < ns; ++s) {
    const Front& f = fronts_[static_cast<std::size_t>(s)];
    map_start_[static_cast<std::size_t>(s) + 1] = map_start_[static_cast<std::size_t>(s)] + f.rows - f.cols;
  }
  map_.assign(static_cast<std::size_t>(map_start_.back()), 0);
  entry_start_.assign(static_cast<std::size_t>(ns) + 1, 0);
  entry_offset_.assign(static_cast<std::size_t>(col_start[n_]), 0);
  std::vector<int> local(static_cast<std::size_t>(n_), -1);  // row → its row in the current front
  auto missing = [](const char* what, int s, int row) {
    return NumericalError(std::string("multifrontal analyze: ") + what + " row " + std::to_string(row) +
                          " is not in supernode " + std::to_string(s) + "'s pattern");
  };
  for (int s = 0; s < ns; ++s) {
    const Front& f = fronts_[static_cast<std::size_t>(s)];
    for (int k = 0; k < f.rows; ++k) local[static_cast<std::size_t>(Ls[pi[s] + k])] = k;
    for (int k = child_start_[static_cast<std::size_t>(s)]; k < child_start_[static_cast<std::size_t>(s) + 1];
         ++k) {
      const int c = children_[static_cast<std::size_t>(k)];
      const Front& fc = fronts_[static_cast<std::size_t>(c)];
      for (int r = fc.cols; r < fc.rows; ++r) {
        const int l = local[static_cast<std::size_t>(Ls[pi[c] + r])];
        if (l < 0) throw missing("a child's update", s, Ls[pi[c] + r]);
        map_[static_cast<std::size_t>(map_start_[static_cast<std::size_t>(c)] + r - fc.cols)] = l;
      }
    }
    entry_start_[static_cast<std::size_t>(s)] = col_start[f.first_col];
    for (int j = f.first_col; j < f.first_col + f.cols; ++j)
      for (int e = col_start[j]; e < col_start[j + 1]; ++e) {
        const int l = local[static_cast<std::size_t>(row_index[e])];
        if (l < 0) throw missing("an entry of A's", s, row_index[e]);
        entry_offset_[static_cast<std::size_t>(e)] = l + static_cast<Index>(j - f.first_col) * f.rows;
      }
    for (int k = 0; k < f.rows; ++k) local[static_cast<std::size_t>(Ls[pi[s] + k])] = -1;
  }
  entry_start_[static_cast<std::size_t>(ns)] = col_start[n_];
}

Index MultifrontalFactor::factorize(const double* values, cholmod_factor& L, cholmod_common& common) {
  if (L.xtype == CHOLMOD_PATTERN) {  // as cholmod_super_numeric does on its first call
    cholmod_change_factor(CHOLMOD_REAL, 1, 1, 1, 1, &L, &common);
    if (common.status < CHOLMOD_OK || L.x == nullptr)
      throw NumericalError("multifrontal factorize: CHOLMOD could not allocate L (status " +
                           std::to_string(common.status) + ")");
  }
  values_ = values;
  x_ = static_cast<double*>(L.x);
  failed_column_.store(static_cast<int>(n_));
  error_ = nullptr;
  if (in_parallel_team()) {
    factor_forest(true);  // tasks of the enclosing team
  } else if (omp_get_max_threads() > 1 && total_flops_ >= kTeamFlops) {
#pragma omp parallel
#pragma omp single
    factor_forest(true);
  } else {
    factor_range(0, static_cast<int>(postorder_.size()));
  }
  if (error_) std::rethrow_exception(error_);
  L.minor = static_cast<std::size_t>(failed_column_.load());
  return failed_column_.load();
}

void MultifrontalFactor::factor_forest(bool spawn) {
  for (const int root : roots_) {
#pragma omp task default(shared) firstprivate(root) if (spawn && roots_.size() > 1)
    factor_subtree(root, spawn);
  }
#pragma omp taskwait
}

void MultifrontalFactor::factor_subtree(int s, bool spawn) {
  try {
    bool spawned = false;
    for (int k = child_start_[static_cast<std::size_t>(s)]; k < child_start_[static_cast<std::size_t>(s) + 1];
         ++k) {
      const int c = children_[static_cast<std::size_t>(k)];
      if (spawn && fronts_[static_cast<std::size_t>(c)].subtree_flops >= kTaskFlops) {
        spawned = true;
#pragma omp task default(shared) firstprivate(c)
        factor_subtree(c, true);
      } else {
        factor_range(subtree_begin_[static_cast<std::size_t>(c)], position_[static_cast<std::size_t>(c)] + 1);
      }
    }
    if (spawned) {
#pragma omp taskwait
    }
    factor_front(s);
  } catch (...) {  // an exception must not leave a task: kept, rethrown by factorize()
#pragma omp critical(softinv_multifrontal_error)
    if (!error_) error_ = std::current_exception();
  }
}

void MultifrontalFactor::factor_range(int begin, int end) {
  for (int k = begin; k < end; ++k) factor_front(postorder_[static_cast<std::size_t>(k)]);
}

void MultifrontalFactor::factor_front(int s) {
  const Front& f = fronts_[static_cast<std::size_t>(s)];
  const Index below = f.rows - f.cols;
  std::vector<double>& U = updates_[static_cast<std::size_t>(s)];
  double* F = x_ + f.x_offset;  // the front's first cols columns: L's block, rows × cols
  std::fill_n(F, static_cast<Index>(f.rows) * f.cols, 0.0);
  // The rest: the update matrix, below × below, of which only the lower triangle is ever written or read
  // (the children's extend-add, the gram below, the parent's extend-add): zeroing it alone halves the
  // memset, in which callgrind counted a fifth of the trunk and cup factorisation's instructions.
  U.resize(static_cast<std::size_t>(below * below));
  for (Index q = 0; q < below; ++q) std::fill_n(U.data() + q * below + q, below - q, 0.0);
  for (int e = entry_start_[static_cast<std::size_t>(s)]; e < entry_start_[static_cast<std::size_t>(s) + 1];
       ++e)
    F[entry_offset_[static_cast<std::size_t>(e)]] = values_[entry_source_[static_cast<std::size_t>(e)]];
  for (int k = child_start_[static_cast<std::size_t>(s)]; k < child_start_[static_cast<std::size_t>(s) + 1];
       ++k) {
    const int c = children_[static_cast<std::size_t>(k)];
    extend_add(c, s, F, U.data());
    if (!keep_updates_) std::vector<double>().swap(updates_[static_cast<std::size_t>(c)]);
  }
  if (failed_column_.load(std::memory_order_relaxed) < n_) return;  // A is not positive definite: stop
  const int info = f.cols >= kTiledCols ? tiled_cholesky_lower(f.cols, F, f.rows)
                                        : blas::cholesky_lower(f.cols, F, f.rows);
  if (info != 0) {
    if (info < 0)
      throw NumericalError("multifrontal factorize: dpotrf rejected argument " + std::to_string(-info));
    const int column = f.first_col + info - 1;
    int seen = failed_column_.load();
    while (column < seen && !failed_column_.compare_exchange_weak(seen, column)) {
    }
    return;
  }
  if (below == 0) return;
  blas::solve_lower_transposed_right(below, f.cols, F, f.rows, F + f.cols, f.rows);
  blas::subtract_lower_gram(below, f.cols, F + f.cols, f.rows, U.data(), below);
}

void MultifrontalFactor::extend_add(int child, int s, double* F, double* U) const {
  const Front& fc = fronts_[static_cast<std::size_t>(child)];
  const Front& f = fronts_[static_cast<std::size_t>(s)];
  const Index uc = fc.rows - fc.cols, below = f.rows - f.cols;
  const double* Uc = updates_[static_cast<std::size_t>(child)].data();
  const int* map = map_.data() + map_start_[static_cast<std::size_t>(child)];
  for (Index q = 0; q < uc; ++q) {
    const int lq = map[q];
    // Column q of the child's update (rows q..uc, lower triangle) into column lq of the front: L's block
    // while lq < cols, else the update matrix (its rows shifted by cols).
    const bool in_l = lq < f.cols;
    double* column = in_l ? F + static_cast<Index>(lq) * f.rows : U + static_cast<Index>(lq - f.cols) * below;
    const int shift = in_l ? 0 : f.cols;
    const double* from = Uc + q * uc;
    for (Index p = q; p < uc; ++p) column[map[p] - shift] += from[p];
  }
}

}  // namespace softinv::cpu
