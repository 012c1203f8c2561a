/// @file bvh.cpp
#include "core/bvh.hpp"

#include <algorithm>
#include <numeric>
#include <string>

#include "core/errors.hpp"

namespace softinv {

AabbTree::AabbTree(const std::vector<Box>& boxes, int leaf_size) : leaf_size_(leaf_size) {
  if (leaf_size < 1) throw InvalidArgument("AabbTree: expected leaf_size >= 1, got " + std::to_string(leaf_size));
  const Index n = static_cast<Index>(boxes.size());
  order_.resize(boxes.size());
  std::iota(order_.begin(), order_.end(), Index{0});
  if (n == 0) return;
  std::vector<Vec3> centroids(boxes.size());
  for (std::size_t i = 0; i < boxes.size(); ++i) centroids[i] = boxes[i].center();
  nodes_.reserve(2 * boxes.size() / static_cast<std::size_t>(leaf_size) + 1);
  build(boxes, centroids, 0, n);
}

Index AabbTree::build(const std::vector<Box>& boxes, std::vector<Vec3>& centroids, Index begin, Index end) {
  const Index id = static_cast<Index>(nodes_.size());
  nodes_.push_back(Node{});
  Box box;
  Box centre_box;
  for (Index k = begin; k < end; ++k) {
    box.extend(boxes[order_[k]]);
    centre_box.extend(centroids[order_[k]]);
  }
  nodes_[id].box = box;
  if (end - begin <= leaf_size_) {
    nodes_[id].begin = begin;
    nodes_[id].end = end;
    return id;
  }
  int axis = 0;
  centre_box.sizes().maxCoeff(&axis);
  const Index mid = begin + (end - begin) / 2;
  // Median split; ties broken by primitive index so the tree is deterministic.
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end, [&](Index i, Index j) {
    const double ci = centroids[i][axis];
    const double cj = centroids[j][axis];
    return ci < cj || (ci == cj && i < j);
  });
  build(boxes, centroids, begin, mid);
  const Index right = build(boxes, centroids, mid, end);
  nodes_[id].right = right;
  return id;
}

void AabbTree::refit(const std::vector<Box>& boxes) {
  if (boxes.size() != order_.size()) {
    throw InvalidArgument("AabbTree::refit: expected " + std::to_string(order_.size()) + " boxes, got " +
                          std::to_string(boxes.size()));
  }
  for (Index id = num_nodes() - 1; id >= 0; --id) {
    Node& node = nodes_[id];
    if (node.right < 0) {
      node.box.setEmpty();
      for (Index k = node.begin; k < node.end; ++k) node.box.extend(boxes[order_[k]]);
    } else {
      node.box = nodes_[id + 1].box.merged(nodes_[node.right].box);
    }
  }
}

void AabbTree::query_ball(const Vec3& p, double radius, std::vector<Index>& out) const {
  if (nodes_.empty()) return;
  const double r2 = radius * radius;
  Index stack[64];  // depth ≤ log2(#P) + 1 for a median-split tree
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (node.box.squaredExteriorDistance(p) > r2) continue;
    if (node.right < 0) {
      for (Index k = node.begin; k < node.end; ++k) out.push_back(order_[k]);
    } else {
      stack[top++] = node.right;
      stack[top++] = &node - nodes_.data() + 1;
    }
  }
}

}  // namespace softinv
