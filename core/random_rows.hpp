#pragma once
/// @file random_rows.hpp
/// Random constraint Jacobian rows with the sparsity of the real ones, for tests, benchmarks and
/// `softinv compliance`. The values are geometric (gradients of lengths, volumes, barycentric weights) so the
/// rows are well scaled, but they do not describe a meaningful scene.

#include <cstdint>
#include <span>
#include <vector>

#include "core/mesh.hpp"

namespace softinv {

/// The kinds of rows generated, each with the pattern of its real counterpart.
enum class RandomRowType {
  NodeEffector,  ///< 3 rows, one nonzero each: the position of a node
  TetPoint,      ///< 3 rows, 4 nonzeros each: a point embedded barycentrically in a tetrahedron
  Cable,         ///< 1 row: gradient of the length of a polyline through points embedded in adjacent tets
  Pressure,      ///< 1 row: gradient of the volume enclosed under a patch of surface triangles
  Contact,       ///< 3 rows (normal, two tangents), 9 nonzeros each: a barycentric point on a surface triangle
};

/// Every row type, in the order random_rows() cycles through them.
inline constexpr RandomRowType kAllRandomRowTypes[] = {RandomRowType::NodeEffector, RandomRowType::TetPoint,
                                                       RandomRowType::Cable, RandomRowType::Pressure,
                                                       RandomRowType::Contact};

/// M random rows of mixed types: groups of the given types in turn (the last group is cut to fit M).
/// Entries on the DoFs of fixed nodes are dropped; nodes of node effectors are never fixed ones.
/// @param[in] mesh         the body; V (#V × 3) mm, T (#T × 4); `surface` (#F × 3) is needed for the
///                         Pressure and Contact types
/// @param[in] num_rows     M ≥ 0
/// @param[in] seed         seed of the generator (same seed, same rows)
/// @param[in] fixed_nodes  nodes whose DoFs are fixed
/// @param[in] types        row types to cycle through; non-empty
/// @return (M × 3#V) CSR matrix
/// Throws InvalidArgument on an empty mesh, a fixed node out of range, every node fixed, or a surface type
/// asked for on a mesh without surface.
SparseRowMatrix random_rows(const TetMesh& mesh, Index num_rows, std::uint64_t seed,
                            const std::vector<Index>& fixed_nodes,
                            std::span<const RandomRowType> types = kAllRandomRowTypes);

}  // namespace softinv
