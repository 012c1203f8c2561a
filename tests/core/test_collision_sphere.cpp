/// @file test_collision_sphere.cpp
/// Rigid spheres against a box surface: one contact per region (face, edge, corner) with analytic gaps,
/// a sphere carried by a body node, alarm distance, bad input.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/collision_sphere.hpp"
#include "core/errors.hpp"
#include "core/mesh_generation.hpp"

namespace softinv {
namespace collision_sphere_test {
namespace {

/// Positions are O(10) mm; distances after a projection carry ~100·eps relative round-off.
constexpr double kTol = 1e-10;

Eigen::VectorXd flatten(const Eigen::MatrixX3d& V) {
  Eigen::VectorXd x(3 * V.rows());
  for (Index i = 0; i < V.rows(); ++i) x.segment<3>(3 * i) = V.row(i).transpose();
  return x;
}

class SphereOnBox : public ::testing::Test {
 protected:
  TetMesh box = generate_box(BoxParams{20, 20, 10}, 2.5);
  CollisionSurface surface{0, box.surface, flatten(box.V)};
  ProximityParams params{1.0, 0.1};
};

TEST_F(SphereOnBox, OneContactAboveTheTopFaceWherever) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(2.0, 18.0);
  std::uniform_real_distribution<double> h(-0.5, 0.9);
  for (int k = 0; k < 50; ++k) {
    const double lift = h(rng);
    const SphereObstacle s{Vec3(u(rng), u(rng), 10.0 + 5.0 + lift), 5.0};
    const ContactList c = sphere_contacts(surface, s, params);
    ASSERT_EQ(c.size(), 1u) << "centre " << s.centre.transpose();
    EXPECT_NEAR(c[0].gap, lift - params.contact_distance, kTol);
    EXPECT_NEAR((c[0].normal + Vec3::UnitZ()).norm(), 0.0, kTol);  // from the sphere toward the surface
    EXPECT_NEAR(c[0].a.fixed_position.z(), 10.0, kTol);
    EXPECT_NEAR(c[0].normal.dot(c[0].a.fixed_position - c[0].b.fixed_position), c[0].gap, kTol);
    EXPECT_NEAR((c[0].a.fixed_position.head<2>() - s.centre.head<2>()).norm(), 0.0, kTol);
    double w = 0;
    for (const double wi : c[0].a.weights) w += wi;
    EXPECT_NEAR(w, 1.0, kTol);
  }
}

TEST_F(SphereOnBox, EdgeAndCornerGiveOneContact) {
  // Over the edge y = 0, z = 10 (at x = 7.3, between nodes) and over the corner (0, 0, 10).
  const SphereObstacle edge{Vec3(7.3, -3.0, 14.0), 4.5};
  ContactList c = sphere_contacts(surface, edge, params);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c[0].gap, 5.0 - 4.5 - 0.1, kTol);
  EXPECT_NEAR((c[0].normal - Vec3(0, 3, -4) / 5.0).norm(), 0.0, kTol);
  const SphereObstacle corner{Vec3(-2, -2, 11), 2.5};
  c = sphere_contacts(surface, corner, params);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c[0].gap, 3.0 - 2.5 - 0.1, kTol);
  EXPECT_NEAR((c[0].a.fixed_position - Vec3(0, 0, 10)).norm(), 0.0, kTol);
}

TEST_F(SphereOnBox, BeyondTheAlarmDistanceNothing) {
  EXPECT_TRUE(sphere_contacts(surface, SphereObstacle{Vec3(10, 10, 16.0), 5.0}, params).empty());
  EXPECT_EQ(sphere_contacts(surface, SphereObstacle{Vec3(10, 10, 15.999), 5.0}, params).size(), 1u);
}

TEST_F(SphereOnBox, CentreOnABodyNode) {
  Eigen::VectorXd finger(6);
  finger << 0, 0, 0, 10.2, 9.9, 10.0 + 3.0 + 0.4;
  const SphereObstacle s{Vec3::Zero(), 3.0, 7, 1};
  const ContactList c = sphere_contacts(surface, s, finger, params);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].b.body, 7);
  EXPECT_EQ(c[0].b.nodes[0], 1);
  EXPECT_EQ(c[0].b.weights[0], 1.0);
  EXPECT_NEAR(c[0].gap, 0.4 - 0.1, kTol);
  // b is the centre node: n·(p_a − centre) = gap + radius + contact distance (the documented offset).
  EXPECT_NEAR(c[0].normal.dot(c[0].a.fixed_position - finger.segment<3>(3)), c[0].gap + 3.0 + 0.1, kTol);
}

TEST_F(SphereOnBox, BadInput) {
  EXPECT_THROW(sphere_contacts(surface, SphereObstacle{Vec3::Zero(), 0.0}, params), InvalidArgument);
  EXPECT_THROW(sphere_contacts(surface, SphereObstacle{Vec3::Zero(), 1.0, 3, 0}, params), InvalidArgument);
  Eigen::VectorXd finger = Eigen::VectorXd::Constant(3, std::nan(""));
  try {
    sphere_contacts(surface, SphereObstacle{Vec3::Zero(), 1.0, 3, 0}, finger, params);
    FAIL() << "expected NumericalError";
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("body 3 node 0"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace collision_sphere_test
}  // namespace softinv
