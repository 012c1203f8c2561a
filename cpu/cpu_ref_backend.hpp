#pragma once
/// @file cpu_ref_backend.hpp
/// `cpu-ref`: Eigen's SimplicialLDLT and one solve per row of H. The reference every other backend is tested
/// against, and the stand-in for what SOFA's SparseLDLSolver does.

#include <memory>

#include "core/compliance_backend.hpp"

namespace softinv::cpu {

/// Creates a `cpu-ref` backend.
std::unique_ptr<ComplianceBackend> make_reference_backend();

}  // namespace softinv::cpu
