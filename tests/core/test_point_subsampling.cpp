/// @file test_point_subsampling.cpp
/// subsample_nodes: on seeded random points and a generated cup's surface, the kept nodes are pairwise at
/// least the spacing apart and every node left out is closer than the spacing to a kept one (checked by brute
/// force over all pairs); spacing 0 keeps everything; the input order decides; bad input.

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>

#include "core/collision_surface.hpp"
#include "core/errors.hpp"
#include "core/mesh_generation.hpp"
#include "core/point_subsampling.hpp"

namespace softinv {
namespace point_subsampling_test {
namespace {

/// Brute-force check of the two properties; returns the number of violations.
int violations(const Eigen::MatrixX3d& V, const std::vector<Index>& nodes, const std::vector<Index>& kept,
               double spacing) {
  int bad = 0;
  for (std::size_t a = 0; a < kept.size(); ++a) {
    for (std::size_t b = a + 1; b < kept.size(); ++b) {
      if ((V.row(kept[a]) - V.row(kept[b])).norm() < spacing) ++bad;
    }
  }
  for (const Index i : nodes) {
    double nearest = std::numeric_limits<double>::infinity();
    for (const Index k : kept) nearest = std::min(nearest, (V.row(i) - V.row(k)).norm());
    if (!(nearest < spacing) && std::find(kept.begin(), kept.end(), i) == kept.end()) ++bad;
  }
  return bad;
}

TEST(PointSubsampling, KeptNodesAreSpacedAndCoverRandomPoints) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-20.0, 20.0);  // includes negative coordinates (cells below 0)
  Eigen::MatrixX3d V(2000, 3);
  for (Index i = 0; i < V.rows(); ++i) V.row(i) = Eigen::RowVector3d(u(rng), u(rng), 0.2 * u(rng));
  std::vector<Index> nodes;
  for (Index i = 0; i < V.rows(); i += 2) nodes.push_back(i);  // a subset: the others must be ignored
  for (const double spacing : {0.5, 2.0, 7.0}) {
    const std::vector<Index> kept = subsample_nodes(V, nodes, spacing);
    EXPECT_EQ(violations(V, nodes, kept, spacing), 0) << "spacing " << spacing;
    EXPECT_LT(kept.size(), nodes.size()) << "spacing " << spacing;
    EXPECT_TRUE(std::is_sorted(kept.begin(), kept.end()));  // the input's order is kept
    for (const Index k : kept) EXPECT_EQ(k % 2, 0);
  }
}

TEST(PointSubsampling, CupSurfaceAtTwiceTheSpacingKeepsFewerNodesThatCoverIt) {
  const TetMesh cup = generate_cup(CupParams{}, 3.0);
  const std::vector<Index> nodes = surface_nodes(cup.surface);
  const std::vector<Index> kept = subsample_nodes(cup.V, nodes, 6.0);
  EXPECT_EQ(violations(cup.V, nodes, kept, 6.0), 0);
  EXPECT_LT(kept.size(), nodes.size() / 2);
}

TEST(PointSubsampling, ZeroSpacingKeepsEveryNodeAndFirstNodeIsAlwaysKept) {
  Eigen::MatrixX3d V(3, 3);
  V << 0, 0, 0, 0.5, 0, 0, 3, 0, 0;
  const std::vector<Index> all{2, 0, 1};
  EXPECT_EQ(subsample_nodes(V, all, 0.0), all);
  EXPECT_EQ(subsample_nodes(V, all, 1.0), (std::vector<Index>{2, 0}));  // 1 is within 1 mm of 0
  EXPECT_EQ(subsample_nodes(V, std::vector<Index>{1, 0, 2}, 1.0), (std::vector<Index>{1, 2}));
  EXPECT_TRUE(subsample_nodes(V, std::vector<Index>{}, 1.0).empty());
}

TEST(PointSubsampling, BadInputIsRejected) {
  Eigen::MatrixX3d V = Eigen::MatrixX3d::Zero(2, 3);
  const std::vector<Index> nodes{0, 1};
  EXPECT_THROW(subsample_nodes(V, nodes, -1.0), InvalidArgument);
  EXPECT_THROW(subsample_nodes(V, nodes, std::numeric_limits<double>::quiet_NaN()), InvalidArgument);
  EXPECT_THROW(subsample_nodes(V, std::vector<Index>{0, 2}, 1.0), InvalidArgument);
  V(1, 0) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(subsample_nodes(V, nodes, 1.0), InvalidArgument);
}

}  // namespace
}  // namespace point_subsampling_test
}  // namespace softinv
