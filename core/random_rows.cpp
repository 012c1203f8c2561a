/// @file random_rows.cpp
#include "core/random_rows.hpp"

#include <algorithm>
#include <array>
#include <random>
#include <string>

#include <Eigen/Geometry>

#include "core/errors.hpp"

namespace softinv {

namespace {

constexpr int kCablePoints = 8;           // points of a random cable polyline
constexpr int kPressurePatchFaces = 24;   // surface triangles of a random pressure cavity
constexpr double kMinBarycentric = 0.05;  // keeps embedded points off the element's faces

/// Accumulates rows as triplets, dropping entries on fixed DoFs.
class RowBuilder {
 public:
  RowBuilder(const TetMesh& mesh, std::uint64_t seed, const std::vector<bool>& fixed)
      : mesh_(mesh), rng_(seed), fixed_(fixed) {
    for (Index i = 0; i < mesh.num_nodes(); ++i)
      if (!fixed[static_cast<std::size_t>(i)]) free_nodes_.push_back(i);
  }

  /// Appends one group of rows of `type`, at most `max_rows` of them; returns how many.
  Index add_group(RandomRowType type, Index max_rows);

  [[nodiscard]] SparseRowMatrix finish(Index num_rows) const {
    SparseRowMatrix H(num_rows, mesh_.num_dofs());
    H.setFromTriplets(triplets_.begin(), triplets_.end());
    H.makeCompressed();
    return H;
  }

 private:
  void add(Index row, Index node, const Vec3& g) {
    if (fixed_[static_cast<std::size_t>(node)]) return;
    for (int k = 0; k < 3; ++k)
      if (g[k] != 0.0) triplets_.emplace_back(static_cast<int>(row), static_cast<int>(3 * node + k), g[k]);
  }
  /// Rows d_r · x(point) for the point Σ w_i x_{nodes_i}, one per direction.
  Index add_point_rows(std::span<const Index> nodes, std::span<const double> w, const Mat3& dirs, Index max_rows);
  Index node_effector(Index max_rows);
  Index tet_point(Index max_rows);
  Index cable();
  Index pressure();
  Index contact(Index max_rows);

  Index uniform_index(Index n) { return std::uniform_int_distribution<Index>(0, n - 1)(rng_); }
  std::array<double, 4> barycentric(int count);
  Vec3 embedded(Index tet, const std::array<double, 4>& w) const {
    Vec3 x = Vec3::Zero();
    for (int i = 0; i < 4; ++i) x += w[static_cast<std::size_t>(i)] * mesh_.V.row(mesh_.T(tet, i)).transpose();
    return x;
  }
  Index next_tet_along(Index tet, const Vec3& dir);
  void build_node_tets();

