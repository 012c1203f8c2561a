#pragma once
/// @file multifrontal_front.hpp
/// One front (supernode) of gpu-multifrontal's plan, as the host builds it and the kernels read it, and the
/// plan's device tables. Plain structs with fixed-width fields: shared by the C++20 host files and the C++17
/// kernels (no Eigen here).
///
/// Front s holds the columns [first_col, first_col + cols) of L (permuted numbering) and `rows` row indices
/// (its own columns first, then the rows below, ascending). Its block of L is rows × cols, column-major, at
/// x_offset in the factor's value array (CHOLMOD's supernodal layout). Its update matrix (the Schur
/// complement it passes to its parent) is (rows − cols)², column-major, lower triangle used, at u_offset in
/// the update pool.

#include <cstdint>

namespace softinv::gpu {

struct MultifrontalFront {
  std::int32_t first_col = 0;
  std::int32_t cols = 0;
  std::int32_t rows = 0;
  std::int32_t row_offset = 0;   ///< of its row indices in MultifrontalTables::row_index
  std::int64_t x_offset = 0;     ///< of its rows × cols block in the factor's values
  std::int64_t u_offset = 0;     ///< of its (rows − cols)² update matrix in the update pool
  std::int32_t entry_begin = 0;  ///< its entries of tril(P A Pᵀ): [entry_begin, entry_end)
  std::int32_t entry_end = 0;
  std::int32_t child_begin = 0;  ///< its children: MultifrontalTables::children[child_begin, child_end)
  std::int32_t child_end = 0;
  std::int32_t map_offset = 0;  ///< of its rows − cols update rows' positions in its parent's rows
};

/// The plan's index arrays on the device (non-owning).
struct MultifrontalTables {
  const MultifrontalFront* fronts = nullptr;
  const std::int32_t* row_index = nullptr;     ///< every front's rows (permuted numbering)
  const std::int32_t* entry_source = nullptr;  ///< index in A's values of each entry of tril(P A Pᵀ)
  const std::int32_t* entry_target = nullptr;  ///< its place in its front's block: row + col · rows
  const std::int32_t* children = nullptr;
  const std::int32_t* parent_rows = nullptr;  ///< per front, where its update rows sit in its parent's rows
};

}  // namespace softinv::gpu
