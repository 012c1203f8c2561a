/// @file multifrontal_kernels.cu
/// gpu-multifrontal's kernels; see multifrontal_kernels.hpp. A small front lives in shared memory as its
/// packed lower triangle (column j holds rows j .. rows − 1), so that a front of up to ~240 rows fits the
/// 227 KiB of an H100 block.

#include <algorithm>

#include "gpu/cuda_check.hpp"
#include "gpu/multifrontal_kernels.hpp"

namespace softinv::gpu {

namespace {

constexpr int kThreads = 256;
/// Blocks per task of assemble_front (a task: A's entries, or one child's update matrix).
constexpr int kAssembleBlocks = 32;

/// Offset of (i, j), i ≥ j, in the packed lower triangle of an R × R matrix.
__device__ __forceinline__ int packed(int i, int j, int R) { return j * (2 * R - j + 1) / 2 + (i - j); }

/// Zero the front, then A's entries, then each child's update matrix (one child at a time: two children
/// may add to the same entry; within one child the targets differ).
__device__ void gather_small_front(const MultifrontalTables& t, const MultifrontalFront& f, const double* A,
                                   const double* U, double* F) {
  const int R = f.rows;
  for (int k = threadIdx.x; k < R * (R + 1) / 2; k += blockDim.x) F[k] = 0.0;
  __syncthreads();
  for (int e = f.entry_begin + threadIdx.x; e < f.entry_end; e += blockDim.x) {
    const int d = t.entry_target[e];
    F[packed(d % R, d / R, R)] = A[t.entry_source[e]];
  }
  __syncthreads();
  for (int k = f.child_begin; k < f.child_end; ++k) {
    const MultifrontalFront c = t.fronts[t.children[k]];
    const int uc = c.rows - c.cols;
    const int* map = t.parent_rows + c.map_offset;
    const double* Uc = U + c.u_offset;
    for (int e = threadIdx.x; e < uc * uc; e += blockDim.x) {
      const int p = e % uc;
      const int q = e / uc;
      if (p >= q) F[packed(map[p], map[q], R)] += Uc[e];
    }
    __syncthreads();
  }
}

/// Right-looking Cholesky of the front's first C columns in shared memory, the trailing update covering the
/// update matrix. @return false on a pivot that is not positive (recorded in failed_column)
__device__ bool cholesky_small_front(const MultifrontalFront& f, double* F, int* failed_column) {
  __shared__ int stop;
  const int R = f.rows;
  for (int j = 0; j < f.cols; ++j) {
    const int cj = packed(j, j, R);
    if (threadIdx.x == 0) {
      const double d = F[cj];
      stop = d > 0.0 ? 0 : 1;  // also for NaN
      if (stop != 0) atomicMin(failed_column, f.first_col + j);
      else F[cj] = sqrt(d);
    }
    __syncthreads();
    if (stop != 0) return false;
    const double inv = 1.0 / F[cj];
    for (int i = j + 1 + threadIdx.x; i < R; i += blockDim.x) F[cj + (i - j)] *= inv;
    __syncthreads();
    const int w = R - j - 1;
    for (int e = threadIdx.x; e < w * w; e += blockDim.x) {
      const int a = e % w;
      const int b = e / w;
      if (a >= b) F[packed(j + 1 + a, j + 1 + b, R)] -= F[cj + 1 + a] * F[cj + 1 + b];
    }
    __syncthreads();
  }
  return true;
}

__global__ void factor_small_fronts_kernel(MultifrontalTables t, const std::int32_t* front_list, const double* A,
                                           double* L, double* U, int* failed_column) {
  extern __shared__ double F[];
  const MultifrontalFront f = t.fronts[front_list[blockIdx.x]];
  gather_small_front(t, f, A, U, F);
  if (!cholesky_small_front(f, F, failed_column)) return;
  const int R = f.rows;
  const int C = f.cols;
  const int B = R - C;
  double* Lf = L + f.x_offset;
  for (int e = threadIdx.x; e < R * C; e += blockDim.x) {
    const int i = e % R;
    const int j = e / R;
    Lf[e] = i >= j ? F[packed(i, j, R)] : 0.0;
  }
  double* Uf = U + f.u_offset;
  for (int e = threadIdx.x; e < B * B; e += blockDim.x) {
    const int p = e % B;
    const int q = e / B;
    if (p >= q) Uf[e] = F[packed(C + p, C + q, R)];
  }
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
    for (int e = f.entry_begin + start; e < f.entry_end; e += stride) atomicAdd(&Lf[t.entry_target[e]], A[t.entry_source[e]]);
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

/// One block per (front, chunk of kForwardChunk right-hand sides).
__global__ void forward_small_fronts_kernel(MultifrontalTables t, const std::int32_t* front_list, const double* L,
                                            double* Z, std::int64_t ldz, int m) {
  extern __shared__ double X[];  // X[j * kForwardChunk + c]
  const MultifrontalFront f = t.fronts[front_list[blockIdx.x]];
  const int R = f.rows;
  const int C = f.cols;
  const int B = R - C;
  const int c0 = static_cast<int>(blockIdx.y) * kForwardChunk;
  const int mc = min(kForwardChunk, m - c0);
  const double* Lf = L + f.x_offset;
  double* Zc = Z + static_cast<std::int64_t>(c0) * ldz;
  for (int e = threadIdx.x; e < C * mc; e += blockDim.x)
    X[(e % C) * kForwardChunk + e / C] = Zc[f.first_col + e % C + static_cast<std::int64_t>(e / C) * ldz];
  __syncthreads();
  for (int j = 0; j < C; ++j) {
    if (static_cast<int>(threadIdx.x) < mc) X[j * kForwardChunk + threadIdx.x] /= Lf[j + static_cast<std::int64_t>(j) * R];
    __syncthreads();
    const int w = C - j - 1;
    for (int e = threadIdx.x; e < w * mc; e += blockDim.x) {
      const int i = j + 1 + e % w;
      const int c = e / w;
      X[i * kForwardChunk + c] -= Lf[i + static_cast<std::int64_t>(j) * R] * X[j * kForwardChunk + c];
    }
    __syncthreads();
  }
  for (int e = threadIdx.x; e < C * mc; e += blockDim.x)
    Zc[f.first_col + e % C + static_cast<std::int64_t>(e / C) * ldz] = X[(e % C) * kForwardChunk + e / C];
  const std::int32_t* rows = t.row_index + f.row_offset + C;
  for (int e = threadIdx.x; e < B * mc; e += blockDim.x) {
    const int k = e % B;
    const int c = e / B;
    double acc = 0.0;
    for (int j = 0; j < C; ++j) acc += Lf[C + k + static_cast<std::int64_t>(j) * R] * X[j * kForwardChunk + c];
    atomicAdd(&Zc[rows[k] + static_cast<std::int64_t>(c) * ldz], -acc);
  }
}

__global__ void subtract_rows_kernel(const std::int32_t* rows, const double* T, int below, int m, double* Z,
                                     std::int64_t ldz) {
  const std::int64_t e = blockIdx.x * static_cast<std::int64_t>(blockDim.x) + threadIdx.x;
  if (e >= static_cast<std::int64_t>(below) * m) return;
  const int k = static_cast<int>(e % below);
  const std::int64_t c = e / below;
  Z[rows[k] + c * ldz] -= T[e];
}

/// One block per front: its columns minus L₂₁ᵀ times the (final) rows below, then the diagonal block.
__global__ void backward_fronts_kernel(MultifrontalTables t, const std::int32_t* front_list, const double* L,
                                       double* x) {
  extern __shared__ double xs[];
  const MultifrontalFront f = t.fronts[front_list[blockIdx.x]];
  const int R = f.rows;
  const int C = f.cols;
  const double* Lf = L + f.x_offset;
  const std::int32_t* rows = t.row_index + f.row_offset;
  for (int j = threadIdx.x; j < C; j += blockDim.x) {
    double v = x[f.first_col + j];
    const double* column = Lf + static_cast<std::int64_t>(j) * R;
    for (int k = C; k < R; ++k) v -= column[k] * x[rows[k]];
    xs[j] = v;
  }
  __syncthreads();
  for (int j = C - 1; j >= 0; --j) {
    if (threadIdx.x == 0) xs[j] /= Lf[j + static_cast<std::int64_t>(j) * R];
    __syncthreads();
    for (int i = threadIdx.x; i < j; i += blockDim.x) xs[i] -= Lf[j + static_cast<std::int64_t>(i) * R] * xs[j];
    __syncthreads();
  }
  for (int j = threadIdx.x; j < C; j += blockDim.x) x[f.first_col + j] = xs[j];
}

}  // namespace

std::size_t small_front_bytes(int rows) {
  return sizeof(double) * static_cast<std::size_t>(rows) * static_cast<std::size_t>(rows + 1) / 2;
}

int prepare_multifrontal_kernels() {
  int device = 0;
  int optin = 0;
  SOFTINV_GPU_CHECK(cudaGetDevice(&device));
  SOFTINV_GPU_CHECK(cudaDeviceGetAttribute(&optin, cudaDevAttrMaxSharedMemoryPerBlockOptin, device));
  const std::size_t usable = static_cast<std::size_t>(optin) - 64;  // the `stop` flag
  SOFTINV_GPU_CHECK(cudaFuncSetAttribute(factor_small_fronts_kernel, cudaFuncAttributeMaxDynamicSharedMemorySize,
                                         static_cast<int>(usable)));
  SOFTINV_GPU_CHECK(cudaFuncSetAttribute(backward_fronts_kernel, cudaFuncAttributeMaxDynamicSharedMemorySize,
                                         static_cast<int>(usable)));
  int rows = 1;
  while (small_front_bytes(rows + 1) <= usable) ++rows;
  return rows;
}

void factor_small_fronts(const MultifrontalTables& t, const std::int32_t* front_list, int count, int max_rows,
                         const double* A, double* L, double* U, int* failed_column, cudaStream_t stream) {
  if (count == 0) return;
  factor_small_fronts_kernel<<<count, kThreads, small_front_bytes(max_rows), stream>>>(t, front_list, A, L, U,
                                                                                       failed_column);
  check_launch("factor_small_fronts_kernel");
}

void assemble_front(const MultifrontalTables& t, std::int32_t front, const MultifrontalFront& f, const double* A,
                    double* L, double* U, cudaStream_t stream) {
  const dim3 grid(kAssembleBlocks, static_cast<unsigned>(1 + f.child_end - f.child_begin));
  assemble_front_kernel<<<grid, kThreads, 0, stream>>>(t, front, A, L, U);
  check_launch("assemble_front_kernel");
}

void forward_small_fronts(const MultifrontalTables& t, const std::int32_t* front_list, int count, int max_cols,
                          const double* L, double* Z, std::int64_t ldz, int m, cudaStream_t stream) {
  if (count == 0 || m == 0) return;
  const dim3 grid(static_cast<unsigned>(count), static_cast<unsigned>((m + kForwardChunk - 1) / kForwardChunk));
  const std::size_t bytes = sizeof(double) * static_cast<std::size_t>(max_cols) * kForwardChunk;
  forward_small_fronts_kernel<<<grid, kThreads, bytes, stream>>>(t, front_list, L, Z, ldz, m);
  check_launch("forward_small_fronts_kernel");
}

void subtract_rows(const std::int32_t* rows, const double* T, int below, int m, double* Z, std::int64_t ldz,
                   cudaStream_t stream) {
  const std::int64_t count = static_cast<std::int64_t>(below) * m;
  if (count == 0) return;
  subtract_rows_kernel<<<static_cast<unsigned>((count + kThreads - 1) / kThreads), kThreads, 0, stream>>>(
      rows, T, below, m, Z, ldz);
  check_launch("subtract_rows_kernel");
}

void backward_fronts(const MultifrontalTables& t, const std::int32_t* front_list, int count, int max_cols,
                     const double* L, double* x, cudaStream_t stream) {
  if (count == 0) return;
  backward_fronts_kernel<<<count, kThreads, sizeof(double) * static_cast<std::size_t>(max_cols), stream>>>(
      t, front_list, L, x);
  check_launch("backward_fronts_kernel");
}

}  // namespace softinv::gpu
