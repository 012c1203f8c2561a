/// @file test_mesh.cpp
/// TetMesh basics: volumes, quality, bad tets, orientation, boundary surface, node selections.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <random>

#include "core/errors.hpp"
#include "core/mesh.hpp"

namespace softinv {
namespace mesh_test {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
// Volumes and qualities here are a handful of products of O(1) numbers: 100 ulps covers their rounding.
constexpr double kTol = 100 * kEps;

/// n × n × n unit cubes of side h, each split into 6 tetrahedra around its main diagonal (Kuhn
/// subdivision: conforming across cubes), every tet positively oriented.
TetMesh cube_grid(int n, double h = 1.0) {
  TetMesh mesh;
  const int m = n + 1;
  mesh.V.resize(m * m * m, 3);
  for (int z = 0; z < m; ++z)
    for (int y = 0; y < m; ++y)
      for (int x = 0; x < m; ++x) mesh.V.row(x + m * (y + m * z)) << h * x, h * y, h * z;
  std::vector<std::array<int, 4>> tets;
  std::array<int, 3> axes{0, 1, 2};
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        std::sort(axes.begin(), axes.end());
        do {
          std::array<int, 3> p{x, y, z};
          std::array<int, 4> tet{};
          tet[0] = p[0] + m * (p[1] + m * p[2]);
          for (int k = 0; k < 3; ++k) {
            ++p[axes[k]];
            tet[k + 1] = p[0] + m * (p[1] + m * p[2]);
          }
          tets.push_back(tet);
        } while (std::next_permutation(axes.begin(), axes.end()));
      }
  mesh.T.resize(static_cast<Index>(tets.size()), 4);
  for (std::size_t i = 0; i < tets.size(); ++i)
    for (int k = 0; k < 4; ++k) mesh.T(static_cast<Index>(i), k) = tets[i][k];
  mesh.region = Eigen::VectorXi::Zero(mesh.T.rows());
  orient_tets(mesh);
  mesh.surface = boundary_surface(mesh.T);
  return mesh;
}

TEST(Mesh, SignedVolumeOfUnitTetAndItsMirror) {
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0), d(0, 0, 1);
  EXPECT_NEAR(signed_volume(a, b, c, d), 1.0 / 6.0, kTol);
  EXPECT_NEAR(signed_volume(a, c, b, d), -1.0 / 6.0, kTol);
}

TEST(Mesh, QualityIsOneForRegularTetAndInvariantUnderSimilarity) {
  const Vec3 a(1, 1, 1), b(-1, 1, -1), c(1, -1, -1), d(-1, -1, 1);  // regular tetrahedron
  const double q = tet_quality(a, b, c, d);
  EXPECT_NEAR(q, 1.0, kTol);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const Vec3 shift(5, -3, 2);
  const double s = 3.5;
  auto f = [&](const Vec3& x) -> Vec3 { return s * (R * x) + shift; };
  EXPECT_NEAR(tet_quality(f(a), f(b), f(c), f(d)), q, kTol);
  EXPECT_NEAR(tet_quality(a, c, b, d), -1.0, kTol);  // inverted
  EXPECT_EQ(tet_quality(a, a, a, a), 0.0);           // all points coincide: no NaN
  EXPECT_NEAR(tet_quality(a, b, c, (a + b + c) / 3.0), 0.0, kTol);  // flat
}

TEST(Mesh, FindBadTetsReportsDegenerateAndInvertedByIndex) {
  TetMesh mesh = cube_grid(1);
  ASSERT_TRUE(find_bad_tets(mesh.V, mesh.T).empty());
  std::swap(mesh.T(2, 0), mesh.T(2, 1));  // inverted
  mesh.V.conservativeResize(mesh.V.rows() + 1, 3);
  mesh.V.row(mesh.V.rows() - 1) << 0.5, 0.5, 0.0;  // midpoint of the face diagonal (0,0,0)-(1,1,0)
  mesh.T.conservativeResize(mesh.T.rows() + 1, 4);
  mesh.T.row(mesh.T.rows() - 1) << 0, 3, static_cast<int>(mesh.V.rows() - 1), 1;  // coplanar in z = 0
  const std::vector<BadTet> bad = find_bad_tets(mesh.V, mesh.T);
  ASSERT_EQ(bad.size(), 2u);
  EXPECT_EQ(bad[0].index, 2);
  EXPECT_LT(bad[0].volume, 0.0);
  EXPECT_NE(bad[0].reason.find("inverted"), std::string::npos);
  EXPECT_EQ(bad[1].index, 6);
  EXPECT_NE(bad[1].reason.find("degenerate"), std::string::npos);
}

