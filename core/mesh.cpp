/// @file mesh.cpp
#include "core/mesh.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include <Eigen/Geometry>

#include "core/errors.hpp"

namespace softinv {

namespace {

Vec3 row(const Eigen::MatrixX3d& V, int i) { return V.row(i).transpose(); }

/// Throws MeshError when a tet references a node outside [0, #V).
void check_indices(const Eigen::MatrixX3d& V, const Eigen::MatrixX4i& T, const std::string& what) {
  for (Index t = 0; t < T.rows(); ++t) {
    for (int k = 0; k < 4; ++k) {
      if (T(t, k) < 0 || T(t, k) >= V.rows()) {
        std::ostringstream msg;
        msg << what << ": tetrahedron " << t << " node " << k << ": expected an index in [0, " << V.rows()
            << "), got " << T(t, k);
        throw MeshError(msg.str());
      }
    }
  }
}

double mean_edge_length(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  return ((b - a).norm() + (c - a).norm() + (d - a).norm() + (c - b).norm() + (d - b).norm() + (d - c).norm()) /
         6.0;
}

}  // namespace

double signed_volume(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  return (b - a).dot((c - a).cross(d - a)) / 6.0;
}

std::vector<BadTet> find_bad_tets(const Eigen::MatrixX3d& V, const Eigen::MatrixX4i& T, double rel_tol) {
  check_indices(V, T, "find_bad_tets");
  std::vector<BadTet> bad;
  for (Index t = 0; t < T.rows(); ++t) {
    const Vec3 a = row(V, T(t, 0)), b = row(V, T(t, 1)), c = row(V, T(t, 2)), d = row(V, T(t, 3));
    const double vol = signed_volume(a, b, c, d);
    const double h = mean_edge_length(a, b, c, d);
    if (!std::isfinite(vol)) {
      bad.push_back({t, vol, "non-finite volume"});
    } else if (std::abs(vol) < rel_tol * h * h * h || vol == 0.0) {
      bad.push_back({t, vol, "degenerate (volume negligible against mean edge length cubed)"});
    } else if (vol < 0.0) {
      bad.push_back({t, vol, "inverted (negative volume)"});
    }
  }
  return bad;
}

void validate_mesh(const TetMesh& mesh, const std::string& what) {
  if (mesh.T.rows() == 0) throw MeshError(what + ": expected at least one tetrahedron, got 0");
  for (Index i = 0; i < mesh.V.rows(); ++i) {
    if (!mesh.V.row(i).allFinite()) {
      throw MeshError(what + ": node " + std::to_string(i) + " has a non-finite coordinate");
    }
  }
  if (mesh.region.size() != mesh.T.rows()) {
    throw MeshError(what + ": expected " + std::to_string(mesh.T.rows()) + " region ids, got " +
                    std::to_string(mesh.region.size()));
  }
  check_indices(mesh.V, mesh.T, what);
  const std::vector<BadTet> bad = find_bad_tets(mesh.V, mesh.T);
  if (bad.empty()) return;
  constexpr std::size_t kShown = 5;
  std::ostringstream msg;
  msg << what << ": " << bad.size() << " bad tetrahedra:";
  for (std::size_t i = 0; i < std::min(kShown, bad.size()); ++i) {
    msg << " #" << bad[i].index << " (volume " << bad[i].volume << " mm³, " << bad[i].reason << ")";
  }
  if (bad.size() > kShown) msg << " ...";
  throw MeshError(msg.str());
}

Index orient_tets(TetMesh& mesh) {
  check_indices(mesh.V, mesh.T, "orient_tets");
  Index flipped = 0;
  for (Index t = 0; t < mesh.T.rows(); ++t) {
    const double vol = signed_volume(row(mesh.V, mesh.T(t, 0)), row(mesh.V, mesh.T(t, 1)),
                                     row(mesh.V, mesh.T(t, 2)), row(mesh.V, mesh.T(t, 3)));
    if (vol < 0.0) {
      std::swap(mesh.T(t, 2), mesh.T(t, 3));
      ++flipped;
    }
  }
  if (flipped > 0) mesh.surface = boundary_surface(mesh.T);
  return flipped;
}

Eigen::MatrixX3i boundary_surface(const Eigen::MatrixX4i& T) {
  // The four faces of a positive tet (a, b, c, d), each counter-clockwise seen from outside.
  constexpr std::array<std::array<int, 3>, 4> kFaces{{{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}}};
  struct Face {
    std::array<int, 3> key;  // sorted node indices
    Index tet;
    int local;
  };
  std::vector<Face> faces;
  faces.reserve(static_cast<std::size_t>(4 * T.rows()));
  for (Index t = 0; t < T.rows(); ++t) {
    for (int f = 0; f < 4; ++f) {
      std::array<int, 3> key{T(t, kFaces[f][0]), T(t, kFaces[f][1]), T(t, kFaces[f][2])};
      std::sort(key.begin(), key.end());
      faces.push_back({key, t, f});
    }
  }
  std::sort(faces.begin(), faces.end(), [](const Face& x, const Face& y) { return x.key < y.key; });
  std::vector<std::array<int, 3>> boundary;
  for (std::size_t i = 0; i < faces.size();) {
    std::size_t j = i + 1;
    while (j < faces.size() && faces[j].key == faces[i].key) ++j;
    if (j == i + 1) {
      const auto& f = kFaces[faces[i].local];
      boundary.push_back({T(faces[i].tet, f[0]), T(faces[i].tet, f[1]), T(faces[i].tet, f[2])});
    }
    i = j;
  }
  Eigen::MatrixX3i F(static_cast<Index>(boundary.size()), 3);
  for (std::size_t i = 0; i < boundary.size(); ++i) {
    for (int k = 0; k < 3; ++k) F(static_cast<Index>(i), k) = boundary[i][k];
  }
  return F;
}

std::vector<Index> nodes_in_box(const Eigen::MatrixX3d& V, const Vec3& lo, const Vec3& hi) {
  std::vector<Index> nodes;
  for (Index i = 0; i < V.rows(); ++i) {
    const Vec3 x = row(V, static_cast<int>(i));
    if ((x.array() >= lo.array()).all() && (x.array() <= hi.array()).all()) nodes.push_back(i);
  }
  return nodes;
}

std::vector<Index> nodes_below_plane(const Eigen::MatrixX3d& V, const Vec3& n, double d, double tol) {
  std::vector<Index> nodes;
  for (Index i = 0; i < V.rows(); ++i) {
    if (n.dot(row(V, static_cast<int>(i))) <= d + tol) nodes.push_back(i);
  }
  return nodes;
}

double tet_quality(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const double sum_sq = (b - a).squaredNorm() + (c - a).squaredNorm() + (d - a).squaredNorm() +
                        (c - b).squaredNorm() + (d - b).squaredNorm() + (d - c).squaredNorm();
  const double rms = std::sqrt(sum_sq / 6.0);
  if (rms == 0.0) return 0.0;
  return 6.0 * std::sqrt(2.0) * signed_volume(a, b, c, d) / (rms * rms * rms);
}

Eigen::VectorXd lumped_node_volumes(const TetMesh& mesh) {
  check_indices(mesh.V, mesh.T, "lumped_node_volumes");
  Eigen::VectorXd volume = Eigen::VectorXd::Zero(mesh.V.rows());
  for (Index t = 0; t < mesh.T.rows(); ++t) {
    const double quarter = std::abs(signed_volume(row(mesh.V, mesh.T(t, 0)), row(mesh.V, mesh.T(t, 1)),
                                                  row(mesh.V, mesh.T(t, 2)), row(mesh.V, mesh.T(t, 3)))) /
                           4.0;
    for (int k = 0; k < 4; ++k) volume(mesh.T(t, k)) += quarter;
  }
  return volume;
}

}  // namespace softinv
