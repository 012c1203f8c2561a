#pragma once
/// @file cholmod_view.hpp
/// Symmetric CSC matrices as cholmod_sparse views (no copy), for the CHOLMOD calls of cpu/.
/// Internal to cpu/ (the header includes cholmod.h).

#include <cstddef>

#include <cholmod.h>

#include "core/types.hpp"

namespace softinv::cpu {

/// A symmetric n × n matrix of which CHOLMOD reads the lower triangle (stype −1): sorted, packed CSC with int
/// indices. CHOLMOD does not write through it.
/// @param[in] p  (n + 1) column starts; @param[in] i, x  (nnz) row indices and values
inline cholmod_sparse symmetric_lower_view(Index n, std::size_t nnz, const int* p, const int* i, const double* x) {
  cholmod_sparse s{};
  s.nrow = s.ncol = static_cast<std::size_t>(n);
  s.nzmax = nnz;
  s.p = const_cast<int*>(p);
  s.i = const_cast<int*>(i);
  s.x = const_cast<double*>(x);
  s.stype = -1;
  s.itype = CHOLMOD_INT;
  s.xtype = CHOLMOD_REAL;
  s.dtype = CHOLMOD_DOUBLE;
  s.sorted = 1;
  s.packed = 1;
  return s;
}

/// A's lower triangle (A compressed, both triangles stored; the upper one is ignored).
inline cholmod_sparse symmetric_lower_view(const SparseMatrix& A) {
  return symmetric_lower_view(A.rows(), static_cast<std::size_t>(A.nonZeros()), A.outerIndexPtr(),
                              A.innerIndexPtr(), A.valuePtr());
}

}  // namespace softinv::cpu
