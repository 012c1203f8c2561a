/// ConstraintRows (CSR assembly, duplicates, fixed DoFs, bad input), position effectors (Jacobians against
/// central differences, barycentre rows, target clamp) and contact rows (Jacobians, free values, frames).

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>

#include <Eigen/Geometry>

#include "core/contact_rows.hpp"
#include "core/errors.hpp"
#include "core/mesh_generation.hpp"
#include "core/point_embedding.hpp"
#include "core/position_effector.hpp"
#include "test_constraint_fd.hpp"

namespace softinv {
namespace constraint_rows_test {
namespace {

using test::Positions;
using ::testing::HasSubstr;

constexpr double kEps = std::numeric_limits<double>::epsilon();
// Central differences of functions linear in x are exact but for round-off: each δ is a sum of a few
// products of O(30 mm) coordinates, so its error is ≲ 100 eps · 30 mm, divided by 2h. With h = 1e-3 mm that
// is ≲ 3e-10; the tolerance leaves a factor ~30.
constexpr double kStep = 1e-3;
constexpr double kLinearFdTol = 1e4 * kEps * 30.0 / kStep;

TetMesh small_box() {
  BoxParams p;
  p.lx = 20.0;
  p.ly = 10.0;
  p.lz = 10.0;
  return generate_box(p, 5.0);  // 5 × 3 × 3 nodes
}

TEST(ConstraintRows, SumsDuplicatesSortsColumnsAndMatchesSetFromTriplets) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> dof(0, 29);
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  ConstraintRows rows({30, 12});
  std::vector<Eigen::Triplet<double, int>> reference;
  for (int r = 0; r < 8; ++r) {
    const Index row = rows.add_row(0.5 * r);
    for (int k = 0; k < 20; ++k) {  // 20 entries in 30 columns: duplicates are certain
      const int c = dof(rng);
      const double v = value(rng);
      rows.add_entry(row, 0, c, v);
      reference.emplace_back(r, c, v);
    }
  }
  SparseRowMatrix expected(8, 30);
  expected.setFromTriplets(reference.begin(), reference.end());
  SparseRowMatrix H = rows.jacobian(0);
  ASSERT_EQ(H.rows(), 8);
  ASSERT_EQ(H.cols(), 30);
  EXPECT_EQ(H.nonZeros(), expected.nonZeros());
  // Summation order may differ from Eigen's: a few ulps of the O(1) sums.
  EXPECT_LT((Eigen::MatrixXd(H) - Eigen::MatrixXd(expected)).cwiseAbs().maxCoeff(), 64 * kEps);
  for (Index r = 0; r < H.rows(); ++r)
    for (int k = H.outerIndexPtr()[r] + 1; k < H.outerIndexPtr()[r + 1]; ++k)
      EXPECT_LT(H.innerIndexPtr()[k - 1], H.innerIndexPtr()[k]) << "row " << r;
  // The second body has no entries: an empty (8 × 12) matrix.
  const SparseRowMatrix H1 = rows.jacobian(1);
  EXPECT_EQ(H1.rows(), 8);
  EXPECT_EQ(H1.cols(), 12);
  EXPECT_EQ(H1.nonZeros(), 0);
  EXPECT_EQ(rows.delta(), Eigen::VectorXd::LinSpaced(8, 0.0, 3.5));
}

TEST(ConstraintRows, FixedDofsAreDroppedAndStorageIsReused) {
  ConstraintRows rows({6});
  const Index r0 = rows.add_row(1.0);
  const Index r1 = rows.add_row(2.0);
  for (int j = 0; j < 6; ++j) {
    rows.add_entry(r0, 0, j, 1.0 + j);
    rows.add_entry(r1, 0, 5 - j, -1.0 - j);
  }
  const std::vector<bool> fixed{false, true, false, false, true, false};
  SparseRowMatrix H;
  rows.jacobian(0, fixed, H);
  const Eigen::MatrixXd D(H);
  for (int j = 0; j < 6; ++j) {
    EXPECT_EQ(D(0, j), fixed[static_cast<std::size_t>(j)] ? 0.0 : 1.0 + j);
    EXPECT_EQ(D(1, j), fixed[static_cast<std::size_t>(j)] ? 0.0 : -6.0 + j);
  }
  EXPECT_EQ(H.nonZeros(), 8);  // structurally absent, not stored zeros
  const double* storage = H.valuePtr();
  rows.clear();
  EXPECT_EQ(rows.num_rows(), 0);
  const Index r = rows.add_row(0.0);
  rows.add_entry(r, 0, 3, 4.0);
  rows.jacobian(0, fixed, H);
  EXPECT_EQ(H.valuePtr(), storage);  // a smaller Jacobian fits the previous allocation
  EXPECT_EQ(H.rows(), 1);
  EXPECT_EQ(H.coeff(0, 3), 4.0);
}

TEST(ConstraintRows, BadInputNamesTheCause) {
  ConstraintRows rows({6});
  EXPECT_THROW(rows.add_entry(0, 0, 0, 1.0), InvalidArgument);  // no row yet
  const Index r = rows.add_row(0.0);
  EXPECT_THAT([&] { rows.add_entry(r, 1, 0, 1.0); },
              ::testing::ThrowsMessage<InvalidArgument>(HasSubstr("expected a body in [0, 1), got 1")));
  EXPECT_THAT([&] { rows.add_entry(r, 0, 6, 1.0); },
              ::testing::ThrowsMessage<InvalidArgument>(HasSubstr("in [0, 6), got 6")));
  EXPECT_THROW(rows.add_entry(r, 0, 0, std::numeric_limits<double>::quiet_NaN()), InvalidArgument);
  EXPECT_THROW(rows.add_row(std::numeric_limits<double>::infinity()), InvalidArgument);
  EXPECT_THAT([&] { (void)rows.jacobian(0, std::vector<bool>(5, false)); },
              ::testing::ThrowsMessage<InvalidArgument>(HasSubstr("mask of size 6")));
  EXPECT_THROW(ConstraintRows({-1}), InvalidArgument);
}

TEST(PointEmbedding, ReproducesThePointAndRejectsOutsidePoints) {
  const TetMesh mesh = small_box();
  const Positions rest{test::flat_positions(mesh)};
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 50; ++k) {
    const Vec3 p(20.0 * u(rng), 10.0 * u(rng), 10.0 * u(rng));
    const BodyPoint bp = embed_point(mesh, p, 0, "test point");
    double sum = 0.0;
    for (double w : bp.weights) {
      EXPECT_GE(w, -1e-9);
      sum += w;
    }
    EXPECT_NEAR(sum, 1.0, 16 * kEps);
    EXPECT_LT((point_position(bp, rest) - p).norm(), 1e3 * kEps * 20.0);  // a 3 × 3 solve at O(20) mm
  }
  EXPECT_FALSE(try_embed_point(mesh, Vec3(25.0, 5.0, 5.0)).has_value());
  // 0.3 mm beyond the face x = 20: rejected by default and with max_outside 0.2, embedded with 0.5 with
  // extrapolated weights that still reproduce the point (barycentric coordinates are affine).
  const Vec3 outside(20.3, 5.5, 4.5);
  EXPECT_FALSE(try_embed_point(mesh, outside).has_value());
  EXPECT_FALSE(try_embed_point(mesh, outside, 0, 0.2).has_value());
  const auto near = try_embed_point(mesh, outside, 0, 0.5);
  ASSERT_TRUE(near.has_value());
  EXPECT_LT(*std::min_element(near->weights.begin(), near->weights.end()), 0.0);
  EXPECT_LT((point_position(*near, rest) - outside).norm(), 1e3 * kEps * 20.0);
  EXPECT_THAT([&] { embed_point(mesh, Vec3(25.0, 5.0, 5.0), 0, "effector 2"); },
              ::testing::ThrowsMessage<InvalidArgument>(HasSubstr("effector 2: expected a point inside the mesh")));
}

TEST(PositionEffector, JacobiansMatchCentralDifferences) {
  const TetMesh mesh = small_box();
  const Positions x{test::perturbed(test::flat_positions(mesh), 0.5, 11)};
  std::vector<PositionEffector> effectors{
      PositionEffector::at_node(0, 7), PositionEffector::at_point(embed_point(mesh, Vec3(12.3, 4.1, 6.6), 0, "p")),
      PositionEffector::at_centre(0, mesh.num_nodes()), PositionEffector::at_barycentre(0, {1, 5, 9, 30})};
  effectors[1].set_axes({true, false, true});
  effectors[2].set_weights(Vec3(2.0, 0.5, 1.0));
  effectors[3].set_target(Vec3(1.0, 2.0, 3.0));
  ConstraintRows rows({mesh.num_dofs()});
  for (const auto& e : effectors) e.add_rows(x, rows);
  EXPECT_EQ(rows.num_rows(), 3 + 2 + 3 + 3);
  const auto delta = [&](const Positions& y) {
    ConstraintRows r({mesh.num_dofs()});
    for (const auto& e : effectors) e.add_rows(y, r);
    return Eigen::VectorXd(r.delta());
  };
  EXPECT_LT(test::max_fd_error(delta, x, rows, kStep), kLinearFdTol);
}

TEST(PositionEffector, BarycentreRowsSumToTheirWeightAndGiveTheCentroid) {
  const TetMesh mesh = small_box();
  const Positions x{test::perturbed(test::flat_positions(mesh), 0.5, 12)};
  PositionEffector centre = PositionEffector::at_centre(0, mesh.num_nodes());
  centre.set_weights(Vec3(1.0, 2.0, 3.0));
  ConstraintRows rows({mesh.num_dofs()});
  centre.add_rows(x, rows);
  const SparseRowMatrix H = rows.jacobian(0);
  Vec3 centroid = Vec3::Zero();
  for (Index i = 0; i < mesh.num_nodes(); ++i) centroid += x[0].segment<3>(3 * i) / double(mesh.num_nodes());
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(H.row(k).nonZeros(), mesh.num_nodes());  // one entry per node, on DoF 3i + k only
    EXPECT_NEAR(H.row(k).sum(), k + 1.0, 64 * kEps);   // N weights 1/N, times the row weight
    // H x = w · centroid, and δ_free = w · (centroid − target) with target 0.
    EXPECT_NEAR(H.row(k).dot(x[0]), (k + 1.0) * centroid[k], 1e3 * kEps * 20.0);
    EXPECT_NEAR(rows.delta(k), (k + 1.0) * centroid[k], 1e3 * kEps * 20.0);
  }
  EXPECT_LT((centre.position(x) - centroid).norm(), 1e3 * kEps * 20.0);
}

