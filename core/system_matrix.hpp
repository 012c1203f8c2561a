#pragma once
/// @file system_matrix.hpp
/// A convenience for tests, benchmarks and `softinv compliance`: the implicit-Euler system matrix of a mesh
/// at its rest configuration, A = (1 + h·α_m) M + h (h + α_k) K, with the fixed DoFs as identity rows and
/// columns. The simulation assembles the same matrix through DeformableBody every step.

#include <vector>

#include "core/mesh.hpp"

namespace softinv {

/// Material and integration parameters of rest_system_matrix().
struct RestSystemParams {
  double young = 450.0;       ///< Young's modulus, kPa (kg/(mm·s²))
  double poisson = 0.45;      ///< Poisson ratio
  double total_mass = 0.042;  ///< kg, spread uniformly over the nodes (as SOFA's UniformMass)
  double dt = 0.01;           ///< time step h, s
  double rayleigh_mass = 0.1;       ///< α_m, 1/s
  double rayleigh_stiffness = 0.1;  ///< α_k, s
};

/// @param[in] mesh         the body; V (#V × 3) mm
/// @param[in] params       material and time step
/// @param[in] fixed_nodes  nodes whose 3 DoFs are fixed (identity rows and columns)
/// @return (3#V × 3#V) SPD matrix, both triangles stored
SparseMatrix rest_system_matrix(const TetMesh& mesh, const RestSystemParams& params,
                                const std::vector<Index>& fixed_nodes);

}  // namespace softinv