  const TetMesh& mesh_;
  std::mt19937_64 rng_;
  const std::vector<bool>& fixed_;
  std::vector<Index> free_nodes_;
  std::vector<std::vector<Index>> node_tets_;   // built on first use (cables)
  std::vector<std::vector<Index>> node_faces_;  // built on first use (pressure)
  std::vector<Eigen::Triplet<double, int>> triplets_;
  Index row_ = 0;
};

std::array<double, 4> RowBuilder::barycentric(int count) {
  std::uniform_real_distribution<double> u(kMinBarycentric, 1.0);
  std::array<double, 4> w{0, 0, 0, 0};
  double sum = 0.0;
  for (int i = 0; i < count; ++i) sum += (w[static_cast<std::size_t>(i)] = u(rng_));
  for (double& wi : w) wi /= sum;
  return w;
}

Index RowBuilder::add_point_rows(std::span<const Index> nodes, std::span<const double> w, const Mat3& dirs,
                                 Index max_rows) {
  const Index rows = std::min<Index>(3, max_rows);
  for (Index r = 0; r < rows; ++r, ++row_)
    for (std::size_t i = 0; i < nodes.size(); ++i) add(row_, nodes[i], w[i] * dirs.col(r));
  return rows;
}

Index RowBuilder::node_effector(Index max_rows) {
  const Index node = free_nodes_[static_cast<std::size_t>(uniform_index(static_cast<Index>(free_nodes_.size())))];
  const std::array<Index, 1> nodes{node};
  const std::array<double, 1> w{1.0};
  return add_point_rows(nodes, w, Mat3::Identity(), max_rows);
}

Index RowBuilder::tet_point(Index max_rows) {
  const Index tet = uniform_index(mesh_.num_tets());
  const std::array<Index, 4> nodes{mesh_.T(tet, 0), mesh_.T(tet, 1), mesh_.T(tet, 2), mesh_.T(tet, 3)};
  const auto w = barycentric(4);
  return add_point_rows(nodes, w, Mat3::Identity(), max_rows);
}

Index RowBuilder::contact(Index max_rows) {
  const Index f = uniform_index(mesh_.surface.rows());
  const std::array<Index, 3> nodes{mesh_.surface(f, 0), mesh_.surface(f, 1), mesh_.surface(f, 2)};
  const auto w = barycentric(3);
  const Vec3 a = mesh_.V.row(nodes[0]), b = mesh_.V.row(nodes[1]), c = mesh_.V.row(nodes[2]);
  Mat3 dirs;
  dirs.col(0) = (b - a).cross(c - a).normalized();
  dirs.col(1) = (b - a).normalized();
  dirs.col(2) = dirs.col(0).cross(dirs.col(1));
  return add_point_rows(std::span(nodes), std::span(w.data(), 3), dirs, max_rows);
}

void RowBuilder::build_node_tets() {
  node_tets_.assign(static_cast<std::size_t>(mesh_.num_nodes()), {});
  for (Index t = 0; t < mesh_.num_tets(); ++t)
    for (int i = 0; i < 4; ++i) node_tets_[static_cast<std::size_t>(mesh_.T(t, i))].push_back(t);
}

/// Among the tets sharing a node with `tet`, the one whose centroid is furthest along `dir`.
Index RowBuilder::next_tet_along(Index tet, const Vec3& dir) {
  Index best = tet;
  double best_score = -1e300;
  for (int i = 0; i < 4; ++i)
    for (Index t : node_tets_[static_cast<std::size_t>(mesh_.T(tet, i))]) {
      const double score = dir.dot(embedded(t, {0.25, 0.25, 0.25, 0.25}));
      if (t != tet && score > best_score) best = t, best_score = score;
    }
  return best;
}

/// d(length)/dx_j = u_{j−1} − u_j for the unit segment directions u_j = (x_{j+1} − x_j)/|…|.
Index RowBuilder::cable() {
  if (node_tets_.empty()) build_node_tets();
  std::normal_distribution<double> g;
  const Vec3 dir = Vec3(g(rng_), g(rng_), g(rng_)).normalized();
  std::array<Index, kCablePoints> tets{};
  std::array<std::array<double, 4>, kCablePoints> w{};
  std::array<Vec3, kCablePoints> x;
  tets[0] = uniform_index(mesh_.num_tets());
  for (int j = 0; j < kCablePoints; ++j) {
    const auto ju = static_cast<std::size_t>(j);
    if (j > 0) tets[ju] = next_tet_along(tets[ju - 1], dir);
    w[ju] = barycentric(4);
    x[ju] = embedded(tets[ju], w[ju]);
  }
  for (int j = 0; j < kCablePoints; ++j) {
    const auto ju = static_cast<std::size_t>(j);
    Vec3 grad = Vec3::Zero();
    if (j > 0) grad += (x[ju] - x[ju - 1]).normalized();
    if (j + 1 < kCablePoints) grad -= (x[ju + 1] - x[ju]).normalized();
    for (int i = 0; i < 4; ++i) add(row_, mesh_.T(tets[ju], i), w[ju][static_cast<std::size_t>(i)] * grad);
  }
  ++row_;
  return 1;
}

/// dV/dx_a = Σ_{faces f ∋ a} (area vector of f) / 3 over a breadth-first patch of surface triangles.
Index RowBuilder::pressure() {
  const auto& F = mesh_.surface;
  if (node_faces_.empty()) {
    node_faces_.assign(static_cast<std::size_t>(mesh_.num_nodes()), {});
    for (Index f = 0; f < F.rows(); ++f)
      for (int i = 0; i < 3; ++i) node_faces_[static_cast<std::size_t>(F(f, i))].push_back(f);
  }
  std::vector<Index> patch{uniform_index(F.rows())};
  for (std::size_t head = 0; head < patch.size() && patch.size() < kPressurePatchFaces; ++head)
    for (int i = 0; i < 3; ++i)
      for (Index f : node_faces_[static_cast<std::size_t>(F(patch[head], i))])
        if (patch.size() < kPressurePatchFaces && std::find(patch.begin(), patch.end(), f) == patch.end())
          patch.push_back(f);
  for (Index f : patch) {
    const Vec3 a = mesh_.V.row(F(f, 0)), b = mesh_.V.row(F(f, 1)), c = mesh_.V.row(F(f, 2));
    const Vec3 g = (b - a).cross(c - a) / 6.0;
    for (int i = 0; i < 3; ++i) add(row_, F(f, i), g);
  }
  ++row_;
  return 1;
}

Index RowBuilder::add_group(RandomRowType type, Index max_rows) {
  switch (type) {
    case RandomRowType::NodeEffector: return node_effector(max_rows);
    case RandomRowType::TetPoint: return tet_point(max_rows);
    case RandomRowType::Cable: return cable();
    case RandomRowType::Pressure: return pressure();
    case RandomRowType::Contact: return contact(max_rows);
  }
  return 0;
}

void check_inputs(const TetMesh& mesh, Index num_rows, const std::vector<Index>& fixed_nodes,
                  std::span<const RandomRowType> types) {
  if (num_rows < 0) throw InvalidArgument("random_rows: expected num_rows >= 0, got " + std::to_string(num_rows));
  if (mesh.num_nodes() == 0 || mesh.num_tets() == 0)
    throw InvalidArgument("random_rows: expected a mesh with nodes and tetrahedra, got " +
                          std::to_string(mesh.num_nodes()) + " nodes and " + std::to_string(mesh.num_tets()) +
                          " tetrahedra");
  if (types.empty()) throw InvalidArgument("random_rows: expected at least one row type, got none");
  for (Index i : fixed_nodes)
    if (i < 0 || i >= mesh.num_nodes())
      throw InvalidArgument("random_rows: expected fixed nodes in [0, " + std::to_string(mesh.num_nodes()) +
                            "), got " + std::to_string(i));
  const bool needs_surface = std::any_of(types.begin(), types.end(), [](RandomRowType t) {
    return t == RandomRowType::Pressure || t == RandomRowType::Contact;
  });
  if (needs_surface && mesh.surface.rows() == 0)
    throw InvalidArgument("random_rows: expected a mesh with a boundary surface for pressure and contact rows, "
                          "got none (TetMesh::surface is empty)");
}

}  // namespace

SparseRowMatrix random_rows(const TetMesh& mesh, Index num_rows, std::uint64_t seed,
                            const std::vector<Index>& fixed_nodes, std::span<const RandomRowType> types) {
  check_inputs(mesh, num_rows, fixed_nodes, types);
  std::vector<bool> fixed(static_cast<std::size_t>(mesh.num_nodes()), false);
  for (Index i : fixed_nodes) fixed[static_cast<std::size_t>(i)] = true;
  if (static_cast<Index>(fixed_nodes.size()) >= mesh.num_nodes() &&
      std::all_of(fixed.begin(), fixed.end(), [](bool f) { return f; }))
    throw InvalidArgument("random_rows: expected at least one free node, got every node fixed");
  RowBuilder builder(mesh, seed, fixed);
  for (Index row = 0, group = 0; row < num_rows; ++group)
    row += builder.add_group(types[static_cast<std::size_t>(group) % types.size()], num_rows - row);
  return builder.finish(num_rows);
}

}  // namespace softinv
