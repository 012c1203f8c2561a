#pragma once
/// @file collision_point_triangle.hpp
/// Closest point of a triangle to a point, with its barycentric weights: the primitive of every
/// point-against-surface proximity test (spheres and deformable bodies against surface triangles).

#include <array>

#include "core/types.hpp"

namespace softinv {

/// The feature of the triangle (a, b, c) that holds the closest point.
enum class TriangleFeature { VertexA, VertexB, VertexC, EdgeAB, EdgeBC, EdgeCA, Face };

/// Closest point q = wa·a + wb·b + wc·c of a triangle to a point.
struct PointTriangleResult {
  Vec3 closest = Vec3::Zero();              ///< q, mm
  std::array<double, 3> weights{1, 0, 0};   ///< (wa, wb, wc) ≥ 0, summing to 1
  double distance_squared = 0.0;            ///< |p − q|², mm²
  TriangleFeature feature = TriangleFeature::VertexA;
};

/// Closest point of triangle (a, b, c) to p, by Voronoi regions (Ericson, Real-Time Collision Detection,
/// §5.1.5). A degenerate triangle (collinear or coincident corners: |(b − a) × (c − a)| below 1e-12 times
/// its longest edge squared) is treated as its three segments, so the result is always finite for finite
/// input. @param[in] p, a, b, c  points, mm
PointTriangleResult closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

}  // namespace softinv
