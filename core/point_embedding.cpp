/// @file point_embedding.cpp
#include "core/point_embedding.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "core/errors.hpp"

namespace softinv {

namespace {

std::string to_string(const Vec3& p) {
  return "(" + std::to_string(p.x()) + ", " + std::to_string(p.y()) + ", " + std::to_string(p.z()) + ")";
}

}  // namespace

Eigen::Vector4d barycentric_weights(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, const Vec3& p) {
  Mat3 D;
  D << b - a, c - a, d - a;
  const Vec3 w = D.partialPivLu().solve(p - a);
  return {1.0 - w.sum(), w[0], w[1], w[2]};
}

namespace {

constexpr double kBarycentricTolerance = 1e-9;  // a weight ≥ −this counts as inside (round-off)

/// How far p lies outside tet e: max over faces of (−w_i)⁺ · h_i, h_i the height over face i (0 inside).
double outside_distance(const std::array<Vec3, 4>& q, const Eigen::Vector4d& w) {
  double out = 0.0;
  const double six_volume = std::abs((q[1] - q[0]).dot((q[2] - q[0]).cross(q[3] - q[0])));
  for (std::size_t i = 0; i < 4; ++i) {
    if (w[static_cast<Index>(i)] >= -kBarycentricTolerance) continue;
    const Vec3& a = q[(i + 1) % 4];
    const double twice_area = (q[(i + 2) % 4] - a).cross(q[(i + 3) % 4] - a).norm();
    out = std::max(out, -w[static_cast<Index>(i)] * six_volume / twice_area);
  }
  return out;
}

}  // namespace

std::optional<BodyPoint> try_embed_point(const TetMesh& mesh, const Vec3& p, int body, double max_outside) {
  if (!(max_outside >= 0.0)) {
    throw InvalidArgument("try_embed_point: expected max_outside ≥ 0, got " + std::to_string(max_outside));
  }
  if (!p.allFinite()) throw InvalidArgument("try_embed_point: expected a finite point, got " + to_string(p));
  Index best = -1;
  double best_outside = max_outside, best_min = -std::numeric_limits<double>::infinity();
  Eigen::Vector4d best_w = Eigen::Vector4d::Zero();
  std::array<Vec3, 4> q;
  for (Index e = 0; e < mesh.num_tets(); ++e) {
    for (int i = 0; i < 4; ++i) q[static_cast<std::size_t>(i)] = mesh.V.row(mesh.T(e, i)).transpose();
    const Vec3 lo = q[0].cwiseMin(q[1]).cwiseMin(q[2]).cwiseMin(q[3]);
    const Vec3 hi = q[0].cwiseMax(q[1]).cwiseMax(q[2]).cwiseMax(q[3]);
    const Vec3 slack = Vec3::Constant(max_outside) + kBarycentricTolerance * (hi - lo);
    if (((p - lo).array() < -slack.array()).any() || ((p - hi).array() > slack.array()).any()) continue;
    const Eigen::Vector4d w = barycentric_weights(q[0], q[1], q[2], q[3], p);
    if (!w.allFinite()) continue;
    const double outside = w.minCoeff() >= -kBarycentricTolerance ? 0.0 : outside_distance(q, w);
    if (outside < best_outside || (outside == best_outside && w.minCoeff() > best_min)) {
      best = e;
      best_outside = outside;
      best_min = w.minCoeff();
      best_w = w;
    }
  }
  if (best < 0) return std::nullopt;
  BodyPoint bp;
  bp.body = body;
  for (int i = 0; i < 4; ++i) {
    bp.nodes[static_cast<std::size_t>(i)] = mesh.T(best, i);
    bp.weights[static_cast<std::size_t>(i)] = best_w[i];
  }
  return bp;
}

BodyPoint embed_point(const TetMesh& mesh, const Vec3& p, int body, const std::string& what, double max_outside) {
  if (auto bp = try_embed_point(mesh, p, body, max_outside)) return *bp;
  std::string where = "the mesh has no tetrahedra";
  if (mesh.num_nodes() > 0) {
    const Vec3 lo = mesh.V.colwise().minCoeff().transpose();
    const Vec3 hi = mesh.V.colwise().maxCoeff().transpose();
    const double outside = (p - p.cwiseMax(lo).cwiseMin(hi)).norm();
    where = "distance to the mesh's bounding box " + std::to_string(outside) + " mm";
  }
  throw InvalidArgument(what + ": expected a point inside the mesh (or within " + std::to_string(max_outside) +
                        " mm of a tetrahedron), got " + to_string(p) + ", which no tetrahedron contains (" + where + ")");
}

BodyPoint node_point(int body, Index node) {
  BodyPoint p;
  p.body = body;
  p.nodes[0] = node;
  p.weights[0] = 1.0;
  return p;
}

Vec3 point_position(const BodyPoint& p, const std::vector<Eigen::VectorXd>& x) {
  if (p.body < 0) return p.fixed_position;
  if (p.body >= static_cast<int>(x.size())) {
    throw InvalidArgument("point_position: expected a body in [0, " + std::to_string(x.size()) + "), got " +
                          std::to_string(p.body));
  }
  const Eigen::VectorXd& xb = x[static_cast<std::size_t>(p.body)];
  Vec3 out = Vec3::Zero();
  for (std::size_t i = 0; i < p.nodes.size(); ++i) {
    const Index node = p.nodes[i];
    if (node < 0) continue;
    if (3 * node + 2 >= xb.size()) {
      throw InvalidArgument("point_position: expected a node of body " + std::to_string(p.body) + " in [0, " +
                            std::to_string(xb.size() / 3) + "), got " + std::to_string(node));
    }
    out += p.weights[i] * xb.segment<3>(3 * node);
  }
  return out;
}

}  // namespace softinv
