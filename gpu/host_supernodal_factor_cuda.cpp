/// @file host_supernodal_factor_cuda.cpp
/// HostSupernodalFactor over CHOLMOD (SuiteSparse 5). Compiled in CUDA builds only (the `_cuda.cpp` rule of
/// gpu/CMakeLists.txt), as only gpu-sparse uses it.

#include "gpu/host_supernodal_factor.hpp"

#include <cholmod.h>

#include <string>

#include "core/errors.hpp"
#include "gpu/cholmod_permutation.hpp"

namespace softinv::gpu {

struct HostSupernodalFactor::Impl {
  cholmod_common common{};
  cholmod_factor* L = nullptr;
};

namespace {

/// A non-owning CHOLMOD view of A's upper triangle (stype = 1: CHOLMOD reads entries with row ≤ column).
cholmod_sparse upper_view(const SparseMatrix& A) {
  cholmod_sparse view{};
  view.nrow = static_cast<std::size_t>(A.rows());
  view.ncol = static_cast<std::size_t>(A.cols());
  view.nzmax = static_cast<std::size_t>(A.nonZeros());
  view.p = const_cast<int*>(A.outerIndexPtr());
  view.i = const_cast<int*>(A.innerIndexPtr());
  view.x = const_cast<double*>(A.valuePtr());
  view.stype = 1;
  view.itype = CHOLMOD_INT;
  view.xtype = CHOLMOD_REAL;
  view.dtype = CHOLMOD_DOUBLE;
  view.sorted = 1;
  view.packed = 1;
  return view;
}

/// Lower CSR pattern of L (and its sources) from the CSC pattern, by a counting transpose.
void build_csr(FactorPattern& f) {
  const auto n = static_cast<std::size_t>(f.n);
  const std::size_t nnz = f.csc_row.size();
  f.csr_row_ptr.assign(n + 1, 0);
  for (const std::int32_t r : f.csc_row) ++f.csr_row_ptr[static_cast<std::size_t>(r) + 1];
  for (std::size_t i = 0; i < n; ++i) f.csr_row_ptr[i + 1] += f.csr_row_ptr[i];
  f.csr_col.resize(nnz);
  f.csr_source.resize(nnz);
  std::vector<std::int32_t> next(f.csr_row_ptr.begin(), f.csr_row_ptr.end() - 1);
  for (std::size_t j = 0; j < n; ++j)
    for (auto k = static_cast<std::size_t>(f.csc_col_ptr[j]);
         k < static_cast<std::size_t>(f.csc_col_ptr[j + 1]); ++k) {
      const auto dst = static_cast<std::size_t>(next[static_cast<std::size_t>(f.csc_row[k])]++);
      f.csr_col[dst] = static_cast<std::int32_t>(j);  // columns come in increasing order: rows stay sorted
      f.csr_source[dst] = f.csc_source[k];
    }
}

/// CSC pattern of L from CHOLMOD's supernodal symbolic factor: in supernode s (columns k1 ≤ j < k2, row
/// indices Ls[pi[s] ..], values a column-major nsrow × (k2 − k1) block at px[s]), column j holds the rows
/// Ls[pi[s] + j − k1 ..] from its diagonal down.
void build_csc(const cholmod_factor& L, FactorPattern& f) {
  const auto* super = static_cast<const int*>(L.super);
  const auto* pi = static_cast<const int*>(L.pi);
  const auto* px = static_cast<const int*>(L.px);
  const auto* s = static_cast<const int*>(L.s);
  f.csc_col_ptr.assign(static_cast<std::size_t>(f.n) + 1, 0);
  f.csc_row.clear();
  f.csc_source.clear();
  for (std::size_t sn = 0; sn < L.nsuper; ++sn) {
    const int k1 = super[sn];
    const int k2 = super[sn + 1];
    const int nsrow = pi[sn + 1] - pi[sn];
    for (int j = k1; j < k2; ++j) {
      const int jj = j - k1;
      for (int ii = jj; ii < nsrow; ++ii) {
        f.csc_row.push_back(s[pi[sn] + ii]);
        f.csc_source.push_back(px[sn] + jj * nsrow + ii);
      }
      f.csc_col_ptr[static_cast<std::size_t>(j) + 1] = static_cast<std::int32_t>(f.csc_row.size());
    }
  }
}

}  // namespace

HostSupernodalFactor::HostSupernodalFactor() : impl_(new Impl) {
  cholmod_start(&impl_->common);
  impl_->common.supernodal = CHOLMOD_SUPERNODAL;
  impl_->common.final_ll = 1;
  impl_->common.print = 0;
}

HostSupernodalFactor::~HostSupernodalFactor() {
  if (impl_->L != nullptr) cholmod_free_factor(&impl_->L, &impl_->common);
  cholmod_finish(&impl_->common);
  delete impl_;
}

FactorPattern HostSupernodalFactor::analyze(const SparseMatrix& A) {
  if (impl_->L != nullptr) cholmod_free_factor(&impl_->L, &impl_->common);
  cholmod_sparse view = upper_view(A);
  impl_->L = cholmod_analyze(&view, &impl_->common);
  if (impl_->L == nullptr || impl_->common.status < CHOLMOD_OK)
    throw NumericalError("gpu-sparse: CHOLMOD analysis failed (status " +
                         std::to_string(impl_->common.status) + ")");
  const cholmod_factor& L = *impl_->L;
  if (L.is_super == 0)
    throw NumericalError("gpu-sparse: expected a supernodal CHOLMOD analysis, got a simplicial one");
  FactorPattern f;
  f.n = A.rows();
  cholmod_permutation(L, "gpu-sparse", f.perm, f.perm_inv);
  f.supernodal_size = L.xsize;
  build_csc(L, f);
  build_csr(f);
  return f;
}

void HostSupernodalFactor::factorize(const SparseMatrix& A) {
  if (impl_->L == nullptr) throw InvalidArgument("gpu-sparse: expected analyze() before factorize()");
  cholmod_sparse view = upper_view(A);
  const int ok = cholmod_factorize(&view, impl_->L, &impl_->common);
  if (ok == 0 || impl_->common.status == CHOLMOD_NOT_POSDEF || impl_->L->minor < impl_->L->n)
    throw NumericalError("gpu-sparse: the system matrix is not positive definite (CHOLMOD: column " +
                         std::to_string(impl_->L->minor) + " of " + std::to_string(impl_->L->n) + ")");
  if (impl_->L->is_super == 0) throw NumericalError("gpu-sparse: CHOLMOD returned a simplicial factor");
}

const double* HostSupernodalFactor::supernodal_values() const {
  return impl_ == nullptr || impl_->L == nullptr ? nullptr : static_cast<const double*>(impl_->L->x);
}

}  // namespace softinv::gpu
