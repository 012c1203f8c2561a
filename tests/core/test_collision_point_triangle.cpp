/// @file test_collision_point_triangle.cpp
/// Closest point on a triangle: the optimality condition of a projection onto a convex set, brute-force
/// sampling on random (seeded) triangles, and collinear / coincident degenerate triangles.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>

#include "core/collision_point_triangle.hpp"

namespace softinv {
namespace collision_point_triangle_test {
namespace {

/// Coordinates are O(1): round-off in distances and dot products of a few flops is a few eps; 1e3·eps
/// leaves a wide margin and is still far below any geometric error the tests look for.
constexpr double kTol = 1e3 * std::numeric_limits<double>::epsilon();
/// Barycentric sampling resolution for the brute force.
constexpr int kSamples = 60;

Vec3 random_point(std::mt19937& rng, double half) {
  std::uniform_real_distribution<double> u(-half, half);
  return Vec3(u(rng), u(rng), u(rng));
}

/// Minimum distance over barycentric grid points (i, j, N − i − j) / N.
double sampled_distance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= kSamples; ++i) {
    for (int j = 0; i + j <= kSamples; ++j) {
      const double u = double(i) / kSamples;
      const double v = double(j) / kSamples;
      best = std::min(best, (p - ((1 - u - v) * a + u * b + v * c)).norm());
    }
  }
  return best;
}

/// Checks weights, the reconstruction of q and the projection condition (p − q)·(v − q) ≤ 0 for every
/// corner v: together they say q is the closest point of the (convex) triangle.
void expect_projection(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, const PointTriangleResult& r) {
  const double scale = std::max({1.0, (b - a).norm(), (c - a).norm(), (p - a).norm()});
  EXPECT_NEAR(r.weights[0] + r.weights[1] + r.weights[2], 1.0, kTol);
  for (const double w : r.weights) EXPECT_GE(w, -kTol);
  const Vec3 q = r.weights[0] * a + r.weights[1] * b + r.weights[2] * c;
  EXPECT_LE((q - r.closest).norm(), kTol * scale);
  EXPECT_NEAR(r.distance_squared, (p - r.closest).squaredNorm(), kTol * scale * scale);
  for (const Vec3& v : {a, b, c}) EXPECT_LE((p - r.closest).dot(v - r.closest), kTol * scale * scale);
}

TEST(PointTriangle, RandomTrianglesMatchSamplingAndProjectionCondition) {
  std::mt19937 rng(5);
  for (int t = 0; t < 60; ++t) {
    const Vec3 a = random_point(rng, 1), b = random_point(rng, 1), c = random_point(rng, 1);
    const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    for (int k = 0; k < 5; ++k) {
      const Vec3 p = random_point(rng, 2);
      const PointTriangleResult r = closest_point_on_triangle(p, a, b, c);
      expect_projection(p, a, b, c, r);
      const double d = std::sqrt(r.distance_squared);
      const double sampled = sampled_distance(p, a, b, c);
      // Never worse than a sample; every point of the triangle is within longest/N of a grid point.
      EXPECT_LE(d, sampled + kTol);
      EXPECT_GE(d, sampled - longest / kSamples - kTol);
    }
  }
}

TEST(PointTriangle, RegionsOfARightTriangle) {
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  auto r = closest_point_on_triangle(Vec3(0.2, 0.3, 0.7), a, b, c);
  EXPECT_EQ(r.feature, TriangleFeature::Face);
  EXPECT_NEAR(r.distance_squared, 0.49, kTol);
  EXPECT_NEAR(r.weights[1], 0.2, kTol);
  EXPECT_NEAR(r.weights[2], 0.3, kTol);
  r = closest_point_on_triangle(Vec3(-1, -1, 0.5), a, b, c);
  EXPECT_EQ(r.feature, TriangleFeature::VertexA);
  r = closest_point_on_triangle(Vec3(0.5, -2, 0), a, b, c);
  EXPECT_EQ(r.feature, TriangleFeature::EdgeAB);
  EXPECT_NEAR(r.distance_squared, 4.0, kTol);
  r = closest_point_on_triangle(Vec3(1, 1, 0), a, b, c);
  EXPECT_EQ(r.feature, TriangleFeature::EdgeBC);
  EXPECT_NEAR(r.weights[1], 0.5, kTol);
  r = closest_point_on_triangle(Vec3(-3, 0.25, 0), a, b, c);
  EXPECT_EQ(r.feature, TriangleFeature::EdgeCA);
  EXPECT_NEAR(r.weights[2], 0.25, kTol);
  r = closest_point_on_triangle(Vec3(0, 3, 1), a, b, c);
  EXPECT_EQ(r.feature, TriangleFeature::VertexC);
}

TEST(PointTriangle, DegenerateTrianglesAreTheirSegments) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.5, 2.5);
  for (int t = 0; t < 40; ++t) {
    const Vec3 a = random_point(rng, 1), b = random_point(rng, 1);
    // Collinear c (inside or outside [a, b]), then coincident corners.
    for (const Vec3& c : {Vec3(a + u(rng) * (b - a)), Vec3(b), Vec3(a)}) {
      for (int k = 0; k < 4; ++k) {
        const Vec3 p = random_point(rng, 2);
        const PointTriangleResult r = closest_point_on_triangle(p, a, b, c);
        ASSERT_TRUE(r.closest.allFinite());
        expect_projection(p, a, b, c, r);
        const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
        EXPECT_GE(std::sqrt(r.distance_squared), sampled_distance(p, a, b, c) - longest / kSamples - kTol);
      }
    }
  }
  const Vec3 a(1, 2, 3);
  const PointTriangleResult r = closest_point_on_triangle(Vec3(1, 2, 5), a, a, a);
  EXPECT_NEAR(r.distance_squared, 4.0, kTol);
  EXPECT_NEAR(r.weights[0] + r.weights[1] + r.weights[2], 1.0, kTol);
}

}  // namespace
}  // namespace collision_point_triangle_test
}  // namespace softinv
