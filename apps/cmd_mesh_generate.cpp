/// @file cmd_mesh_generate.cpp
/// `softinv mesh generate SHAPE (--size H | --nodes N | --scale S) --out FILE.vtk`: writes a generated
/// tetrahedral mesh of one of the paper's robot shapes (default parameters, mm) as legacy VTK ASCII.

#include <chrono>
#include <iostream>
#include <memory>
#include <string>

#include "apps/commands.hpp"
#include "core/errors.hpp"
#include "core/mesh_generation.hpp"

namespace softinv::app {
namespace {

struct MeshGenerateOptions {
  std::string shape;
  double size = 0.0;   ///< mm; 0: unset
  long nodes = 0;      ///< 0: unset
  double scale = 0.0;  ///< 0: unset
  std::string out;
};

ShapeParams shape_params(const std::string& shape) {
  if (shape == "box") return BoxParams{};
  if (shape == "ring") return RingParams{};
  if (shape == "trunk") return TrunkParams{};
  if (shape == "icosahedral") return IcosahedralBodyParams{};
  if (shape == "cup") return CupParams{};
  throw InvalidArgument("mesh generate: expected SHAPE box|ring|trunk|icosahedral|cup, got '" + shape + "'");
}

void run_mesh_generate(const MeshGenerateOptions& o) {
  const ShapeParams params = shape_params(o.shape);
  const auto start = std::chrono::steady_clock::now();
  SizedMesh result;
  if (o.nodes > 0) {
    result = generate_mesh_for_node_count(params, o.nodes);
  } else if (o.scale > 0.0) {
    result = generate_mesh_scaled(params, o.scale);
  } else {
    const double h = o.size > 0.0 ? o.size : default_size(params);
    result = SizedMesh{generate_mesh(params, h), h, 1};
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  write_vtk_ascii(result.mesh, o.out);
  std::cout << o.shape << ": h = " << result.size << " mm, " << result.mesh.num_nodes() << " nodes ("
            << reference_node_count(params) << " in the paper's mesh), " << result.mesh.num_tets()
            << " tetrahedra, " << result.mesh.surface.rows() << " surface triangles, " << result.runs
            << " generator run(s), " << seconds << " s -> " << o.out << "\n";
}

}  // namespace

void add_mesh_generate_command(CLI::App& mesh) {
  auto options = std::make_shared<MeshGenerateOptions>();
  CLI::App* cmd =
      mesh.add_subcommand("generate", "Generate a tetrahedral mesh of a robot shape (mm), write VTK");
  cmd->add_option("shape", options->shape, "box | ring | trunk | icosahedral | cup")
      ->required()
      ->check(CLI::IsMember({"box", "ring", "trunk", "icosahedral", "cup"}));
  auto* size =
      cmd->add_option("--size", options->size, "characteristic element length h, mm (default: the shape's)")
          ->check(CLI::PositiveNumber);
  auto* nodes = cmd->add_option("--nodes", options->nodes, "target node count (searches h)")
                    ->check(CLI::Range(8L, 100000000L));
  auto* scale = cmd->add_option("--scale", options->scale, "target = scale x the paper's node count")
                    ->check(CLI::PositiveNumber);
  size->excludes(nodes)->excludes(scale);
  nodes->excludes(scale);
  cmd->add_option("--out", options->out, "output file, legacy VTK ASCII (.vtk)")->required();
  cmd->callback([options] { run_mesh_generate(*options); });
}

}  // namespace softinv::app
