#pragma once
/// @file cholmod_backend.hpp
/// `cpu`: CHOLMOD supernodal Cholesky P A Pᵀ = L Lᵀ; W = Zᵀ Z with Z = L⁻¹ P Hᵀ computed by one blocked
/// dense solve over all rows of H (OpenMP across blocks of rows), then a SYRK (OpenBLAS) over the rows of Z
/// that are not zero (those outside the elimination-tree reach of H's columns are skipped).

#include <memory>

#include "core/compliance_backend.hpp"

namespace softinv::cpu {

/// Fill-reducing ordering used by the symbolic analysis.
enum class CholmodOrdering {
  Metis,  ///< nested dissection (METIS): less fill on 3D meshes, slower analysis
  Amd,    ///< approximate minimum degree: faster analysis
};

struct CholmodOptions {
  CholmodOrdering ordering = CholmodOrdering::Metis;
  /// Threads for the blocked solve; 0 = omp_get_max_threads().
  int num_threads = 0;
};

/// Creates a `cpu` backend.
std::unique_ptr<ComplianceBackend> make_cholmod_backend(const CholmodOptions& options = {});

}  // namespace softinv::cpu
