#include "core/elastic_force.hpp"

#include <cmath>
#include <string>

#include "core/errors.hpp"

namespace softinv {

ElasticForce::ElasticForce(const TetMesh& mesh, ElasticModel model, const Eigen::VectorXd& young,
                           const Eigen::VectorXd& poisson)
    : mesh_(mesh), model_(model), young_(young), poisson_(poisson), pattern_(mesh.T, mesh.V) {
  const Index nt = mesh.num_tets();
  if (young.size() != nt || poisson.size() != nt) {
    throw InvalidArgument("ElasticForce: expected " + std::to_string(nt) + " Young's moduli and Poisson ratios, got " +
                          std::to_string(young.size()) + " and " + std::to_string(poisson.size()));
  }
  for (Index e = 0; e < nt; ++e) {
    if (!(young[e] > 0.0) || !(poisson[e] > -1.0 && poisson[e] < 0.5)) {
      throw InvalidArgument("ElasticForce: tet " + std::to_string(e) + ": expected E > 0 and -1 < nu < 0.5, got E = " +
                            std::to_string(young[e]) + ", nu = " + std::to_string(poisson[e]));
    }
  }
  validate_mesh(mesh, "ElasticForce");
  rest_.resize(static_cast<std::size_t>(nt));
  rotation_.assign(static_cast<std::size_t>(nt), Eigen::Quaterniond::Identity());
  for (Index e = 0; e < nt; ++e) rest_[static_cast<std::size_t>(e)] = make_tet_rest(rest_nodes(e));
}

std::array<Vec3, 4> ElasticForce::rest_nodes(Index e) const {
  std::array<Vec3, 4> X;
  for (int i = 0; i < 4; ++i) X[i] = mesh_.V.row(mesh_.T(e, i)).transpose();
  return X;
}

std::array<Vec3, 4> ElasticForce::current_nodes(Index e, const Eigen::VectorXd& x) const {
  std::array<Vec3, 4> xe;
  for (int i = 0; i < 4; ++i) xe[i] = x.segment<3>(3 * mesh_.T(e, i));
  return xe;
}

Mat3 ElasticForce::rotation(Index e) const {
  return model_ == ElasticModel::Linear ? Mat3::Identity() : rotation_[static_cast<std::size_t>(e)].toRotationMatrix();
}

void ElasticForce::update_rotations(const Eigen::VectorXd& x) {
  if (model_ == ElasticModel::Linear) return;
  const Index nt = mesh_.num_tets();
#pragma omp parallel for schedule(static)
  for (Index e = 0; e < nt; ++e) {
    const Mat3 F = deformation_gradient(rest_[static_cast<std::size_t>(e)], current_nodes(e, x));
    polar_rotation(F, rotation_[static_cast<std::size_t>(e)]);
  }
}

double ElasticForce::add_force(const Eigen::VectorXd& x, Eigen::VectorXd& f) const {
  double energy = 0.0;
  Vec12 fe;
  for (Index e = 0; e < mesh_.num_tets(); ++e) {
    const auto k = static_cast<std::size_t>(e);
    energy += tet_force(rest_[k], rest_nodes(e), current_nodes(e, x), rotation(e),
                        lame_from_young_poisson(young_[e], poisson_[e]), fe);
    for (int i = 0; i < 4; ++i) f.segment<3>(3 * mesh_.T(e, i)) += fe.segment<3>(3 * i);
  }
  return energy;
}

double ElasticForce::energy(const Eigen::VectorXd& x) const {
  double energy = 0.0;
  Vec12 fe;
  for (Index e = 0; e < mesh_.num_tets(); ++e) {
    const auto k = static_cast<std::size_t>(e);
    Eigen::Quaterniond q = rotation_[k];
    const Mat3 R = model_ == ElasticModel::Linear
                       ? Mat3::Identity()
                       : polar_rotation(deformation_gradient(rest_[k], current_nodes(e, x)), q);
    energy += tet_force(rest_[k], rest_nodes(e), current_nodes(e, x), R, lame_from_young_poisson(young_[e], poisson_[e]), fe);
  }
  return energy;
}

Mat12 ElasticForce::element_stiffness(Index e, const std::array<Vec3, 4>& x_e, const Mat3& R,
                                      TangentMode mode, const Lame& lame) const {
  const auto k = static_cast<std::size_t>(e);
  if (model_ == ElasticModel::Linear) return tet_linear_stiffness(rest_[k], lame);
  if (mode == TangentMode::Corotated) return tet_corotated_stiffness(rest_[k], R, lame);
  return tet_exact_stiffness(rest_[k], rest_nodes(e), x_e, R, lame);
}

void ElasticForce::assemble_stiffness(const Eigen::VectorXd& x, TangentMode mode, SparseMatrix& K) {
  pattern_.assemble_elements(
      [&](Index e) -> Mat12 {
        return element_stiffness(e, current_nodes(e, x), rotation(e), mode,
                                 lame_from_young_poisson(young_[e], poisson_[e]));
      },
      K);
}

void ElasticForce::add_force_and_assemble_stiffness(const Eigen::VectorXd& x, TangentMode mode,
                                                    Eigen::VectorXd& f, SparseMatrix& K) const {
  pattern_.zero_values(K);
  pattern_.for_each_element_by_colour([&](int e) {
    const auto k = static_cast<std::size_t>(e);
    const std::array<Vec3, 4> x_e = current_nodes(e, x);
    const Mat3 R = rotation(e);
    const Lame lame = lame_from_young_poisson(young_[e], poisson_[e]);
    Vec12 fe;
    tet_force(rest_[k], rest_nodes(e), x_e, R, lame, fe);
    for (int i = 0; i < 4; ++i) f.segment<3>(3 * mesh_.T(e, i)) += fe.segment<3>(3 * i);
    pattern_.add_element(e, element_stiffness(e, x_e, R, mode, lame), K);
  });
}

void ElasticForce::add_region_force_per_unit_young(int region, const Eigen::VectorXd& x, Eigen::VectorXd& f) const {
  Vec12 fe;
  for (Index e = 0; e < mesh_.num_tets(); ++e) {
    if (mesh_.region[e] != region) continue;
    tet_force(rest_[static_cast<std::size_t>(e)], rest_nodes(e), current_nodes(e, x), rotation(e),
              lame_from_young_poisson(1.0, poisson_[e]), fe);
    for (int i = 0; i < 4; ++i) f.segment<3>(3 * mesh_.T(e, i)) += fe.segment<3>(3 * i);
  }
}

void ElasticForce::set_region_young(int region, double young) {
  if (!(young > 0.0) || !std::isfinite(young)) {
    throw InvalidArgument("set_region_young: expected E > 0, got " + std::to_string(young));
  }
  for (Index e = 0; e < mesh_.num_tets(); ++e) {
    if (mesh_.region[e] == region) young_[e] = young;
  }
}

void ElasticForce::set_young(Index tet, double young) {
  if (tet < 0 || tet >= mesh_.num_tets() || !(young > 0.0) || !std::isfinite(young)) {
    throw InvalidArgument("set_young: expected a tet in [0, " + std::to_string(mesh_.num_tets()) + ") and E > 0, got " +
                          std::to_string(tet) + ", " + std::to_string(young));
  }
  young_[tet] = young;
}

Eigen::VectorXd ElasticForce::von_mises_stress(const Eigen::VectorXd& x) const {
  Eigen::VectorXd out(mesh_.num_tets());
  for (Index e = 0; e < mesh_.num_tets(); ++e) {
    const auto k = static_cast<std::size_t>(e);
    const Mat3 R = rotation(e);
    const auto xe = current_nodes(e, x);
    const auto Xe = rest_nodes(e);
    Mat3 H = Mat3::Zero();
    for (int i = 0; i < 4; ++i) H += (R.transpose() * xe[i] - Xe[i]) * rest_[k].grad[i].transpose();
    const Mat3 eps = 0.5 * (H + H.transpose());
    const Lame l = lame_from_young_poisson(young_[e], poisson_[e]);
    const Mat3 s = l.lambda * eps.trace() * Mat3::Identity() + 2.0 * l.mu * eps;
    const Mat3 dev = s - s.trace() / 3.0 * Mat3::Identity();
    out[e] = std::sqrt(1.5 * (dev.array() * dev.array()).sum());
  }
  return out;
}

}  // namespace softinv
