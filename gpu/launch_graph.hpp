#pragma once
/// @file launch_graph.hpp
/// A fixed sequence of launches on one stream (kernels, memsets, cuBLAS and cuSOLVER calls), captured once
/// into a CUDA graph and replayed: one graph launch instead of tens of launches per step. The sequence must
/// read and write the same device pointers every time; reset() drops the graph when they change. Where
/// capture fails (a call that cannot be captured), the sequence runs directly from then on.

#include <functional>

#include <cuda_runtime.h>

namespace softinv::gpu {

class LaunchGraph {
 public:
  LaunchGraph() = default;
  ~LaunchGraph() { reset(); }
  LaunchGraph(const LaunchGraph&) = delete;
  LaunchGraph& operator=(const LaunchGraph&) = delete;

  /// Queues `record`'s launches on `stream`: the first time by capturing them (they do not run during
  /// capture) and launching the graph, later by launching it again. Throws what `record` throws, CudaError.
  void run(cudaStream_t stream, const std::function<void()>& record);

  /// Forgets the graph (the pointers or sizes it captured changed).
  void reset() noexcept;

 private:
  cudaGraphExec_t exec_ = nullptr;
  bool capture_failed_ = false;
};

}  // namespace softinv::gpu
