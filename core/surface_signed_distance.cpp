/// @file surface_signed_distance.cpp
#include "core/surface_signed_distance.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace softinv {
namespace {

/// Local corner index (0, 1, 2) of node v in triangle g, or −1.
int corner_of(const Eigen::MatrixX3i& F, Index g, Index v) {
  for (int j = 0; j < 3; ++j) {
    if (F(g, j) == v) return j;
  }
  return -1;
}

/// Interior angle of triangle g at its corner j, radians.
double angle_at(const CollisionSurface& s, Index g, int j) {
  const Vec3 a = s.corner(g, j), b = s.corner(g, (j + 1) % 3), c = s.corner(g, (j + 2) % 3);
  return std::atan2((b - a).cross(c - a).norm(), (b - a).dot(c - a));
}

Vec3 vertex_normal(const CollisionSurface& s, Index f, Index v) {
  Vec3 n = Vec3::Zero();
  for (const Index g : s.neighbours(f)) {
    const int j = corner_of(s.triangles(), g, v);
    if (j >= 0) n += angle_at(s, g, j) * s.triangle_normal(g);
  }
  return n;
}

Vec3 edge_normal(const CollisionSurface& s, Index f, Index v0, Index v1) {
  Vec3 n = Vec3::Zero();
  for (const Index g : s.neighbours(f)) {
    if (corner_of(s.triangles(), g, v0) >= 0 && corner_of(s.triangles(), g, v1) >= 0)
      n += s.triangle_normal(g);
  }
  return n;
}

}  // namespace

Vec3 pseudo_normal(const CollisionSurface& surface, Index f, TriangleFeature feature) {
  const auto node = [&](int j) { return Index{surface.triangles()(f, j)}; };
  Vec3 n = Vec3::Zero();
  switch (feature) {
    case TriangleFeature::Face:
      n = surface.triangle_normal(f);
      break;
    case TriangleFeature::VertexA:
      n = vertex_normal(surface, f, node(0));
      break;
    case TriangleFeature::VertexB:
      n = vertex_normal(surface, f, node(1));
      break;
    case TriangleFeature::VertexC:
      n = vertex_normal(surface, f, node(2));
      break;
    case TriangleFeature::EdgeAB:
      n = edge_normal(surface, f, node(0), node(1));
      break;
    case TriangleFeature::EdgeBC:
      n = edge_normal(surface, f, node(1), node(2));
      break;
    case TriangleFeature::EdgeCA:
      n = edge_normal(surface, f, node(2), node(0));
      break;
  }
  const double len = n.norm();
  return len > 0.0 ? Vec3(n / len) : Vec3::Zero();
}

std::optional<SurfaceDistance> signed_distance_to_surface(const CollisionSurface& surface, const Vec3& p,
                                                          double radius) {
  const auto closest = [&](Index f) {
    return closest_point_on_triangle(p, surface.corner(f, 0), surface.corner(f, 1), surface.corner(f, 2));
  };
  const auto [f, d2] =
      surface.tree().nearest(p, radius, [&](Index g) { return closest(g).distance_squared; });
  if (f < 0) return std::nullopt;
  SurfaceDistance best;
  best.triangle = f;
  best.closest = closest(f);
  const double dist = std::sqrt(best.closest.distance_squared);
  const Vec3 n = pseudo_normal(surface, best.triangle, best.closest.feature);
  best.signed_distance = n.dot(p - best.closest.closest) < 0.0 ? -dist : dist;
  return best;
}

Penetration penetration(const CollisionSurface& surface_b, const Eigen::VectorXd& x_a,
                        std::span<const Index> nodes_a, double radius) {
  Index count = 0;
  double depth = 0.0;
  const auto n = static_cast<std::ptrdiff_t>(nodes_a.size());
#pragma omp parallel for schedule(static) reduction(+ : count) reduction(max : depth)
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    const Index i = nodes_a[static_cast<std::size_t>(k)];
    const auto d = signed_distance_to_surface(surface_b, x_a.segment<3>(3 * i), radius);
    if (d && d->signed_distance < 0.0) {
      ++count;
      depth = std::max(depth, -d->signed_distance);
    }
  }
  return {count, depth};
}

}  // namespace softinv
