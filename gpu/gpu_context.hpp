#pragma once
/// @file gpu_context.hpp
/// The CUDA objects one backend instance (one body) owns: a non-blocking stream and the cuBLAS, cuSPARSE
/// and cuSOLVER handles bound to it, so that the bodies of a scene run on separate streams.

#include <cublas_v2.h>
#include <cuda_runtime.h>
#include <cusolverDn.h>
#include <cusparse.h>

namespace softinv::gpu {

class GpuContext {
 public:
  /// Creates the stream and the handles; throws NoDeviceError without a device, CudaError on failure.
  GpuContext();
  ~GpuContext();
  GpuContext(const GpuContext&) = delete;
  GpuContext& operator=(const GpuContext&) = delete;

  [[nodiscard]] cudaStream_t stream() const { return stream_; }
  [[nodiscard]] cublasHandle_t cublas() const { return cublas_; }
  [[nodiscard]] cusparseHandle_t cusparse() const { return cusparse_; }
  [[nodiscard]] cusolverDnHandle_t cusolver() const { return cusolver_; }

  /// Waits for the work queued on the stream; throws CudaError if any of it failed.
  void synchronize() const;

 private:
  void release() noexcept;
  cudaStream_t stream_ = nullptr;
  cublasHandle_t cublas_ = nullptr;
  cusparseHandle_t cusparse_ = nullptr;
  cusolverDnHandle_t cusolver_ = nullptr;
};

}  // namespace softinv::gpu
