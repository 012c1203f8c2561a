/// @file test_collision_mesh.cpp
/// Deformable against deformable: the AABB tree (built once, refitted) finds exactly the contacts of the
/// brute force over all triangles on generated meshes moved and deformed relative to each other; a node
/// above a face gets the analytic gap and the face normal; one contact per node; bad input.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>

#include "core/collision_mesh.hpp"
#include "core/errors.hpp"
#include "core/mesh_generation.hpp"

namespace softinv {
namespace collision_mesh_test {
namespace {

/// Positions are O(10–100) mm: distances of a few flops carry ~100·eps relative round-off.
constexpr double kTol = 1e-9;

Eigen::VectorXd flatten(const Eigen::MatrixX3d& V) {
  Eigen::VectorXd x(3 * V.rows());
  for (Index i = 0; i < V.rows(); ++i) x.segment<3>(3 * i) = V.row(i).transpose();
  return x;
}

/// Rigid motion R x + t of every node, plus a seeded random perturbation of amplitude `noise`, mm.
Eigen::VectorXd moved(const Eigen::MatrixX3d& V, const Mat3& R, const Vec3& t, double noise, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-noise, noise);
  Eigen::VectorXd x(3 * V.rows());
  for (Index i = 0; i < V.rows(); ++i) {
    x.segment<3>(3 * i) = R * V.row(i).transpose() + t + Vec3(u(rng), u(rng), u(rng));
  }
  return x;
}

void expect_same_contacts(const ContactList& fast, const ContactList& brute) {
  ASSERT_EQ(fast.size(), brute.size());
  for (std::size_t k = 0; k < fast.size(); ++k) {
    EXPECT_EQ(fast[k].a.nodes, brute[k].a.nodes);
    EXPECT_EQ(fast[k].b.nodes, brute[k].b.nodes);
    EXPECT_EQ(fast[k].gap, brute[k].gap);  // the same arithmetic on the same triangle: bit-identical
    EXPECT_EQ(fast[k].normal, brute[k].normal);
  }
}

TEST(MeshContacts, TreeEqualsBruteForceOnMovedMeshes) {
  const TetMesh cup = generate_cup(CupParams{}, CupParams::default_size);
  const TetMesh box = generate_box(BoxParams{60, 12, 12}, 3.0);
  const TetMesh ring = generate_ring(RingParams{}, RingParams::default_size);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> angle(-0.5, 0.5);
  CollisionSurface cup_surface(1, cup.surface, flatten(cup.V));  // built at rest, refitted below
  const ProximityParams params{2.0, 0.5};
  Index total = 0;
  for (int trial = 0; trial < 6; ++trial) {
    cup_surface.update(moved(cup.V, Mat3::Identity(), Vec3::Zero(), 0.4, rng));
    const TetMesh& a = trial % 2 == 0 ? box : ring;
    const Mat3 R = (Eigen::AngleAxisd(angle(rng), Vec3::UnitX()) * Eigen::AngleAxisd(angle(rng), Vec3::UnitY()))
                       .toRotationMatrix();
    // Through the cup's wall and into its cavity.
    const Vec3 t(-30.0 + 8.0 * trial, -6.0, 20.0 + 3.0 * trial);
    const Eigen::VectorXd xa = moved(a.V, R, t, 0.2, rng);
    const std::vector<Index> nodes = surface_nodes(a.surface);
    const ContactList fast = mesh_contacts(xa, nodes, 0, cup_surface, params);
    expect_same_contacts(fast, mesh_contacts_brute_force(xa, nodes, 0, cup_surface, params));
    total += static_cast<Index>(fast.size());
    for (const ContactPoint& c : fast) {
      EXPECT_LT(std::abs(c.gap + params.contact_distance), params.alarm_distance);
      EXPECT_NEAR(c.normal.norm(), 1.0, kTol);
      EXPECT_NEAR(c.normal.dot(c.a.fixed_position - c.b.fixed_position), c.gap + params.contact_distance, kTol);
    }
  }
  EXPECT_GT(total, 20) << "the placements must produce contacts for the comparison to mean anything";
}

TEST(MeshContacts, NodeAboveAFaceGetsTheAnalyticGap) {
  const TetMesh box = generate_box(BoxParams{10, 10, 10}, 2.5);
  const CollisionSurface surface(1, box.surface, flatten(box.V));
  // A three-node body A: above the top face, inside the box below the top face, and far away.
  Eigen::VectorXd xa(9);
  xa << 3.3, 4.1, 10.7, 6.2, 6.9, 9.6, 50, 50, 50;
  const std::vector<Index> nodes{0, 1, 2};
  const ProximityParams params{1.0, 0.2};
  const ContactList c = mesh_contacts(xa, nodes, 0, surface, params);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_NEAR(c[0].gap, 0.7 - 0.2, kTol);
  EXPECT_NEAR(c[1].gap, -0.4 - 0.2, kTol);
  for (const ContactPoint& k : c) {
    EXPECT_NEAR((k.normal - Vec3::UnitZ()).norm(), 0.0, kTol);  // from B (the box) toward the node
    EXPECT_NEAR(k.b.fixed_position.z(), 10.0, kTol);
    EXPECT_EQ(k.b.body, 1);
  }
}

TEST(MeshContacts, TreeEqualsBruteForceWithDeepContacts) {
  // The same placements through the cup's wall, now also catching the nodes inside it beyond the alarm.
  const TetMesh cup = generate_cup(CupParams{}, CupParams::default_size);
  const TetMesh box = generate_box(BoxParams{60, 12, 12}, 3.0);
  std::mt19937 rng(12);
  CollisionSurface cup_surface(1, cup.surface, flatten(cup.V));
  const ProximityParams params{0.6, 0.0, 3.0};
  Index deep = 0;
  for (int trial = 0; trial < 4; ++trial) {
    const Vec3 t(-30.0 + 8.0 * trial, -6.0 - 22.0 * (trial % 2), 20.0 + 3.0 * trial);
    const Eigen::VectorXd xa = moved(box.V, Mat3::Identity(), t, 0.3, rng);
    const std::vector<Index> nodes = surface_nodes(box.surface);
    const ContactList fast = mesh_contacts(xa, nodes, 0, cup_surface, params);
    expect_same_contacts(fast, mesh_contacts_brute_force(xa, nodes, 0, cup_surface, params));
    for (const ContactPoint& c : fast) {
      EXPECT_LE(std::abs(c.gap), params.penetration_depth + kTol);
      if (c.gap <= -params.alarm_distance) ++deep;
      EXPECT_NEAR(c.normal.dot(c.a.fixed_position - c.b.fixed_position), c.gap, kTol);
    }
  }
  EXPECT_GT(deep, 5) << "the wall (3 mm) must hold nodes deeper than the alarm for the test to mean anything";
}

TEST(MeshContacts, DeepNodeInsideGetsANegativeGapOnlyWithPenetrationDepth) {
  const TetMesh box = generate_box(BoxParams{10, 10, 10}, 2.5);
  const CollisionSurface surface(1, box.surface, flatten(box.V));
  // 2 mm below the top face (inside), 2 mm above it (outside), and 4.5 mm inside (beyond the depth).
  Eigen::VectorXd xa(9);
  xa << 3.3, 4.1, 8.0, 6.2, 6.9, 12.0, 5.0, 5.0, 5.5;
  const std::vector<Index> nodes{0, 1, 2};
  EXPECT_TRUE(mesh_contacts(xa, nodes, 0, surface, ProximityParams{0.6, 0.0}).empty());
  const ContactList c = mesh_contacts(xa, nodes, 0, surface, ProximityParams{0.6, 0.1, 3.0});
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].a.nodes[0], 0);
  EXPECT_NEAR(c[0].gap, -2.0 - 0.1, kTol);
  EXPECT_NEAR((c[0].normal - Vec3::UnitZ()).norm(), 0.0, kTol);
  EXPECT_THROW((void)mesh_contacts(xa, nodes, 0, surface, ProximityParams{0.6, 0.0, -1.0}), InvalidArgument);
  EXPECT_THROW((void)mesh_contacts(xa, nodes, 0, surface,
                                   ProximityParams{0.6, 0.0, std::numeric_limits<double>::quiet_NaN()}),
               InvalidArgument);
}

