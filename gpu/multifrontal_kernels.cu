/// @file multifrontal_kernels.cu
/// gpu-multifrontal's kernels; see multifrontal_kernels.hpp. A small front lives in shared memory as its
/// packed lower triangle (column j holds rows j .. rows − 1), so that a front of up to about 240 rows fits
/// the 227 KiB of an H100 or H200 block.

#include <algorithm>

#include "gpu/cuda_check.hpp"
#include "gpu/multifrontal_kernels.hpp"

namespace softinv::gpu {

namespace {

constexpr int kThreads = 256;
/// Threads of a block of the per-front kernels on a level of few fronts (the top of the tree, where a
/// front's latency is the step's); a level of at least kManyBlocks blocks (two per multiprocessor of an
/// H100) takes kThreads, so that more blocks share a multiprocessor.
constexpr int kMaxThreads = 512;
constexpr int kManyBlocks = 264;

int threads_for(long long blocks) { return blocks >= kManyBlocks ? kThreads : kMaxThreads; }
/// Blocks per task of assemble_front (a task: A's entries, or one child's update matrix).
constexpr int kAssembleBlocks = 32;

/// Panel width of the blocked Cholesky of a small front.
constexpr int kPanel = 16;

/// A small front in shared memory: its packed lower triangle F, column j holding rows j .. R − 1, and the
/// column starts cs, so that F(i, j) = F[cs[j] + i] for i ≥ j.
struct SharedFront {
  double* F;
  int* cs;
  int R;
  __device__ double& at(int i, int j) const { return F[cs[j] + i]; }
};

/// Zero the front, then A's entries, then each child's update matrix (one child at a time: two children
/// may add to the same entry; within one child the targets differ).
__device__ void gather_small_front(const MultifrontalTables& t, const MultifrontalFront& f, const double* A,
                                   const double* U, const SharedFront& S) {
  const int R = f.rows;
  for (int j = threadIdx.x; j < R; j += blockDim.x) S.cs[j] = j * (2 * R - j + 1) / 2 - j;
  for (int k = threadIdx.x; k < R * (R + 1) / 2; k += blockDim.x) S.F[k] = 0.0;
  __syncthreads();
  for (int e = f.entry_begin + threadIdx.x; e < f.entry_end; e += blockDim.x) {
    const int d = t.entry_target[e];
    S.at(d % R, d / R) = A[t.entry_source[e]];
  }
  __syncthreads();
  for (int k = f.child_begin; k < f.child_end; ++k) {
    const MultifrontalFront c = t.fronts[t.children[k]];
    const int uc = c.rows - c.cols;
    const int* map = t.parent_rows + c.map_offset;
    const double* Uc = U + c.u_offset;
    for (int q = threadIdx.x / 32; q < uc; q += blockDim.x / 32)  // a warp per column of the child's update
      for (int p = q + threadIdx.x % 32; p < uc; p += 32)
        S.at(map[p], map[q]) += Uc[p + static_cast<std::int64_t>(q) * uc];
    __syncthreads();
  }
}

/// Rows and columns of one warp's unit of a trailing update: lane l holds rows row0 + l and row0 + 32 + l
/// (consecutive rows across the lanes: conflict-free shared-memory accesses down a packed column) of
/// kUnitCols consecutive columns, kUnitCols · 2 accumulators in registers.
constexpr int kUnitRows = 64;
constexpr int kUnitCols = 8;

/// F(i, k) −= Σ_{j0 ≤ p < j1} F(i, p) F(k, p) for k0 ≤ k < k0 + kUnitCols, row0 ≤ i < row0 + kUnitRows,
/// i ≥ k, i < R: one warp.
__device__ void update_unit(const SharedFront& S, int j0, int j1, int k0, int row0) {
  const int R = S.R;
  const int lane = static_cast<int>(threadIdx.x % 32);
  const int i0 = row0 + lane;
  const int i1 = row0 + 32 + lane;
  double acc0[kUnitCols] = {};
  double acc1[kUnitCols] = {};
  for (int p = j0; p < j1; ++p) {
    const double* col = S.F + S.cs[p];
    const double a0 = i0 < R ? col[i0] : 0.0;
    const double a1 = i1 < R ? col[i1] : 0.0;
#pragma unroll
    for (int c = 0; c < kUnitCols; ++c) {
      const double b = k0 + c < R ? col[k0 + c] : 0.0;  // the same address in every lane: a broadcast
      acc0[c] += a0 * b;
      acc1[c] += a1 * b;
    }
  }
#pragma unroll
  for (int c = 0; c < kUnitCols; ++c) {
    const int k = k0 + c;
    if (k >= R) break;
    if (i0 < R && i0 >= k) S.at(i0, k) -= acc0[c];
    if (i1 < R && i1 >= k) S.at(i1, k) -= acc1[c];
  }
}

/// The panel j0 .. j1's update of the trailing lower triangle (rows and columns j1 .. R − 1, which covers
/// the update matrix), in units of kUnitCols columns × kUnitRows rows starting at the unit's first column.
/// Warp 0 takes the units (columns j1 .. j1 + 2·kUnitCols, first rows), which hold the next panel's
/// diagonal block, so that it can factorise that block right after (look-ahead); the other warps share
/// the rest.
__device__ void trailing_update(const SharedFront& S, int j0, int j1) {
  const int R = S.R;
  const int w = R - j1;
  if (w <= 0) return;
  const int warp = static_cast<int>(threadIdx.x / 32);
  const int warps = static_cast<int>(blockDim.x / 32);
  const int groups = (w + kUnitCols - 1) / kUnitCols;
  const int blocks = (w + kUnitRows - 1) / kUnitRows;
  if (warp == 0) {
    for (int g = 0; g < min(2, groups); ++g) update_unit(S, j0, j1, j1 + g * kUnitCols, j1 + g * kUnitCols);
    return;
  }
  for (int u = warp - 1; u < groups * blocks; u += warps - 1) {
    const int g = u % groups;
    const int rb = u / groups;
    if (rb == 0 && g < 2) continue;  // warp 0's
    const int k0 = j1 + g * kUnitCols;
    const int row0 = k0 + rb * kUnitRows;
    if (row0 < R) update_unit(S, j0, j1, k0, row0);
  }
}

/// Warp 0 factorises the panel's nb × nb diagonal block: lane r holds row r in registers, the columns are
/// eliminated with shuffles; the result goes back to the front, column-major to D (kPanel × kPanel), and
/// the reciprocals of its diagonal to Dinv.
/// Not inlined: its two inlined copies (prologue and look-ahead) made the kernel spill at 128 registers.
/// @return the first column whose pivot is not positive, or −1 (the same in every lane)
__device__ __noinline__ int factor_diagonal_block(const SharedFront& S, int j0, int nb, double* D,
                                                  double* Dinv) {
  const int lane = static_cast<int>(threadIdx.x % 32);
  __syncwarp();  // the warp's own updates of the block are visible
  double a[kPanel];
#pragma unroll
  for (int c = 0; c < kPanel; ++c) a[c] = lane < nb && c <= lane ? S.at(j0 + lane, j0 + c) : 0.0;
  int failed = -1;
#pragma unroll
  for (int jj = 0; jj < kPanel; ++jj) {
    if (jj >= nb) break;
    const double d = __shfl_sync(0xffffffffU, a[jj], jj);
    if (!(d > 0.0)) {  // also NaN; the same in every lane
      failed = j0 + jj;
      break;
    }
    const double inv = rsqrt(d);  // 1 / L(jj, jj)
    if (lane == jj) {
      a[jj] = d * inv;
      Dinv[jj] = inv;
    } else if (lane > jj) {
      a[jj] *= inv;
    }
#pragma unroll
    for (int kk = jj + 1; kk < kPanel; ++kk) {
      const double lk = __shfl_sync(0xffffffffU, a[jj], kk);  // L(kk, jj), held by lane kk
      if (lane >= kk) a[kk] -= a[jj] * lk;
    }
  }
  if (failed >= 0) return failed;
#pragma unroll
  for (int c = 0; c < kPanel; ++c) {
    if (lane < nb && c <= lane) S.at(j0 + lane, j0 + c) = a[c];
    if (lane < kPanel) D[lane + kPanel * c] = lane < nb && c <= lane ? a[c] : 0.0;
  }
  return -1;
}

/// Rows i ≥ j0 + nb of the panel: L(i, panel) ← A(i, panel) L₁₁⁻ᵀ, a row per thread (forward substitution
/// with the panel's factorised diagonal block D and its reciprocal diagonal Dinv).
__device__ void solve_panel_rows(const SharedFront& S, int j0, int nb, const double* D, const double* Dinv) {
  for (int i = j0 + nb + static_cast<int>(threadIdx.x); i < S.R; i += blockDim.x) {
    double x[kPanel];
#pragma unroll
    for (int p = 0; p < kPanel; ++p) x[p] = p < nb ? S.at(i, j0 + p) : 0.0;
#pragma unroll
    for (int p = 0; p < kPanel; ++p) {
      if (p >= nb) break;
      x[p] *= Dinv[p];
#pragma unroll
      for (int q = p + 1; q < kPanel; ++q) x[q] -= D[q + kPanel * p] * x[p];  // D is zero past nb
    }
#pragma unroll
    for (int p = 0; p < kPanel; ++p)
      if (p < nb) S.at(i, j0 + p) = x[p];
  }
}

/// Blocked right-looking Cholesky of the front's first C columns in shared memory, by panels of kPanel
/// columns: every thread solves rows of the panel below its (already factorised) diagonal block, then the
/// tiled update of the trailing triangle (which covers the update matrix), during which warp 0 also
/// factorises the next panel's diagonal block: two barriers a panel.
/// @return false on a pivot that is not positive (recorded in failed_column)
__device__ bool cholesky_small_front(const MultifrontalFront& f, const SharedFront& S, int* failed_column) {
  __shared__ int bad;
  __shared__ double D[kPanel * kPanel];
  __shared__ double Dinv[kPanel];
  if (threadIdx.x < 32) {
    const int failed = factor_diagonal_block(S, 0, min(kPanel, f.cols), D, Dinv);
    if (threadIdx.x == 0) bad = failed;
  }
  __syncthreads();
  for (int j0 = 0; j0 < f.cols; j0 += kPanel) {
    if (bad >= 0) {  // the same for every thread
      if (threadIdx.x == 0) atomicMin(failed_column, f.first_col + bad);
      return false;
    }
    const int nb = min(kPanel, f.cols - j0);
    const int j1 = j0 + nb;
    solve_panel_rows(S, j0, nb, D, Dinv);
    __syncthreads();
    trailing_update(S, j0, j1);
    if (threadIdx.x < 32 && j1 < f.cols) {  // look-ahead: warp 0 updated the next diagonal block itself
      const int failed = factor_diagonal_block(S, j1, min(kPanel, f.cols - j1), D, Dinv);
      if (threadIdx.x == 0) bad = failed;
    }
    __syncthreads();
  }
  return true;
}

__global__ void __launch_bounds__(kMaxThreads)
    factor_small_fronts_kernel(MultifrontalTables t, const std::int32_t* front_list, const double* A,
                               double* L, double* U, int* failed_column) {
  extern __shared__ double shared[];
  const MultifrontalFront f = t.fronts[front_list[blockIdx.x]];
  const int R = f.rows;
  const int C = f.cols;
  const int B = R - C;
  const SharedFront S{shared, reinterpret_cast<int*>(shared + R * (R + 1) / 2), R};
  gather_small_front(t, f, A, U, S);
  if (!cholesky_small_front(f, S, failed_column)) return;
  double* Lf = L + f.x_offset;
  for (int j = threadIdx.x / 32; j < C; j += blockDim.x / 32)  // a warp per column
    for (int i = threadIdx.x % 32; i < R; i += 32)
      Lf[i + static_cast<std::int64_t>(j) * R] = i >= j ? S.at(i, j) : 0.0;
  double* Uf = U + f.u_offset;
  for (int q = threadIdx.x / 32; q < B; q += blockDim.x / 32)
    for (int p = q + threadIdx.x % 32; p < B; p += 32)
      Uf[p + static_cast<std::int64_t>(q) * B] = S.at(C + p, C + q);
}

/// blockIdx.y = 0: A's entries; k > 0: child k − 1's update matrix. Atomic adds: tasks overlap.
__global__ void assemble_front_kernel(MultifrontalTables t, std::int32_t front, const double* A, double* L,
                                      double* U) {
  const MultifrontalFront f = t.fronts[front];
  const int R = f.rows;
  const int C = f.cols;
  const int B = R - C;
  double* Lf = L + f.x_offset;
  double* Uf = U + f.u_offset;
  const int start = blockIdx.x * blockDim.x + threadIdx.x;
  const int stride = gridDim.x * blockDim.x;
  if (blockIdx.y == 0) {
    for (int e = f.entry_begin + start; e < f.entry_end; e += stride)
      atomicAdd(&Lf[t.entry_target[e]], A[t.entry_source[e]]);
    return;
  }
  const MultifrontalFront c = t.fronts[t.children[f.child_begin + static_cast<int>(blockIdx.y) - 1]];
  const int uc = c.rows - c.cols;
  const int* map = t.parent_rows + c.map_offset;
  const double* Uc = U + c.u_offset;
  const std::int64_t count = static_cast<std::int64_t>(uc) * uc;
  for (std::int64_t e = start; e < count; e += stride) {
    const int p = static_cast<int>(e % uc);
    const int q = static_cast<int>(e / uc);
    if (p < q) continue;
    const int i = map[p];
    const int j = map[q];
    double* dst = j < C ? &Lf[i + static_cast<std::int64_t>(j) * R]
                        : &Uf[(i - C) + static_cast<std::int64_t>(j - C) * B];
    atomicAdd(dst, Uc[e]);
  }
}

/// Right-hand sides one thread of the forward kernels' updates carries (register blocking).
constexpr int kForwardCarry = 4;

/// Panel width of forward_fronts_kernel: a warp's lanes hold one panel's rows.
constexpr int kDiagPanel = 32;
/// Elements of a kDiagPanel² block each thread stages (blocks have at least kThreads threads).
constexpr int kDiagStage = kDiagPanel * kDiagPanel / kThreads;

/// The lower triangle of L(j0 .. j0 + nb, j0 .. j0 + nb) (zero elsewhere in the kDiagPanel² block), as
/// element k · blockDim.x + threadIdx.x of the block column-major: the loads of stage_diag_block.
__device__ void load_diag_block(const double* Lf, int R, int j0, int nb, double (&v)[kDiagStage]) {
#pragma unroll
  for (int k = 0; k < kDiagStage; ++k) {
    const int e = k * static_cast<int>(blockDim.x) + static_cast<int>(threadIdx.x);
    const int r = e % kDiagPanel;
    const int p = e / kDiagPanel;
    v[k] = e < kDiagPanel * kDiagPanel && r < nb && p <= r
               ? Lf[j0 + r + static_cast<std::int64_t>(j0 + p) * R]
               : 0.0;
  }
}

/// Stores load_diag_block's values to D (kDiagPanel², column-major) and their diagonal's reciprocals to
/// Dinv.
__device__ void store_diag_block(const double (&v)[kDiagStage], int nb, double* D, double* Dinv) {
#pragma unroll
  for (int k = 0; k < kDiagStage; ++k) {
    const int e = k * static_cast<int>(blockDim.x) + static_cast<int>(threadIdx.x);
    if (e >= kDiagPanel * kDiagPanel) break;
    D[e] = v[k];
    if (e % kDiagPanel == e / kDiagPanel && e % kDiagPanel < nb) Dinv[e % kDiagPanel] = 1.0 / v[k];
  }
}

/// forward_fronts_kernel's triangle of one panel: X[c · C + j0 .. + nb] ← D⁻¹ X for the chunk's mc
/// right-hand sides, a warp per right-hand side, lane r holding row r, eliminated with shuffles; D the
/// panel's triangle (kDiagPanel², column-major, zero past nb) and Dinv its diagonal's reciprocals.
__device__ __forceinline__ void solve_panel_triangle(double* X, int C, int j0, int nb, int mc, const double* D,
                                     const double* Dinv) {
  const int lane = static_cast<int>(threadIdx.x % 32);
  for (int c = static_cast<int>(threadIdx.x / 32); c < mc; c += static_cast<int>(blockDim.x / 32)) {
    double v = lane < nb ? X[c * C + j0 + lane] : 0.0;
    for (int r = 0; r < nb; ++r) {
      const double xr = __shfl_sync(0xffffffffU, v, r) * Dinv[r];
      if (lane == r)
        v = xr;
      else if (lane > r)
        v -= D[lane + kDiagPanel * r] * xr;  // zero past nb
    }
    if (lane < nb) X[c * C + j0 + lane] = v;
  }
}

/// forward_fronts_kernel's update after one panel: the front's w later columns (X) and its B rows below
/// (Y, accumulated) minus L(rows, panel) times the panel's solved X; a row and kForwardCarry right-hand
/// sides per work item, L read from global memory down its columns, the thread's first item's row from
/// `lfirst` (loaded before the panel's triangle).
__device__ __forceinline__ void update_after_panel(const double* Lf, int R, int B, double* X, double* Y, int j0, int nb, int w,
                                   int mc, const double (&lfirst)[kDiagPanel]) {
  const int C = j0 + nb + w;
  const int wb = w + B;
  const int groups = (mc + kForwardCarry - 1) / kForwardCarry;
  const int first = static_cast<int>(threadIdx.x);
  for (int e = first; e < wb * groups; e += blockDim.x) {
    const int r = e % wb;
    const int g = e / wb;
    int cols[kForwardCarry];
#pragma unroll
    for (int q = 0; q < kForwardCarry; ++q) cols[q] = min(g * kForwardCarry + q, mc - 1) * C + j0;
    double acc[kForwardCarry] = {};
    const double* lrow = Lf + j0 + nb + r + static_cast<std::int64_t>(j0) * R;
#pragma unroll
    for (int p = 0; p < kDiagPanel; ++p) {
      if (p >= nb) break;
      const double l = e == first ? lfirst[p] : lrow[static_cast<std::int64_t>(p) * R];
#pragma unroll
      for (int q = 0; q < kForwardCarry; ++q) acc[q] += l * X[cols[q] + p];
    }
#pragma unroll
    for (int q = 0; q < kForwardCarry; ++q) {
      const int c = g * kForwardCarry + q;
      if (c >= mc) break;
      if (r < w)
        X[c * C + j0 + nb + r] -= acc[q];
      else
        Y[c * B + r - w] += acc[q];
    }
  }
}

/// One block per (front, chunk of `chunk` ≤ kForwardChunk right-hand sides): the front's diagonal block
/// X ← L₁₁⁻¹ X by panels of kDiagPanel columns, X (cols × chunk) in shared memory. Per panel: each thread
/// loads, into registers, its first row of the update and its share of the next panel's triangle, then a
/// warp per right-hand side solves the panel's triangle (shuffles; the triangle staged in shared memory
/// the panel before) while those loads land; then the front's later rows are updated, a row and
/// kForwardCarry right-hand sides per thread, L read from global memory (coalesced down its columns). Two
/// barriers a panel. kBelow (the small fronts): the rows below too, accumulated in shared memory (Y) and
/// subtracted from Z by atomic adds at the end (fronts of one level may share them); else (the large
/// fronts) they are forward_below_kernel's.
template <bool kBelow>
__global__ void __launch_bounds__(kMaxThreads)
    forward_fronts_kernel(MultifrontalTables t, const std::int32_t* front_list, const double* L, double* Z,
                          std::int64_t ldz, int m, int chunk) {
  extern __shared__ double X[];  // X[c * C + j]: right-hand side c of the chunk, the front's column j
  __shared__ double D[2][kDiagPanel * kDiagPanel];  // this panel's triangle and the next one's
  __shared__ double Dinv[2][kDiagPanel];
  const MultifrontalFront f = t.fronts[front_list[blockIdx.x]];
  const int R = f.rows;
  const int C = f.cols;
  const int B = kBelow ? R - C : 0;   // the rows below this kernel updates
  double* Y = X + C * kForwardChunk;  // Y[c * B + k]: what the front subtracts from its row k below
  const int c0 = static_cast<int>(blockIdx.y) * chunk;
  const int mc = min(chunk, m - c0);
  const int groups = (mc + kForwardCarry - 1) / kForwardCarry;
  const double* Lf = L + f.x_offset;
  double* Zc = Z + static_cast<std::int64_t>(c0) * ldz + f.first_col;
  for (int e = threadIdx.x; e < C * mc; e += blockDim.x)
    X[e] = Zc[e % C + static_cast<std::int64_t>(e / C) * ldz];
  for (int e = threadIdx.x; e < B * mc; e += blockDim.x) Y[e] = 0.0;
  double staged[kDiagStage];
  load_diag_block(Lf, R, 0, min(kDiagPanel, C), staged);
  store_diag_block(staged, min(kDiagPanel, C), D[0], Dinv[0]);
  __syncthreads();
  int buf = 0;
  for (int j0 = 0; j0 < C; j0 += kDiagPanel, buf ^= 1) {
    const int nb = min(kDiagPanel, C - j0);
    const int w = C - j0 - nb;  // the front's later columns
    const int wb = w + B;       // and its rows below
    const int next_nb = min(kDiagPanel, w);
    // Loads for later in this panel, issued before the triangle so that they land during it.
    double lfirst[kDiagPanel];
    const int first = static_cast<int>(threadIdx.x);
    if (first < wb * groups) {
      const double* lrow = Lf + j0 + nb + first % wb + static_cast<std::int64_t>(j0) * R;
#pragma unroll
      for (int p = 0; p < kDiagPanel; ++p) lfirst[p] = p < nb ? lrow[static_cast<std::int64_t>(p) * R] : 0.0;
    }
    if (w > 0) load_diag_block(Lf, R, j0 + nb, next_nb, staged);
    solve_panel_triangle(X, C, j0, nb, mc, D[buf], Dinv[buf]);
    if (w > 0) store_diag_block(staged, next_nb, D[buf ^ 1], Dinv[buf ^ 1]);  // read after the barrier
    __syncthreads();                                                          // the panel's X is solved
    update_after_panel(Lf, R, B, X, Y, j0, nb, w, mc, lfirst);
    __syncthreads();  // X's later rows are updated before the next panel's triangle
  }
  for (int e = threadIdx.x; e < C * mc; e += blockDim.x)
    Zc[e % C + static_cast<std::int64_t>(e / C) * ldz] = X[e];
  if constexpr (kBelow) {
    const std::int32_t* rows = t.row_index + f.row_offset + C;
    double* Zb = Z + static_cast<std::int64_t>(c0) * ldz;
    for (int e = threadIdx.x; e < B * mc; e += blockDim.x)
      atomicAdd(&Zb[rows[e % B] + static_cast<std::int64_t>(e / B) * ldz], -Y[e]);
  }
}

/// Threads of solve_panel_below_kernel (one per row below the panel's diagonal block).
constexpr int kPanelBelowThreads = 128;

/// One warp: the nb × nb diagonal block (nb ≤ 32) of the panel at column j0 of a front (R rows,
/// column-major, its earlier panels' updates applied), Cholesky-factorised in place: lane r holds row r
/// in registers and the columns are eliminated with shuffles, as factor_diagonal_block does for the small
/// fronts. A pivot that is not positive (or NaN) is the same in every lane; lane 0 reports it.
__global__ void __launch_bounds__(32)
    factor_panel_diag_kernel(double* Lf, int R, int j0, int nb, int first_col, int* failed_column) {
  const int lane = static_cast<int>(threadIdx.x);
  double* diag = Lf + j0 + static_cast<std::int64_t>(j0) * R;
  double a[kMaxPanelCols];
#pragma unroll
  for (int c = 0; c < kMaxPanelCols; ++c)
    a[c] = lane < nb && c <= lane ? diag[lane + static_cast<std::int64_t>(c) * R] : 0.0;
#pragma unroll
  for (int jj = 0; jj < kMaxPanelCols; ++jj) {
    if (jj >= nb) break;
    const double d = __shfl_sync(0xffffffffU, a[jj], jj);
    if (!(d > 0.0)) {
      if (lane == 0) atomicMin(failed_column, first_col + j0 + jj);
      return;
    }
    const double inv = rsqrt(d);  // 1 / L(jj, jj)
    if (lane == jj)
      a[jj] = d * inv;
    else if (lane > jj)
      a[jj] *= inv;
#pragma unroll
    for (int kk = jj + 1; kk < kMaxPanelCols; ++kk) {
      const double lk = __shfl_sync(0xffffffffU, a[jj], kk);  // L(kk, jj), held by lane kk
      if (lane >= kk) a[kk] -= a[jj] * lk;
    }
  }
#pragma unroll
  for (int c = 0; c < kMaxPanelCols; ++c)
    if (lane < nb && c <= lane) diag[lane + static_cast<std::int64_t>(c) * R] = a[c];
}

/// One thread per row i ≥ j0 + nb of the front: L(i, panel) ← A(i, panel) L₁₁⁻ᵀ, L₁₁ the panel's factorised
/// diagonal block (staged in shared memory, column-major, read as broadcasts) and the row in registers
/// (forward substitution, right-looking: each solved entry is subtracted from the later ones at once).
template <int kCols>
__global__ void __launch_bounds__(kPanelBelowThreads)
    solve_panel_below_kernel(double* Lf, int R, int j0, int nb) {
  __shared__ double D[kCols * kCols];  // D[q + kCols · p] = L(j0 + q, j0 + p), zero above and past nb
  __shared__ double Dinv[kCols];
  const double* diag = Lf + j0 + static_cast<std::int64_t>(j0) * R;
  for (int e = static_cast<int>(threadIdx.x); e < kCols * kCols; e += kPanelBelowThreads) {
    const int q = e % kCols;
    const int p = e / kCols;
    D[e] = q < nb && p < nb && q >= p ? diag[q + static_cast<std::int64_t>(p) * R] : 0.0;
    if (q == p) Dinv[p] = p < nb ? 1.0 / diag[p + static_cast<std::int64_t>(p) * R] : 0.0;
  }
  __syncthreads();
  const int i = j0 + nb + static_cast<int>(blockIdx.x * kPanelBelowThreads + threadIdx.x);
  if (i >= R) return;
  double* row = Lf + i + static_cast<std::int64_t>(j0) * R;
  double x[kCols];
#pragma unroll
  for (int p = 0; p < kCols; ++p) x[p] = p < nb ? row[static_cast<std::int64_t>(p) * R] : 0.0;
#pragma unroll
  for (int p = 0; p < kCols; ++p) {
    x[p] *= Dinv[p];  // zero past nb
#pragma unroll
    for (int q = p + 1; q < kCols; ++q) x[q] -= D[q + kCols * p] * x[p];
  }
#pragma unroll
  for (int p = 0; p < kCols; ++p)
    if (p < nb) row[static_cast<std::int64_t>(p) * R] = x[p];
}

/// Rows of one tile of forward_below_kernel, and the depth of its staged slice of X.
constexpr int kBelowRows = kBelowTileRows;
constexpr int kBelowDepth = 64;
constexpr int kBelowThreads = kBelowRows * kForwardChunk / kForwardCarry;

/// One block per (tile, chunk of kForwardChunk right-hand sides); tile k is kBelowRows rows below the
/// diagonal block of front tile_front[k] from its row tile_row[k] (counted from the front's first row
/// below): Z[rows, chunk] −= L₂₁ X for those rows, X the front's solved columns of Z, staged kBelowDepth
/// columns of L at a time; a thread holds one row and kForwardCarry right-hand sides. Atomic adds: the
/// fronts of one level may update the same rows.
__global__ void __launch_bounds__(kBelowThreads)
    forward_below_kernel(MultifrontalTables t, const std::int32_t* tile_front, const std::int32_t* tile_row,
                         const double* L, double* Z, std::int64_t ldz, int m) {
  __shared__ double Xs[kBelowDepth * kForwardChunk];  // Xs[p + kBelowDepth · c]
  const MultifrontalFront f = t.fronts[tile_front[blockIdx.x]];
  const int R = f.rows;
  const int C = f.cols;
  const int c0 = static_cast<int>(blockIdx.y) * kForwardChunk;
  const int mc = min(kForwardChunk, m - c0);
  const int r = static_cast<int>(threadIdx.x % kBelowRows);
  const int g = static_cast<int>(threadIdx.x / kBelowRows);  // the same in a warp: Xs reads broadcast
  const int i = C + tile_row[blockIdx.x] + r;                // the thread's row of the front
  const bool active = i < R && g * kForwardCarry < mc;
  const double* Lf = L + f.x_offset;
  double* Zc = Z + static_cast<std::int64_t>(c0) * ldz;
  double acc[kForwardCarry] = {};
  for (int k0 = 0; k0 < C; k0 += kBelowDepth) {
    const int kd = min(kBelowDepth, C - k0);
    __syncthreads();  // the previous slice is read
    for (int e = threadIdx.x; e < kBelowDepth * kForwardChunk; e += blockDim.x) {
      const int p = e % kBelowDepth;
      const int c = e / kBelowDepth;
      Xs[e] = p < kd && c < mc ? Zc[f.first_col + k0 + p + static_cast<std::int64_t>(c) * ldz] : 0.0;
    }
    __syncthreads();
    if (!active) continue;
    const double* lrow = Lf + i + static_cast<std::int64_t>(k0) * R;
    const double* xs = Xs + kBelowDepth * g * kForwardCarry;
#pragma unroll 8
    for (int p = 0; p < kd; ++p) {
      const double l = lrow[static_cast<std::int64_t>(p) * R];
#pragma unroll
      for (int q = 0; q < kForwardCarry; ++q) acc[q] += l * xs[p + kBelowDepth * q];
    }
  }
  if (!active) return;
  const std::int32_t row = t.row_index[f.row_offset + i];
#pragma unroll
  for (int q = 0; q < kForwardCarry; ++q) {
    const int c = g * kForwardCarry + q;
    if (c < mc) atomicAdd(&Zc[row + static_cast<std::int64_t>(c) * ldz], -acc[q]);
  }
}

/// The sum of `v` over the warp, in every lane.
__device__ double warp_sum(double v) {
#pragma unroll
  for (int o = 16; o > 0; o /= 2) v += __shfl_xor_sync(0xffffffffU, v, o);
  return v;
}

/// Columns of one block of backward_fronts' triangular solve: lane r of warp 0 holds column j0 + r.
constexpr int kBackwardBlock = 32;

/// Warp 0: xs[j] ← (xs[j] − Σ_{j < i < j0 + nb} L(i, j) xs[i]) / L(j, j) for j = j0 + nb − 1 down to j0, the
/// block's columns of the front's L (column-major, leading dimension R) held in registers, a lane each.
__device__ void backward_block(const double* Lf, int R, int j0, int nb, double* xs) {
  const int lane = static_cast<int>(threadIdx.x % 32);
  double l[kBackwardBlock];
  const double* column = Lf + static_cast<std::int64_t>(j0 + min(lane, nb - 1)) * R + j0;
#pragma unroll
  for (int q = 0; q < kBackwardBlock; ++q) l[q] = q < nb ? column[q] : 0.0;
  double diag = 1.0;
#pragma unroll
  for (int q = 0; q < kBackwardBlock; ++q)
    if (q == lane) diag = l[q];
  const double dinv = 1.0 / diag;
  double v = lane < nb ? xs[j0 + lane] : 0.0;
#pragma unroll
  for (int i = kBackwardBlock - 1; i >= 0; --i) {
    if (i >= nb) continue;
    if (lane == i) v *= dinv;
    const double xi = __shfl_sync(0xffffffffU, v, i);
    if (lane < i) v -= l[i] * xi;
  }
  if (lane < nb) xs[j0 + lane] = v;
}

/// One block per front: its columns minus L₂₁ᵀ times the (final) rows below (a warp per column, its lanes
/// down the column), then the diagonal block by blocks of kBackwardBlock columns from the last: each minus
/// the front's later, solved columns (a warp per column), then its triangle by warp 0 (shuffles).
__global__ void __launch_bounds__(kMaxThreads)
    backward_fronts_kernel(MultifrontalTables t, const std::int32_t* front_list, const double* L, double* x) {
  extern __shared__ double xs[];
  const MultifrontalFront f = t.fronts[front_list[blockIdx.x]];
  const int R = f.rows;
  const int C = f.cols;
  const double* Lf = L + f.x_offset;
  const std::int32_t* rows = t.row_index + f.row_offset;
  const int lane = static_cast<int>(threadIdx.x % 32);
  const int warp = static_cast<int>(threadIdx.x / 32);
  const int warps = static_cast<int>(blockDim.x / 32);
  for (int j = warp; j < C; j += warps) {
    const double* column = Lf + static_cast<std::int64_t>(j) * R;
    double s = 0.0;
    for (int k = C + lane; k < R; k += 32) s += column[k] * x[rows[k]];
    s = warp_sum(s);
    if (lane == 0) xs[j] = x[f.first_col + j] - s;
  }
  __syncthreads();
  for (int j0 = (C - 1) / kBackwardBlock * kBackwardBlock; j0 >= 0; j0 -= kBackwardBlock) {
    const int nb = min(kBackwardBlock, C - j0);
    for (int j = j0 + warp; j < j0 + nb; j += warps) {
      const double* column = Lf + static_cast<std::int64_t>(j) * R;
      double s = 0.0;
      for (int i = j0 + nb + lane; i < C; i += 32) s += column[i] * xs[i];
      s = warp_sum(s);
      if (lane == 0) xs[j] -= s;
    }
    __syncthreads();
    if (warp == 0) backward_block(Lf, R, j0, nb, xs);
    __syncthreads();
  }
  for (int j = threadIdx.x; j < C; j += blockDim.x) x[f.first_col + j] = xs[j];
}

}  // namespace

std::size_t forward_front_bytes(int rows) {
  return sizeof(double) * static_cast<std::size_t>(rows) * kForwardChunk;  // X and Y
}

std::size_t small_front_bytes(int rows) {
  const auto r = static_cast<std::size_t>(rows);
  return sizeof(double) * (r * (r + 1) / 2) + sizeof(int) * r;  // F, then its column starts
}

namespace {

/// Shared memory, bytes, that forward_large_diag uses for a front of `cols` columns.
std::size_t forward_large_bytes(int cols) {
  return sizeof(double) * static_cast<std::size_t>(cols) * kForwardChunk;
}

/// Sets `kernel`'s dynamic shared memory limit to what its static shared memory leaves of `optin`.
/// @return that limit, bytes
template <typename Kernel>
std::size_t allow_shared_memory(Kernel kernel, int optin) {
  cudaFuncAttributes attributes{};
  SOFTINV_GPU_CHECK(cudaFuncGetAttributes(&attributes, kernel));
  const auto usable = static_cast<std::size_t>(optin) - attributes.sharedSizeBytes;
  SOFTINV_GPU_CHECK(
      cudaFuncSetAttribute(kernel, cudaFuncAttributeMaxDynamicSharedMemorySize, static_cast<int>(usable)));
  return usable;
}

}  // namespace

MultifrontalLimits prepare_multifrontal_kernels() {
  int device = 0;
  int optin = 0;
  SOFTINV_GPU_CHECK(cudaGetDevice(&device));
  SOFTINV_GPU_CHECK(cudaDeviceGetAttribute(&optin, cudaDevAttrMaxSharedMemoryPerBlockOptin, device));
  // Static and dynamic shared memory together may not exceed the opt-in limit.
  const std::size_t factor = allow_shared_memory(factor_small_fronts_kernel, optin);
  const std::size_t forward = allow_shared_memory(forward_fronts_kernel<true>, optin);
  const std::size_t diag = allow_shared_memory(forward_fronts_kernel<false>, optin);
  allow_shared_memory(backward_fronts_kernel, optin);
  MultifrontalLimits limits;
  limits.small_front_rows = 1;
  while (small_front_bytes(limits.small_front_rows + 1) <= factor &&
         forward_front_bytes(limits.small_front_rows + 1) <= forward)
    ++limits.small_front_rows;
  limits.fused_solve_cols = static_cast<int>(diag / forward_large_bytes(1));
  return limits;
}

void factor_small_fronts(const MultifrontalTables& t, const std::int32_t* front_list, int count, int max_rows,
                         const double* A, double* L, double* U, int* failed_column, cudaStream_t stream) {
  if (count == 0) return;
  factor_small_fronts_kernel<<<count, threads_for(count), small_front_bytes(max_rows), stream>>>(
      t, front_list, A, L, U, failed_column);
  check_launch("factor_small_fronts_kernel");
}

void factor_front_panel(double* Lf, int R, int j0, int nb, int first_col, int* failed_column,
                        cudaStream_t stream) {
  factor_panel_diag_kernel<<<1, 32, 0, stream>>>(Lf, R, j0, nb, first_col, failed_column);
  check_launch("factor_panel_diag_kernel");
  const int below = R - j0 - nb;
  if (below <= 0) return;
  const auto blocks = static_cast<unsigned>((below + kPanelBelowThreads - 1) / kPanelBelowThreads);
  if (nb <= 16)
    solve_panel_below_kernel<16><<<blocks, kPanelBelowThreads, 0, stream>>>(Lf, R, j0, nb);
  else
    solve_panel_below_kernel<kMaxPanelCols><<<blocks, kPanelBelowThreads, 0, stream>>>(Lf, R, j0, nb);
  check_launch("solve_panel_below_kernel");
}

void assemble_front(const MultifrontalTables& t, std::int32_t front, const MultifrontalFront& f,
                    const double* A, double* L, double* U, cudaStream_t stream) {
  const dim3 grid(kAssembleBlocks, static_cast<unsigned>(1 + f.child_end - f.child_begin));
  assemble_front_kernel<<<grid, kThreads, 0, stream>>>(t, front, A, L, U);
  check_launch("assemble_front_kernel");
}

int forward_chunk(int count, int m, int spread_below_blocks) {
  int chunk = kForwardChunk;
  const auto blocks = [&] { return static_cast<long long>(count) * ((m + chunk - 1) / chunk); };
  while (chunk > kForwardCarry && blocks() < spread_below_blocks) chunk /= 2;
  return chunk;
}

void forward_small_fronts(const MultifrontalTables& t, const std::int32_t* front_list, int count,
                          int max_rows, const double* L, double* Z, std::int64_t ldz, int m,
                          int spread_below_blocks, cudaStream_t stream) {
  if (count == 0 || m == 0) return;
  const int chunk = forward_chunk(count, m, spread_below_blocks);
  const dim3 grid(static_cast<unsigned>(count), static_cast<unsigned>((m + chunk - 1) / chunk));
  const std::size_t bytes = forward_front_bytes(max_rows);
  forward_fronts_kernel<true><<<grid, threads_for(static_cast<long long>(grid.x) * grid.y), bytes, stream>>>(
      t, front_list, L, Z, ldz, m, chunk);
  check_launch("forward_fronts_kernel (small fronts)");
}

void forward_large_diag(const MultifrontalTables& t, const std::int32_t* front_list, int count, int max_cols,
                        const double* L, double* Z, std::int64_t ldz, int m, int spread_below_blocks,
                        cudaStream_t stream) {
  if (count == 0 || m == 0) return;
  const int chunk = forward_chunk(count, m, spread_below_blocks);
  const dim3 grid(static_cast<unsigned>(count), static_cast<unsigned>((m + chunk - 1) / chunk));
  forward_fronts_kernel<false>
      <<<grid, threads_for(static_cast<long long>(grid.x) * grid.y), forward_large_bytes(max_cols), stream>>>(
          t, front_list, L, Z, ldz, m, chunk);
  check_launch("forward_fronts_kernel (large fronts' diagonal blocks)");
}

void forward_below(const MultifrontalTables& t, const std::int32_t* tile_front, const std::int32_t* tile_row,
                   int tiles, const double* L, double* Z, std::int64_t ldz, int m, cudaStream_t stream) {
  if (tiles == 0 || m == 0) return;
  const dim3 grid(static_cast<unsigned>(tiles),
                  static_cast<unsigned>((m + kForwardChunk - 1) / kForwardChunk));
  forward_below_kernel<<<grid, kBelowThreads, 0, stream>>>(t, tile_front, tile_row, L, Z, ldz, m);
  check_launch("forward_below_kernel");
}

void backward_fronts(const MultifrontalTables& t, const std::int32_t* front_list, int count, int max_cols,
                     const double* L, double* x, cudaStream_t stream) {
  if (count == 0) return;
  backward_fronts_kernel<<<count, threads_for(count), sizeof(double) * static_cast<std::size_t>(max_cols),
                           stream>>>(t, front_list, L, x);
  check_launch("backward_fronts_kernel");
}

}  // namespace softinv::gpu
