/// @file triangular_solve_cuda.cpp
/// TriangularCsr and TriangularSolve over cuSPARSE SpSM; see triangular_solve.hpp.

#include "gpu/triangular_solve.hpp"

namespace softinv::gpu {

namespace {
constexpr double kOne = 1.0;
}

TriangularCsr::TriangularCsr(std::int64_t n, std::int64_t nnz, std::int32_t* row_ptr, std::int32_t* col_index,
                             double* values, bool lower)
    : n_(n), values_(values) {
  SOFTINV_GPU_CHECK(cusparseCreateCsr(&descr_, n, n, nnz, row_ptr, col_index, values, CUSPARSE_INDEX_32I,
                                      CUSPARSE_INDEX_32I, CUSPARSE_INDEX_BASE_ZERO, CUDA_R_64F));
  cusparseFillMode_t fill = lower ? CUSPARSE_FILL_MODE_LOWER : CUSPARSE_FILL_MODE_UPPER;
  cusparseDiagType_t diag = CUSPARSE_DIAG_TYPE_NON_UNIT;
  try {
    SOFTINV_GPU_CHECK(cusparseSpMatSetAttribute(descr_, CUSPARSE_SPMAT_FILL_MODE, &fill, sizeof fill));
    SOFTINV_GPU_CHECK(cusparseSpMatSetAttribute(descr_, CUSPARSE_SPMAT_DIAG_TYPE, &diag, sizeof diag));
  } catch (...) {
    cusparseDestroySpMat(descr_);
    throw;
  }
}

TriangularCsr::~TriangularCsr() {
  if (descr_ != nullptr) cusparseDestroySpMat(descr_);  // a destructor does not throw: status unchecked
}

TriangularSolve::TriangularSolve(cusparseHandle_t handle, const TriangularCsr& T, std::int64_t columns,
                                 double* B, double* C)
    : handle_(handle), T_(T), columns_(columns) {
  const std::int64_t n = T.order();
  try {
    SOFTINV_GPU_CHECK(cusparseCreateDnMat(&B_, n, columns, n, B, CUDA_R_64F, CUSPARSE_ORDER_COL));
    SOFTINV_GPU_CHECK(cusparseCreateDnMat(&C_, n, columns, n, C, CUDA_R_64F, CUSPARSE_ORDER_COL));
    SOFTINV_GPU_CHECK(cusparseSpSM_createDescr(&spsm_));
    std::size_t bytes = 0;
    SOFTINV_GPU_CHECK(cusparseSpSM_bufferSize(handle_, CUSPARSE_OPERATION_NON_TRANSPOSE,
                                              CUSPARSE_OPERATION_NON_TRANSPOSE, &kOne, T.descriptor(), B_, C_,
                                              CUDA_R_64F, CUSPARSE_SPSM_ALG_DEFAULT, spsm_, &bytes));
    buffer_.reserve(bytes > 0 ? bytes : 1);
    SOFTINV_GPU_CHECK(cusparseSpSM_analysis(handle_, CUSPARSE_OPERATION_NON_TRANSPOSE,
                                            CUSPARSE_OPERATION_NON_TRANSPOSE, &kOne, T.descriptor(), B_, C_,
                                            CUDA_R_64F, CUSPARSE_SPSM_ALG_DEFAULT, spsm_, buffer_.data()));
  } catch (...) {
    release();
    throw;
  }
}

TriangularSolve::~TriangularSolve() { release(); }

void TriangularSolve::release() noexcept {
  // Statuses unchecked: this runs in the destructor, which does not throw.
  if (spsm_ != nullptr) cusparseSpSM_destroyDescr(spsm_);
  if (C_ != nullptr) cusparseDestroyDnMat(C_);
  if (B_ != nullptr) cusparseDestroyDnMat(B_);
  spsm_ = nullptr;
  C_ = nullptr;
  B_ = nullptr;
}

void TriangularSolve::update_values() {
  SOFTINV_GPU_CHECK(cusparseSpSM_updateMatrix(handle_, spsm_, T_.values(), CUSPARSE_SPSM_UPDATE_GENERAL));
}

void TriangularSolve::solve() {
  SOFTINV_GPU_CHECK(cusparseSpSM_solve(handle_, CUSPARSE_OPERATION_NON_TRANSPOSE,
                                       CUSPARSE_OPERATION_NON_TRANSPOSE, &kOne, T_.descriptor(), B_, C_,
                                       CUDA_R_64F, CUSPARSE_SPSM_ALG_DEFAULT, spsm_));
}

}  // namespace softinv::gpu
