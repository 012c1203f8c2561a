/// @file test_mesh_malformed.cpp
/// Malformed mesh files give a ParseError naming the file and the line (or byte offset); never a crash.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "core/errors.hpp"
#include "core/mesh_io.hpp"
#include "core/msh_reader.hpp"
#include "core/parse_cursor.hpp"
#include "core/stl_reader.hpp"
#include "core/vtk_reader.hpp"

namespace softinv {
namespace mesh_malformed_test {
namespace {

const std::filesystem::path kData = SOFTINV_TEST_DATA_DIR;

std::string file_text(const std::string& name) { return read_file_bytes(kData / name); }

/// Replaces the first occurrence of `from` (which must exist) by `to`.
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

/// Runs `parse` on `text` and checks that it throws a ParseError at `line`, naming the file and
/// containing `words` in its message.
template <typename Parse>
void expect_parse_error(Parse parse, const std::string& text, std::size_t line, const std::string& words) {
  try {
    parse(text, "bad.file");
    ADD_FAILURE() << "expected a ParseError containing '" << words << "'";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.file(), "bad.file");
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind("bad.file:", 0), 0u) << e.what();
  }
}

void expect_vtk_error(const std::string& text, std::size_t line, const std::string& words) {
  expect_parse_error(parse_vtk, text, line, words);
}
void expect_msh_error(const std::string& text, std::size_t line, const std::string& words) {
  expect_parse_error(parse_msh, text, line, words);
}

TEST(MeshMalformed, VtkTruncatedAnywhereNeverCrashes) {
  const std::string good = file_text("two_tets.vtk");
  expect_vtk_error(good.substr(0, good.find("4 1 2 3 4")), 9, "CELLS count 16 cannot fit");
  expect_vtk_error(good.substr(0, good.find("0 0 1  1 1 1")), 5, "POINTS count 15 cannot fit");
  expect_vtk_error(good.substr(0, good.find(" 0.5\nSCALARS material")), 23, "end of file");
  for (std::size_t n = 0; n < good.size(); ++n) {
    try {
      parse_vtk(std::string_view(good).substr(0, n), "cut.vtk");
    } catch (const ParseError& e) {
      EXPECT_EQ(e.file(), "cut.vtk");
    }
  }
}

TEST(MeshMalformed, VtkWrongCounts) {
  const std::string good = file_text("two_tets.vtk");
  expect_vtk_error(replaced(good, "CELLS 4 16", "CELLS 4 17"), 13, "the cells hold 16");
  expect_vtk_error(replaced(good, "CELL_TYPES 4", "CELL_TYPES 3"), 14, "expected as many types");
  expect_vtk_error(replaced(good, "CELL_DATA 4", "CELL_DATA 5"), 20, "expected 4 tuples");
  expect_vtk_error(replaced(good, "10\n5\n", "10\n10\n"), 17, "cell 2: a tetrahedron (type 10) needs 4 nodes, got 3");
  expect_vtk_error(replaced(good, "4 1 2 3 4", "3 1 2 3 4"), 16, "cell 1: a tetrahedron (type 10) needs 4 nodes");
}

TEST(MeshMalformed, VtkBadIndicesAndNaN) {
  const std::string good = file_text("two_tets.vtk");
  expect_vtk_error(replaced(good, "4 1 2 3 4", "4 1 2 3 5"), 11, "cell node index in [0, 4], got 5");
  expect_vtk_error(replaced(good, "4 1 2 3 4", "4 1 -2 3 4"), 11, "got -2");
  expect_vtk_error(replaced(good, "0 1 0\n", "0 nan 0\n"), 6, "finite point coordinate");
  expect_vtk_error(replaced(good, "0 1 0\n", "0 x 0\n"), 6, "a number");
}

TEST(MeshMalformed, VtkHugeCountsAreRejectedBeforeAllocating) {
  const std::string good = file_text("two_tets.vtk");
  expect_vtk_error(replaced(good, "POINTS 5", "POINTS 2000000000"), 5, "cannot fit");
  expect_vtk_error(replaced(good, "CELLS 4 16", "CELLS 4 2000000000"), 9, "cannot fit");
  expect_vtk_error(replaced(good, "POINTS 5", "POINTS 99999999999999999999"), 5, "out of range");
}

TEST(MeshMalformed, VtkHeaderAndSections) {
  const std::string good = file_text("two_tets.vtk");
  expect_vtk_error(replaced(good, "# vtk", "# vtx"), 2, "legacy VTK");
  expect_vtk_error(replaced(good, "ASCII", "EBCDIC"), 3, "ASCII or BINARY");
  expect_vtk_error(replaced(good, "UNSTRUCTURED_GRID", "POLYDATA"), 4, "UNSTRUCTURED_GRID");
  expect_vtk_error(replaced(good, "VECTORS dir float", "VECTORS dir quad"), 27, "unknown VTK data type");
  expect_vtk_error(replaced(good, "VECTORS", "BLOBS"), 27, "unknown VTK attribute");
}

TEST(MeshMalformed, VtkBinaryTruncatedGivesTheByteOffset) {
  std::string f = "# vtk DataFile Version 2.0\nb\nBINARY\nDATASET UNSTRUCTURED_GRID\nPOINTS 2 double\n";
  const std::size_t data_start = f.size();
  f.append(40, '\0');  // 5 of the 6 doubles
  try {
    parse_vtk(f, "bin.vtk");
    FAIL() << "expected ParseError";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), data_start);  // the count check fails before reading
    EXPECT_NE(std::string(e.what()).find("byte offset"), std::string::npos) << e.what();
  }
  f.append(8, '\xFF');  // the sixth double: a NaN bit pattern
  try {
    parse_vtk(f, "bin.vtk");
    FAIL() << "expected ParseError";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), data_start + 48);
    EXPECT_NE(std::string(e.what()).find("finite"), std::string::npos) << e.what();
  }
}

