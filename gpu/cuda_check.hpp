#pragma once
/// @file cuda_check.hpp
/// Turns the status of every CUDA runtime, cuSPARSE, cuBLAS and cuSOLVER call into a typed CudaError.
/// One overload of check() per library; SOFTINV_GPU_CHECK only forwards the call's text to it.

#include <cublas_v2.h>
#include <cuda_runtime.h>
#include <cusolverDn.h>
#include <cusparse.h>

#include "core/errors.hpp"

namespace softinv::gpu {

/// Text of a cuSOLVER status (the library has no function for it).
const char* cusolver_status_text(cusolverStatus_t status);

/// @param[in] status  return value of a CUDA runtime call
/// @param[in] call    the call's source text, for the message
inline void check(cudaError_t status, const char* call) {
  if (status != cudaSuccess) {
    (void)cudaGetLastError();  // clear a non-sticky error, so that the next launch check does not report it
    throw CudaError("CUDA runtime", call, static_cast<int>(status), cudaGetErrorString(status));
  }
}

inline void check(cusparseStatus_t status, const char* call) {
  if (status != CUSPARSE_STATUS_SUCCESS)
    throw CudaError("cuSPARSE", call, static_cast<int>(status), cusparseGetErrorString(status));
}

inline void check(cublasStatus_t status, const char* call) {
  if (status != CUBLAS_STATUS_SUCCESS)
    throw CudaError("cuBLAS", call, static_cast<int>(status), cublasGetStatusString(status));
}

inline void check(cusolverStatus_t status, const char* call) {
  if (status != CUSOLVER_STATUS_SUCCESS)
    throw CudaError("cuSOLVER", call, static_cast<int>(status), cusolver_status_text(status));
}

/// Checks the launch of the kernel named `kernel` (launch errors are reported by cudaGetLastError).
inline void check_launch(const char* kernel) { check(cudaGetLastError(), kernel); }

}  // namespace softinv::gpu

/// Checks a CUDA / cuSPARSE / cuBLAS / cuSOLVER call, naming it in the error: forwards to
/// softinv::gpu::check.
#define SOFTINV_GPU_CHECK(call) ::softinv::gpu::check((call), #call)
