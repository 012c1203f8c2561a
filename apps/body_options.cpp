#include "apps/body_options.hpp"

#include "core/errors.hpp"
#include "core/mesh_io.hpp"
#include "core/node_selector.hpp"

namespace softinv::app {

void add_body_options(CLI::App& cmd, BodyOptions& o, bool with_damping) {
  cmd.add_option("--mesh", o.mesh, "tetrahedral mesh (.vtk, .msh)")->required()->check(CLI::ExistingFile);
  cmd.add_option("--young", o.young, "Young's modulus (kPa for a mm mesh)")->capture_default_str();
  cmd.add_option("--poisson", o.poisson, "Poisson ratio")->capture_default_str();
  cmd.add_option("--density", o.density, "density (kg/mm^3 for a mm mesh)")->capture_default_str();
  cmd.add_option("--gravity", o.gravity, "gravity GX,GY,GZ (mm/s^2 for a mm mesh)")->capture_default_str();
  cmd.add_option("--fix", o.fix, "fix the nodes with AXIS<VALUE or AXIS>VALUE (repeatable)");
  cmd.add_option("--tip-load", o.tip_load, "AXIS>VALUE:FX,FY,FZ total force spread over the selected nodes");
  cmd.add_option("--model", o.model, "linear | corotational")
      ->check(CLI::IsMember({"linear", "corotational"}))
      ->capture_default_str();
  if (with_damping) {
    cmd.add_option("--rayleigh-mass", o.rayleigh_mass, "Rayleigh mass damping (1/s)")->capture_default_str();
    cmd.add_option("--rayleigh-stiffness", o.rayleigh_stiffness, "Rayleigh stiffness damping (s)")
        ->capture_default_str();
  }
}

namespace {
/// The nodes at the far end along the first fix's axis (within 1e-6 of the extreme coordinate's span).
std::vector<Index> free_end(const TetMesh& mesh, const std::vector<NodeSelector>& fixes) {
  const NodeSelector s = fixes.empty() ? NodeSelector{} : fixes.front();
  const double lo = mesh.V.col(s.axis).minCoeff();
  const double hi = mesh.V.col(s.axis).maxCoeff();
  const double tol = 1e-6 * (hi - lo);
  return s.below ? select_nodes(mesh.V, {s.axis, false, hi - tol}) : select_nodes(mesh.V, {s.axis, true, lo + tol});
}
}  // namespace

std::unique_ptr<DeformableBody> make_body(const BodyOptions& o, std::vector<Index>& loaded) {
  TetMesh mesh = read_mesh(o.mesh);
  BodySettings s;
  s.model = o.model == "linear" ? ElasticModel::Linear : ElasticModel::Corotational;
  s.mass_model = MassModel::Lumped;
  s.density = o.density;
  s.gravity = parse_vec3(o.gravity);
  s.rayleigh_mass = o.rayleigh_mass;
  s.rayleigh_stiffness = o.rayleigh_stiffness;
  auto body = std::make_unique<DeformableBody>(mesh, o.young, o.poisson, s);
  std::vector<NodeSelector> fixes;
  for (const auto& f : o.fix) {
    fixes.push_back(parse_node_selector(f));
    const auto nodes = select_nodes(mesh.V, fixes.back());
    if (nodes.empty()) throw InvalidArgument("--fix " + f + ": expected at least one node, got none");
    body->fix_nodes(nodes);
  }
  loaded.clear();
  for (const auto& l : o.tip_load) {
    const auto [selector, force] = parse_selected_load(l);
    const auto nodes = select_nodes(mesh.V, selector);
    if (nodes.empty()) throw InvalidArgument("--tip-load " + l + ": expected at least one node, got none");
    body->add_distributed_load(nodes, force);
    loaded.insert(loaded.end(), nodes.begin(), nodes.end());
  }
  if (loaded.empty()) loaded = free_end(mesh, fixes);
  return body;
}

}  // namespace softinv::app
