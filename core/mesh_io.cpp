/// @file mesh_io.cpp
#include "core/mesh_io.hpp"

#include <algorithm>
#include <cctype>
#include <string>
#include <string_view>

#include "core/errors.hpp"
#include "core/msh_reader.hpp"
#include "core/parse_cursor.hpp"
#include "core/stl_reader.hpp"
#include "core/vtk_reader.hpp"

namespace softinv {

namespace {

enum class MeshFormat { vtk, msh, stl, unknown };

MeshFormat detect_format(std::string_view bytes, const std::filesystem::path& path) {
  const std::size_t start = std::min(bytes.find_first_not_of(" \t\r\n"), bytes.size());
  const std::string_view head = bytes.substr(start);
  if (head.starts_with("# vtk DataFile")) return MeshFormat::vtk;
  if (head.starts_with("$MeshFormat")) return MeshFormat::msh;
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".stl" || head.starts_with("solid")) return MeshFormat::stl;
  return MeshFormat::unknown;
}

[[noreturn]] void unknown_format(const std::filesystem::path& path, std::string_view expected) {
  throw ParseError(path.string(), 1,
                   "unknown mesh format: expected " + std::string(expected) + ", got extension '" +
                       path.extension().string() + "' and no known first line");
}

}  // namespace

TetMesh read_mesh(const std::filesystem::path& path) {
  const std::string bytes = read_file_bytes(path);
  TetMesh mesh;
  switch (detect_format(bytes, path)) {
    case MeshFormat::vtk: mesh = parse_vtk(bytes, path.string()); break;
    case MeshFormat::msh: mesh = parse_msh(bytes, path.string()); break;
    case MeshFormat::stl:
      throw ParseError(path.string(), 1, "expected a volume mesh (legacy VTK or Gmsh MSH), got an STL surface");
    case MeshFormat::unknown: unknown_format(path, "legacy VTK ('# vtk DataFile') or Gmsh MSH ('$MeshFormat')");
  }
  mesh.surface = boundary_surface(mesh.T);
  return mesh;
}

TriangleMesh read_surface(const std::filesystem::path& path) {
  const std::string bytes = read_file_bytes(path);
  switch (detect_format(bytes, path)) {
    case MeshFormat::stl: return parse_stl(bytes, path.string());
    case MeshFormat::vtk:
    case MeshFormat::msh: {
      TetMesh mesh = read_mesh(path);
      return {std::move(mesh.V), std::move(mesh.surface)};
    }
    case MeshFormat::unknown: unknown_format(path, "STL, legacy VTK or Gmsh MSH");
  }
  unknown_format(path, "STL, legacy VTK or Gmsh MSH");
}

}  // namespace softinv
