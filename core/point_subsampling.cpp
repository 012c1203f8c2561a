#include "core/point_subsampling.hpp"

#include <cmath>
#include <string>
#include <unordered_map>

#include "core/errors.hpp"

namespace softinv {
namespace {

struct CellKey {
  long long i, j, k;
  bool operator==(const CellKey&) const = default;
};

struct CellHash {
  std::size_t operator()(const CellKey& c) const {
    // Large odd multipliers (Teschner et al.'s spatial hash) mix the three cell coordinates.
    return static_cast<std::size_t>(c.i * 73856093LL ^ c.j * 19349663LL ^ c.k * 83492791LL);
  }
};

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
  // A kept node closer than `spacing` to p lies in p's cell or one of its 26 neighbours (cells are spacing
  // wide).
  std::unordered_map<CellKey, std::vector<Index>, CellHash> grid;
  std::vector<Index> kept;
  const auto cell_of = [spacing](const Vec3& p) {
    return CellKey{static_cast<long long>(std::floor(p.x() / spacing)),
                   static_cast<long long>(std::floor(p.y() / spacing)),
                   static_cast<long long>(std::floor(p.z() / spacing))};
  };
  const auto near_kept = [&](const Vec3& p, const CellKey& c) {
    for (long long di = -1; di <= 1; ++di) {
      for (long long dj = -1; dj <= 1; ++dj) {
        for (long long dk = -1; dk <= 1; ++dk) {
          const auto it = grid.find({c.i + di, c.j + dj, c.k + dk});
          if (it == grid.end()) continue;
          for (const Index q : it->second) {
            if ((V.row(q).transpose() - p).norm() < spacing) return true;
          }
        }
      }
    }
    return false;
  };
  for (const Index i : nodes) {
    const Vec3 p = V.row(i).transpose();
    const CellKey c = cell_of(p);
    if (near_kept(p, c)) continue;
    grid[c].push_back(i);
    kept.push_back(i);
  }
  return kept;
}

}  // namespace softinv
