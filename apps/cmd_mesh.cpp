/// @file cmd_mesh.cpp
/// `softinv mesh info FILE`: counts, bounding box, element quality and bad tetrahedra of a mesh file.

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>
#include <string>

#include "apps/commands.hpp"
#include "core/mesh.hpp"
#include "core/mesh_io.hpp"

namespace softinv::app {

namespace {

void print_box(const Eigen::MatrixX3d& V) {
  if (V.rows() == 0) return;
  const Eigen::RowVector3d lo = V.colwise().minCoeff(), hi = V.colwise().maxCoeff();
  std::cout << "bounding box:      [" << lo(0) << ", " << hi(0) << "] x [" << lo(1) << ", " << hi(1) << "] x ["
            << lo(2) << ", " << hi(2) << "] mm\n";
}

void print_surface_info(const std::string& file) {
  const TriangleMesh s = read_surface(file);
  std::cout << "file:              " << file << "\nvertices:          " << s.V.rows()
            << "\ntriangles:         " << s.F.rows() << "\n";
  print_box(s.V);
}

void print_quality(const TetMesh& mesh) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (Index t = 0; t < mesh.num_tets(); ++t) {
    const double q = tet_quality(mesh.V.row(mesh.T(t, 0)), mesh.V.row(mesh.T(t, 1)), mesh.V.row(mesh.T(t, 2)),
                                 mesh.V.row(mesh.T(t, 3)));
    lo = std::min(lo, q);
    hi = std::max(hi, q);
  }
  if (mesh.num_tets() > 0) std::cout << "tet quality:       min " << lo << ", max " << hi << " (1 = regular)\n";
}

void print_mesh_info(const std::string& file) {
  TetMesh mesh = read_mesh(file);
  const Index flipped = orient_tets(mesh);
  std::cout << std::setprecision(6) << "file:              " << file << "\nnodes:             " << mesh.num_nodes()
            << "\ntetrahedra:        " << mesh.num_tets() << "\nsurface triangles: " << mesh.surface.rows() << "\n";
  if (mesh.region.size() > 0)
    std::cout << "regions:           " << mesh.region.minCoeff() << " .. " << mesh.region.maxCoeff() << "\n";
  print_box(mesh.V);
  print_quality(mesh);
  if (flipped > 0) std::cout << "inverted tets:     " << flipped << " (flipped by orient_tets; quality shown after)\n";
  const std::vector<BadTet> bad = find_bad_tets(mesh.V, mesh.T);
  std::cout << "bad tets:          " << bad.size() << "\n";
  constexpr std::size_t kShown = 20;
  for (std::size_t i = 0; i < std::min(kShown, bad.size()); ++i)
    std::cout << "  #" << bad[i].index << " volume " << bad[i].volume << " mm^3: " << bad[i].reason << "\n";
  if (bad.size() > kShown) std::cout << "  ... " << bad.size() - kShown << " more\n";
}

}  // namespace

CLI::App& add_mesh_command(CLI::App& app) {
  CLI::App* mesh = app.add_subcommand("mesh", "Inspect and generate tetrahedral meshes");
  mesh->require_subcommand(1);
  CLI::App* info = mesh->add_subcommand("info", "Print counts, bounding box, element quality and bad tetrahedra");
  auto file = std::make_shared<std::string>();
  info->add_option("FILE", *file, "mesh file: legacy VTK, Gmsh MSH 2.2/4.1 (ASCII) or STL")->required();
  info->callback([file] {
    std::string ext = std::filesystem::path(*file).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    ext == ".stl" ? print_surface_info(*file) : print_mesh_info(*file);
  });
  return *mesh;
}

}  // namespace softinv::app
