/// @file collision_surface.cpp
#include "core/collision_surface.hpp"

#include <algorithm>
#include <string>

#include "core/collision_proximity.hpp"
#include "core/errors.hpp"

namespace softinv {
namespace {

/// CSR lists of the triangles sharing a node with each triangle (itself included), sorted.
void triangle_neighbours(const Eigen::MatrixX3i& F, Index num_nodes, std::vector<Index>& start,
                         std::vector<Index>& list) {
  std::vector<std::vector<Index>> node_tris(static_cast<std::size_t>(num_nodes));
  for (Index f = 0; f < F.rows(); ++f) {
    for (int j = 0; j < 3; ++j) node_tris[static_cast<std::size_t>(F(f, j))].push_back(f);
  }
  start.assign(static_cast<std::size_t>(F.rows()) + 1, 0);
  list.clear();
  std::vector<Index> around;
  for (Index f = 0; f < F.rows(); ++f) {
    around.clear();
    for (int j = 0; j < 3; ++j) {
      const auto& tris = node_tris[static_cast<std::size_t>(F(f, j))];
      around.insert(around.end(), tris.begin(), tris.end());
    }
    std::sort(around.begin(), around.end());
    around.erase(std::unique(around.begin(), around.end()), around.end());
    list.insert(list.end(), around.begin(), around.end());
    start[static_cast<std::size_t>(f) + 1] = static_cast<Index>(list.size());
  }
}

}  // namespace

std::vector<Index> surface_nodes(const Eigen::MatrixX3i& F) {
  std::vector<Index> nodes(F.data(), F.data() + F.size());
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  return nodes;
}

CollisionSurface::CollisionSurface(int body, const Eigen::MatrixX3i& F, const Eigen::VectorXd& x)
    : body_(body), F_(F), x_(x), nodes_(surface_nodes(F)) {
  if (F.rows() == 0) throw InvalidArgument("CollisionSurface: expected at least one triangle, got 0");
  if (F.minCoeff() < 0) {
    throw InvalidArgument("CollisionSurface: expected triangle node indices >= 0, got " +
                          std::to_string(F.minCoeff()));
  }
  check_node_positions(x_, nodes_, body_, "CollisionSurface");
  triangle_neighbours(F_, x_.size() / 3, neighbour_start_, neighbour_list_);
  triangle_boxes();
  tree_ = AabbTree(boxes_);
}

void CollisionSurface::update(const Eigen::VectorXd& x) {
  if (x.size() != x_.size()) {
    throw InvalidArgument("CollisionSurface::update: expected body " + std::to_string(body_) +
                          " positions of size " + std::to_string(x_.size()) + ", got " + std::to_string(x.size()));
  }
  check_node_positions(x, nodes_, body_, "CollisionSurface::update");
  x_ = x;
  triangle_boxes();
  tree_.refit(boxes_);
}

void CollisionSurface::triangle_boxes() {
  boxes_.resize(static_cast<std::size_t>(F_.rows()));
  for (Index f = 0; f < F_.rows(); ++f) {
    AabbTree::Box box(corner(f, 0));
    box.extend(corner(f, 1));
    box.extend(corner(f, 2));
    boxes_[static_cast<std::size_t>(f)] = box;
  }
}

Vec3 CollisionSurface::triangle_normal(Index f) const {
  const Vec3 n = (corner(f, 1) - corner(f, 0)).cross(corner(f, 2) - corner(f, 0));
  const double len = n.norm();
  return len > 0.0 ? Vec3(n / len) : Vec3::Zero();
}

std::span<const Index> CollisionSurface::neighbours(Index f) const {
  const auto b = static_cast<std::size_t>(neighbour_start_[static_cast<std::size_t>(f)]);
  const auto e = static_cast<std::size_t>(neighbour_start_[static_cast<std::size_t>(f) + 1]);
  return std::span<const Index>(neighbour_list_).subspan(b, e - b);
}

}  // namespace softinv
