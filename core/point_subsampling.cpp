#include "core/point_subsampling.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/bvh.hpp"
#include "core/errors.hpp"

namespace softinv {
namespace {

void check_input(const Eigen::MatrixX3d& V, std::span<const Index> nodes, double spacing) {
  if (!std::isfinite(spacing) || spacing < 0.0) {
    throw InvalidArgument("subsample_nodes: expected a finite spacing >= 0 mm, got " +
                          std::to_string(spacing));
  }
  for (const Index i : nodes) {
    if (i < 0 || i >= V.rows()) {
      throw InvalidArgument("subsample_nodes: expected node indices in [0, " + std::to_string(V.rows()) +
                            "), got " + std::to_string(i));
    }
    if (!V.row(i).allFinite()) {
      throw InvalidArgument("subsample_nodes: node " + std::to_string(i) + " has a non-finite position");
    }
  }
}

}  // namespace

std::vector<Index> subsample_nodes(const Eigen::MatrixX3d& V, std::span<const Index> nodes, double spacing) {
  check_input(V, nodes, spacing);
  if (spacing == 0.0) return {nodes.begin(), nodes.end()};
  // A tree over the candidates (point boxes, in the order of `nodes`); a kept candidate closer than `spacing`
  // to p is among those its ball query returns.
  std::vector<AabbTree::Box> boxes;
  boxes.reserve(nodes.size());
  for (const Index i : nodes) boxes.emplace_back(V.row(i).transpose(), V.row(i).transpose());
  const AabbTree tree(boxes);
  std::vector<char> is_kept(nodes.size(), 0);
  std::vector<Index> kept, near;
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    const Vec3 p = V.row(nodes[k]).transpose();
    near.clear();
    tree.query_ball(p, spacing, near);
    const bool covered = std::any_of(near.begin(), near.end(), [&](Index q) {
      return is_kept[static_cast<std::size_t>(q)] &&
             (V.row(nodes[static_cast<std::size_t>(q)]).transpose() - p).norm() < spacing;
    });
    if (covered) continue;
    is_kept[k] = 1;
    kept.push_back(nodes[k]);
  }
  return kept;
}

}  // namespace softinv
