/// @file stream_branches_cuda.cpp
/// StreamBranches; see stream_branches.hpp.

#include "gpu/stream_branches.hpp"

#include "gpu/cuda_check.hpp"

namespace softinv::gpu {

StreamBranches::StreamBranches(int count) {
  try {
    SOFTINV_GPU_CHECK(cudaEventCreateWithFlags(&forked_, cudaEventDisableTiming));
    for (int k = 0; k < count; ++k) {
      branches_.push_back(std::make_unique<GpuContext>());
      joined_.push_back(nullptr);
      SOFTINV_GPU_CHECK(cudaEventCreateWithFlags(&joined_.back(), cudaEventDisableTiming));
    }
  } catch (...) {
    release();
    throw;
  }
}

StreamBranches::~StreamBranches() { release(); }

void StreamBranches::release() noexcept {
  // A destructor's path: statuses are not checked.
  for (cudaEvent_t e : joined_)
    if (e != nullptr) cudaEventDestroy(e);
  joined_.clear();
  if (forked_ != nullptr) cudaEventDestroy(forked_);
  forked_ = nullptr;
  branches_.clear();
}

void StreamBranches::fork(cudaStream_t main) const {
  if (branches_.empty()) return;
  SOFTINV_GPU_CHECK(cudaEventRecord(forked_, main));
  for (const auto& b : branches_) SOFTINV_GPU_CHECK(cudaStreamWaitEvent(b->stream(), forked_, 0));
}

void StreamBranches::join(cudaStream_t main) const {
  for (std::size_t k = 0; k < branches_.size(); ++k) {
    SOFTINV_GPU_CHECK(cudaEventRecord(joined_[k], branches_[k]->stream()));
    SOFTINV_GPU_CHECK(cudaStreamWaitEvent(main, joined_[k], 0));
  }
}

}  // namespace softinv::gpu
