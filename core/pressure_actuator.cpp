/// @file pressure_actuator.cpp
#include "core/pressure_actuator.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <unordered_map>
#include <utility>

#include <Eigen/Geometry>

#include "core/errors.hpp"

namespace softinv {

namespace {

/// Throws unless every directed edge of the triangles appears once and its reverse once.
void check_closed(const Eigen::MatrixX3i& triangles) {
  std::map<std::pair<int, int>, int> directed;  // (from, to) → count
  for (Index f = 0; f < triangles.rows(); ++f)
    for (int k = 0; k < 3; ++k) ++directed[{triangles(f, k), triangles(f, (k + 1) % 3)}];
  std::size_t bad = 0;
  std::string first;
  for (const auto& [edge, count] : directed) {
    const auto reverse = directed.find({edge.second, edge.first});
    const int reverse_count = reverse == directed.end() ? 0 : reverse->second;
    if (count == 1 && reverse_count == 1) continue;
    if (bad++ == 0) {
      first = "edge (" + std::to_string(edge.first) + ", " + std::to_string(edge.second) + ") is used " +
              std::to_string(count) + " time(s) and its reverse " + std::to_string(reverse_count) + " time(s)";
    }
  }
  if (bad > 0) {
    throw InvalidArgument("PressureActuator: expected a closed, consistently oriented cavity surface (each edge "
                          "once in each direction), got " + std::to_string(bad) + " bad directed edge(s); " + first);
  }
}

}  // namespace

PressureActuator::PressureActuator(int body, const Eigen::MatrixX3i& triangles, const Eigen::VectorXd& rest_positions,
                                   const ActuatorLimits& limits, CavityOrientation orientation)
    : body_(body), sign_(orientation == CavityOrientation::NormalsOutOfCavity ? 1.0 : -1.0) {
  if (body < 0) throw InvalidArgument("PressureActuator: expected a body index ≥ 0, got " + std::to_string(body));
  if (triangles.rows() < 4) {
    throw InvalidArgument("PressureActuator: expected a closed cavity surface of at least 4 triangles, got " +
                          std::to_string(triangles.rows()));
  }
  const Index num_nodes = rest_positions.size() / 3;
  if (triangles.minCoeff() < 0 || triangles.maxCoeff() >= num_nodes) {
    throw InvalidArgument("PressureActuator: expected triangle node indices in [0, " + std::to_string(num_nodes) +
                          "), got [" + std::to_string(triangles.minCoeff()) + ", " +
                          std::to_string(triangles.maxCoeff()) + "]");
  }
  check_closed(triangles);
  std::unordered_map<int, int> local_of;
  local_.resize(triangles.rows(), 3);
  for (Index f = 0; f < triangles.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const auto [it, inserted] = local_of.try_emplace(triangles(f, k), static_cast<int>(nodes_.size()));
      if (inserted) nodes_.push_back(triangles(f, k));
      local_(f, k) = it->second;
    }
  }
  rest_volume_ = volume_and_gradient(rest_positions, nullptr);
  if (!(rest_volume_ > 0.0)) {
    throw InvalidArgument("PressureActuator: expected a positive rest volume, got " + std::to_string(rest_volume_) +
                          " mm³ (are the triangles oriented as the CavityOrientation says?)");
  }
  set_limits(limits);
}

void PressureActuator::set_limits(const ActuatorLimits& limits) {
  validate_limits(limits, "PressureActuator");
  limits_ = limits;
}

double PressureActuator::volume_and_gradient(const Eigen::VectorXd& xb, Eigen::MatrixX3d* grad) const {
  Eigen::MatrixX3d q(static_cast<Index>(nodes_.size()), 3);
  for (std::size_t i = 0; i < nodes_.size(); ++i) q.row(static_cast<Index>(i)) = xb.segment<3>(3 * nodes_[i]);
  const Eigen::RowVector3d o = q.colwise().mean();
  q.rowwise() -= o;
  if (grad) grad->setZero(q.rows(), 3);
  double six_v = 0.0;
  for (Index f = 0; f < local_.rows(); ++f) {
    const Vec3 a = q.row(local_(f, 0)), b = q.row(local_(f, 1)), c = q.row(local_(f, 2));
    six_v += a.dot(b.cross(c));
    if (grad) {
      grad->row(local_(f, 0)) += b.cross(c).transpose();
      grad->row(local_(f, 1)) += c.cross(a).transpose();
      grad->row(local_(f, 2)) += a.cross(b).transpose();
    }
  }
  if (grad) *grad *= sign_ / 6.0;
  return sign_ * six_v / 6.0;
}

const Eigen::VectorXd& PressureActuator::body_positions(const std::vector<Eigen::VectorXd>& x) const {
  if (body_ >= static_cast<int>(x.size())) {
    throw InvalidArgument("PressureActuator: expected positions of body " + std::to_string(body_) + ", got " +
                          std::to_string(x.size()) + " bodies");
  }
  const Eigen::VectorXd& xb = x[static_cast<std::size_t>(body_)];
  const Index highest = *std::max_element(nodes_.begin(), nodes_.end());
  if (3 * highest + 2 >= xb.size()) {
    throw InvalidArgument("PressureActuator: expected at least " + std::to_string(3 * (highest + 1)) +
                          " DoFs for body " + std::to_string(body_) + ", got " + std::to_string(xb.size()));
  }
  return xb;
}

double PressureActuator::volume(const std::vector<Eigen::VectorXd>& x) const {
  return volume_and_gradient(body_positions(x), nullptr);
}

void PressureActuator::add_rows(const std::vector<Eigen::VectorXd>& x, ConstraintRows& rows) const {
  Eigen::MatrixX3d grad;
  const double V = volume_and_gradient(body_positions(x), &grad);
  const Index row = rows.add_row(V - rest_volume_);
  for (std::size_t i = 0; i < nodes_.size(); ++i)
    for (int k = 0; k < 3; ++k) rows.add_entry(row, body_, 3 * nodes_[i] + k, grad(static_cast<Index>(i), k));
}

}  // namespace softinv
