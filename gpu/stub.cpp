/// @file stub.cpp
/// The GPU entry points of a build without CUDA: they exist, and say how to get the real ones.

#include "core/errors.hpp"
#include "core/gpu_backends.hpp"

namespace softinv::gpu {

namespace {
[[noreturn]] void not_compiled(const char* what) {
  throw NotCompiledError(
      std::string("the ") + what +
      " backend was not compiled: configure with -DSOFTINV_CUDA=ON (needs nvcc and the CUDA "
      "toolkit) to build gpu/");
}
}  // namespace

bool compiled() { return false; }

bool device_available(std::string* why) {
  if (why != nullptr) *why = "built without CUDA (CMake option SOFTINV_CUDA=OFF or nvcc not found)";
  return false;
}

std::string device_description() { return "none (built without CUDA)"; }

std::unique_ptr<ComplianceBackend> make_sparse_backend() { not_compiled("gpu-sparse"); }
std::unique_ptr<ComplianceBackend> make_dense_backend() { not_compiled("gpu-dense"); }
std::unique_ptr<ComplianceBackend> make_multifrontal_backend(const MultifrontalOptions& /*options*/) {
  not_compiled("gpu-multifrontal");
}
bool cudss_compiled() { return false; }
std::unique_ptr<ComplianceBackend> make_cudss_backend(const CudssOptions& /*options*/) {
  throw NotCompiledError(
      "the gpu-cudss backend was not compiled: configure with -DSOFTINV_CUDA=ON and cuDSS "
      "(scripts/fetch-cudss.sh, then -DSOFTINV_CUDSS=ON) to build it");
}

}  // namespace softinv::gpu
