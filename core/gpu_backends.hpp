#pragma once
/// @file gpu_backends.hpp
/// The GPU backends' entry points, declared once here and implemented in gpu/ (CUDA), or by gpu/stub.cpp
/// when built without CUDA, where they throw NotCompiledError naming the CMake option SOFTINV_CUDA.

#include <memory>
#include <string>

#include "core/compliance_backend.hpp"

namespace softinv::gpu {

/// True when this build contains the CUDA backends.
bool compiled();

/// True when a CUDA device is usable; `why` receives the reason when it is not.
bool device_available(std::string* why = nullptr);

/// Human-readable device description ("NVIDIA H100 80GB HBM3, 132 SMs, 79.1 GiB"), or the reason none.
std::string device_description();

/// cuSPARSE SpSM on a Cholesky factor, cuBLAS SYRK.
std::unique_ptr<ComplianceBackend> make_sparse_backend();

/// Dense cuSOLVER potrf, TRSM and SYRK; for small and medium bodies.
std::unique_ptr<ComplianceBackend> make_dense_backend();

/// True when this build contains the cuDSS backend (CUDA and cuDSS found at configure time).
bool cudss_compiled();

/// cuDSS sparse Cholesky on the device (analysis once per pattern, refactorisation each step), a
/// multi-column cuDSS solve for A⁻¹ Hᵀ and a cuBLAS GEMM for W. Throws NotCompiledError naming the CMake
/// option SOFTINV_CUDSS when built without cuDSS.
std::unique_ptr<ComplianceBackend> make_cudss_backend();

}  // namespace softinv::gpu
