/// @file collision_point_triangle.cpp
#include "core/collision_point_triangle.hpp"

#include <Eigen/Geometry>
#include <algorithm>

namespace softinv {
namespace {

/// |(b − a) × (c − a)| ≤ kDegenerateSine · (longest edge)²: the triangle is treated as segments.
constexpr double kDegenerateSine = 1e-12;

PointTriangleResult make_result(const Vec3& p, double wa, double wb, double wc, const Vec3& q,
                                TriangleFeature feature) {
  PointTriangleResult r;
  r.closest = q;
  r.weights = {wa, wb, wc};
  r.distance_squared = (p - q).squaredNorm();
  r.feature = feature;
  return r;
}

/// Closest point of segment [u, v] to p as the parameter t ∈ [0, 1] of u + t (v − u).
double segment_parameter(const Vec3& p, const Vec3& u, const Vec3& v) {
  const Vec3 e = v - u;
  const double len2 = e.squaredNorm();
  if (len2 <= 0.0) return 0.0;
  return std::clamp((p - u).dot(e) / len2, 0.0, 1.0);
}

/// Degenerate triangle: the best of its three edges (each a possibly zero-length segment).
PointTriangleResult closest_on_segments(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const double tab = segment_parameter(p, a, b);
  const double tbc = segment_parameter(p, b, c);
  const double tca = segment_parameter(p, c, a);
  PointTriangleResult best = make_result(p, 1 - tab, tab, 0, a + tab * (b - a), TriangleFeature::EdgeAB);
  const PointTriangleResult rbc = make_result(p, 0, 1 - tbc, tbc, b + tbc * (c - b), TriangleFeature::EdgeBC);
  const PointTriangleResult rca = make_result(p, tca, 0, 1 - tca, c + tca * (a - c), TriangleFeature::EdgeCA);
  if (rbc.distance_squared < best.distance_squared) best = rbc;
  if (rca.distance_squared < best.distance_squared) best = rca;
  return best;
}

}  // namespace

PointTriangleResult closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a;
  const Vec3 ac = c - a;
  const double longest2 = std::max({ab.squaredNorm(), ac.squaredNorm(), (c - b).squaredNorm()});
  if (ab.cross(ac).norm() <= kDegenerateSine * longest2) return closest_on_segments(p, a, b, c);

  const Vec3 ap = p - a;
  const double d1 = ab.dot(ap);
  const double d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return make_result(p, 1, 0, 0, a, TriangleFeature::VertexA);
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp);
  const double d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return make_result(p, 0, 1, 0, b, TriangleFeature::VertexB);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return make_result(p, 1 - v, v, 0, a + v * ab, TriangleFeature::EdgeAB);
  }
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp);
  const double d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return make_result(p, 0, 0, 1, c, TriangleFeature::VertexC);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return make_result(p, 1 - w, 0, w, a + w * ac, TriangleFeature::EdgeCA);
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return make_result(p, 0, 1 - w, w, b + w * (c - b), TriangleFeature::EdgeBC);
  }
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom;
  const double w = vc * denom;
  return make_result(p, 1 - v - w, v, w, a + v * ab + w * ac, TriangleFeature::Face);
}

}  // namespace softinv
