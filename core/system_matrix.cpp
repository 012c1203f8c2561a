#include "core/system_matrix.hpp"

#include "core/deformable_body.hpp"

namespace softinv {

SparseMatrix rest_system_matrix(const TetMesh& mesh, const RestSystemParams& params,
                                const std::vector<Index>& fixed_nodes) {
  BodySettings settings;
  settings.total_mass = params.total_mass;
  settings.rayleigh_mass = params.rayleigh_mass;
  settings.rayleigh_stiffness = params.rayleigh_stiffness;
  DeformableBody body(mesh, params.young, params.poisson, settings);
  body.fix_nodes(fixed_nodes);
  body.assemble(params.dt);
  return body.system_matrix();
}

}  // namespace softinv