TEST(Mesh, ValidateMeshNamesTheBadTetAndRejectsBadIndicesAndNaN) {
  TetMesh mesh = cube_grid(2);
  EXPECT_NO_THROW(validate_mesh(mesh, "grid"));
  TetMesh inverted = mesh;
  std::swap(inverted.T(17, 0), inverted.T(17, 1));
  try {
    validate_mesh(inverted, "grid");
    FAIL() << "expected MeshError";
  } catch (const MeshError& e) {
    EXPECT_NE(std::string(e.what()).find("#17"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("grid"), std::string::npos) << e.what();
  }
  TetMesh out_of_range = mesh;
  out_of_range.T(3, 2) = static_cast<int>(mesh.V.rows());
  EXPECT_THROW(validate_mesh(out_of_range, "grid"), MeshError);
  TetMesh nan = mesh;
  nan.V(4, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(validate_mesh(nan, "grid"), MeshError);
  EXPECT_THROW(validate_mesh(TetMesh{}, "empty"), MeshError);
}

TEST(Mesh, OrientTetsFlipsExactlyTheInvertedOnes) {
  TetMesh mesh = cube_grid(2);
  std::mt19937 rng(42);
  std::vector<Index> flipped_rows;
  for (Index t = 0; t < mesh.num_tets(); ++t) {
    if (rng() % 3 == 0) {
      std::swap(mesh.T(t, 1), mesh.T(t, 3));
      flipped_rows.push_back(t);
    }
  }
  ASSERT_FALSE(flipped_rows.empty());
  EXPECT_EQ(orient_tets(mesh), static_cast<Index>(flipped_rows.size()));
  EXPECT_TRUE(find_bad_tets(mesh.V, mesh.T).empty());
  EXPECT_EQ(orient_tets(mesh), 0);
}

TEST(Mesh, BoundarySurfaceIsClosedOutwardAndEnclosesTheVolume) {
  const int n = 3;
  const TetMesh mesh = cube_grid(n, 2.0);
  ASSERT_EQ(mesh.surface.rows(), 6 * n * n * 2);  // two triangles per boundary square
  // Closed 2-manifold: every directed edge appears once, and its reverse once.
  std::map<std::pair<int, int>, int> directed;
  for (Index f = 0; f < mesh.surface.rows(); ++f)
    for (int k = 0; k < 3; ++k) ++directed[{mesh.surface(f, k), mesh.surface(f, (k + 1) % 3)}];
  for (const auto& [edge, count] : directed) {
    EXPECT_EQ(count, 1);
    EXPECT_EQ(directed.count({edge.second, edge.first}), 1u);
  }
  // Divergence theorem: the signed volumes of the cones from the origin sum to the enclosed volume,
  // positive only when the triangles face outward.
  double enclosed = 0.0;
  for (Index f = 0; f < mesh.surface.rows(); ++f)
    enclosed += signed_volume(Vec3::Zero(), mesh.V.row(mesh.surface(f, 0)), mesh.V.row(mesh.surface(f, 1)),
                              mesh.V.row(mesh.surface(f, 2)));
  const double total = std::pow(2.0 * n, 3);
  EXPECT_NEAR(enclosed, total, kTol * total * static_cast<double>(mesh.surface.rows()));
}

TEST(Mesh, LumpedVolumesSumToTheMeshVolume) {
  const TetMesh mesh = cube_grid(2, 1.5);
  const Eigen::VectorXd v = lumped_node_volumes(mesh);
  ASSERT_EQ(v.size(), mesh.num_nodes());
  EXPECT_NEAR(v.sum(), std::pow(3.0, 3), kTol * 27 * static_cast<double>(mesh.num_tets()));
  EXPECT_GT(v.minCoeff(), 0.0);
}

TEST(Mesh, NodeSelectionsByBoxAndPlane) {
  const TetMesh mesh = cube_grid(2);  // nodes at 0, 1, 2 on each axis
  EXPECT_EQ(nodes_in_box(mesh.V, Vec3(-1, -1, -1), Vec3(3, 3, 3)).size(), 27u);
  EXPECT_EQ(nodes_in_box(mesh.V, Vec3(-1, -1, -0.5), Vec3(3, 3, 0.5)).size(), 9u);
  const std::vector<Index> corner = nodes_in_box(mesh.V, Vec3(1.5, 1.5, 1.5), Vec3(2, 2, 2));
  ASSERT_EQ(corner.size(), 1u);
  EXPECT_EQ(mesh.V.row(corner[0]), Eigen::RowVector3d(2, 2, 2));
  EXPECT_EQ(nodes_below_plane(mesh.V, Vec3(1, 0, 0), 0.0).size(), 9u);
  EXPECT_EQ(nodes_below_plane(mesh.V, Vec3(1, 0, 0), 0.9).size(), 9u);
  EXPECT_EQ(nodes_below_plane(mesh.V, Vec3(1, 0, 0), 0.9, 0.2).size(), 18u);
  EXPECT_EQ(nodes_below_plane(mesh.V, Vec3(0, 0, -1), -2.0).size(), 9u);  // z ≥ 2
}

}  // namespace
}  // namespace mesh_test
}  // namespace softinv
