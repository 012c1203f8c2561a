#pragma once
/// @file blas_threads.hpp
/// How many threads OpenBLAS runs CHOLMOD's supernodal kernels on in the cpu backend's factorisation
/// (gpu-sparse's host factor keeps OpenBLAS's process-wide setting: the policy has not run on a GPU
/// machine yet). BLAS threads only pay off on supernodes far larger than a soft robot's (hundreds of
/// columns); on shared cores they made those factorisations 2-100x slower. So, unless the user sets
/// OPENBLAS_NUM_THREADS (then nothing here changes it), BLAS runs on one thread, the backends parallelising
/// themselves with OpenMP across blocks of rows and across bodies, except in the factorisations of large
/// meshes, whose top supernodes are dense blocks of thousands of columns (kThreadedBlasFlops).
/// Header-only: used where OpenBLAS is linked (cpu/).

#include <cstdlib>
#include <mutex>

extern "C" void openblas_set_num_threads(int num_threads);  // OpenBLAS's own API (cblas.h)

namespace softinv {

/// Factorisations of more flops than this (CHOLMOD's count for the chosen ordering, cholmod_common::fl;
/// about 0.1 s of one core) run BLAS on all threads.
inline constexpr double kThreadedBlasFlops = 1e9;

/// Whether softinv chooses OpenBLAS's thread count: not when the user set OPENBLAS_NUM_THREADS.
inline bool blas_threads_are_ours() {
  static const bool ours = std::getenv("OPENBLAS_NUM_THREADS") == nullptr;
  return ours;
}

/// BLAS on one thread from the first backend on (once per process), unless the user chose.
inline void single_threaded_blas_unless_asked() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (blas_threads_are_ours()) openblas_set_num_threads(1);
  });
}

/// OpenBLAS on `threads` threads for the scope's lifetime, then back to one; nothing when `threads` ≤ 1 or
/// the user chose. The count is process-wide: a small body factorised meanwhile on another thread also
/// gets them (a cost in time only).
class BlasThreadsScope {
 public:
  explicit BlasThreadsScope(int threads) : active_(threads > 1 && blas_threads_are_ours()) {
    if (active_) openblas_set_num_threads(threads);
  }
  ~BlasThreadsScope() {
    if (active_) openblas_set_num_threads(1);
  }
  BlasThreadsScope(const BlasThreadsScope&) = delete;
  BlasThreadsScope& operator=(const BlasThreadsScope&) = delete;

 private:
  bool active_;
};

/// The BLAS threads for a factorisation of `flops` (cholmod_common::fl) with `max_threads` available: one
/// inside a parallel region (the bodies factorised side by side, core/simulation.cpp), where every thread
/// already has its core. There, BLAS threads oversubscribed the cores: the 8x trunk-cup's factorisation
/// (two bodies, the cup's above kThreadedBlasFlops) took 369 ms with them, 136 ms without (2-core box).
inline int blas_threads_for(double flops, int max_threads, bool in_parallel_region) {
  return flops > kThreadedBlasFlops && !in_parallel_region ? max_threads : 1;
}

}  // namespace softinv
