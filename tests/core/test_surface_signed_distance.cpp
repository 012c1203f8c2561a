/// @file test_surface_signed_distance.cpp
/// The pseudo-normal signed distance: the analytic signed distance of a box at seeded random points (faces,
/// edges and corners all hold closest points), invariant under a rigid motion; on the notched, non-convex
/// gripper trunk its sign agrees with a brute-force point-in-tetrahedron test.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <random>

#include "core/mesh_generation.hpp"
#include "core/surface_signed_distance.hpp"

namespace softinv {
namespace surface_signed_distance_test {
namespace {

/// Distances of O(10) mm from a few flops: ~100 eps relative round-off.
constexpr double kTol = 1e-9;

Eigen::VectorXd flatten(const Eigen::MatrixX3d& V, const Mat3& R = Mat3::Identity(),
                        const Vec3& t = Vec3::Zero()) {
  Eigen::VectorXd x(3 * V.rows());
  for (Index i = 0; i < V.rows(); ++i) x.segment<3>(3 * i) = R * V.row(i).transpose() + t;
  return x;
}

/// Signed distance of p to the box [0, l], negative inside.
double box_distance(const Vec3& p, const Vec3& l) {
  const Vec3 q = (p - 0.5 * l).cwiseAbs() - 0.5 * l;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

/// Whether p lies in a tetrahedron of the mesh (brute force, barycentric).
bool inside_tets(const TetMesh& m, const Vec3& p) {
  for (Index t = 0; t < m.T.rows(); ++t) {
    const Vec3 a = m.V.row(m.T(t, 0)), b = m.V.row(m.T(t, 1)), c = m.V.row(m.T(t, 2)), d = m.V.row(m.T(t, 3));
    Mat3 M;
    M << b - a, c - a, d - a;
    const Vec3 l = M.inverse() * (p - a);
    if (l.minCoeff() >= 0.0 && l.sum() <= 1.0) return true;
  }
  return false;
}

TEST(SurfaceSignedDistance, EqualsTheBoxAnalyticDistanceUnderARigidMotion) {
  const Vec3 l(20.0, 12.0, 8.0);
  const TetMesh box = generate_box(BoxParams{l.x(), l.y(), l.z()}, 2.0);
  const Mat3 R = (Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized())).toRotationMatrix();
  const Vec3 t(5.0, -3.0, 40.0);
  const CollisionSurface surface(0, box.surface, flatten(box.V, R, t));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-4.0, 1.0);
  int inside = 0, corners = 0;
  for (int k = 0; k < 400; ++k) {
    const Vec3 local(u(rng) * l.x() / 4.0 + (k % 2) * l.x(), (u(rng) + 1.5) * l.y() / 3.0,
                     u(rng) + (k % 3) * l.z() / 2.0);
    const double expected = box_distance(local, l);
    const auto d = signed_distance_to_surface(surface, R * local + t, 100.0);
    ASSERT_TRUE(d.has_value());
    EXPECT_NEAR(d->signed_distance, expected, kTol) << "at local " << local.transpose();
    inside += expected < 0.0;
    corners += d->closest.feature != TriangleFeature::Face;
  }
  EXPECT_GT(inside, 40);
  EXPECT_GT(corners, 40) << "edges and corners of the triangulation must hold closest points";
  EXPECT_FALSE(signed_distance_to_surface(surface, t + Vec3(500, 0, 0), 10.0).has_value());
}

TEST(SurfaceSignedDistance, SignMatchesPointInTetOnTheNotchedTrunk) {
  TrunkParams p;
  p.length = 80.0;
  p.base_radius = p.tip_radius = 11.0;
  p.notch_count = 3;
  p.first_notch = 20.0;
  p.notch_depth = 0.5;
  const TetMesh trunk = generate_mesh(p, 4.0);
  const CollisionSurface surface(0, trunk.surface, flatten(trunk.V));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ux(-13.0, 13.0), uz(-2.0, 82.0);
  int inside = 0;
  for (int k = 0; k < 300; ++k) {
    const Vec3 q(ux(rng), ux(rng), uz(rng));
    const auto d = signed_distance_to_surface(surface, q, 40.0);
    ASSERT_TRUE(d.has_value());
    if (std::abs(d->signed_distance) < 1e-6) continue;  // on the surface: either answer is right
    EXPECT_EQ(d->signed_distance < 0.0, inside_tets(trunk, q)) << "at " << q.transpose();
    inside += d->signed_distance < 0.0;
  }
  EXPECT_GT(inside, 50);
}

TEST(SurfaceSignedDistance, PenetrationCountsTheNodesInsideAndTheDeepest) {
  const TetMesh box = generate_box(BoxParams{10.0, 10.0, 10.0}, 2.5);
  const CollisionSurface surface(1, box.surface, flatten(box.V));
  // Inside 1 mm, inside 3 mm (the deepest), outside 2 mm, inside 4.5 mm (beyond the 4 mm search), and a
  // node not in the list (inside 2 mm).
  Eigen::VectorXd x(15);
  x << 5, 5, 9, 3, 5, 5, 5, 5, 12, 5, 5, 5.5, 5, 8, 5;
  const std::vector<Index> nodes{0, 1, 2, 3};
  const Penetration p = penetration(surface, x, nodes, 4.0);
  EXPECT_EQ(p.nodes, 2);
  EXPECT_NEAR(p.max_depth, 3.0, kTol);
  const Penetration none = penetration(surface, x, std::vector<Index>{2}, 4.0);
  EXPECT_EQ(none.nodes, 0);
  EXPECT_EQ(none.max_depth, 0.0);
}

}  // namespace
}  // namespace surface_signed_distance_test
}  // namespace softinv
