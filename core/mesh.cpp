/// @file mesh.cpp
#include "core/mesh.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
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

namespace {

// The four faces of a positive tet (a, b, c, d), each counter-clockwise seen from outside.
constexpr std::array<std::array<int, 3>, 4> kTetFaces{{{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}}};

/// Face ids (4 · tet + local face) bucketed by their smallest node: a counting sort, O(#T + #V).
/// @param[out] offsets  (#V + 1) bucket starts into the returned ids
std::vector<Index> faces_by_min_node(const Eigen::MatrixX4i& T, std::vector<Index>& offsets) {
  const Index num_nodes = T.size() > 0 ? Index{T.maxCoeff()} + 1 : 0;
  offsets.assign(static_cast<std::size_t>(num_nodes) + 1, 0);
  auto min_node = [&T](Index face) {
    const auto& f = kTetFaces[face % 4];
    return std::min({T(face / 4, f[0]), T(face / 4, f[1]), T(face / 4, f[2])});
  };
  for (Index face = 0; face < 4 * T.rows(); ++face) ++offsets[min_node(face) + 1];
  for (std::size_t i = 1; i < offsets.size(); ++i) offsets[i] += offsets[i - 1];
  std::vector<Index> ids(static_cast<std::size_t>(4 * T.rows()));
  std::vector<Index> fill(offsets.begin(), offsets.end() - 1);
  for (Index face = 0; face < 4 * T.rows(); ++face) ids[fill[min_node(face)]++] = face;
  return ids;
}

}  // namespace

Eigen::MatrixX3i boundary_surface(const Eigen::MatrixX4i& T) {
  if (T.size() > 0 && T.minCoeff() < 0)
    throw InvalidArgument("boundary_surface: expected node indices ≥ 0, got " + std::to_string(T.minCoeff()));
  std::vector<Index> offsets;
  const std::vector<Index> ids = faces_by_min_node(T, offsets);
  // Within a bucket (faces sharing their smallest node), faces match when their other two nodes do.
  std::vector<std::pair<std::uint64_t, Index>> bucket;
  std::vector<Index> boundary;
  for (std::size_t v = 0; v + 1 < offsets.size(); ++v) {
    bucket.clear();
    for (Index k = offsets[v]; k < offsets[v + 1]; ++k) {
      const Index face = ids[static_cast<std::size_t>(k)];
      const auto& f = kTetFaces[face % 4];
      std::array<int, 3> n{T(face / 4, f[0]), T(face / 4, f[1]), T(face / 4, f[2])};
      std::sort(n.begin(), n.end());
      bucket.emplace_back((static_cast<std::uint64_t>(n[1]) << 32) | static_cast<std::uint32_t>(n[2]), face);
    }
    std::sort(bucket.begin(), bucket.end());
    for (std::size_t i = 0; i < bucket.size();) {
      std::size_t j = i + 1;
      while (j < bucket.size() && bucket[j].first == bucket[i].first) ++j;
      if (j == i + 1) boundary.push_back(bucket[i].second);
      i = j;
    }
  }
  std::sort(boundary.begin(), boundary.end());  // tet order, independent of the bucketing
  Eigen::MatrixX3i F(static_cast<Index>(boundary.size()), 3);
  for (std::size_t i = 0; i < boundary.size(); ++i) {
    const auto& f = kTetFaces[boundary[i] % 4];
    for (int k = 0; k < 3; ++k) F(static_cast<Index>(i), k) = T(boundary[i] / 4, f[k]);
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

Vec3 surface_triangle_normal(const TetMesh& mesh, Index f) {
  const Vec3 a = mesh.V.row(mesh.surface(f, 0)).transpose();
  const Vec3 b = mesh.V.row(mesh.surface(f, 1)).transpose();
  const Vec3 c = mesh.V.row(mesh.surface(f, 2)).transpose();
  return (b - a).cross(c - a).normalized();
}

Index nearest_node(const Eigen::MatrixX3d& V, const Vec3& p) {
  Index best = 0;
  (V.rowwise() - p.transpose()).rowwise().squaredNorm().minCoeff(&best);
  return best;
}

Vec3 mean_position(const Eigen::VectorXd& x) { return x.reshaped(3, x.size() / 3).rowwise().mean(); }

}  // namespace softinv
