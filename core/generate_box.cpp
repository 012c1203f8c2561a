/// @file generate_box.cpp
/// Structured tetrahedral mesh of a box: a grid of hexahedra, each cut into the 6 tetrahedra of its
/// Kuhn (Freudenthal) subdivision along a main diagonal. The cells are mirrored by the parity of their
/// index along each axis, so neighbours are mirror images across their shared face (which keeps the mesh
/// conforming) and the mesh has the box's mirror symmetries: an unmirrored Kuhn grid shares one diagonal
/// direction everywhere and couples the axes (a cantilever bent in z also moved 7% sideways in y).

#include <array>
#include <cmath>
#include <string>

#include "core/errors.hpp"
#include "core/mesh_generation.hpp"

namespace softinv {
namespace {

void check_positive(double value, const char* name) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw InvalidArgument(std::string("generate_box: expected ") + name + " > 0 (finite), got " +
                          std::to_string(value));
  }
}

/// Number of cells along a side of length l for element length h, at least 1.
Index cell_count(double l, double h) {
  const double n = std::round(l / h);
  if (n > 1e4) {
    throw InvalidArgument("generate_box: expected at most 1e4 cells per axis, got l / h = " +
                          std::to_string(n));
  }
  return std::max<Index>(1, static_cast<Index>(n));
}

/// Grid nodes of the box, x fastest: node (i, j, k) is row i + (n_x + 1) (j + (n_y + 1) k).
Eigen::MatrixX3d grid_nodes(const std::array<Index, 3>& n, const std::array<double, 3>& len) {
  Eigen::MatrixX3d V((n[0] + 1) * (n[1] + 1) * (n[2] + 1), 3);
  Index v = 0;
  for (Index k = 0; k <= n[2]; ++k) {
    for (Index j = 0; j <= n[1]; ++j) {
      for (Index i = 0; i <= n[0]; ++i) {
        V.row(v++) << len[0] * static_cast<double>(i) / static_cast<double>(n[0]),
            len[1] * static_cast<double>(j) / static_cast<double>(n[1]),
            len[2] * static_cast<double>(k) / static_cast<double>(n[2]);
      }
    }
  }
  return V;
}

/// The 6 tets of each grid cell: one per monotone path 000 → 111 (one per permutation of the axes), all
/// sharing the cell's main diagonal; odd permutations are reoriented by swapping their last two nodes.
Eigen::MatrixX4i kuhn_tets(const std::array<Index, 3>& n) {
  constexpr std::array<std::array<std::size_t, 3>, 6> kPermutations{
      {{0, 1, 2}, {1, 2, 0}, {2, 0, 1}, {0, 2, 1}, {1, 0, 2}, {2, 1, 0}}};  // 3 even, then 3 odd
  const auto node = [&](const std::array<Index, 3>& c) {
    return static_cast<int>(c[0] + (n[0] + 1) * (c[1] + (n[1] + 1) * c[2]));
  };
  Eigen::MatrixX4i T(6 * n[0] * n[1] * n[2], 4);
  Index t = 0;
  for (Index k = 0; k < n[2]; ++k) {
    for (Index j = 0; j < n[1]; ++j) {
      for (Index i = 0; i < n[0]; ++i) {
        const std::array<Index, 3> cell{i, j, k};
        const std::array<bool, 3> flip{i % 2 == 1, j % 2 == 1, k % 2 == 1};
        const bool mirrored = (flip[0] != flip[1]) != flip[2];  // an odd number of reflections
        const auto corner = [&](const std::array<Index, 3>& local) {
          std::array<Index, 3> c{};
          for (std::size_t a = 0; a < 3; ++a) c[a] = cell[a] + (flip[a] ? 1 - local[a] : local[a]);
          return node(c);
        };
        for (std::size_t p = 0; p < kPermutations.size(); ++p) {
          std::array<Index, 3> local{0, 0, 0};
          T(t, 0) = corner(local);
          for (Index step = 0; step < 3; ++step) {
            ++local[kPermutations[p][static_cast<std::size_t>(step)]];
            T(t, step + 1) = corner(local);
          }
          if ((p >= 3) != mirrored) std::swap(T(t, 2), T(t, 3));
          ++t;
        }
      }
    }
  }
  return T;
}

}  // namespace

TetMesh generate_box(const BoxParams& params, double h) {
  check_positive(params.lx, "lx");
  check_positive(params.ly, "ly");
  check_positive(params.lz, "lz");
  check_positive(h, "h");
  const std::array<Index, 3> n{cell_count(params.lx, h), cell_count(params.ly, h), cell_count(params.lz, h)};
  TetMesh mesh;
  mesh.V = grid_nodes(n, {params.lx, params.ly, params.lz});
  mesh.T = kuhn_tets(n);
  mesh.region = Eigen::VectorXi::Zero(mesh.T.rows());
  mesh.surface = boundary_surface(mesh.T);
  return mesh;
}

}  // namespace softinv
