#pragma once
/// @file point_subsampling.hpp
/// A subset of a mesh's nodes with a minimum spacing (a Poisson-disk sample), for contact candidates that
/// keep one resolution while the FEM mesh is refined: the collision model of a refined body at the
/// contact density of a coarser one, as SOFA's mapped collision models do.

#include <span>
#include <vector>

#include "core/types.hpp"

namespace softinv {

/// Greedy Poisson-disk sample of `nodes`: each node, in the given order, is kept unless a node already kept
/// lies closer than `spacing` to it. So kept nodes are pairwise at least `spacing` apart, and every node left
/// out is closer than `spacing` to a kept one (the sample covers the set). spacing = 0 keeps every node.
/// Deterministic (no randomness); the candidates near each node come from an AabbTree over them.
/// @param[in] V        (#V × 3) node positions, mm, finite
/// @param[in] nodes    node indices into V, each in [0, #V), in the order of preference
/// @param[in] spacing  minimum distance between kept nodes, mm, finite and ≥ 0
/// @return the kept nodes, in the order of `nodes`
/// @throws InvalidArgument on a negative or non-finite spacing, an index out of range or a non-finite
/// position
std::vector<Index> subsample_nodes(const Eigen::MatrixX3d& V, std::span<const Index> nodes, double spacing);

}  // namespace softinv
