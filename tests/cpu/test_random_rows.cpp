/// @file test_random_rows.cpp
/// Random constraint rows: sizes, seeding, the sparsity of each row type, fixed DoFs, invariants.

#include <gtest/gtest.h>

#include <set>

#include "core/errors.hpp"
#include "core/mesh_generation.hpp"
#include "core/random_rows.hpp"

namespace softinv {
namespace random_rows_test {
namespace {

// Sums of a few O(1) terms: exact up to a few ulps.
constexpr double kSumTol = 1e-12;

struct Box {
  TetMesh mesh = generate_box(BoxParams{30, 10, 10}, 2.5);
  std::vector<Index> fixed = nodes_below_plane(mesh.V, Vec3::UnitX(), 0.0, 1e-9);
};

SparseRowMatrix rows_of(const Box& box, RandomRowType type, Index m, std::uint64_t seed = 1) {
  const RandomRowType types[] = {type};
  return random_rows(box.mesh, m, seed, box.fixed, types);
}

TEST(RandomRows, SizeAndSeed) {
  const Box box;
  const SparseRowMatrix H = random_rows(box.mesh, 50, 3, box.fixed);
  EXPECT_EQ(H.rows(), 50);
  EXPECT_EQ(H.cols(), box.mesh.num_dofs());
  const SparseRowMatrix same = random_rows(box.mesh, 50, 3, box.fixed);
  const SparseRowMatrix other = random_rows(box.mesh, 50, 4, box.fixed);
  EXPECT_EQ((Eigen::MatrixXd(H) - Eigen::MatrixXd(same)).norm(), 0.0);
  EXPECT_GT((Eigen::MatrixXd(H) - Eigen::MatrixXd(other)).norm(), 0.0);
  for (Index i = 0; i < H.rows(); ++i) EXPECT_GT(H.row(i).nonZeros(), 0) << "row " << i;
}

TEST(RandomRows, NothingOnFixedDofs) {
  const Box box;
  const SparseRowMatrix H = random_rows(box.mesh, 200, 8, box.fixed);
  const std::set<Index> fixed(box.fixed.begin(), box.fixed.end());
  ASSERT_FALSE(fixed.empty());
  for (Index i = 0; i < H.outerSize(); ++i)
    for (SparseRowMatrix::InnerIterator it(H, i); it; ++it) EXPECT_EQ(fixed.count(it.col() / 3), 0u);
}

TEST(RandomRows, NodeEffectorRowsSelectOneDof) {
  const Box box;
  const SparseRowMatrix H = rows_of(box, RandomRowType::NodeEffector, 12);
  for (Index i = 0; i < H.rows(); ++i) {
    ASSERT_EQ(H.row(i).nonZeros(), 1);
    EXPECT_EQ(H.row(i).sum(), 1.0);
    EXPECT_EQ(SparseRowMatrix::InnerIterator(H, i).col() % 3, i % 3);  // rows x, y, z in turn
  }
}

TEST(RandomRows, TetPointRowsAreBarycentric) {
  Box box;
  box.fixed.clear();  // so that no weight is dropped
  const SparseRowMatrix H = rows_of(box, RandomRowType::TetPoint, 12);
  for (Index i = 0; i < H.rows(); ++i) {
    EXPECT_EQ(H.row(i).nonZeros(), 4);
    EXPECT_NEAR(H.row(i).sum(), 1.0, kSumTol);
  }
}

TEST(RandomRows, CableAndPressureRowsSpanSeveralElements) {
  Box box;
  box.fixed.clear();
  const SparseRowMatrix cable = rows_of(box, RandomRowType::Cable, 5);
  const SparseRowMatrix pressure = rows_of(box, RandomRowType::Pressure, 5);
  for (Index i = 0; i < 5; ++i) {
    EXPECT_GT(cable.row(i).nonZeros(), 12);  // more than one tetrahedron's nodes
    EXPECT_GT(pressure.row(i).nonZeros(), 9);  // more than one triangle's nodes
    // A length is invariant under translation: its gradient sums to zero over the nodes, per axis.
    Vec3 sum = Vec3::Zero();
    for (SparseRowMatrix::InnerIterator it(cable, i); it; ++it) sum[it.col() % 3] += it.value();
    EXPECT_LT(sum.norm(), kSumTol);
  }
}

TEST(RandomRows, ContactRowsAreOrthonormalOnATriangle) {
  Box box;
  box.fixed.clear();
  const SparseRowMatrix H = rows_of(box, RandomRowType::Contact, 3);
  std::set<Index> nodes;
  Mat3 dirs = Mat3::Zero();  // row r: Σ over the nodes of the 3 coefficients = direction r (weights sum to 1)
  for (Index r = 0; r < 3; ++r)
    for (SparseRowMatrix::InnerIterator it(H, r); it; ++it) {
      nodes.insert(it.col() / 3);
      dirs(r, it.col() % 3) += it.value();
    }
  EXPECT_EQ(nodes.size(), 3u);
  EXPECT_LT((dirs * dirs.transpose() - Mat3::Identity()).norm(), kSumTol);
}

TEST(RandomRows, BadInput) {
  const Box box;
  EXPECT_THROW(random_rows(box.mesh, -1, 1, box.fixed), InvalidArgument);
  EXPECT_THROW(random_rows(box.mesh, 5, 1, {box.mesh.num_nodes()}), InvalidArgument);
  TetMesh no_surface = box.mesh;
  no_surface.surface.resize(0, 3);
  try {
    random_rows(no_surface, 5, 1, {});
    ADD_FAILURE() << "no exception";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("surface"), std::string::npos) << e.what();
  }
  const RandomRowType volume_only[] = {RandomRowType::TetPoint, RandomRowType::Cable};
  EXPECT_EQ(random_rows(no_surface, 5, 1, {}, volume_only).rows(), 5);
  std::vector<Index> all(static_cast<std::size_t>(box.mesh.num_nodes()));
  for (Index i = 0; i < box.mesh.num_nodes(); ++i) all[static_cast<std::size_t>(i)] = i;
  EXPECT_THROW(random_rows(box.mesh, 5, 1, all), InvalidArgument);
}

}  // namespace
}  // namespace random_rows_test
}  // namespace softinv
