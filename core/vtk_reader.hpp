#pragma once
/// @file vtk_reader.hpp
/// Legacy VTK UNSTRUCTURED_GRID reader (DataFile Version 2.0 to 5.1: "CELLS n size" lists or the
/// version 5 OFFSETS/CONNECTIVITY arrays), ASCII or BINARY (big-endian).

#include <string>
#include <string_view>

#include "core/mesh.hpp"

namespace softinv {

/// Parses a legacy VTK unstructured grid held in memory. Keeps the tetrahedra (cell type 10) and ignores
/// other cells (triangles, lines, vertices); skips POINT_DATA, CELL_DATA and FIELD sections, except that
/// the first integer one-component cell SCALARS array becomes the region ids (else region is 0).
/// Tetrahedra are returned as in the file (orient_tets fixes inverted ones); surface is left empty
/// (read_mesh fills it with boundary_surface).
/// @param[in] bytes  the file's content
/// @param[in] file   a name for the content in error messages
/// @throws ParseError  naming file and line (or byte offset in binary data) for any malformation
TetMesh parse_vtk(std::string_view bytes, const std::string& file);

}  // namespace softinv
