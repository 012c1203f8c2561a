/// @file cable_actuator.cpp
#include "core/cable_actuator.hpp"

#include <cmath>
#include <numbers>
#include <string>
#include <utility>

#include "core/errors.hpp"
#include "core/point_embedding.hpp"

namespace softinv {

namespace {

constexpr double kMinSegmentLength = 1e-12;  // mm; shorter segments have no direction

}  // namespace

CableActuator::CableActuator(std::vector<BodyPoint> points, std::optional<Vec3> pull_point, double rest_length,
                             const ActuatorLimits& limits)
    : points_(std::move(points)), pull_point_(std::move(pull_point)), rest_length_(rest_length) {
  const std::size_t needed = pull_point_ ? 1 : 2;
  if (points_.size() < needed) {
    throw InvalidArgument("CableActuator: expected at least " + std::to_string(needed) + " embedded point(s)" +
                          (pull_point_ ? " after the pull point" : " without a pull point") + ", got " +
                          std::to_string(points_.size()));
  }
  for (std::size_t i = 0; i < points_.size(); ++i) {
    if (points_[i].body < 0) {
      throw InvalidArgument("CableActuator: expected point " + std::to_string(i) +
                            " on a body with DoFs (body ≥ 0), got body " + std::to_string(points_[i].body));
    }
  }
  if (pull_point_ && !pull_point_->allFinite()) throw InvalidArgument("CableActuator: expected a finite pull point");
  if (!(rest_length > 0.0) || !std::isfinite(rest_length)) {
    throw InvalidArgument("CableActuator: expected a finite rest length > 0, got " + std::to_string(rest_length));
  }
  set_limits(limits);
}

void CableActuator::set_limits(const ActuatorLimits& limits) {
  validate_limits(limits, "CableActuator");
  limits_ = limits;
}

std::vector<Vec3> CableActuator::polyline(const std::vector<Eigen::VectorXd>& x) const {
  std::vector<Vec3> q;
  q.reserve(points_.size() + 1);
  if (pull_point_) q.push_back(*pull_point_);
  for (const BodyPoint& p : points_) q.push_back(point_position(p, x));
  return q;
}

double CableActuator::length(const std::vector<Eigen::VectorXd>& x) const {
  const std::vector<Vec3> q = polyline(x);
  double L = 0.0;
  for (std::size_t j = 0; j + 1 < q.size(); ++j) L += (q[j + 1] - q[j]).norm();
  return L;
}

void CableActuator::add_rows(const std::vector<Eigen::VectorXd>& x, ConstraintRows& rows) const {
  const std::vector<Vec3> q = polyline(x);
  double L = 0.0;
  for (std::size_t j = 0; j + 1 < q.size(); ++j) L += (q[j + 1] - q[j]).norm();
  const Index row = rows.add_row(rest_length_ - L);
  const std::size_t offset = pull_point_ ? 1 : 0;  // q[offset + i] is points_[i]
  for (std::size_t j = 0; j + 1 < q.size(); ++j) {
    const Vec3 s = q[j + 1] - q[j];
    const double len = s.norm();
    if (len < kMinSegmentLength) continue;
    const Vec3 u = s / len;  // ∂L/∂q_{j+1} = u, ∂L/∂q_j = −u; δ = L₀ − L
    if (j >= offset) rows.add_point(row, points_[j - offset], u, 1.0);
    rows.add_point(row, points_[j + 1 - offset], u, -1.0);
  }
}

CableActuator make_cable(const TetMesh& mesh, int body, const std::vector<Vec3>& points,
                         const std::optional<Vec3>& pull_point, const ActuatorLimits& limits,
                         double max_outside) {
  std::vector<BodyPoint> embedded;
  embedded.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    embedded.push_back(embed_point(mesh, points[i], body, "make_cable: cable point " + std::to_string(i), max_outside));
  double L = 0.0;
  std::optional<Vec3> previous = pull_point;
  for (const Vec3& p : points) {
    if (previous) L += (p - *previous).norm();
    previous = p;
  }
  return {std::move(embedded), pull_point, L, limits};
}

namespace {

Vec3 turned_about_z(const Vec3& p, int quarter_turns) {
  const double a = quarter_turns * 0.5 * std::numbers::pi;
  const double c = std::round(std::cos(a)), s = std::round(std::sin(a));  // exact quarter turns
  return {c * p.x() - s * p.y(), s * p.x() + c * p.y(), p.z()};
}

}  // namespace

std::vector<CableActuator> trunk_cables(const TetMesh& mesh, int body, double max_outside) {
  const Vec3 d = Vec3(0.0, 2.0 - 10.0, 195.0).normalized();
  std::vector<CableActuator> cables;
  for (const bool is_long : {true, false}) {
    const int pairs = is_long ? 10 : 5;
    const std::size_t count = is_long ? 20 : 9;
    ActuatorLimits limits;
    limits.force_min = 0.0;
    limits.displacement_max = is_long ? 70.0 : 40.0;
    limits.max_displacement_change = 1.0;
    for (int k = 0; k < 4; ++k) {
      std::vector<Vec3> points;
      for (int j = 0; j < pairs; ++j) {
        points.push_back(turned_about_z(Vec3(0.0, 10.0, 21.0) + 17.5 * j * d, k));
        points.push_back(turned_about_z(Vec3(0.0, 10.0, 27.0) + 17.5 * j * d, k));
      }
      points.resize(count);
      cables.push_back(make_cable(mesh, body, points, turned_about_z(Vec3(0.0, 10.0, 0.0), k), limits, max_outside));
    }
  }
  return cables;
}

std::vector<CableActuator> wheel_cables(const TetMesh& mesh, int body) {
  ActuatorLimits limits;
  limits.force_min = 0.0;
  limits.displacement_max = 12.0;
  limits.max_displacement_change = 1.5;
  const double ends[4][4] = {{16, 0, -16, 0}, {0, 16, 0, -16}, {11, 11, -11, -11}, {11, -11, -11, 11}};
  std::vector<CableActuator> cables;
  for (const auto& e : ends) {
    cables.push_back(make_cable(mesh, body, {Vec3(e[0], e[1], 5.0), Vec3(e[2], e[3], 5.0)}, std::nullopt, limits));
  }
  return cables;
}

}  // namespace softinv
