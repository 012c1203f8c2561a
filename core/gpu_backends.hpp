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

/// gpu-cudss's choices among cuDSS's algorithms, for tuning experiments (bench_gpu_compliance's `Cudss/`
/// benchmarks) and for users whose meshes differ from the measured ones. The `*_alg` values are cuDSS's enum
/// numbers, 0 being its default: for the reordering 1 BTF + COLAMD, 2 COLAMD, 3 AMD, 4 nested dissection, 5
/// none; for the factorisation and the solve, CUDSS_ALG_1.. in cuDSS 0.7, and in 1.0 1 MULTIBLOCK and 2
/// GENERAL (factorisation), 1 GENERAL (solve). A choice the linked cuDSS refuses for this matrix type fails
/// in analyze() with a CudaError ("not supported"). The defaults are cuDSS's own, the fastest measured
/// (paper/results-gpu-h200-cudss-options, paper/results-gpu-cudss-1.0).
struct CudssOptions {
  int reordering_alg = 0;       ///< CUDSS_CONFIG_REORDERING_ALG, 0..5
  int factorization_alg = 0;    ///< CUDSS_CONFIG_FACTORIZATION_ALG, 0..5
  int solve_alg = 0;            ///< CUDSS_CONFIG_SOLVE_ALG, 0..5
  bool superpanels = true;      ///< CUDSS_CONFIG_USE_SUPERPANELS
  bool hybrid_execute = false;  ///< CUDSS_CONFIG_HYBRID_EXECUTE_MODE: parts of the work on the host
  int nd_nlevels = 0;  ///< CUDSS_CONFIG_ND_NLEVELS (nested-dissection levels); 0 keeps cuDSS's default
  /// Gather A's lower triangle on the host into pinned memory and copy only it (nnz_lower · 8 bytes); else
  /// all of A's values cross the bus from pageable memory and are gathered on the device.
  bool host_gather = false;
};

/// cuDSS sparse Cholesky on the device (analysis once per pattern, refactorisation each step), Z = L⁻¹ P Hᵀ
/// by one multi-column forward cuDSS solve and W = Zᵀ Z by a cuBLAS SYRK. Throws InvalidArgument for an
/// option out of range ("expected 0..5, got 7"), NotCompiledError naming the CMake option SOFTINV_CUDSS
/// when built without cuDSS.
std::unique_ptr<ComplianceBackend> make_cudss_backend(const CudssOptions& options = {});

/// gpu-multifrontal's settings.
/// How gpu-multifrontal chooses between CHOLMOD's AMD and METIS orderings (it analyses A both ways, once per
/// pattern).
enum class MultifrontalOrdering {
  /// The smaller estimated factorisation time: the critical path of the tree of fronts (the levels run one
  /// after the other, so a chain of single fronts costs its length in latency however few its flops) plus
  /// the flops at the device's rate. A slender body's AMD ordering is such a chain: the shared trunk's has
  /// 15 levels, 11 of them one front each, against METIS's 6, for 10 % fewer flops. The default: on the
  /// H100 it took the trunk and cup's factor + W from 3.39 to 2.81 ms (bodies one after the other) and
  /// left the cup, the boxes and the merged system as they were (gpu/NOTES.md).
  ShortestCriticalPath,
  LeastFill,  ///< the smaller factor (CHOLMOD's own choice, the cpu backend's)
};

struct MultifrontalOptions {
  MultifrontalOrdering ordering = MultifrontalOrdering::ShortestCriticalPath;
  /// Fronts of at most this many rows are factorised in shared memory, one block each, a level of them per
  /// launch; larger ones by cuSOLVER potrf and cuBLAS trsm / syrk. 0: as many as one block's shared memory
  /// holds (about 240 on an H100 or H200); fewer send more fronts to the libraries (the tests cover both
  /// paths so).
  int small_front_rows = 0;
  /// In the forward solves (W's and the single vector's), the diagonal blocks of the larger fronts of at
  /// most this many columns are solved by a batched kernel of our own, one launch per level, and the rows
  /// below every larger front by another; wider diagonal blocks by cuBLAS trsm each. 0: every one by cuBLAS;
  /// the device's limit (its shared memory holds 16 right-hand sides of the block: about 1,800 columns on
  /// an H100 or H200) caps it. 1024 since the right-hand sides are spread (spread_below_blocks): W on the
  /// H100 against 512, one run, 6k box 0.92 -> 0.79 ms, 60k 7.69 -> 7.18 ms, the trunk and cup the same.
  int fused_solve_cols = 1024;
  /// A launch of the forward solve of W's right-hand sides with fewer blocks than this (a level of one or
  /// a few fronts: the top of the tree, its critical path) gives each block 8, then 4 right-hand sides
  /// instead of 16, so that more multiprocessors share the level's latency-bound panel walk. 0: always 16
  /// (the v7 kernels).
  int spread_below_blocks = 128;
  /// The larger fronts' columns (see panel_max_front_cols) are factorised by panels of this many columns:
  /// kernels of our own for the panel's diagonal block (a warp) and its rows below (a thread each), then a
  /// cuBLAS gemm for the front's later columns; 0: cuSOLVER potrf and cuBLAS trsm per front (the v7
  /// path), whose latency grows by about 0.45 µs a column each. 1 .. 32.
  int panel_cols = 32;
  /// Only fronts of at most this many columns go by panels; wider ones by cuSOLVER potrf and cuBLAS trsm,
  /// whose larger internal blocks use the tensor cores better than gemms of 32-column panels: at 60k DoFs,
  /// every front by panels made the factorisation 18 % slower than 512 (the best of 128, 256, 512 and all
  /// on every scene of bench_gpu_compliance, H100, 2026-12-22). 0: none by panels.
  int panel_max_front_cols = 512;
};

/// A multifrontal sparse Cholesky of our own on the device (CHOLMOD's symbolic analysis on the host, once
/// per pattern), Z = L⁻¹ P Hᵀ level by level and W = Zᵀ Z by a cuBLAS SYRK; needs no cuDSS. Throws
/// InvalidArgument for an option < 0, small_front_rows or fused_solve_cols above the device's limit
/// ("expected 0..N on this device, got 500"), or panel_cols above 32.
std::unique_ptr<ComplianceBackend> make_multifrontal_backend(const MultifrontalOptions& options = {});

}  // namespace softinv::gpu
