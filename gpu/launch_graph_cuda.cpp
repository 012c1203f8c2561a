/// @file launch_graph_cuda.cpp
/// LaunchGraph; see launch_graph.hpp.

#include "gpu/launch_graph.hpp"

#include "gpu/cuda_check.hpp"

namespace softinv::gpu {

void LaunchGraph::reset() noexcept {
  if (exec_ != nullptr) cudaGraphExecDestroy(exec_);  // a destructor's path: the status is not checked
  exec_ = nullptr;
  capture_failed_ = false;
}

void LaunchGraph::run(cudaStream_t stream, const std::function<void()>& record) {
  if (exec_ == nullptr && !capture_failed_) {
    SOFTINV_GPU_CHECK(cudaStreamBeginCapture(stream, cudaStreamCaptureModeThreadLocal));
    cudaGraph_t graph = nullptr;
    try {
      record();
    } catch (...) {
      cudaStreamEndCapture(stream, &graph);  // leave capture mode before anything else runs on the stream
      if (graph != nullptr) cudaGraphDestroy(graph);
      (void)cudaGetLastError();
      capture_failed_ = true;
    }
    if (!capture_failed_) {
      const cudaError_t ended = cudaStreamEndCapture(stream, &graph);
      const cudaError_t made = ended == cudaSuccess ? cudaGraphInstantiate(&exec_, graph, 0) : ended;
      if (graph != nullptr) cudaGraphDestroy(graph);
      if (made != cudaSuccess) {
        (void)cudaGetLastError();
        exec_ = nullptr;
        capture_failed_ = true;
      }
    }
  }
  if (exec_ != nullptr) {
    SOFTINV_GPU_CHECK(cudaGraphLaunch(exec_, stream));
  } else {
    record();  // capture failed: the same launches, directly (a genuine error now throws)
  }
}

}  // namespace softinv::gpu
