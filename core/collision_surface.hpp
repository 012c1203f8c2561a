#pragma once
/// @file collision_surface.hpp
/// The collision model of a deformable body: its outward surface triangles, which triangles touch each
/// node, and an AABB tree over the triangles at the current positions (built once, refitted each step).

#include <span>
#include <vector>

#include "core/bvh.hpp"
#include "core/types.hpp"

namespace softinv {

/// Sorted, unique node indices of a triangle list. @param[in] F  (#F × 3) triangles
std::vector<Index> surface_nodes(const Eigen::MatrixX3i& F);

/// A body's surface for proximity queries.
class CollisionSurface {
 public:
  /// @param[in] body  the body's index in the scene (carried into contacts and messages)
  /// @param[in] F     (#F × 3) outward triangles (TetMesh::surface), indices ≥ 0
  /// @param[in] x     (3n) flattened positions, mm, where the tree is built
  CollisionSurface(int body, const Eigen::MatrixX3i& F, const Eigen::VectorXd& x);

  /// Moves the surface to positions x (same size as at construction) and refits the tree.
  /// Throws NumericalError naming the body and node when a surface node is not finite.
  void update(const Eigen::VectorXd& x);

  /// Candidate triangles within `radius` of p (a superset; see AabbTree::query_ball), appended to out.
  void candidates(const Vec3& p, double radius, std::vector<Index>& out) const { tree_.query_ball(p, radius, out); }

  /// The tree over the triangles at the current positions.
  [[nodiscard]] const AabbTree& tree() const { return tree_; }
  [[nodiscard]] int body() const { return body_; }
  [[nodiscard]] const Eigen::MatrixX3i& triangles() const { return F_; }
  [[nodiscard]] const Eigen::VectorXd& positions() const { return x_; }
  /// Sorted node indices of the surface.
  [[nodiscard]] std::span<const Index> nodes() const { return nodes_; }
  /// Corner j ∈ {0, 1, 2} of triangle f at the current positions, mm.
  [[nodiscard]] Vec3 corner(Index f, int j) const { return x_.segment<3>(3 * Index{F_(f, j)}); }
  /// Unit outward normal of triangle f at the current positions (zero for a degenerate triangle).
  [[nodiscard]] Vec3 triangle_normal(Index f) const;
  /// Triangles that share at least one node with triangle f (f itself included), sorted.
  [[nodiscard]] std::span<const Index> neighbours(Index f) const;

 private:
  void triangle_boxes();

  int body_;
  Eigen::MatrixX3i F_;
  Eigen::VectorXd x_;
  std::vector<Index> nodes_;
  std::vector<Index> neighbour_start_;  ///< CSR over triangles: neighbours of f in [start[f], start[f+1])
  std::vector<Index> neighbour_list_;
  std::vector<AabbTree::Box> boxes_;
  AabbTree tree_;
};

}  // namespace softinv
