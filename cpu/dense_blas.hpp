#pragma once
/// @file dense_blas.hpp
/// The dense kernels of the blocked compliance solve and of the multifrontal factorisation, on the BLAS
/// (OpenBLAS, which picks AVX2 / AVX-512 kernels for the machine at run time) instead of Eigen's, which are
/// compiled for the baseline x86-64 (SSE2) of a portable build. Column-major, Fortran BLAS interface (the one
/// CHOLMOD already links). Header-only.

#include "core/types.hpp"

// The Fortran BLAS / LAPACK names are theirs, not ours.
// NOLINTBEGIN(readability-identifier-naming)
extern "C" {
void dtrsm_(const char* side, const char* uplo, const char* transa, const char* diag, const int* m,
            const int* n, const double* alpha, const double* a, const int* lda, double* b, const int* ldb);
void dgemm_(const char* transa, const char* transb, const int* m, const int* n, const int* k,
            const double* alpha, const double* a, const int* lda, const double* b, const int* ldb,
            const double* beta, double* c, const int* ldc);
void dsyrk_(const char* uplo, const char* trans, const int* n, const int* k, const double* alpha,
            const double* a, const int* lda, const double* beta, double* c, const int* ldc);
void dpotrf_(const char* uplo, const int* n, double* a, const int* lda, int* info);  // LAPACK (in OpenBLAS)
}
// NOLINTEND(readability-identifier-naming)

namespace softinv::cpu::blas {

/// B ← L⁻¹ B. @param[in] L (n × n, leading dimension ldl) lower triangle used; @param[in,out] B (n × w, ldb)
inline void solve_lower(Index n, Index w, const double* L, Index ldl, double* B, Index ldb) {
  const int ni = static_cast<int>(n), wi = static_cast<int>(w), la = static_cast<int>(ldl),
            lb = static_cast<int>(ldb);
  const double one = 1.0;
  dtrsm_("L", "L", "N", "N", &ni, &wi, &one, L, &la, B, &lb);
}

/// C ← alpha op(A) op(B) + beta C, op = transpose where `trans_a` / `trans_b`; C is m × n, the inner size k.
inline void gemm(bool trans_a, bool trans_b, Index m, Index n, Index k, double alpha, const double* A,
                 Index lda, const double* B, Index ldb, double beta, double* C, Index ldc) {
  const int mi = static_cast<int>(m), ni = static_cast<int>(n), ki = static_cast<int>(k);
  const int la = static_cast<int>(lda), lb = static_cast<int>(ldb), lc = static_cast<int>(ldc);
  dgemm_(trans_a ? "T" : "N", trans_b ? "T" : "N", &mi, &ni, &ki, &alpha, A, &la, B, &lb, &beta, C, &lc);
}

/// Cholesky of the lower triangle in place, A = L Lᵀ. @param[in,out] A (n × n, lda)
/// @return 0, or k > 0 when the leading minor of order k is not positive definite (LAPACK's info)
inline int cholesky_lower(Index n, double* A, Index lda) {
  const int ni = static_cast<int>(n), la = static_cast<int>(lda);
  int info = 0;
  dpotrf_("L", &ni, A, &la, &info);
  return info;
}

/// B ← B L⁻ᵀ. @param[in] L (n × n, ldl) lower triangle used; @param[in,out] B (m × n, ldb)
inline void solve_lower_transposed_right(Index m, Index n, const double* L, Index ldl, double* B, Index ldb) {
  const int mi = static_cast<int>(m), ni = static_cast<int>(n), la = static_cast<int>(ldl),
            lb = static_cast<int>(ldb);
  const double one = 1.0;
  dtrsm_("R", "L", "T", "N", &mi, &ni, &one, L, &la, B, &lb);
}

/// Lower triangle of C ← C − B Bᵀ. @param[in] B (n × k, ldb); @param[in,out] C (n × n, ldc)
inline void subtract_lower_gram(Index n, Index k, const double* B, Index ldb, double* C, Index ldc) {
  const int ni = static_cast<int>(n), ki = static_cast<int>(k), lb = static_cast<int>(ldb),
            lc = static_cast<int>(ldc);
  const double minus_one = -1.0, one = 1.0;
  dsyrk_("L", "N", &ni, &ki, &minus_one, B, &lb, &one, C, &lc);
}

}  // namespace softinv::cpu::blas
