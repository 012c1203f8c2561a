#pragma once
/// @file multifrontal_plan.hpp
/// gpu-multifrontal's symbolic analysis, on the host, once per pattern: CHOLMOD's fill-reducing ordering
/// and supernodal symbolic factorisation (the cpu backend's relaxed amalgamation; AMD or METIS, whichever
/// MultifrontalOrdering prefers), turned into the tables the device kernels read: the fronts, where each
/// entry of A goes, each child's rows in its parent, and the fronts grouped by level (a front's level is one
/// more than its children's highest: the fronts of one level are independent). Also the plain sequential
/// reference of the numeric phases on these tables (factor, forward and backward solve), which the device
/// kernels are tested against through the backend.

#include <cstdint>
#include <vector>

#include "core/gpu_backends.hpp"
#include "core/types.hpp"
#include "gpu/multifrontal_front.hpp"

namespace softinv::gpu {

/// What an ordering's supernodal tree costs gpu-multifrontal's factorisation.
struct OrderingCost {
  double flops = 0.0;  ///< Σ over the columns of L of (entries in the column)², the factor's flops
  double critical_panels =
      0.0;         ///< the longest leaf-to-root path of fronts, each counted as 2 + its 16-column panels
  int levels = 0;  ///< the tree's height in fronts
  /// Estimated time, µs: 10 µs per panel of the critical path (the H100's small-front kernel: a 110 × 60
  /// front, 4 panels, took 61 µs) plus the flops at 2 TFLOP/s (the 60k box: 27 GFLOP in 15 ms).
  [[nodiscard]] double estimated_us() const { return 10.0 * critical_panels + flops / 2.0e6; }
};

struct MultifrontalPlan {
  Index n = 0;
  std::vector<std::int32_t> perm;      ///< (n) (P A Pᵀ)(i, j) = A(perm[i], perm[j])
  std::vector<std::int32_t> perm_inv;  ///< (n) perm_inv[perm[i]] = i
  std::vector<MultifrontalFront> fronts;
  std::vector<std::int32_t> row_index;
  std::vector<std::int32_t> entry_source, entry_target;
  std::vector<std::int32_t> children;
  std::vector<std::int32_t> parent_rows;
  std::vector<std::vector<std::int32_t>> levels;  ///< fronts by level, leaves first
  std::int64_t factor_size = 0;                   ///< values of L (CHOLMOD's supernodal layout)
  std::int64_t update_size = 0;                   ///< values of all update matrices
  OrderingCost cost;                              ///< of the ordering chosen
  bool metis = false;                             ///< the ordering chosen: METIS (else AMD)
};

/// Analyses A's pattern. Throws NumericalError if CHOLMOD fails, InvalidArgument for a factor too large
/// for 32-bit indices.
/// @param[in] A         (n × n) symmetric, both triangles stored, compressed; only its pattern is read
/// @param[in] ordering  which of AMD's and METIS's analyses to keep
MultifrontalPlan make_multifrontal_plan(const SparseMatrix& A,
                                        MultifrontalOrdering ordering = MultifrontalOrdering::LeastFill);

/// Sequential reference of the device factorisation on the plan's tables: L (factor_size values) of the
/// A whose values are `values` (A.valuePtr() of the analysed pattern).
/// @return n when A is positive definite, else the first permuted column whose pivot is not positive
Index reference_factorize(const MultifrontalPlan& plan, const double* values, std::vector<double>& L);

/// Sequential reference of the forward solve: Z ← L⁻¹ Z. @param[in,out] Z (n × m, column-major, ld n)
void reference_forward(const MultifrontalPlan& plan, const std::vector<double>& L, double* Z, Index m);

/// Sequential reference of the backward solve: x ← L⁻ᵀ x. @param[in,out] x (n)
void reference_backward(const MultifrontalPlan& plan, const std::vector<double>& L, double* x);

}  // namespace softinv::gpu
