/// @file multifrontal_plan_cuda.cpp
/// make_multifrontal_plan over CHOLMOD, and the sequential reference of the numeric phases. Compiled in CUDA
/// builds only (the `_cuda.cpp` rule of gpu/CMakeLists.txt), as only gpu-multifrontal uses it.

#include "gpu/multifrontal_plan.hpp"

#include <cholmod.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/errors.hpp"
#include "cpu/cholmod_settings.hpp"
#include "gpu/cholmod_permutation.hpp"

namespace softinv::gpu {

namespace {

/// CHOLMOD's symbolic factor of A under `ordering` (Best: both AMD and METIS, CHOLMOD keeping the smaller
/// factor), with the cpu backend's amalgamation settings; freed with its owner.
class SymbolicFactor {
 public:
  SymbolicFactor(const SparseMatrix& A, cpu::CholmodOrdering ordering) {
    cholmod_start(&common_);
    cpu::configure_cpu_common(common_, ordering);
    cholmod_sparse view{};
    view.nrow = view.ncol = static_cast<std::size_t>(A.rows());
    view.nzmax = static_cast<std::size_t>(A.nonZeros());
    view.p = const_cast<int*>(A.outerIndexPtr());
    view.i = const_cast<int*>(A.innerIndexPtr());
    view.stype = -1;  // CHOLMOD reads the lower triangle
    view.itype = CHOLMOD_INT;
    view.xtype = CHOLMOD_PATTERN;
    view.dtype = CHOLMOD_DOUBLE;
    view.sorted = 1;
    view.packed = 1;
    L_ = cholmod_analyze(&view, &common_);
    if (L_ == nullptr || common_.status < CHOLMOD_OK || L_->is_super == 0) {
      const int status = common_.status;
      release();
      throw NumericalError("gpu-multifrontal: CHOLMOD's supernodal analysis failed (status " +
                           std::to_string(status) + ")");
    }
  }
  ~SymbolicFactor() { release(); }
  SymbolicFactor(const SymbolicFactor&) = delete;
  SymbolicFactor& operator=(const SymbolicFactor&) = delete;
  [[nodiscard]] const cholmod_factor& get() const { return *L_; }

