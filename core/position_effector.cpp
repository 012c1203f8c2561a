/// @file position_effector.cpp
#include "core/position_effector.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "core/errors.hpp"
#include "core/point_embedding.hpp"

namespace softinv {

PositionEffector::PositionEffector(int body, std::vector<Index> nodes, std::vector<double> coefficients)
    : body_(body),
      nodes_(std::move(nodes)),
      coefficients_(std::move(coefficients)),
      max_shift_(std::numeric_limits<double>::infinity()) {
  const std::string what = "PositionEffector (body " + std::to_string(body) + ")";
  if (body < 0) throw InvalidArgument(what + ": expected a body index ≥ 0, got " + std::to_string(body));
  if (nodes_.empty()) throw InvalidArgument(what + ": expected at least one node, got an empty node set");
  if (nodes_.size() != coefficients_.size()) {
    throw InvalidArgument(what + ": expected one coefficient per node (" + std::to_string(nodes_.size()) + "), got " +
                          std::to_string(coefficients_.size()));
  }
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    if (nodes_[i] < 0 || !std::isfinite(coefficients_[i])) {
      throw InvalidArgument(what + ": expected a node ≥ 0 with a finite coefficient at entry " + std::to_string(i) +
                            ", got node " + std::to_string(nodes_[i]) + ", coefficient " +
                            std::to_string(coefficients_[i]));
    }
  }
}

PositionEffector PositionEffector::at_node(int body, Index node) { return {body, {node}, {1.0}}; }

PositionEffector PositionEffector::at_point(const BodyPoint& point) {
  std::vector<Index> nodes;
  std::vector<double> coefficients;
  for (std::size_t i = 0; i < point.nodes.size(); ++i) {
    if (point.nodes[i] < 0) continue;
    nodes.push_back(point.nodes[i]);
    coefficients.push_back(point.weights[i]);
  }
  return {point.body, std::move(nodes), std::move(coefficients)};
}

PositionEffector PositionEffector::at_barycentre(int body, std::vector<Index> nodes) {
  if (nodes.empty()) {
    throw InvalidArgument("PositionEffector::at_barycentre (body " + std::to_string(body) +
                          "): expected a non-empty node set, got an empty one");
  }
  std::vector<double> coefficients(nodes.size(), 1.0 / static_cast<double>(nodes.size()));
  return {body, std::move(nodes), std::move(coefficients)};
}

PositionEffector PositionEffector::at_centre(int body, Index num_nodes) {
  std::vector<Index> nodes(static_cast<std::size_t>(std::max<Index>(num_nodes, 0)));
  for (std::size_t i = 0; i < nodes.size(); ++i) nodes[i] = static_cast<Index>(i);
  return at_barycentre(body, std::move(nodes));
}

void PositionEffector::set_target(const Vec3& target) {
  if (!target.allFinite()) throw InvalidArgument("PositionEffector::set_target: expected a finite target");
  target_ = target;
}

void PositionEffector::set_axes(const std::array<bool, 3>& axes) {
  if (!axes[0] && !axes[1] && !axes[2]) {
    throw InvalidArgument("PositionEffector::set_axes: expected at least one controlled axis, got none");
  }
  axes_ = axes;
}

void PositionEffector::set_weights(const Vec3& weights) {
  if (!weights.allFinite() || !(weights.minCoeff() > 0.0)) {
    throw InvalidArgument("PositionEffector::set_weights: expected finite weights > 0, got (" +
                          std::to_string(weights.x()) + ", " + std::to_string(weights.y()) + ", " +
                          std::to_string(weights.z()) + ")");
  }
  weights_ = weights;
}

void PositionEffector::set_max_target_shift(double shift) {
  if (!(shift > 0.0)) {
    throw InvalidArgument("PositionEffector::set_max_target_shift: expected a shift > 0 (∞ for none), got " +
                          std::to_string(shift));
  }
  max_shift_ = shift;
}

Vec3 PositionEffector::position(const std::vector<Eigen::VectorXd>& x) const {
  BodyPoint node = node_point(body_, 0);
  Vec3 p = Vec3::Zero();
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    node.nodes[0] = nodes_[i];
    p += coefficients_[i] * point_position(node, x);
  }
  return p;
}

Vec3 PositionEffector::effective_target(const std::vector<Eigen::VectorXd>& x) const {
  const Vec3 p = position(x);
  return p + (target_ - p).cwiseMax(-max_shift_).cwiseMin(max_shift_);
}

Index PositionEffector::num_rows() const { return std::count(axes_.begin(), axes_.end(), true); }

void PositionEffector::add_rows(const std::vector<Eigen::VectorXd>& x, ConstraintRows& rows) const {
  const Vec3 p = position(x);
  const Vec3 shift = (p - target_).cwiseMax(-max_shift_).cwiseMin(max_shift_);
  for (int k = 0; k < 3; ++k) {
    if (!axes_[static_cast<std::size_t>(k)]) continue;
    const Index row = rows.add_row(weights_[k] * shift[k]);
    for (std::size_t i = 0; i < nodes_.size(); ++i)
      rows.add_entry(row, body_, 3 * nodes_[i] + k, weights_[k] * coefficients_[i]);
  }
}

}  // namespace softinv
