/// @file test_collision_plane.cpp
/// Plane against nodes: a box resting on the circular robot's 10° slope (contact count and gaps analytic),
/// alarm versus contact distance, bad input.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/collision_plane.hpp"
#include "core/collision_surface.hpp"
#include "core/errors.hpp"
#include "core/mesh_generation.hpp"

namespace softinv {
namespace collision_plane_test {
namespace {

/// Coordinates are O(10) mm; a rotation and a dot product carry a few eps of relative round-off.
constexpr double kTol = 1e-12 * 1e3;
const double kSlope = 10.0 * std::numbers::pi / 180.0;

/// The box's positions rotated by R and lifted by `offset` along R·z.
Eigen::VectorXd placed(const TetMesh& box, const Mat3& R, double offset) {
  Eigen::VectorXd x(box.num_dofs());
  for (Index i = 0; i < box.num_nodes(); ++i) {
    x.segment<3>(3 * i) = R * (box.V.row(i).transpose() + Vec3(0, 0, offset));
  }
  return x;
}

TEST(PlaneContacts, BoxOnTheTenDegreeSlope) {
  const TetMesh box = generate_box(BoxParams{20, 10, 5}, 2.5);  // 9 × 5 nodes on the bottom face
  const PlaneObstacle slope = tilted_plane(Vec3::Zero(), Vec3::UnitZ(), Vec3::UnitX(), kSlope);
  const Mat3 R = Eigen::AngleAxisd(kSlope, Vec3::UnitX()).toRotationMatrix();
  const std::vector<Index> nodes = surface_nodes(box.surface);
  const ProximityParams params{1.0, 0.1};
  for (const double offset : {0.3, 0.0, -0.4}) {  // above, touching, interpenetrating
    const ContactList c = plane_contacts(placed(box, R, offset), nodes, 2, slope, params);
    ASSERT_EQ(c.size(), 45u) << "offset " << offset;
    for (const ContactPoint& k : c) {
      EXPECT_NEAR(k.gap, offset - params.contact_distance, kTol);
      EXPECT_NEAR((k.normal - R.col(2)).norm(), 0.0, kTol);
      // b is on the plane moved out by the contact distance: the contact rows' n·(p_a − p_b) is the gap.
      EXPECT_NEAR(k.normal.dot(k.b.fixed_position), params.contact_distance, kTol);
      EXPECT_NEAR(k.normal.dot(k.a.fixed_position - k.b.fixed_position), k.gap, kTol);
      EXPECT_EQ(k.a.body, 2);
      EXPECT_EQ(k.b.body, -1);
      EXPECT_NEAR(box.V(k.a.nodes[0], 2), 0.0, kTol);  // only bottom-face nodes
    }
  }
  // The next layer of nodes is 2.5 mm up: a 3 mm alarm distance also catches its surface nodes, the ring
  // of the 9 × 5 grid (2·9 + 2·3 = 24), not its interior.
  EXPECT_EQ(plane_contacts(placed(box, R, 0.3), nodes, 2, slope, ProximityParams{3.0, 0.0}).size(), 45u + 24u);
}

TEST(PlaneContacts, AlarmIsStrictAndGapSubtractsContactDistance) {
  Eigen::VectorXd x(9);
  x << 0, 0, 1.0, 0, 0, 0.999, 0, 0, -2.0;
  const std::vector<Index> nodes{0, 1, 2};
  const ContactList c = plane_contacts(x, nodes, 0, PlaneObstacle{Vec3::Zero(), Vec3(0, 0, 3)},
                                       ProximityParams{1.0, 0.25});
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0].a.nodes[0], 1);
  EXPECT_NEAR(c[0].gap, 0.999 - 0.25, kTol);
  EXPECT_NEAR(c[1].gap, -2.25, kTol);  // deep below the plane: a plane has no far side
}

TEST(PlaneContacts, BadInput) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(12);
  x(3 * 2 + 2) = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Index> nodes{0, 1, 2, 3};
  try {
    plane_contacts(x, nodes, 5, PlaneObstacle{}, ProximityParams{});
    FAIL() << "expected NumericalError";
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("body 5 node 2"), std::string::npos) << e.what();
  }
  x(8) = 0;
  EXPECT_THROW(plane_contacts(x, nodes, 0, PlaneObstacle{Vec3::Zero(), Vec3::Zero()}, ProximityParams{}),
               InvalidArgument);
  EXPECT_THROW(plane_contacts(x, nodes, 0, PlaneObstacle{}, ProximityParams{-1, 0}), InvalidArgument);
  const std::vector<Index> out_of_range{4};
  EXPECT_THROW(plane_contacts(x, out_of_range, 0, PlaneObstacle{}, ProximityParams{}), InvalidArgument);
  EXPECT_THROW(plane_contacts(x.head(7), nodes, 0, PlaneObstacle{}, ProximityParams{}), InvalidArgument);
}

}  // namespace
}  // namespace collision_plane_test
}  // namespace softinv

namespace softinv {
namespace collision_plane_depth_test {
namespace {

TEST(PlaneDepth, DeepestNodeBelowATiltedPlane) {
  // The plane through (0, 0, 1) with normal (0, 0, 2) (not unit): of the nodes at z = 3, 0.5 and −1.5, two
  // are below, 0.5 and 2.5 mm; then planes x = −1 (every node on the free side) and x = 1.5 (x = 0 is 1.5
  // below).
  Eigen::VectorXd x(9);
  x << 0, 0, 3, 1, 1, 0.5, 2, 2, -1.5;
  EXPECT_DOUBLE_EQ(depth_below_plane(x, PlaneObstacle{Vec3(0, 0, 1), Vec3(0, 0, 2)}), 2.5);
  EXPECT_DOUBLE_EQ(depth_below_plane(x, PlaneObstacle{Vec3(-1, 0, 0), Vec3(1, 0, 0)}),
                   0.0);  // all on the free side
  EXPECT_DOUBLE_EQ(depth_below_plane(x, PlaneObstacle{Vec3(1.5, 0, 0), Vec3(1, 0, 0)}), 1.5);
}

}  // namespace
}  // namespace collision_plane_depth_test
}  // namespace softinv
