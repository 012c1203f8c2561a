/// @file test_collision_frame.cpp
/// Contact frames: orthonormal and right-handed for any normal, deterministic, and carried between steps
/// (no jump where the default rule switches axis, no spin while a node slides to a neighbouring triangle).

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "core/collision_mesh.hpp"
#include "core/collision_plane.hpp"
#include "core/contact_frame.hpp"
#include "core/mesh_generation.hpp"

namespace softinv {
namespace collision_frame_test {
namespace {

/// Unit vectors and cross products of unit vectors: a few eps of round-off.
constexpr double kTol = 1e-14 * 100;

void expect_frame(const ContactPoint& c) {
  EXPECT_NEAR(c.tangent1.norm(), 1.0, kTol);
  EXPECT_NEAR(c.tangent2.norm(), 1.0, kTol);
  EXPECT_NEAR(c.tangent1.dot(c.normal), 0.0, kTol);
  EXPECT_NEAR(c.tangent2.dot(c.normal), 0.0, kTol);
  EXPECT_NEAR(c.tangent1.dot(c.tangent2), 0.0, kTol);
  EXPECT_NEAR((c.tangent1.cross(c.tangent2) - c.normal).norm(), 0.0, kTol);  // (t1, t2, n) right-handed
  EXPECT_NEAR((c.normal.cross(c.tangent1) - c.tangent2).norm(), 0.0, kTol);  // t2 = n × t1
}

ContactPoint node_contact(Index node, const Vec3& n) {
  ContactPoint c;
  c.a.body = 0;
  c.a.nodes = {node, -1, -1, -1};
  c.normal = n.normalized();
  return c;
}

TEST(ContactFrame, DefaultRuleIsOrthonormalRightHandedAndDeterministic) {
  std::mt19937 rng(13);
  std::normal_distribution<double> g;
  for (int k = 0; k < 200; ++k) {
    ContactPoint c = node_contact(0, Vec3(g(rng), g(rng), g(rng)));
    set_default_tangents(c);
    expect_frame(c);
    ContactPoint again = c;
    set_default_tangents(again);
    EXPECT_EQ(again.tangent1, c.tangent1);
  }
  for (int axis = 0; axis < 3; ++axis) {
    ContactPoint c = node_contact(0, -Vec3::Unit(axis));
    set_default_tangents(c);
    expect_frame(c);
  }
}

TEST(ContactFrame, CarriedFrameDoesNotJumpWhereTheRuleSwitchesAxis) {
  // n = normalize(0.1, s, 1) with s from 0.09 to 0.11: the least aligned axis switches from y to x at
  // s = 0.1, where the default t1 turns by ~90°. Carried, t1 moves only as much as n does.
  ContactTracker tracker;
  Vec3 previous_t1 = Vec3::Zero();
  Vec3 previous_n = Vec3::Zero();
  for (int step = 0; step <= 20; ++step) {
    const double s = 0.09 + 0.001 * step;
    const ContactList& c = tracker.track({node_contact(3, Vec3(0.1, s, 1.0))});
    ASSERT_EQ(c.size(), 1u);
    expect_frame(c[0]);
    if (step > 0) {
      // Re-projection moves t1 by at most the normal's rotation (plus round-off).
      EXPECT_LE((c[0].tangent1 - previous_t1).norm(), (c[0].normal - previous_n).norm() + kTol);
    }
    previous_t1 = c[0].tangent1;
    previous_n = c[0].normal;
  }
  ContactPoint fresh = node_contact(3, previous_n);
  set_default_tangents(fresh);
  EXPECT_GT((fresh.tangent1 - previous_t1).norm(), 0.5) << "the default rule must have switched axis";
}

TEST(ContactFrame, DifferentContactsAndFlippedNormalsAreNotCarried) {
  ContactList previous{node_contact(1, Vec3::UnitZ())};
  previous[0].tangent1 = Vec3(1, 1, 0).normalized();
  previous[0].tangent2 = previous[0].normal.cross(previous[0].tangent1);
  ContactList current{node_contact(2, Vec3::UnitZ()), node_contact(1, -Vec3::UnitZ()), node_contact(1, Vec3::UnitZ())};
  carry_tangent_frames(current, previous);
  ContactPoint fresh = node_contact(2, Vec3::UnitZ());
  set_default_tangents(fresh);
  EXPECT_EQ(current[0].tangent1, fresh.tangent1);  // another node
  EXPECT_LT(std::abs(current[1].tangent1.dot(previous[0].tangent1)), 1.0 - 1e-3);  // normal flipped
  EXPECT_NEAR((current[2].tangent1 - previous[0].tangent1).norm(), 0.0, kTol);  // the same contact
}

TEST(ContactFrame, NodeSlidingAcrossTrianglesKeepsItsBasis) {
  const TetMesh box = generate_box(BoxParams{20, 20, 5}, 2.5);
  Eigen::VectorXd xb(box.num_dofs());
  for (Index i = 0; i < box.num_nodes(); ++i) xb.segment<3>(3 * i) = box.V.row(i).transpose();
  const CollisionSurface surface(1, box.surface, xb);
  const std::vector<Index> node{0};
  ContactTracker tracker;
  Index triangle_changes = 0;
  std::array<Index, 4> last_triangle{-1, -1, -1, -1};
  Vec3 first_t1 = Vec3::Zero();
  for (int step = 0; step < 40; ++step) {
    Eigen::VectorXd xa(3);
    xa << 1.1 + 0.4 * step, 3.7 + 0.2 * step, 5.3;  // slides over the top face, 0.3 mm above it
    ContactList c = mesh_contacts(xa, node, 0, surface, ProximityParams{1.0, 0.0});
    ASSERT_EQ(c.size(), 1u);
    const ContactList& tracked = tracker.track(std::move(c));
    if (step == 0) first_t1 = tracked[0].tangent1;  // no history yet: the default rule
    expect_frame(tracked[0]);
    EXPECT_NEAR((tracked[0].tangent1 - first_t1).norm(), 0.0, kTol) << "step " << step;
    if (tracked[0].b.nodes != last_triangle) ++triangle_changes;
    last_triangle = tracked[0].b.nodes;
  }
  EXPECT_GT(triangle_changes, 5) << "the node must cross several triangles for the test to mean anything";
}

TEST(ContactFrame, StableWhenThePlaneTiltsSlightly) {
  const TetMesh box = generate_box(BoxParams{10, 10, 10}, 5.0);
  Eigen::VectorXd x(box.num_dofs());
  for (Index i = 0; i < box.num_nodes(); ++i) x.segment<3>(3 * i) = box.V.row(i).transpose();
  const std::vector<Index> nodes = surface_nodes(box.surface);
  ContactTracker tracker;
  ContactList last;
  for (int step = 0; step < 10; ++step) {
    const PlaneObstacle plane = tilted_plane(Vec3(0, 0, -0.2), Vec3::UnitZ(), Vec3(1, 1, 0), 1e-3 * step);
    const ContactList& c = tracker.track(plane_contacts(x, nodes, 0, plane, ProximityParams{1.0, 0.0}));
    ASSERT_EQ(c.size(), 9u);
    for (std::size_t k = 0; k < c.size(); ++k) {
      expect_frame(c[k]);
      if (step > 0) {
        EXPECT_LE((c[k].tangent1 - last[k].tangent1).norm(), 1e-3 + kTol);  // ≤ the tilt step
      }
    }
    last = c;
  }
}

}  // namespace
}  // namespace collision_frame_test
}  // namespace softinv