TEST(PositionEffector, TargetShiftIsClampedPerAxis) {
  const Positions x{(Eigen::VectorXd(3) << 1.0, 2.0, 3.0).finished()};
  PositionEffector e = PositionEffector::at_node(0, 0);
  e.set_target(Vec3(11.0, 0.0, 3.5));  // offsets t − p = (10, −2, 0.5)
  e.set_max_target_shift(5.0);
  ConstraintRows rows({3});
  e.add_rows(x, rows);
  // δ_free = p − t_eff, t_eff = p + clamp(t − p, −5, 5) = p + (5, −2, 0.5): only x is clamped.
  EXPECT_EQ(rows.delta(), Vec3(-5.0, 2.0, -0.5));
  EXPECT_EQ(e.effective_target(x), Vec3(6.0, 0.0, 3.5));
  e.set_max_target_shift(std::numeric_limits<double>::infinity());
  EXPECT_EQ(e.effective_target(x), e.target());
  EXPECT_THROW(e.set_max_target_shift(0.0), InvalidArgument);
  EXPECT_THROW(e.set_axes({false, false, false}), InvalidArgument);
  EXPECT_THROW(e.set_weights(Vec3(1.0, 0.0, 1.0)), InvalidArgument);
}

TEST(PositionEffector, BadInputNamesTheCause) {
  EXPECT_THAT([] { PositionEffector::at_barycentre(2, {}); },
              ::testing::ThrowsMessage<InvalidArgument>(HasSubstr("body 2): expected a non-empty node set")));
  EXPECT_THROW(PositionEffector(0, {1, 2}, {0.5}), InvalidArgument);
  EXPECT_THROW(PositionEffector::at_node(0, -1), InvalidArgument);
  const Positions x{Eigen::VectorXd::Zero(6)};
  ConstraintRows rows({6});
  EXPECT_THAT([&] { PositionEffector::at_node(0, 2).add_rows(x, rows); },
              ::testing::ThrowsMessage<InvalidArgument>(HasSubstr("expected a node of body 0 in [0, 2), got 2")));
}