TEST(MeshContacts, AlarmDistanceIsStrict) {
  const TetMesh box = generate_box(BoxParams{10, 10, 10}, 5.0);
  const CollisionSurface surface(1, box.surface, flatten(box.V));
  Eigen::VectorXd xa(6);
  xa << 5, 5, 11.0, 5, 5, 10.999;
  const std::vector<Index> nodes{0, 1};
  const ContactList c = mesh_contacts(xa, nodes, 0, surface, ProximityParams{1.0, 0.0});
  ASSERT_EQ(c.size(), 1u);  // at exactly the alarm distance: no contact
  EXPECT_EQ(c[0].a.nodes[0], 1);
}

TEST(MeshContacts, NonFinitePositionsNameBodyAndNode) {
  const TetMesh box = generate_box(BoxParams{10, 10, 10}, 5.0);
  Eigen::VectorXd x = flatten(box.V);
  CollisionSurface surface(4, box.surface, x);
  const std::vector<Index> nodes = surface_nodes(box.surface);
  Eigen::VectorXd bad = x;
  bad(3 * nodes[2] + 1) = std::numeric_limits<double>::quiet_NaN();
  try {
    surface.update(bad);
    FAIL() << "expected NumericalError";
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("body 4 node " + std::to_string(nodes[2])), std::string::npos) << e.what();
  }
  try {
    mesh_contacts(bad, nodes, 2, surface, ProximityParams{});
    FAIL() << "expected NumericalError";
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("body 2 node " + std::to_string(nodes[2])), std::string::npos) << e.what();
  }
  EXPECT_THROW(mesh_contacts(x, nodes, 4, surface, ProximityParams{}), InvalidArgument);  // self-contact
  EXPECT_THROW(mesh_contacts(x, nodes, 0, surface, ProximityParams{1.0, 2.0}), InvalidArgument);
  EXPECT_THROW(surface.update(x.head(6)), InvalidArgument);
}

}  // namespace
}  // namespace collision_mesh_test
}  // namespace softinv
