#pragma once
/// @file blas.hpp
/// The few BLAS kernels of the blocked compliance solve, on column-major double arrays, through the
/// Fortran interface of the BLAS that CHOLMOD links (OpenBLAS, kept on one thread by the backend). At the
/// sizes of a supernode times a block of rows (tens to hundreds × 16) OpenBLAS's small-matrix kernels beat
/// Eigen's packing GEMM.

extern "C" {
void dtrsm_(const char* side, const char* uplo, const char* transa, const char* diag, const int* m, const int* n,
            const double* alpha, const double* a, const int* lda, double* b, const int* ldb);
void dgemm_(const char* transa, const char* transb, const int* m, const int* n, const int* k, const double* alpha,
            const double* a, const int* lda, const double* b, const int* ldb, const double* beta, double* c,
            const int* ldc);
void dsyrk_(const char* uplo, const char* trans, const int* n, const int* k, const double* alpha, const double* a,
            const int* lda, const double* beta, double* c, const int* ldc);
}

namespace softinv::cpu::blas {

/// B ← L⁻¹ B with L (m × m) lower triangular, B (m × n).
inline void trsm_lower(int m, int n, const double* L, int ldl, double* B, int ldb) {
  const double one = 1.0;
  dtrsm_("L", "L", "N", "N", &m, &n, &one, L, &ldl, B, &ldb);
}

/// C ← A B with A (m × k), B (k × n), C (m × n).
inline void gemm_nn(int m, int n, int k, const double* A, int lda, const double* B, int ldb, double* C, int ldc) {
  const double one = 1.0, zero = 0.0;
  dgemm_("N", "N", &m, &n, &k, &one, A, &lda, B, &ldb, &zero, C, &ldc);
}

/// C ← C + Aᵀ B with A (k × m), B (k × n), C (m × n).
inline void gemm_tn(int m, int n, int k, const double* A, int lda, const double* B, int ldb, double* C, int ldc) {
  const double one = 1.0;
  dgemm_("T", "N", &m, &n, &k, &one, A, &lda, B, &ldb, &one, C, &ldc);
}

/// lower(C) ← lower(C + Aᵀ A) with A (k × n), C (n × n); the strict upper triangle of C is not touched.
inline void syrk_lower_tn(int n, int k, const double* A, int lda, double* C, int ldc) {
  const double one = 1.0;
  dsyrk_("L", "T", &n, &k, &one, A, &lda, &one, C, &ldc);
}

}  // namespace softinv::cpu::blas
