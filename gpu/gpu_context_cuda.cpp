/// @file gpu_context_cuda.cpp
/// GpuContext, and the device queries of core/gpu_backends.hpp. (The `_cuda.cpp` suffix is the rule by
/// which gpu/CMakeLists.txt compiles a host file only in CUDA builds.)

#include "gpu/gpu_context.hpp"

#include <iomanip>
#include <sstream>
#include <string>

#include "core/errors.hpp"
#include "core/gpu_backends.hpp"
#include "gpu/cuda_check.hpp"

namespace softinv::gpu {

const char* cusolver_status_text(cusolverStatus_t status) {
  switch (status) {
    case CUSOLVER_STATUS_SUCCESS:
      return "success";
    case CUSOLVER_STATUS_NOT_INITIALIZED:
      return "not initialized";
    case CUSOLVER_STATUS_ALLOC_FAILED:
      return "allocation failed";
    case CUSOLVER_STATUS_INVALID_VALUE:
      return "invalid value";
    case CUSOLVER_STATUS_ARCH_MISMATCH:
      return "architecture mismatch";
    case CUSOLVER_STATUS_EXECUTION_FAILED:
      return "execution failed";
    case CUSOLVER_STATUS_INTERNAL_ERROR:
      return "internal error";
    case CUSOLVER_STATUS_MATRIX_TYPE_NOT_SUPPORTED:
      return "matrix type not supported";
    case CUSOLVER_STATUS_NOT_SUPPORTED:
      return "not supported";
    case CUSOLVER_STATUS_ZERO_PIVOT:
      return "zero pivot";
    case CUSOLVER_STATUS_INVALID_WORKSPACE:
      return "invalid workspace";
    default:
      return "other cuSOLVER status";
  }
}

bool compiled() { return true; }

bool device_available(std::string* why) {
  int count = 0;
  const cudaError_t status = cudaGetDeviceCount(&count);
  if (status != cudaSuccess || count == 0) {
    if (why != nullptr)
      *why = status != cudaSuccess ? std::string("no usable CUDA device: ") + cudaGetErrorString(status)
                                   : std::string("no CUDA device found");
    cudaGetLastError();  // clear the sticky error state of the failed query
    return false;
  }
  return true;
}

std::string device_description() {
  std::string why;
  if (!device_available(&why)) return "none (" + why + ")";
  int device = 0;
  SOFTINV_GPU_CHECK(cudaGetDevice(&device));
  cudaDeviceProp prop{};
  SOFTINV_GPU_CHECK(cudaGetDeviceProperties(&prop, device));
  const double gib = static_cast<double>(prop.totalGlobalMem) / (1024.0 * 1024.0 * 1024.0);
  std::ostringstream text;
  text << prop.name << ", " << prop.multiProcessorCount << " SMs, " << std::fixed << std::setprecision(1)
       << gib << " GiB, compute capability " << prop.major << "." << prop.minor;
  return text.str();
}

GpuContext::GpuContext() {
  std::string why;
  if (!device_available(&why)) throw NoDeviceError("cannot create a GPU backend: " + why);
  try {
    SOFTINV_GPU_CHECK(cudaStreamCreateWithFlags(&stream_, cudaStreamNonBlocking));
    SOFTINV_GPU_CHECK(cublasCreate(&cublas_));
    SOFTINV_GPU_CHECK(cublasSetStream(cublas_, stream_));
    SOFTINV_GPU_CHECK(cusparseCreate(&cusparse_));
    SOFTINV_GPU_CHECK(cusparseSetStream(cusparse_, stream_));
    SOFTINV_GPU_CHECK(cusolverDnCreate(&cusolver_));
    SOFTINV_GPU_CHECK(cusolverDnSetStream(cusolver_, stream_));
  } catch (...) {
    release();  // what was created before the failure
    throw;
  }
}

GpuContext::~GpuContext() { release(); }

void GpuContext::release() noexcept {
  // Statuses are not checked here: this runs in the destructor, which must not throw.
  if (cusolver_ != nullptr) cusolverDnDestroy(cusolver_);
  if (cusparse_ != nullptr) cusparseDestroy(cusparse_);
  if (cublas_ != nullptr) cublasDestroy(cublas_);
  if (stream_ != nullptr) cudaStreamDestroy(stream_);
  cusolver_ = nullptr;
  cusparse_ = nullptr;
  cublas_ = nullptr;
  stream_ = nullptr;
}

void GpuContext::synchronize() const { SOFTINV_GPU_CHECK(cudaStreamSynchronize(stream_)); }

}  // namespace softinv::gpu
