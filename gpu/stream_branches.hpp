#pragma once
/// @file stream_branches.hpp
/// Side streams that run independent work beside a main stream: `fork` makes every branch wait for what is
/// queued on the main stream so far, `join` makes the main stream wait for every branch. Inside a CUDA graph
/// capture of the main stream the branches join the capture, and the graph gets parallel paths.
/// gpu-multifrontal runs the large fronts of one level on them (one cuBLAS and cuSOLVER call each is too
/// small to fill the device alone).

#include <memory>
#include <vector>

#include <cuda_runtime.h>

#include "gpu/gpu_context.hpp"

namespace softinv::gpu {

class StreamBranches {
 public:
  StreamBranches() = default;
  /// `count` branches, each a GpuContext (its own stream and library handles). Throws CudaError.
  explicit StreamBranches(int count);
  ~StreamBranches();
  StreamBranches(const StreamBranches&) = delete;
  StreamBranches& operator=(const StreamBranches&) = delete;

  [[nodiscard]] int size() const { return static_cast<int>(branches_.size()); }
  [[nodiscard]] const GpuContext& at(int k) const { return *branches_[static_cast<std::size_t>(k)]; }

  /// Every branch waits for the work queued on `main` so far.
  void fork(cudaStream_t main) const;
  /// `main` waits for the work queued on every branch so far.
  void join(cudaStream_t main) const;

 private:
  void release() noexcept;
  std::vector<std::unique_ptr<GpuContext>> branches_;
  cudaEvent_t forked_ = nullptr;
  std::vector<cudaEvent_t> joined_;
};

}  // namespace softinv::gpu
