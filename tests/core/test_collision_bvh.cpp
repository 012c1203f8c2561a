/// @file test_collision_bvh.cpp
/// The AABB tree: ball queries return every primitive whose box is within the radius (against brute force)
/// on random boxes, before and after a refit to moved boxes; the root bounds everything; bad input.

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "core/bvh.hpp"
#include "core/errors.hpp"

namespace softinv {
namespace collision_bvh_test {
namespace {

std::vector<AabbTree::Box> random_boxes(std::mt19937& rng, int n, double spread) {
  std::uniform_real_distribution<double> centre(-spread, spread);
  std::uniform_real_distribution<double> size(0.0, 2.0);
  std::vector<AabbTree::Box> boxes;
  for (int i = 0; i < n; ++i) {
    const Vec3 c(centre(rng), centre(rng), centre(rng));
    const Vec3 half(size(rng), size(rng), size(rng));
    boxes.emplace_back(c - half, c + half);
  }
  return boxes;
}

/// Every box within the radius is reported exactly once; reported ones are in range.
void expect_query_covers(const AabbTree& tree, const std::vector<AabbTree::Box>& boxes, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-25.0, 25.0);
  for (int q = 0; q < 200; ++q) {
    const Vec3 p(u(rng), u(rng), u(rng));
    const double radius = 0.1 * (q % 40);
    std::vector<Index> found;
    tree.query_ball(p, radius, found);
    std::sort(found.begin(), found.end());
    ASSERT_TRUE(std::adjacent_find(found.begin(), found.end()) == found.end()) << "duplicate primitive";
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      if (boxes[i].squaredExteriorDistance(p) <= radius * radius) {
        EXPECT_TRUE(std::binary_search(found.begin(), found.end(), static_cast<Index>(i))) << "missed " << i;
      }
    }
    for (const Index i : found) ASSERT_TRUE(i >= 0 && i < static_cast<Index>(boxes.size()));
  }
}

TEST(AabbTree, BallQueriesCoverBruteForceBeforeAndAfterRefit) {
  std::mt19937 rng(17);
  for (const int n : {1, 3, 50, 777}) {
    const std::vector<AabbTree::Box> boxes = random_boxes(rng, n, 20.0);
    AabbTree tree(boxes);
    EXPECT_EQ(tree.num_primitives(), n);
    expect_query_covers(tree, boxes, rng);
    // Refit to unrelated boxes: still exact (only slower).
    const std::vector<AabbTree::Box> moved = random_boxes(rng, n, 20.0);
    tree.refit(moved);
    expect_query_covers(tree, moved, rng);
    for (const auto& b : moved) EXPECT_TRUE(tree.bounds().contains(b));
  }
}

TEST(AabbTree, NearestEqualsBruteForceWithTies) {
  // Primitives are the boxes themselves (distance = the box's exterior distance); every box is there twice,
  // so the nearest always ties and the lower index must win; seeded, several radii, before and after a refit.
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-25.0, 25.0);
  for (const int n : {1, 7, 300}) {
    // Every box twice, at indices far apart: exact ties at any distance.
    const auto doubled = [&] {
      std::vector<AabbTree::Box> b = random_boxes(rng, n, 20.0);
      const std::vector<AabbTree::Box> copy = b;
      b.insert(b.begin(), copy.rbegin(), copy.rend());
      return b;
    };
    std::vector<AabbTree::Box> boxes = doubled();
    AabbTree tree(boxes);
    for (int pass = 0; pass < 2; ++pass) {
      for (int k = 0; k < 200; ++k) {
        const Vec3 p(u(rng), u(rng), u(rng));
        const double radius = k % 4 == 0 ? 1e9 : 0.5 + 0.05 * k;
        Index best = -1;
        double best_d2 = radius * radius;
        for (Index i = 0; i < 2 * n; ++i) {
          const double d2 = boxes[static_cast<std::size_t>(i)].squaredExteriorDistance(p);
          if (d2 < best_d2 || (d2 == best_d2 && best < 0)) {
            best = i;
            best_d2 = d2;
          }
        }
        const auto [i, d2] = tree.nearest(p, radius, [&](Index j) {
          return boxes[static_cast<std::size_t>(j)].squaredExteriorDistance(p);
        });
        ASSERT_EQ(i, best) << "n " << n << " point " << p.transpose() << " radius " << radius;
        if (best >= 0) {
          EXPECT_EQ(d2, best_d2);
        }
      }
      boxes = doubled();
      tree.refit(boxes);
    }
  }
}

TEST(AabbTree, EmptyAndBadInput) {
  const AabbTree empty(std::vector<AabbTree::Box>{});
  std::vector<Index> found;
  empty.query_ball(Vec3::Zero(), 1.0, found);
  EXPECT_TRUE(found.empty());
  std::mt19937 rng(1);
  const auto boxes = random_boxes(rng, 10, 5.0);
  EXPECT_THROW(AabbTree(boxes, 0), InvalidArgument);
  AabbTree tree(boxes);
  EXPECT_THROW(tree.refit(random_boxes(rng, 9, 5.0)), InvalidArgument);
}

}  // namespace
}  // namespace collision_bvh_test
}  // namespace softinv
