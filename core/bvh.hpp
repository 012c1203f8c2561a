#pragma once
/// @file bvh.hpp
/// Axis-aligned bounding-box tree over primitives given by their boxes (surface triangles): built once
/// (top-down, median split on the longest axis of the centroids), refitted each step when the primitives
/// move. Refitting keeps every query exact; only its speed degrades if the primitives move far from the
/// arrangement the tree was built for (rebuild then).

#include <Eigen/Geometry>
#include <utility>
#include <vector>

#include "core/types.hpp"

namespace softinv {

/// An AABB tree. Nodes are stored in depth-first order (a parent before its children), so a reverse sweep
/// refits bottom-up.
class AabbTree {
 public:
  using Box = Eigen::AlignedBox3d;

  AabbTree() = default;
  /// Builds the tree. @param[in] boxes  (#P) primitive boxes, mm; @param[in] leaf_size  ≥ 1 primitives per leaf
  explicit AabbTree(const std::vector<Box>& boxes, int leaf_size = 4);

  /// Recomputes every node's box from new primitive boxes (same count and order as at construction).
  void refit(const std::vector<Box>& boxes);

  /// Appends to `out` candidate primitives for a ball of `radius` around p: the primitives of every leaf
  /// whose box is within `radius` of p, so a superset of those whose own box is (callers test exactly).
  /// @param[in] p  point, mm; @param[in] radius  ≥ 0, mm
  void query_ball(const Vec3& p, double radius, std::vector<Index>& out) const;

  /// The primitive nearest to p within `radius`, by branch and bound (nearer child first, boxes farther than
  /// the best so far pruned): `squared_distance(i)` is primitive i's exact squared distance to p, mm². Ties
  /// go to the lower primitive index, so the answer is that of testing every primitive within `radius`.
  /// @returns {index, squared distance}, index −1 when no primitive is within `radius`
  template <class SquaredDistance>
  std::pair<Index, double> nearest(const Vec3& p, double radius, SquaredDistance&& squared_distance) const;

  [[nodiscard]] Index num_primitives() const { return static_cast<Index>(order_.size()); }
  [[nodiscard]] Index num_nodes() const { return static_cast<Index>(nodes_.size()); }
  /// The box of the whole tree (empty when there are no primitives).
  [[nodiscard]] Box bounds() const { return nodes_.empty() ? Box() : nodes_.front().box; }

 private:
  struct Node {
    Box box;
    Index begin = 0;   ///< first primitive (into order_) for a leaf
    Index end = 0;     ///< one past the last primitive for a leaf
    Index right = -1;  ///< right child (the left child is the next node); −1 for a leaf
  };
  Index build(const std::vector<Box>& boxes, std::vector<Vec3>& centroids, Index begin, Index end);

  std::vector<Node> nodes_;
  std::vector<Index> order_;  ///< primitive indices, permuted so each leaf holds a contiguous range
  int leaf_size_ = 4;
};

template <class SquaredDistance>
std::pair<Index, double> AabbTree::nearest(const Vec3& p, double radius,
                                           SquaredDistance&& squared_distance) const {
  Index best = -1;
  double best_d2 = radius * radius;
  if (nodes_.empty()) return {best, best_d2};
  Index stack[64];  // depth ≤ log2(#P) + 1 for a median-split tree
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Index n = stack[--top];
    const Node& node = nodes_[static_cast<std::size_t>(n)];
    if (node.box.squaredExteriorDistance(p) > best_d2) continue;
    if (node.right < 0) {
      for (Index k = node.begin; k < node.end; ++k) {
        const Index i = order_[static_cast<std::size_t>(k)];
        const double d2 = squared_distance(i);
        if (d2 < best_d2 || (d2 == best_d2 && (best < 0 || i < best))) {
          best = i;
          best_d2 = d2;
        }
      }
      continue;
    }
    const Index left = n + 1, right = node.right;
    const bool left_first = nodes_[static_cast<std::size_t>(left)].box.squaredExteriorDistance(p) <=
                            nodes_[static_cast<std::size_t>(right)].box.squaredExteriorDistance(p);
    stack[top++] = left_first ? right : left;  // the nearer child is popped first
    stack[top++] = left_first ? left : right;
  }
  return {best, best_d2};
}

}  // namespace softinv