TEST(MeshMalformed, Msh22) {
  const std::string good = file_text("two_tets_v22.msh");
  expect_msh_error(good.substr(0, good.find("4 4 2 4 1")), 22, "end of file");
  expect_msh_error(replaced(good, "$Elements\n4", "$Elements\n5"), 23, "element tag");
  expect_msh_error(replaced(good, "4 4 2 4 1 20 30 40 50", "4 4 2 4 1 20 30 40 60"), 22, "unknown node tag 60");
  expect_msh_error(replaced(good, "4 4 2 4 1 20 30 40 50", "4 4 2 4 1 20 30 40 50 10"), 22, "4 nodes");
  expect_msh_error(replaced(good, "30 0 1 0", "30 0 inf 0"), 13, "finite node y");
  expect_msh_error(replaced(good, "$Nodes\n5", "$Nodes\n1000000000"), 10, "cannot fit");
  expect_msh_error(replaced(good, "40 0 0 1", "30 0 0 1"), 14, "duplicate node tag 30");
  expect_msh_error(replaced(good, "2.2 0 8", "2.2 1 8"), 2, "binary MSH");
  expect_msh_error(replaced(good, "2.2 0 8", "3.0 0 8"), 2, "2.2 or 4.1");
  expect_msh_error(replaced(good, "$EndNodeData", "$EndNodeDat"), 28, "$EndNodeData");
}

TEST(MeshMalformed, Msh41) {
  const std::string good = file_text("two_tets_v41.msh");
  expect_msh_error(replaced(good, "3 5 1 5", "3 6 1 5"), 28, "the blocks hold 5");
  expect_msh_error(replaced(good, "3 5 1 5", "3 1000000000 1 5"), 12, "cannot fit");
  expect_msh_error(replaced(good, "3 2 4 2", "3 2 4 3"), 36, "number of elements in block in [0, 2], got 3");
  expect_msh_error(replaced(good, "3 2 3 4 5", "3 2 3 4 7"), 37, "unknown node tag 7");
  expect_msh_error(replaced(good, "0.25 0.25", "0.25"), 27, "number of nodes in block");  // misaligned
  for (std::size_t n = 0; n < good.size(); ++n) {
    try {
      parse_msh(std::string_view(good).substr(0, n), "cut.msh");
    } catch (const ParseError& e) {
      EXPECT_EQ(e.file(), "cut.msh");
    }
  }
}

TEST(MeshMalformed, Stl) {
  const std::string good = file_text("tet.stl");
  auto expect_stl_error = [](const std::string& text, std::size_t line, const std::string& words) {
    expect_parse_error(parse_stl, text, line, words);
  };
  expect_stl_error(good.substr(0, good.find("endloop")), 7, "endloop");
  expect_stl_error(replaced(good, "vertex 0 1 0", "vertex 0 nan 0"), 5, "finite vertex y");
  expect_stl_error(replaced(good, "endfacet", "endfacets"), 8, "endfacet");
  std::string binary(80, '\0');
  binary += std::string("\xFF\xFF\xFF\x7F", 4);  // 2^31 − 1 triangles: ~100 GB announced
  binary.append(50, '\0');
  expect_stl_error(binary, 80, "header says 2147483647 triangles");
  for (std::size_t n = 0; n < good.size(); ++n) {
    try {
      parse_stl(std::string_view(good).substr(0, n), "cut.stl");
    } catch (const ParseError& e) {
      EXPECT_EQ(e.file(), "cut.stl");
    }
  }
}

TEST(MeshMalformed, UnknownFormatAndMissingFile) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "softinv_test_mesh_malformed";
  std::filesystem::create_directories(dir);
  const std::filesystem::path path = dir / "mesh.obj";
  std::ofstream(path) << "v 0 0 0\nv 1 0 0\n";
  try {
    read_mesh(path);
    FAIL() << "expected ParseError";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.file(), path.string());
    EXPECT_NE(std::string(e.what()).find("unknown mesh format"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_mesh(dir / "missing.vtk"), ParseError);
  EXPECT_THROW(read_mesh(kData / "tet.stl"), ParseError);  // a surface is not a volume mesh
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace mesh_malformed_test
}  // namespace softinv
