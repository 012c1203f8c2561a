#pragma once
/// @file mesh_io.hpp
/// Reading meshes from files: the format is recognised from the content (legacy VTK, Gmsh MSH, STL).

#include <filesystem>

#include "core/mesh.hpp"

namespace softinv {

/// Reads a tetrahedral mesh: legacy VTK unstructured grid (ASCII or BINARY) or Gmsh MSH 2.2 / 4.1 ASCII,
/// recognised by the first line ("# vtk DataFile", "$MeshFormat"). Tetrahedra are kept as in the file
/// (call orient_tets to flip inverted ones, validate_mesh to reject degenerate ones); surface holds
/// boundary_surface(T).
/// @throws ParseError  naming the file and the line (or byte offset) for unreadable, unknown or
///                     malformed files
TetMesh read_mesh(const std::filesystem::path& path);

/// Reads a triangle surface: an STL file (ASCII or binary), or the boundary surface of a tetrahedral mesh
/// file (then V holds every node of the volume mesh).
/// @throws ParseError  as read_mesh
TriangleMesh read_surface(const std::filesystem::path& path);

}  // namespace softinv
