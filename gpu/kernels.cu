/// @file kernels.cu
/// Element-wise kernels of the GPU backends; see kernels.hpp.

#include "gpu/cuda_check.hpp"
#include "gpu/kernels.hpp"

namespace softinv::gpu {

namespace {

constexpr int kThreads = 256;

int blocks_for(std::int64_t count) { return static_cast<int>((count + kThreads - 1) / kThreads); }

__global__ void scatter_values_kernel(const double* in, const std::int64_t* index, std::int64_t count,
                                      double* out) {
  const std::int64_t k = blockIdx.x * static_cast<std::int64_t>(blockDim.x) + threadIdx.x;
  if (k < count) out[index[k]] = in[k];
}

__global__ void gather_values_kernel(const double* in, const std::int32_t* index, std::int64_t count,
                                     double* out) {
  const std::int64_t k = blockIdx.x * static_cast<std::int64_t>(blockDim.x) + threadIdx.x;
  if (k < count) out[k] = in[index[k]];
}

// A warp per row of H, its lanes along the row (an effector on a node set's barycentre is a long row).
__global__ void scatter_transposed_rows_kernel(std::int32_t rows, const std::int32_t* row_ptr,
                                               const std::int32_t* col_index, const double* values,
                                               const std::int32_t* row_of_col, double* B, std::int64_t ld) {
  const std::int64_t r = (blockIdx.x * static_cast<std::int64_t>(blockDim.x) + threadIdx.x) / 32;
  if (r >= rows) return;
  for (std::int32_t k = row_ptr[r] + static_cast<std::int32_t>(threadIdx.x % 32); k < row_ptr[r + 1];
       k += 32) {
    const std::int32_t j = col_index[k];
    const std::int64_t i = row_of_col != nullptr ? row_of_col[j] : j;
    B[i + r * ld] = values[k];
  }
}

}  // namespace

void scatter_values(const double* in, const std::int64_t* index, std::int64_t count, double* out,
                    cudaStream_t stream) {
  if (count == 0) return;
  scatter_values_kernel<<<blocks_for(count), kThreads, 0, stream>>>(in, index, count, out);
  check_launch("scatter_values_kernel");
}

void gather_values(const double* in, const std::int32_t* index, std::int64_t count, double* out,
                   cudaStream_t stream) {
  if (count == 0) return;
  gather_values_kernel<<<blocks_for(count), kThreads, 0, stream>>>(in, index, count, out);
  check_launch("gather_values_kernel");
}

void scatter_transposed_rows(std::int32_t rows, const std::int32_t* row_ptr, const std::int32_t* col_index,
                             const double* values, const std::int32_t* row_of_col, double* B, std::int64_t ld,
                             cudaStream_t stream) {
  if (rows == 0) return;
  scatter_transposed_rows_kernel<<<blocks_for(32 * static_cast<std::int64_t>(rows)), kThreads, 0, stream>>>(
      rows, row_ptr, col_index, values, row_of_col, B, ld);
  check_launch("scatter_transposed_rows_kernel");
}

}  // namespace softinv::gpu
