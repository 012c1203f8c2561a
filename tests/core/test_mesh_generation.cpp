/// @file test_mesh_generation.cpp
/// Invariants of the generated meshes: analytic volume, positive and well-shaped tets, closed outward
/// boundary, conforming icosahedral cells, node counts of the paper's meshes and h⁻³ growth.

#include <gtest/gtest.h>

#include <omp.h>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "core/errors.hpp"
#include "core/mesh_generation.hpp"
#include "core/mesh_io.hpp"
#include "tests/sanitizer_build.hpp"

#if SOFTINV_ADDRESS_SANITIZER
/// gmsh 4.8 (Debian) leaks a few hundred bytes per surface mesh inside meshGFace (its own allocations,
/// seen in LeakSanitizer stacks entirely within libgmsh.so); suppress leaks whose stack is in libgmsh only.
extern "C" const char* __lsan_default_suppressions() { return "leak:libgmsh.so\n"; }
#endif

namespace softinv {
namespace mesh_generation_test {
namespace {

constexpr double kPi = std::numbers::pi;
/// Relative round-off allowance for sums of ~10⁴ tet volumes of size ~10² mm³ (≈ n · eps, with margin).
constexpr double kRoundoffRel = 1e-10;
/// Default sizes must reproduce the paper's node counts within 15 % (task requirement).
constexpr double kNodeCountRel = 0.15;

Vec3 row(const TetMesh& m, int v) { return m.V.row(v).transpose(); }

double tet_volume_sum(const TetMesh& m, int region = -1) {
  double sum = 0.0;
  for (Index t = 0; t < m.num_tets(); ++t) {
    if (region >= 0 && m.region(t) != region) continue;
    sum += signed_volume(row(m, m.T(t, 0)), row(m, m.T(t, 1)), row(m, m.T(t, 2)), row(m, m.T(t, 3)));
  }
  return sum;
}

/// Divergence theorem with F = x / 3: the volume enclosed by triangles F is Σ a · (b × c) / 6.
double enclosed_volume(const TetMesh& m, const Eigen::MatrixX3i& F) {
  double sum = 0.0;
  for (Index f = 0; f < F.rows(); ++f)
    sum += row(m, F(f, 0)).dot(row(m, F(f, 1)).cross(row(m, F(f, 2)))) / 6.0;
  return sum;
}

/// Every directed boundary edge must appear once and its reverse once: closed and consistently oriented.
void expect_closed_oriented(const Eigen::MatrixX3i& F) {
  std::map<std::pair<int, int>, int> directed;
  for (Index f = 0; f < F.rows(); ++f) {
    for (int e = 0; e < 3; ++e) ++directed[{F(f, e), F(f, (e + 1) % 3)}];
  }
  int bad = 0;
  for (const auto& [edge, count] : directed) {
    const auto reverse = directed.find({edge.second, edge.first});
    if (count != 1 || reverse == directed.end() || reverse->second != 1) ++bad;
  }
  EXPECT_EQ(bad, 0) << "boundary edges not shared by exactly two oppositely oriented triangles";
}

double min_quality(const TetMesh& m) {
  double q = 1.0;
  for (Index t = 0; t < m.num_tets(); ++t) {
    q = std::min(q, tet_quality(row(m, m.T(t, 0)), row(m, m.T(t, 1)), row(m, m.T(t, 2)), row(m, m.T(t, 3))));
  }
  return q;
}

struct ShapeCase {
  std::string name;
  ShapeParams params;
  double volume;   ///< analytic volume, mm³
  double rel_tol;  ///< allowed relative volume error at the default size (see make_cases)
  double min_q;    ///< lower bound on tet_quality at the default size
};

/// Icosahedron of circumradius R: edge a = 4R / √(10 + 2√5), volume 5 (3 + √5) a³ / 12.
double icosahedron_volume(double R) {
  const double a = 4.0 * R / std::sqrt(10.0 + 2.0 * std::sqrt(5.0));
  return 5.0 * (3.0 + std::sqrt(5.0)) * a * a * a / 12.0;
}

/// ∫ π r(z)² dz over [z0, z1] for the trunk's linear radius.
double trunk_slice(const TrunkParams& p, double z0, double z1) {
  const auto r = [&](double z) { return p.base_radius + (p.tip_radius - p.base_radius) * z / p.length; };
  const double a = r(z0);
  const double b = r(z1);
  return kPi * (z1 - z0) * (a * a + a * b + b * b) / 3.0;
}

double trunk_volume(const TrunkParams& p) {
  double v = (1.0 - p.hollow * p.hollow) * trunk_slice(p, 0.0, p.length);
  const double keep = 1.0 - p.notch_depth;
  for (int j = 0; j < p.notch_count; ++j) {
    const double z0 = p.first_notch + j * p.notch_pitch - 0.5 * p.notch_width;
    v -= (1.0 - keep * keep) * trunk_slice(p, z0, z0 + p.notch_width);
  }
  return v;
}

std::vector<ShapeCase> make_cases() {
  // Curved surfaces are meshed by inscribed triangles: a chord of length c on a circle of radius r misses
  // the area c² · c / (12 r) per chord, i.e. a relative volume error of ~ c² / (6 r²) (inscribed-polygon
  // area deficit θ² / 6 with θ = c / r) for a solid bounded by that surface. With boundary edges up to
  // c ≈ 1.5 h this gives the tolerances below (0.375 (h / r)²). Planar shapes are exact up to round-off.
  const auto polygon_tol = [](double h, double r) { return 0.375 * (h / r) * (h / r); };
  const RingParams ring;
  const CupParams cup;
  const TrunkParams trunk;
  const IcosahedralBodyParams ico;
  const BoxParams box;
  return {
      {"box", box, box.lx * box.ly * box.lz, kRoundoffRel, 0.5},
      {"ring", ring,
       kPi * (ring.outer_radius * ring.outer_radius - ring.inner_radius * ring.inner_radius) * ring.thickness,
       polygon_tol(RingParams::default_size, ring.inner_radius), 0.1},
      {"trunk", trunk, trunk_volume(trunk), polygon_tol(TrunkParams::default_size, trunk.tip_radius), 0.1},
      {"icosahedral_body", ico, icosahedron_volume(ico.radius) - icosahedron_volume(ico.cavity_radius),
       kRoundoffRel, 0.1},
      {"cup", cup,
       kPi * (cup.outer_radius * cup.outer_radius * cup.height -
              (cup.outer_radius - cup.wall) * (cup.outer_radius - cup.wall) * (cup.height - cup.bottom)),
       polygon_tol(CupParams::default_size, cup.outer_radius - cup.wall), 0.1},
  };
}

/// Meshes at the default size, generated once per shape for the tests that only read them.
const TetMesh& default_mesh(const ShapeCase& c) {
  static std::map<std::string, TetMesh> cache;
  auto it = cache.find(c.name);
  if (it == cache.end()) it = cache.emplace(c.name, generate_mesh(c.params, default_size(c.params))).first;
  return it->second;
}

class GeneratedShape : public ::testing::TestWithParam<ShapeCase> {};

TEST_P(GeneratedShape, DefaultSizeMatchesPaperNodeCount) {
  const ShapeCase& c = GetParam();
  const TetMesh& m = default_mesh(c);
  const double ref = static_cast<double>(reference_node_count(c.params));
  EXPECT_NEAR(static_cast<double>(m.num_nodes()) / ref, 1.0, kNodeCountRel)
      << c.name << ": " << m.num_nodes();
}

TEST_P(GeneratedShape, VolumePositiveTetsClosedOutwardSurface) {
  const ShapeCase& c = GetParam();
  const TetMesh& m = default_mesh(c);
  ASSERT_GT(m.num_tets(), 0);
  ASSERT_EQ(m.region.size(), m.num_tets());
  EXPECT_TRUE(find_bad_tets(m.V, m.T).empty());
  EXPECT_GT(min_quality(m), c.min_q) << c.name;
  const double volume = tet_volume_sum(m);
  EXPECT_NEAR(volume / c.volume, 1.0, c.rel_tol) << c.name << ": " << volume << " vs " << c.volume;
  expect_closed_oriented(m.surface);
  EXPECT_NEAR(enclosed_volume(m, m.surface) / volume, 1.0, kRoundoffRel) << c.name;
  // Every node is used by a tet (no stray geometry points).
  std::vector<bool> used(static_cast<std::size_t>(m.num_nodes()), false);
  for (Index i = 0; i < m.T.size(); ++i) used[static_cast<std::size_t>(m.T.data()[i])] = true;
  EXPECT_EQ(std::count(used.begin(), used.end(), false), 0);
}

TEST_P(GeneratedShape, RepeatedCallsGiveTheSameMesh) {
  const ShapeCase& c = GetParam();
  const double h = 1.3 * default_size(c.params);
  const TetMesh a = generate_mesh(c.params, h);
  const TetMesh b = generate_mesh(c.params, h);
  ASSERT_EQ(a.num_nodes(), b.num_nodes());
  ASSERT_EQ(a.num_tets(), b.num_tets());
  EXPECT_EQ(a.T, b.T);
  EXPECT_EQ(a.V, b.V);
}

/// gmsh meshes with one thread (General.NumThreads = 1, through omp_set_num_threads): generation must leave
/// the caller's OpenMP thread count as it found it, or every later parallel region (assembly, the bodies, W)
/// runs on one thread. Asked for 3 threads, a count no machine's default gives by accident here.
TEST_P(GeneratedShape, GenerationKeepsTheCallersOpenMpThreadCount) {
  const ShapeCase& c = GetParam();
  const int saved = omp_get_max_threads();
  omp_set_num_threads(3);
  (void)generate_mesh(c.params, 1.5 * default_size(c.params));
  const int after = omp_get_max_threads();
  omp_set_num_threads(saved);
  EXPECT_EQ(after, 3) << c.name;
}

INSTANTIATE_TEST_SUITE_P(MeshGeneration, GeneratedShape, ::testing::ValuesIn(make_cases()),
                         [](const auto& test_info) { return test_info.param.name; });

TEST(MeshGeneration, IcosahedralCellsAreEqualTwentieths) {
  const IcosahedralBodyParams p;
  const TetMesh m = generate_icosahedral_body(p, IcosahedralBodyParams::default_size);
  EXPECT_EQ(m.region.minCoeff(), 0);
  EXPECT_EQ(m.region.maxCoeff(), 19);
  const double total = tet_volume_sum(m);
  for (int r = 0; r < 20; ++r) {
    // Cells are congruent polyhedra with planar faces: their meshes fill them exactly (round-off only).
    EXPECT_NEAR(tet_volume_sum(m, r) / (total / 20.0), 1.0, kRoundoffRel) << "cell " << r;
  }
}

TEST(MeshGeneration, CavitySurfaceEnclosesTheCavity) {
  const IcosahedralBodyParams p;
  const TetMesh m = generate_icosahedral_body(p, IcosahedralBodyParams::default_size);
  const Eigen::MatrixX3i cavity = cavity_surface(m, p);
  ASSERT_GT(cavity.rows(), 0);
  expect_closed_oriented(cavity);
  // Oriented outward from the body, i.e. into the cavity: the enclosed volume is minus the cavity's.
  EXPECT_NEAR(-enclosed_volume(m, cavity) / icosahedron_volume(p.cavity_radius), 1.0, kRoundoffRel);
  for (Index f = 0; f < cavity.rows(); ++f) {
    for (int c = 0; c < 3; ++c) EXPECT_LE(row(m, cavity(f, c)).norm(), p.cavity_radius * (1 + kRoundoffRel));
  }
}

TEST(MeshGeneration, NodeCountGrowsAsInverseCubeOfSize) {
  const RingParams p;
  const double h = RingParams::default_size;
  const auto n1 = static_cast<double>(generate_ring(p, h).num_nodes());
  const auto n2 = static_cast<double>(generate_ring(p, h / 2.0).num_nodes());
  // Nodes = interior (∝ h⁻³) + boundary (∝ h⁻²): the local exponent lies between 2 and 3, nearer 2 at the
  // coarse end where boundary nodes dominate; 0.3 of margin for the rounding of through-wall layer counts.
  const double exponent = std::log(n2 / n1) / std::log(2.0);
  EXPECT_GT(exponent, 2.0 - 0.3);
  EXPECT_LT(exponent, 3.0 + 0.3);
  // The structured box follows (l / h + 1)³ exactly.
  EXPECT_EQ(generate_box(BoxParams{.lx = 4, .ly = 4, .lz = 4}, 0.5).num_nodes(), 9 * 9 * 9);
}

TEST(MeshGeneration, ScaleTenReachesTenTimesTheNodes) {
  // The search stops within 5 % or after 6 runs keeping the closest; 10 % leaves room for the discrete
  // jumps of the node count in h.
  constexpr double kScaleRel = 0.10;
  for (const ShapeParams& p : {ShapeParams{BoxParams{}}, ShapeParams{RingParams{}}}) {
    const SizedMesh s = generate_mesh_scaled(p, 10.0);
    const double target = 10.0 * static_cast<double>(reference_node_count(p));
    EXPECT_NEAR(static_cast<double>(s.mesh.num_nodes()) / target, 1.0, kScaleRel) << s.mesh.num_nodes();
    EXPECT_LT(s.size, default_size(p));
    EXPECT_LE(s.runs, 6);
  }
}

TEST(MeshGeneration, BadArgumentsThrow) {
  EXPECT_THROW(generate_box(BoxParams{}, 0.0), InvalidArgument);
  EXPECT_THROW(generate_box(BoxParams{.lx = std::nan("")}, 1.0), InvalidArgument);
  EXPECT_THROW(generate_ring(RingParams{.outer_radius = 10, .inner_radius = 12}, 1.0), InvalidArgument);
  EXPECT_THROW(generate_ring(RingParams{}, -1.0), InvalidArgument);
  EXPECT_THROW(generate_cup(CupParams{.wall = 30}, 4.0), InvalidArgument);
  EXPECT_THROW(generate_trunk(TrunkParams{.notch_count = 20}, 8.0), InvalidArgument);
  EXPECT_THROW(generate_trunk(TrunkParams{.notch_depth = 0.5, .hollow = 0.6}, 8.0), InvalidArgument);
  EXPECT_THROW(generate_icosahedral_body(IcosahedralBodyParams{.cavity_radius = 50}, 7.0), InvalidArgument);
  EXPECT_THROW(generate_mesh_for_node_count(RingParams{}, 3), InvalidArgument);
  EXPECT_THROW(generate_mesh_scaled(RingParams{}, 0.0), InvalidArgument);
}

TEST(MeshGeneration, HollowTrunkVolume) {
  TrunkParams p;
  p.hollow = 0.3;
  const TetMesh m = generate_trunk(p, TrunkParams::default_size);
  const double tol = 0.375 * std::pow(TrunkParams::default_size / (p.hollow * p.tip_radius), 2);
  EXPECT_NEAR(tet_volume_sum(m) / trunk_volume(p), 1.0, tol);
  expect_closed_oriented(m.surface);
}

TEST(MeshGeneration, VtkAsciiRoundTripsThroughReadMesh) {
  const IcosahedralBodyParams p;
  const TetMesh m = generate_icosahedral_body(p, 2.0 * IcosahedralBodyParams::default_size);
  const auto path = std::filesystem::temp_directory_path() / "softinv_test_generated_icosahedral.vtk";
  write_vtk_ascii(m, path.string());
  const TetMesh r = read_mesh(path);
  std::filesystem::remove(path);
  ASSERT_EQ(r.num_nodes(), m.num_nodes());
  ASSERT_EQ(r.num_tets(), m.num_tets());
  // Coordinates are written with 17 significant digits: the round trip is exact.
  EXPECT_EQ(r.V, m.V);
  EXPECT_EQ(r.T, m.T);
  EXPECT_EQ(r.region, m.region);
  EXPECT_THROW(write_vtk_ascii(m, "/nonexistent-dir/x.vtk"), Error);
}

}  // namespace
}  // namespace mesh_generation_test
}  // namespace softinv
