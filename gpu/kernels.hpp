#pragma once
/// @file kernels.hpp
/// The few element-wise kernels of the GPU backends (gpu/kernels.cu); everything else is cuBLAS, cuSPARSE
/// and cuSOLVER. Each launches on `stream` and checks its launch.

#include <cstdint>

#include <cuda_runtime.h>

namespace softinv::gpu {

/// out[index[k]] = in[k] for k < count.
/// @param[in]  in     (count) values
/// @param[in]  index  (count) destinations in out
/// @param[out] out    destination array
void scatter_values(const double* in, const std::int64_t* index, std::int64_t count, double* out,
                    cudaStream_t stream);

/// out[k] = in[index[k]] for k < count.
void gather_values(const double* in, const std::int32_t* index, std::int64_t count, double* out,
                   cudaStream_t stream);

/// Writes the transpose of a CSR matrix H (m × n) into the dense column-major B (≥ n × m, leading
/// dimension ld), optionally with its rows permuted: B(row_of_col[j], r) = H(r, j). B must be zeroed first.
/// @param[in] rows        m
/// @param[in] row_ptr     (m + 1) CSR row pointers of H
/// @param[in] col_index   (nnz) CSR column indices of H
/// @param[in] values      (nnz) CSR values of H
/// @param[in] row_of_col  (n) permutation, or nullptr for the identity
void scatter_transposed_rows(std::int32_t rows, const std::int32_t* row_ptr, const std::int32_t* col_index,
                             const double* values, const std::int32_t* row_of_col, double* B, std::int64_t ld,
                             cudaStream_t stream);

}  // namespace softinv::gpu
