#pragma once
/// @file cholmod_backend.hpp
/// `cpu`: supernodal Cholesky P A Pᵀ = L Lᵀ, CHOLMOD's symbolic analysis once per pattern and a multifrontal
/// numeric factorisation on it every step (multifrontal_factor.hpp; CholmodNumeric::Cholmod keeps
/// cholmod_super_numeric); W = Zᵀ Z with
/// Z = L⁻¹ P Hᵀ computed by one blocked solve over all rows of H that visits only the elimination-tree reach
/// of each block of rows, and the product restricted to the rows both blocks reach
/// (supernodal_compliance.hpp); OpenMP across blocks of rows. Free motion and correction by cholmod_solve2
/// with kept workspaces.

#include <memory>

#include "core/compliance_backend.hpp"

namespace softinv::cpu {

/// Fill-reducing ordering used by the symbolic analysis.
enum class CholmodOrdering {
  Best,   ///< both AMD and METIS, keeping the one with the smaller factor (CHOLMOD's nmethods = 2)
  Metis,  ///< nested dissection (METIS): less fill on 3D meshes, slower analysis
  Amd,    ///< approximate minimum degree: faster analysis
};

/// Numeric factorisation, on CHOLMOD's symbolic analysis either way.
enum class CholmodNumeric {
  Multifrontal,  ///< multifrontal_factor.hpp: the elimination tree's subtrees as OpenMP tasks
  Cholmod,       ///< cholmod_super_numeric: one supernode after another (BLAS threads on large factors)
};

struct CholmodOptions {
  CholmodOrdering ordering = CholmodOrdering::Best;
  /// Threads for the blocked solve and product; 0 = all (omp_get_max_threads()) when n·m ≥ 2·10⁵, else one.
  /// Called inside a parallel region of several threads (bodies side by side), the blocks become tasks of
  /// that region's team instead.
  int num_threads = 0;
  CholmodNumeric numeric = CholmodNumeric::Multifrontal;
};

/// Creates a `cpu` backend.
std::unique_ptr<ComplianceBackend> make_cholmod_backend(const CholmodOptions& options = {});

}  // namespace softinv::cpu
