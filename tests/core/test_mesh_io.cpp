/// @file test_mesh_io.cpp
/// Reading legacy VTK (ASCII, binary), Gmsh MSH 2.2 / 4.1 and STL (ASCII, binary) files.

#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include "core/errors.hpp"
#include "core/mesh_io.hpp"
#include "core/stl_reader.hpp"
#include "core/vtk_reader.hpp"

namespace softinv {
namespace mesh_io_test {
namespace {

const std::filesystem::path kData = SOFTINV_TEST_DATA_DIR;
const std::filesystem::path kShared = std::filesystem::path(SOFTINV_SHARED_DIR) / "meshes";

void put_be32(std::string& out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out += static_cast<char>((v >> s) & 0xFF);
}
void put_be64(std::string& out, std::uint64_t v) {
  for (int s = 56; s >= 0; s -= 8) out += static_cast<char>((v >> s) & 0xFF);
}

/// The two-tet mesh of tests/data/two_tets.vtk (plus a triangle) as a BINARY legacy VTK file.
std::string binary_two_tets() {
  std::string f = "# vtk DataFile Version 2.0\nbinary\nBINARY\nDATASET UNSTRUCTURED_GRID\nPOINTS 5 double\n";
  const double xyz[15] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1};
  for (const double x : xyz) put_be64(f, std::bit_cast<std::uint64_t>(x));
  f += "\nCELLS 3 14\n";
  for (const int v : {4, 0, 1, 2, 3, 4, 1, 2, 3, 4, 3, 1, 2, 3}) put_be32(f, static_cast<std::uint32_t>(v));
  f += "\nCELL_TYPES 3\n";
  for (const int v : {10, 10, 5}) put_be32(f, static_cast<std::uint32_t>(v));
  f += "\nCELL_DATA 3\nSCALARS material int\nLOOKUP_TABLE default\n";
  for (const int v : {7, 9, 0}) put_be32(f, static_cast<std::uint32_t>(v));
  f += "\nPOINT_DATA 5\nVECTORS u float\n";
  for (int i = 0; i < 15; ++i) put_be32(f, std::bit_cast<std::uint32_t>(0.25f * static_cast<float>(i)));
  f += "\n";
  return f;
}

void expect_two_tets(const TetMesh& mesh, const Eigen::Vector2i& region) {
  ASSERT_EQ(mesh.num_nodes(), 5);
  ASSERT_EQ(mesh.num_tets(), 2);
  EXPECT_EQ(mesh.V.row(4), Eigen::RowVector3d(1, 1, 1));
  EXPECT_EQ(mesh.T.row(0), Eigen::RowVector4i(0, 1, 2, 3));
  EXPECT_EQ(mesh.T.row(1), Eigen::RowVector4i(1, 2, 3, 4));
  EXPECT_EQ(mesh.region, region);
}

TEST(MeshIo, VtkAsciiKeepsTetsAndUsesTheIntegerCellScalarAsRegion) {
  const TetMesh mesh = read_mesh(kData / "two_tets.vtk");
  expect_two_tets(mesh, Eigen::Vector2i(7, 9));
  EXPECT_EQ(mesh.surface.rows(), 6);  // 8 faces, the shared one is interior
}

TEST(MeshIo, VtkBinaryBigEndian) {
  expect_two_tets(parse_vtk(binary_two_tets(), "binary.vtk"), Eigen::Vector2i(7, 9));
}

constexpr const char* kVtk51 =
    "# vtk DataFile Version 5.1\nv5\nASCII\nDATASET UNSTRUCTURED_GRID\n"
    "POINTS 5 float\n0 0 0 1 0 0 0 1 0 0 0 1 1 1 1\n"
    "CELLS 4 11\nOFFSETS vtktypeint64\n0 4 8 11\nCONNECTIVITY vtktypeint64\n0 1 2 3 1 2 3 4 1 2 3\n"
    "CELL_TYPES 3\n10 10 5\nCELL_DATA 3\nSCALARS material int 1\nLOOKUP_TABLE default\n7 9 0\n";

TEST(MeshIo, Vtk51OffsetsAndConnectivity) {
  expect_two_tets(parse_vtk(kVtk51, "v5.vtk"), Eigen::Vector2i(7, 9));
  const std::string bad_offsets = std::regex_replace(std::string(kVtk51), std::regex("0 4 8 11"), "0 4 8 10");
  EXPECT_THROW(parse_vtk(bad_offsets, "v5.vtk"), ParseError);
  const std::string decreasing = std::regex_replace(std::string(kVtk51), std::regex("0 4 8 11"), "0 8 4 11");
  EXPECT_THROW(parse_vtk(decreasing, "v5.vtk"), ParseError);
}

TEST(MeshIo, StlNonNumericNormalsAreIgnored) {
  const std::string stl = "solid s\nfacet normal nan -nan nan\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
                          "vertex 0 1 0\nendloop\nendfacet\nendsolid s\n";
  EXPECT_EQ(parse_stl(stl, "s.stl").F.rows(), 1);
}

TEST(MeshIo, Msh22WithPhysicalGroupsAndSparseNodeTags) {
  const TetMesh mesh = read_mesh(kData / "two_tets_v22.msh");
  expect_two_tets(mesh, Eigen::Vector2i(3, 4));
}

TEST(MeshIo, Msh41WithEntitiesParametricNodesAndBlocks) {
  TetMesh mesh = read_mesh(kData / "two_tets_v41.msh");
  ASSERT_EQ(mesh.num_nodes(), 5);
  ASSERT_EQ(mesh.num_tets(), 3);
  EXPECT_EQ(mesh.V.row(1), Eigen::RowVector3d(1, 0, 0));
  EXPECT_EQ(mesh.T.row(0), Eigen::RowVector4i(0, 1, 2, 3));
  EXPECT_EQ(mesh.T.row(2), Eigen::RowVector4i(4, 1, 2, 3));
  EXPECT_EQ(mesh.region, Eigen::Vector3i(3, 0, 0));  // volume 1 is physical group 3, volume 2 has none
  EXPECT_EQ(orient_tets(mesh), 1);                   // the last tet is (1,2,3,4) with an odd permutation
}

TEST(MeshIo, StlAsciiAndBinaryGiveTheSameWeldedSurface) {
  const TriangleMesh ascii = read_surface(kData / "tet.stl");
  ASSERT_EQ(ascii.V.rows(), 4);
  ASSERT_EQ(ascii.F.rows(), 4);
  std::string bin(80, ' ');
  const std::uint32_t n = 4;
  for (int s = 0; s < 32; s += 8) bin += static_cast<char>((n >> s) & 0xFF);
  for (Index f = 0; f < ascii.F.rows(); ++f) {
    bin.append(12, '\0');  // normal, ignored
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) {
        const auto bits = std::bit_cast<std::uint32_t>(static_cast<float>(ascii.V(ascii.F(f, k), c)));
        for (int s = 0; s < 32; s += 8) bin += static_cast<char>((bits >> s) & 0xFF);
      }
    bin.append(2, '\0');
  }
  const TriangleMesh binary = parse_stl(bin, "tet_binary.stl");
  EXPECT_EQ(binary.V, ascii.V);
  EXPECT_EQ(binary.F, ascii.F);
}

TEST(MeshIo, VolumeMeshAsSurface) {
  const TriangleMesh s = read_surface(kData / "two_tets.vtk");
  EXPECT_EQ(s.V.rows(), 5);
  EXPECT_EQ(s.F.rows(), 6);
}

struct SharedMesh {
  const char* file;
  Index nodes, tets, triangles;  // triangles: the surface cells (type 5) the mesher also wrote
};

TEST(MeshIo, ReferenceMeshesLoadWithTheirCounts) {
  if (!std::filesystem::exists(kShared)) GTEST_SKIP() << "no reference meshes at " << kShared;
  for (const SharedMesh& m : {SharedMesh{"wheel.vtk", 746, 2475, 1228}, SharedMesh{"trunk.vtk", 709, 1972, 1322},
                              SharedMesh{"bar.vtk", 445, 1326, 802}}) {
    SCOPED_TRACE(m.file);
    TetMesh mesh = read_mesh(kShared / m.file);
    EXPECT_EQ(mesh.num_nodes(), m.nodes);
    EXPECT_EQ(mesh.num_tets(), m.tets);
    EXPECT_EQ(orient_tets(mesh), 0);
    EXPECT_NO_THROW(validate_mesh(mesh, m.file));
    // boundary_surface finds exactly the boundary the mesher wrote as triangle cells.
    EXPECT_EQ(mesh.surface.rows(), m.triangles);
  }
}

TEST(MeshIo, ReferenceStlSurfacesLoad) {
  if (!std::filesystem::exists(kShared)) GTEST_SKIP() << "no reference meshes at " << kShared;
  for (const char* file : {"wheel_collision.stl", "trunk.stl", "trunk_colli1.stl", "trunk_colli2.stl"}) {
    SCOPED_TRACE(file);
    const TriangleMesh s = read_surface(kShared / file);
    EXPECT_GT(s.F.rows(), 0);
    EXPECT_GT(s.V.rows(), 3);
    EXPECT_LT(s.V.rows(), 3 * s.F.rows());  // welded: vertices are shared
    EXPECT_GE(s.F.minCoeff(), 0);
    EXPECT_LT(s.F.maxCoeff(), s.V.rows());
  }
}

}  // namespace
}  // namespace mesh_io_test
}  // namespace softinv
