#pragma once
/// @file multifrontal_kernels.hpp
/// gpu-multifrontal's kernels (multifrontal_kernels.cu). "Small" fronts, whose rows × rows lower triangle
/// fits one block's shared memory, are assembled, factorised and written back by one block each, a whole
/// level of them in one launch. Larger fronts are assembled by assemble_front (atomic adds, one launch) and
/// factorised by cuSOLVER potrf and cuBLAS trsm / syrk from the backend. Every launch is on `stream` and
/// checks its launch. The sequential reference of each is in multifrontal_plan.hpp.

#include <cstdint>

#include <cuda_runtime.h>

#include "gpu/multifrontal_front.hpp"

namespace softinv::gpu {

/// Columns of the right-hand sides one block of forward_small_fronts handles.
constexpr int kForwardChunk = 16;

/// Rows below a large front's diagonal block that one block of forward_below handles.
constexpr int kBelowTileRows = 64;

/// What one block's shared memory holds on this device.
struct MultifrontalLimits {
  int small_front_rows = 0;  ///< the largest front (rows) factor_small_fronts takes
  int fused_solve_cols = 0;  ///< the widest diagonal block (columns) forward_large_diag takes
};

/// The device's limits, and sets the kernels' shared-memory limits to the device's maximum. Throws
/// CudaError.
MultifrontalLimits prepare_multifrontal_kernels();

/// Shared memory, bytes, that factor_small_fronts uses for a front of `rows` rows.
std::size_t small_front_bytes(int rows);

/// Factorises the fronts front_list[0 .. count): for each, zero, gather A's entries and the children's
/// update matrices, Cholesky of its columns, Schur complement of its rows below; writes its block of L and
/// its update matrix. On a pivot that is not positive, atomicMin(failed_column, the front's column).
/// @param[in] max_rows  the largest front in the list (sets the shared memory)
void factor_small_fronts(const MultifrontalTables& t, const std::int32_t* front_list, int count, int max_rows,
                         const double* A, double* L, double* U, int* failed_column, cudaStream_t stream);

/// Widest panel factor_front_panel takes (columns).
constexpr int kMaxPanelCols = 32;

/// Columns j0 .. j0 + nb of a large front (already updated by its earlier columns) factorised as a tall
/// panel: the nb × nb diagonal block's Cholesky (one warp), then the rows below times its inverse
/// transpose (a thread per row), two launches instead of cuSOLVER potrf and cuBLAS trsm, whose latencies
/// grow by about 0.45 µs a column (H100, 2026-12-22). The diagonal block's lower triangle only is read and
/// written. On a pivot that is not positive, atomicMin(failed_column, first_col + its column).
/// @param[in,out] Lf  (R × C, column-major, leading dimension R) the front's block of L
/// @param[in]     nb  1 .. kMaxPanelCols
void factor_front_panel(double* Lf, int R, int j0, int nb, int first_col, int* failed_column,
                        cudaStream_t stream);

/// Adds A's entries and the children's update matrices into front `front` (whose host copy is `f`), whose
/// block of L and update matrix are zero.
void assemble_front(const MultifrontalTables& t, std::int32_t front, const MultifrontalFront& f,
                    const double* A, double* L, double* U, cudaStream_t stream);

/// Shared memory, bytes, that forward_small_fronts uses for a front of `rows` rows.
std::size_t forward_front_bytes(int rows);

/// Z ← L⁻¹ Z restricted to the fronts of the list: their diagonal blocks solved, the rows below updated
/// (atomic adds: fronts of one level may update the same rows).
/// @param[in]     max_rows  the largest front in the list (sets the shared memory)
/// @param[in,out] Z         (n × m, column-major, leading dimension ldz)
/// @param[in]     spread_below_blocks  MultifrontalOptions::spread_below_blocks (see forward_chunk)
void forward_small_fronts(const MultifrontalTables& t, const std::int32_t* front_list, int count,
                          int max_rows, const double* L, double* Z, std::int64_t ldz, int m,
                          int spread_below_blocks, cudaStream_t stream);

/// Z ← L₁₁⁻¹ Z on the diagonal blocks of the (large) fronts of the list, one block per front and chunk of
/// forward_chunk(count, m, spread_below_blocks) right-hand sides, L read from global memory; their rows
/// below are forward_below's.
/// @param[in]     max_cols  the widest front of the list (sets the shared memory; at most
///                          MultifrontalLimits::fused_solve_cols)
/// @param[in,out] Z         (n × m, column-major, leading dimension ldz)
void forward_large_diag(const MultifrontalTables& t, const std::int32_t* front_list, int count, int max_cols,
                        const double* L, double* Z, std::int64_t ldz, int m, int spread_below_blocks,
                        cudaStream_t stream);

/// Right-hand sides per block of forward_small_fronts and forward_large_diag for `count` fronts and m
/// right-hand sides: kForwardChunk, halved down to 4 while the launch would have fewer than
/// `spread_below_blocks` blocks (0: always kForwardChunk). A block walks its front's panels one after the
/// other whatever its chunk, so on a level of one or two fronts more, narrower blocks finish sooner.
int forward_chunk(int count, int m, int spread_below_blocks);

/// Z[below rows] −= L₂₁ X for tiles of kBelowTileRows rows below the diagonal blocks of large fronts (tile k:
/// front tile_front[k], from its row tile_row[k] below the diagonal block), X the front's solved columns
/// of Z; by atomic adds (the fronts of one level may update the same rows).
void forward_below(const MultifrontalTables& t, const std::int32_t* tile_front, const std::int32_t* tile_row,
                   int tiles, const double* L, double* Z, std::int64_t ldz, int m, cudaStream_t stream);

/// x ← L⁻ᵀ x restricted to the fronts of the list (one vector): each front's columns from its rows below
/// (already final), then its diagonal block.
void backward_fronts(const MultifrontalTables& t, const std::int32_t* front_list, int count, int max_cols,
                     const double* L, double* x, cudaStream_t stream);

}  // namespace softinv::gpu
