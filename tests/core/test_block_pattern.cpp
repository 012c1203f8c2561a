/// @file test_block_pattern.cpp
/// BlockPattern's coloured element-by-element assembly against a plain sequential triplet sum.

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <random>
#include <set>

#include "core/block_pattern.hpp"
#include "core/mesh_generation.hpp"

namespace softinv {
namespace block_pattern_test {
namespace {

using Mat12 = Eigen::Matrix<double, 12, 12>;

// Each entry of M is a sum of at most #tets-around-a-node element entries in another order than the
// reference's: a few eps relative to the largest entry (the random entries are in [−1, 1]).
constexpr double kSumTol = 1e-13;

/// A 40 × 12 × 10 mm box of edge 2.5 mm (several hundred tets, many blocks).
TetMesh test_box() {
  BoxParams p;
  p.lx = 40.0;
  p.ly = 12.0;
  p.lz = 10.0;
  return generate_box(p, 2.5);
}

/// The pattern's blocks are race-free by colour, and its assembly is the triplet sum, the same on one thread.
void expect_coloured_assembly_is_the_triplet_sum(const TetMesh& mesh, const BlockPattern& pattern) {
  // Blocks: every tet in exactly one; colours: no two blocks of one colour share a node (the parallel
  // adds' race freedom; a block's own tets run in order on one thread).
  std::vector<int> block_of(static_cast<std::size_t>(mesh.num_tets()), -1);
  for (std::size_t c = 0; c < pattern.colours().size(); ++c) {
    std::vector<int> owner(static_cast<std::size_t>(mesh.num_nodes()), -1);  // the colour's block at a node
    for (int b : pattern.colours()[c]) {
      EXPECT_LE(pattern.block(b).size(), static_cast<std::size_t>(BlockPattern::kBlockTets));
      for (int e : pattern.block(b)) {
        EXPECT_EQ(block_of[static_cast<std::size_t>(e)], -1) << "tet " << e << " in two blocks";
        block_of[static_cast<std::size_t>(e)] = b;
        for (int a = 0; a < 4; ++a) {
          int& o = owner[static_cast<std::size_t>(mesh.T(e, a))];
          EXPECT_TRUE(o == -1 || o == b)
              << "colour " << c << ": blocks " << o << " and " << b << " share node " << mesh.T(e, a);
          o = b;
        }
      }
    }
  }
  for (int b : block_of) EXPECT_GE(b, 0);
  EXPECT_GT(pattern.colours().size(), 1U);

  std::vector<int> seen(static_cast<std::size_t>(mesh.num_tets()), 0);
  SparseMatrix M = pattern.zero_matrix();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Mat12> Ke(static_cast<std::size_t>(mesh.num_tets()));
  for (Mat12& K : Ke) K = Mat12::NullaryExpr([&] { return u(rng); });
  std::vector<Eigen::Triplet<double>> triplets;
  for (Index e = 0; e < mesh.num_tets(); ++e)
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b)
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c)
            triplets.emplace_back(3 * mesh.T(e, a) + r, 3 * mesh.T(e, b) + c,
                                  Ke[static_cast<std::size_t>(e)](3 * a + r, 3 * b + c));
  SparseMatrix expected(M.rows(), M.cols());
  expected.setFromTriplets(triplets.begin(), triplets.end());

  pattern.assemble_elements(
      [&](Index e) -> const Mat12& {
#pragma omp atomic
        ++seen[static_cast<std::size_t>(e)];
        return Ke[static_cast<std::size_t>(e)];
      },
      M);
  for (int s : seen) EXPECT_EQ(s, 1);  // each element matrix asked for once
  EXPECT_LT((Eigen::MatrixXd(M) - Eigen::MatrixXd(expected)).lpNorm<Eigen::Infinity>(), kSumTol);

  // Refilling overwrites: a second assembly of the same matrices gives the same values, and so does one on a
  // single thread (each entry's sum runs colour by colour, block by block, whatever the threads).
  const SparseMatrix first = M;
  pattern.assemble(Ke, M);
  EXPECT_EQ((Eigen::MatrixXd(M) - Eigen::MatrixXd(first)).norm(), 0.0);
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  pattern.assemble(Ke, M);
  omp_set_num_threads(threads);
  EXPECT_EQ((Eigen::MatrixXd(M) - Eigen::MatrixXd(first)).norm(), 0.0);
}

TEST(BlockPattern, ColouredAssemblyIsTheTripletSum) {
  const TetMesh mesh = test_box();
  ASSERT_GT(mesh.num_tets(), 500);
  expect_coloured_assembly_is_the_triplet_sum(mesh, BlockPattern(mesh.T, mesh.V));
}

/// The same mesh with its nodes numbered at random (as far from spatial as it gets): the blocks, in the
/// Morton order of the tets' centroids, and their colours are the same as with the box's own numbering,
/// and the assembly is still race-free and exact.
TEST(BlockPattern, MortonBlocksAreRaceFreeWhateverTheNodeNumbering) {
  TetMesh mesh = test_box();
  const BlockPattern original(mesh.T, mesh.V);
  std::vector<int> perm(static_cast<std::size_t>(mesh.num_nodes()));
  for (std::size_t i = 0; i < perm.size(); ++i) perm[i] = static_cast<int>(i);
  std::shuffle(perm.begin(), perm.end(), std::mt19937(3));
  Eigen::MatrixX3d V(mesh.V.rows(), 3);
  for (Index i = 0; i < mesh.num_nodes(); ++i) V.row(perm[static_cast<std::size_t>(i)]) = mesh.V.row(i);
  for (Index e = 0; e < mesh.num_tets(); ++e)
    for (int a = 0; a < 4; ++a) mesh.T(e, a) = perm[static_cast<std::size_t>(mesh.T(e, a))];
  mesh.V = V;
  const BlockPattern renumbered(mesh.T, mesh.V);
  expect_coloured_assembly_is_the_triplet_sum(mesh, renumbered);
  EXPECT_EQ(renumbered.colours(), original.colours());
  std::size_t blocks = 0;
  for (const auto& colour : original.colours()) blocks += colour.size();
  for (std::size_t b = 0; b < blocks; ++b) {
    const auto got = renumbered.block(static_cast<int>(b)), expected = original.block(static_cast<int>(b));
    EXPECT_TRUE(std::equal(got.begin(), got.end(), expected.begin(), expected.end())) << "block " << b;
  }
}

}  // namespace
}  // namespace block_pattern_test
}  // namespace softinv