/// Two boxes (bodies 0 and 1), a rigid fingertip (body 2, 3 DoFs) and a fixed plane (body −1).
struct ContactScene {
  TetMesh a = small_box();
  TetMesh b = small_box();
  Positions x;
  ContactList contacts;

  ContactScene() {
    x = {test::perturbed(test::flat_positions(a), 0.5, 21),
         test::perturbed(test::flat_positions(b), 0.5, 22),
         Eigen::Vector3d(3.0, -2.0, 12.0)};
    const auto frame = [](ContactPoint& c, const Vec3& n) {
      c.normal = n.normalized();
      c.tangent1 = c.normal.unitOrthogonal();
      c.tangent2 = c.normal.cross(c.tangent1);
    };
    ContactPoint c;  // barycentric on a surface triangle of body 0 against a node of body 1
    c.a.body = 0;
    for (int k = 0; k < 3; ++k) c.a.nodes[static_cast<std::size_t>(k)] = a.surface(4, k);
    c.a.weights = {0.2, 0.3, 0.5, 0.0};
    c.b = node_point(1, 17);
    frame(c, Vec3(0.3, -0.2, 1.0));
    contacts.push_back(c);
    c.a = node_point(0, 40);  // a node of body 0 against a fixed plane point
    c.b = BodyPoint{};
    c.b.fixed_position = Vec3(1.0, 2.0, -0.5);
    frame(c, Vec3(0.0, 0.0, 1.0));
    c.gap_offset = -0.25;  // a contact distance of 0.25 mm
    contacts.push_back(c);
    c.gap_offset = 0.0;
    c.a = embed_point(a, Vec3(4.0, 3.0, 9.0), 0, "contact");  // against the fingertip's position
    c.b = node_point(2, 0);
    frame(c, Vec3(-1.0, 0.5, 0.2));
    contacts.push_back(c);
  }
  [[nodiscard]] std::vector<Index> dofs() const { return test::dof_counts(x); }
};