 private:
  void release() {
    if (L_ != nullptr) cholmod_free_factor(&L_, &common_);
    cholmod_finish(&common_);
  }
  cholmod_common common_{};
  cholmod_factor* L_ = nullptr;
};

/// The supernodal tree's flops, critical path and height (OrderingCost).
OrderingCost ordering_cost(const cholmod_factor& L) {
  const auto ns = static_cast<std::int64_t>(L.nsuper);
  const auto* super = static_cast<const int*>(L.super);
  const auto* pi = static_cast<const int*>(L.pi);
  const auto* s = static_cast<const int*>(L.s);
  std::vector<std::int64_t> col_front(L.n);
  for (std::int64_t k = 0; k < ns; ++k)
    std::fill(col_front.begin() + super[k], col_front.begin() + super[k + 1], k);
  std::vector<double> path(static_cast<std::size_t>(ns), 0.0);
  std::vector<int> height(static_cast<std::size_t>(ns), 1);
  OrderingCost cost;
  for (std::int64_t k = 0; k < ns; ++k) {  // children precede their parent (CHOLMOD's postorder)
    const int cols = super[k + 1] - super[k];
    const int rows = pi[k + 1] - pi[k];
    for (int j = 0; j < cols; ++j) cost.flops += static_cast<double>(rows - j) * (rows - j);
    const auto kk = static_cast<std::size_t>(k);
    path[kk] += 2.0 + (cols + 15) / 16;
    cost.critical_panels = std::max(cost.critical_panels, path[kk]);
    cost.levels = std::max(cost.levels, height[kk]);
    if (rows == cols) continue;
    const auto p = static_cast<std::size_t>(col_front[static_cast<std::size_t>(s[pi[k] + cols])]);
    path[p] = std::max(path[p], path[kk]);
    height[p] = std::max(height[p], height[kk] + 1);
  }
  return cost;
}

/// The fronts, their rows, parents and levels, and the sizes of L and of the update pool.
void build_fronts(const cholmod_factor& L, MultifrontalPlan& plan, std::vector<std::int32_t>& parent) {
  const auto ns = static_cast<std::int32_t>(L.nsuper);
  const auto* super = static_cast<const int*>(L.super);
  const auto* pi = static_cast<const int*>(L.pi);
  const auto* px = static_cast<const int*>(L.px);
  const auto* s = static_cast<const int*>(L.s);
  plan.row_index.assign(s, s + pi[ns]);
  std::vector<std::int32_t> col_front(static_cast<std::size_t>(plan.n));
  plan.fronts.assign(static_cast<std::size_t>(ns), MultifrontalFront{});
  parent.assign(static_cast<std::size_t>(ns), -1);
  std::vector<int> level(static_cast<std::size_t>(ns), 0);
  std::int64_t update = 0;
  for (std::int32_t k = 0; k < ns; ++k) {
    MultifrontalFront& f = plan.fronts[static_cast<std::size_t>(k)];
    f.first_col = super[k];
    f.cols = super[k + 1] - super[k];
    f.rows = pi[k + 1] - pi[k];
    f.row_offset = pi[k];
    f.x_offset = px[k];
    f.u_offset = update;
    const std::int64_t below = f.rows - f.cols;
    update += below * below;
    std::fill(col_front.begin() + f.first_col, col_front.begin() + f.first_col + f.cols, k);
  }
  for (std::int32_t k = 0; k < ns; ++k) {  // children precede their parent (CHOLMOD's postorder)
    const MultifrontalFront& f = plan.fronts[static_cast<std::size_t>(k)];
    if (f.rows == f.cols) continue;
    const std::int32_t p = col_front[static_cast<std::size_t>(s[pi[k] + f.cols])];
    if (p <= k)
      throw NumericalError("gpu-multifrontal: supernode " + std::to_string(k) + " updates supernode " +
                           std::to_string(p) + ", expected a later one");
    parent[static_cast<std::size_t>(k)] = p;
    level[static_cast<std::size_t>(p)] =
        std::max(level[static_cast<std::size_t>(p)], level[static_cast<std::size_t>(k)] + 1);
  }
  plan.levels.assign(static_cast<std::size_t>(*std::max_element(level.begin(), level.end())) + 1, {});
  for (std::int32_t k = 0; k < ns; ++k)
    plan.levels[static_cast<std::size_t>(level[static_cast<std::size_t>(k)])].push_back(k);
  plan.factor_size = static_cast<std::int64_t>(L.xsize);
  plan.update_size = update;
}

/// Position of `row` among front f's rows (they are sorted), or −1.
std::int32_t local_row(const MultifrontalPlan& plan, const MultifrontalFront& f, std::int32_t row) {
  const auto first = plan.row_index.begin() + f.row_offset;
  const auto last = first + f.rows;
  const auto it = std::lower_bound(first, last, row);
  return it != last && *it == row ? static_cast<std::int32_t>(it - first) : -1;
}

/// Each child's list and its update rows' positions in its parent's rows.
void build_children(MultifrontalPlan& plan, const std::vector<std::int32_t>& parent) {
  const auto ns = static_cast<std::int32_t>(plan.fronts.size());
  std::vector<std::int32_t> count(static_cast<std::size_t>(ns) + 1, 0);
  for (const std::int32_t p : parent)
    if (p >= 0) ++count[static_cast<std::size_t>(p) + 1];
  for (std::int32_t k = 0; k < ns; ++k)
    count[static_cast<std::size_t>(k) + 1] += count[static_cast<std::size_t>(k)];
  plan.children.assign(static_cast<std::size_t>(count.back()), 0);
  std::vector<std::int32_t> next(count.begin(), count.end() - 1);
  plan.parent_rows.clear();
  for (std::int32_t k = 0; k < ns; ++k) {
    MultifrontalFront& f = plan.fronts[static_cast<std::size_t>(k)];
    f.child_begin = count[static_cast<std::size_t>(k)];
    f.child_end = count[static_cast<std::size_t>(k) + 1];
    f.map_offset = static_cast<std::int32_t>(plan.parent_rows.size());
    const std::int32_t p = parent[static_cast<std::size_t>(k)];
    if (p < 0) continue;
    plan.children[static_cast<std::size_t>(next[static_cast<std::size_t>(p)]++)] = k;
    const MultifrontalFront& fp = plan.fronts[static_cast<std::size_t>(p)];
    for (std::int32_t r = f.cols; r < f.rows; ++r) {
      const std::int32_t l = local_row(plan, fp, plan.row_index[static_cast<std::size_t>(f.row_offset + r)]);
      if (l < 0)
        throw NumericalError("gpu-multifrontal: supernode " + std::to_string(k) +
                             "'s update rows are not in its parent's pattern");
      plan.parent_rows.push_back(l);
    }
  }
}

/// Where each entry of tril(P A Pᵀ) goes: its front, and its place in the front's block, grouped by front.
void build_entries(const SparseMatrix& A, MultifrontalPlan& plan) {
  std::vector<std::int32_t> col_front(static_cast<std::size_t>(plan.n));
  for (std::size_t k = 0; k < plan.fronts.size(); ++k)
    for (std::int32_t j = 0; j < plan.fronts[k].cols; ++j)
      col_front[static_cast<std::size_t>(plan.fronts[k].first_col + j)] = static_cast<std::int32_t>(k);
  std::vector<std::vector<std::pair<std::int32_t, std::int32_t>>> by_front(plan.fronts.size());
  for (Index c = 0; c < A.cols(); ++c)
    for (int k = A.outerIndexPtr()[c]; k < A.outerIndexPtr()[c + 1]; ++k) {
      const std::int32_t i = plan.perm_inv[static_cast<std::size_t>(A.innerIndexPtr()[k])];
      const std::int32_t j = plan.perm_inv[static_cast<std::size_t>(c)];
      if (i < j) continue;  // the upper triangle of P A Pᵀ: its mirror entry is the one used
      const std::int32_t s = col_front[static_cast<std::size_t>(j)];
      const MultifrontalFront& f = plan.fronts[static_cast<std::size_t>(s)];
      const std::int32_t l = local_row(plan, f, i);
      if (l < 0) throw NumericalError("gpu-multifrontal: an entry of A is not in its factor's pattern");
      by_front[static_cast<std::size_t>(s)].emplace_back(k, l + (j - f.first_col) * f.rows);
    }
  plan.entry_source.clear();
  plan.entry_target.clear();
  for (std::size_t s = 0; s < by_front.size(); ++s) {
    plan.fronts[s].entry_begin = static_cast<std::int32_t>(plan.entry_source.size());
    for (const auto& [source, target] : by_front[s]) {
      plan.entry_source.push_back(source);
      plan.entry_target.push_back(target);
    }
    plan.fronts[s].entry_end = static_cast<std::int32_t>(plan.entry_source.size());
  }
}

}  // namespace

namespace {

/// The plan on the symbolic factor L of A, whose cost is `cost`.
MultifrontalPlan plan_on(const SparseMatrix& A, const cholmod_factor& L, const OrderingCost& cost) {
  MultifrontalPlan plan;
  plan.n = A.rows();
  plan.metis = L.ordering == CHOLMOD_METIS;
  plan.cost = cost;
  cholmod_permutation(L, "gpu-multifrontal", plan.perm, plan.perm_inv);
  std::vector<std::int32_t> parent;
  build_fronts(L, plan, parent);
  build_children(plan, parent);
  build_entries(A, plan);
  return plan;
}

}  // namespace

MultifrontalPlan make_multifrontal_plan(const SparseMatrix& A, MultifrontalOrdering ordering) {
  if (A.rows() != A.cols() || A.rows() == 0 || !A.isCompressed())
    throw InvalidArgument("gpu-multifrontal: expected a non-empty, square, compressed matrix, got " +
                          std::to_string(A.rows()) + " × " + std::to_string(A.cols()));
  if (ordering == MultifrontalOrdering::LeastFill) {
    const SymbolicFactor best(A, cpu::CholmodOrdering::Best);
    return plan_on(A, best.get(), ordering_cost(best.get()));
  }
  const SymbolicFactor amd(A, cpu::CholmodOrdering::Amd);
  const SymbolicFactor metis(A, cpu::CholmodOrdering::Metis);
  const OrderingCost amd_cost = ordering_cost(amd.get());
  const OrderingCost metis_cost = ordering_cost(metis.get());
  return metis_cost.estimated_us() < amd_cost.estimated_us() ? plan_on(A, metis.get(), metis_cost)
                                                             : plan_on(A, amd.get(), amd_cost);
}

namespace {

/// Front f's assembled dense matrix (rows × rows, column-major, lower triangle): A's entries and the
/// children's update matrices.
std::vector<double> assemble_front(const MultifrontalPlan& plan, const MultifrontalFront& f,
                                   const double* values, const std::vector<std::vector<double>>& updates) {
  const Index R = f.rows;
  std::vector<double> F(static_cast<std::size_t>(R * R), 0.0);
  for (std::int32_t e = f.entry_begin; e < f.entry_end; ++e) {
    const std::int32_t t = plan.entry_target[static_cast<std::size_t>(e)];
    F[static_cast<std::size_t>(t % f.rows + (t / f.rows) * R)] =
        values[plan.entry_source[static_cast<std::size_t>(e)]];
  }
  for (std::int32_t k = f.child_begin; k < f.child_end; ++k) {
    const std::int32_t c = plan.children[static_cast<std::size_t>(k)];
    const MultifrontalFront& fc = plan.fronts[static_cast<std::size_t>(c)];
    const Index uc = fc.rows - fc.cols;
    const std::int32_t* map = plan.parent_rows.data() + fc.map_offset;
    const std::vector<double>& U = updates[static_cast<std::size_t>(c)];
    for (Index q = 0; q < uc; ++q)
      for (Index p = q; p < uc; ++p)
        F[static_cast<std::size_t>(map[p] + map[q] * R)] += U[static_cast<std::size_t>(p + q * uc)];
  }
  return F;
}

}  // namespace

Index reference_factorize(const MultifrontalPlan& plan, const double* values, std::vector<double>& L) {
  L.assign(static_cast<std::size_t>(plan.factor_size), 0.0);
  std::vector<std::vector<double>> updates(plan.fronts.size());
  for (std::size_t s = 0; s < plan.fronts.size(); ++s) {  // children precede their parents
    const MultifrontalFront& f = plan.fronts[s];
    const Index R = f.rows, C = f.cols, B = R - C;
    std::vector<double> F = assemble_front(plan, f, values, updates);
    for (Index j = 0; j < C; ++j) {  // right-looking Cholesky of the first C columns, Schur complement below
      const double d = F[static_cast<std::size_t>(j + j * R)];
      if (!(d > 0.0)) return f.first_col + j;
      const double pivot = std::sqrt(d);
      for (Index i = j; i < R; ++i) F[static_cast<std::size_t>(i + j * R)] /= pivot;
      for (Index k = j + 1; k < R; ++k)
        for (Index i = k; i < R; ++i)
          F[static_cast<std::size_t>(i + k * R)] -=
              F[static_cast<std::size_t>(i + j * R)] * F[static_cast<std::size_t>(k + j * R)];
    }
    for (Index j = 0; j < C; ++j)
      for (Index i = j; i < R; ++i)
        L[static_cast<std::size_t>(f.x_offset + i + j * R)] = F[static_cast<std::size_t>(i + j * R)];
    std::vector<double>& U = updates[s];
    U.assign(static_cast<std::size_t>(B * B), 0.0);
    for (Index q = 0; q < B; ++q)
      for (Index p = q; p < B; ++p)
        U[static_cast<std::size_t>(p + q * B)] = F[static_cast<std::size_t>(C + p + (C + q) * R)];
    for (std::int32_t k = f.child_begin; k < f.child_end; ++k)
      std::vector<double>().swap(
          updates[static_cast<std::size_t>(plan.children[static_cast<std::size_t>(k)])]);
  }
  return plan.n;
}

void reference_forward(const MultifrontalPlan& plan, const std::vector<double>& L, double* Z, Index m) {
  const Index n = plan.n;
  for (const MultifrontalFront& f : plan.fronts) {
    const double* Lf = L.data() + f.x_offset;
    const Index R = f.rows, C = f.cols;
    for (Index c = 0; c < m; ++c) {
      double* z = Z + c * n;
      for (Index j = 0; j < C; ++j) {
        const double x = z[f.first_col + j] /= Lf[j + j * R];
        for (Index i = j + 1; i < R; ++i)
          z[plan.row_index[static_cast<std::size_t>(f.row_offset + i)]] -= Lf[i + j * R] * x;
      }
    }
  }
}

void reference_backward(const MultifrontalPlan& plan, const std::vector<double>& L, double* x) {
  for (auto it = plan.fronts.rbegin(); it != plan.fronts.rend(); ++it) {
    const MultifrontalFront& f = *it;
    const double* Lf = L.data() + f.x_offset;
    const Index R = f.rows, C = f.cols;
    for (Index j = C - 1; j >= 0; --j) {
      double v = x[f.first_col + j];
      for (Index i = j + 1; i < R; ++i)
        v -= Lf[i + j * R] * x[plan.row_index[static_cast<std::size_t>(f.row_offset + i)]];
      x[f.first_col + j] = v / Lf[j + j * R];
    }
  }
}

}  // namespace softinv::gpu