TEST(ContactRows, JacobiansMatchCentralDifferencesOfTheGaps) {
  const ContactScene s;
  const Positions anchor = {test::perturbed(s.x[0], 0.2, 31), test::perturbed(s.x[1], 0.2, 32),
                            test::perturbed(s.x[2], 0.2, 33)};
  ConstraintRows rows(s.dofs());
  add_contact_rows(s.contacts, s.x, anchor, rows);
  ASSERT_EQ(rows.num_rows(), 9);
  const auto delta = [&](const Positions& y) {
    Eigen::VectorXd d(9);
    for (std::size_t i = 0; i < s.contacts.size(); ++i)
      d.segment<3>(3 * static_cast<Index>(i)) = contact_gaps(s.contacts[i], y, anchor);
    return d;
  };
  EXPECT_EQ(rows.delta(), delta(s.x));  // the same computation
  EXPECT_LT(test::max_fd_error(delta, s.x, rows, kStep), kLinearFdTol);
  // The fingertip (point b of contact 2, weight 1) gets −(n, t1, t2) in rows 6..8 and nothing else; the
  // plane of contact 1 has no DoFs, so rows 3..5 touch body 0 only.
  const Eigen::MatrixXd H2(rows.jacobian(2));
  Mat3 frame;
  frame << s.contacts[2].normal.transpose(), s.contacts[2].tangent1.transpose(), s.contacts[2].tangent2.transpose();
  EXPECT_EQ(H2.bottomRows(3), -frame);
  EXPECT_EQ(H2.topRows(6).cwiseAbs().sum(), 0.0);
  EXPECT_EQ(rows.jacobian(1).middleRows(3, 3).nonZeros(), 0);
}

TEST(ContactRows, WithoutAnchorTangentsStartAtZeroAndNormalIsTheGap) {
  const ContactScene s;
  ConstraintRows rows(s.dofs());
  add_contact_rows(s.contacts, s.x, rows);
  for (std::size_t i = 0; i < s.contacts.size(); ++i) {
    const ContactPoint& c = s.contacts[i];
    const Index r = 3 * static_cast<Index>(i);
    const double gap = c.normal.dot(point_position(c.a, s.x) - point_position(c.b, s.x)) + c.gap_offset;
    EXPECT_EQ(rows.delta(r), gap);
    EXPECT_EQ(rows.delta(r + 1), 0.0);
    EXPECT_EQ(rows.delta(r + 2), 0.0);
    EXPECT_EQ(contact_gaps(c, s.x, s.x), Vec3(gap, 0.0, 0.0));
  }
  // Normal row of the plane contact: +n on the node's DoFs; tangent rows: ±t, opposite signs on a and b.
  const SparseRowMatrix H0 = rows.jacobian(0);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(H0.coeff(3, 3 * 40 + k), s.contacts[1].normal[k]);
  EXPECT_EQ(rows.jacobian(1).coeff(1, 3 * 17), -s.contacts[0].tangent1.x());
}

TEST(ContactRows, BadFrameNamesTheContact) {
  ContactScene s;
  s.contacts[2].tangent1 = s.contacts[2].normal;
  ConstraintRows rows(s.dofs());
  EXPECT_THAT([&] { add_contact_rows(s.contacts, s.x, rows); },
              ::testing::ThrowsMessage<InvalidArgument>(HasSubstr("orthonormal frame (n, t1, t2 = n × t1) for contact 2")));
}

}  // namespace
}  // namespace constraint_rows_test
}  // namespace softinv
