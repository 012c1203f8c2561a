#include "core/deformable_body.hpp"

#include <cmath>
#include <string>

#include "core/errors.hpp"

namespace softinv {

namespace {
Eigen::VectorXd flatten(const Eigen::MatrixX3d& V) {
  Eigen::VectorXd x(3 * V.rows());
  for (Index i = 0; i < V.rows(); ++i) x.segment<3>(3 * i) = V.row(i).transpose();
  return x;
}
}  // namespace

DeformableBody::DeformableBody(const TetMesh& mesh, const Eigen::VectorXd& young, const Eigen::VectorXd& poisson,
                               const BodySettings& settings)
    : x(flatten(mesh.V)), v(Eigen::VectorXd::Zero(3 * mesh.num_nodes())), settings_(settings),
      elastic_(mesh, settings.model, young, poisson) {
  x_rest_ = x;
  f_ext_ = Eigen::VectorXd::Zero(x.size());
  fixed_.assign(static_cast<std::size_t>(x.size()), false);
  K_ = elastic_.pattern().zero_matrix();
  A_ = K_;
  build_mass();
}

DeformableBody::DeformableBody(const TetMesh& mesh, double young, double poisson, const BodySettings& settings)
    : DeformableBody(mesh, Eigen::VectorXd::Constant(mesh.num_tets(), young),
                     Eigen::VectorXd::Constant(mesh.num_tets(), poisson), settings) {}

void DeformableBody::build_mass() {
  const TetMesh& mesh = elastic_.mesh();
  M_ = elastic_.pattern().zero_matrix();
  double* values = M_.valuePtr();
  const Index n = mesh.num_nodes();
  if (settings_.mass_model == MassModel::Consistent) {
    std::vector<Mat12> Me(static_cast<std::size_t>(mesh.num_tets()));
    for (Index e = 0; e < mesh.num_tets(); ++e) {
      std::array<Vec3, 4> X;
      for (int i = 0; i < 4; ++i) X[i] = mesh.V.row(mesh.T(e, i)).transpose();
      const double m = settings_.density * make_tet_rest(X).volume / 20.0;
      Mat12& M = Me[static_cast<std::size_t>(e)];
      M.setZero();
      for (int a = 0; a < 4; ++a) {
        for (int b = 0; b < 4; ++b) M.block<3, 3>(3 * a, 3 * b) = (a == b ? 2.0 : 1.0) * m * Mat3::Identity();
      }
    }
    elastic_.pattern().assemble(Me, M_);
  } else {
    const Eigen::VectorXd node_volume = lumped_node_volumes(mesh);
    for (Index i = 0; i < n; ++i) {
      const double m = settings_.mass_model == MassModel::Uniform ? settings_.total_mass / static_cast<double>(n)
                                                                  : settings_.density * node_volume[i];
      for (int d = 0; d < 3; ++d) values[elastic_.pattern().diagonal_index(3 * i + d)] = m;
    }
  }
  Eigen::VectorXd g(3 * n);
  for (Index i = 0; i < n; ++i) g.segment<3>(3 * i) = settings_.gravity;
  gravity_force_ = M_ * g;
}

void DeformableBody::fix_nodes(const std::vector<Index>& nodes) {
  for (Index node : nodes) {
    if (node < 0 || node >= elastic_.mesh().num_nodes()) {
      throw InvalidArgument("fix_nodes: expected a node in [0, " + std::to_string(elastic_.mesh().num_nodes()) +
                            "), got " + std::to_string(node));
    }
    for (int d = 0; d < 3; ++d) fixed_[static_cast<std::size_t>(3 * node + d)] = true;
    v.segment<3>(3 * node).setZero();
  }
  fixed_entries_ = elastic_.pattern().entries_touching(fixed_);
}

void DeformableBody::add_point_load(Index node, const Vec3& force) {
  if (node < 0 || node >= elastic_.mesh().num_nodes()) {
    throw InvalidArgument("add_point_load: expected a node in [0, " + std::to_string(elastic_.mesh().num_nodes()) +
                          "), got " + std::to_string(node));
  }
  f_ext_.segment<3>(3 * node) += force;
}

void DeformableBody::add_distributed_load(const std::vector<Index>& nodes, const Vec3& total_force) {
  if (nodes.empty()) throw InvalidArgument("add_distributed_load: expected at least one node, got none");
  for (Index node : nodes) add_point_load(node, total_force / static_cast<double>(nodes.size()));
}

void DeformableBody::add_surface_traction(const Eigen::MatrixX3i& triangles, const Vec3& traction) {
  const TetMesh& mesh = elastic_.mesh();
  for (Index t = 0; t < triangles.rows(); ++t) {
    const Vec3 a = mesh.V.row(triangles(t, 0)).transpose();
    const Vec3 b = mesh.V.row(triangles(t, 1)).transpose();
    const Vec3 c = mesh.V.row(triangles(t, 2)).transpose();
    const double area = 0.5 * (b - a).cross(c - a).norm();
    for (int k = 0; k < 3; ++k) add_point_load(triangles(t, k), traction * area / 3.0);
  }
}

void DeformableBody::project(Eigen::VectorXd& dofs) const {
  for (std::size_t i = 0; i < fixed_.size(); ++i) {
    if (fixed_[i]) dofs[static_cast<Index>(i)] = 0.0;
  }
}

void DeformableBody::apply_fixed(SparseMatrix& A) const {
  double* values = A.valuePtr();
  for (Index k : fixed_entries_) values[k] = 0.0;
  for (std::size_t i = 0; i < fixed_.size(); ++i) {
    if (fixed_[i]) values[elastic_.pattern().diagonal_index(static_cast<Index>(i))] = 1.0;
  }
}

Eigen::VectorXd DeformableBody::total_force(const Eigen::VectorXd& positions, double load_factor) {
  elastic_.update_rotations(positions);
  Eigen::VectorXd f = load_factor * (f_ext_ + gravity_force_);
  elastic_.add_force(positions, f);
  project(f);
  return f;
}

void DeformableBody::assemble(double dt) {
  elastic_.update_rotations(x);
  force_ = f_ext_ + gravity_force_;
  elastic_.add_force_and_assemble_stiffness(x, settings_.tangent, force_, K_);
  const double am = settings_.rayleigh_mass;
  const double ak = settings_.rayleigh_stiffness;
  const Index nnz = K_.nonZeros();
  const double mfac = 1.0 + dt * am;
  const double kfac = dt * (dt + ak);
  const double* k = K_.valuePtr();
  const double* m = M_.valuePtr();
  double* a = A_.valuePtr();
#pragma omp parallel for schedule(static)
  for (Index i = 0; i < nnz; ++i) a[i] = mfac * m[i] + kfac * k[i];
  apply_fixed(A_);
  // b = h (f − h K v − D v) with D v = α_m M v + α_k K v.
  set_free_motion_rhs(dt);
  project(rhs_);
  for (Index i = 0; i < rhs_.size(); ++i) {
    if (!std::isfinite(rhs_[i])) {
      throw NumericalError("assemble: non-finite force at DoF " + std::to_string(i) + " (node " + std::to_string(i / 3) +
                           ")");
    }
  }
}

void DeformableBody::set_free_motion_rhs(double dt) {
  const double am = settings_.rayleigh_mass;
  const double kv_factor = dt + settings_.rayleigh_stiffness;
  if (settings_.tangent == TangentMode::Exact) {  // the consistent tangent is not symmetric
    rhs_ = dt * (force_ - kv_factor * (K_ * v) - am * (M_ * v));
    return;
  }
  // K and M are symmetric and share one pattern, so row j of (kv_factor K + am M) v is column j's entries
  // against v: a gather per column, in parallel (Eigen's column-major product scatters, on one thread).
  const Index n = K_.cols();
  rhs_.resize(n);
  const int* outer = K_.outerIndexPtr();
  const int* inner = K_.innerIndexPtr();
  const double* k = K_.valuePtr();
  const double* m = M_.valuePtr();
#pragma omp parallel for schedule(static)
  for (Index j = 0; j < n; ++j) {
    double damped = 0.0;
    for (int p = outer[j]; p < outer[j + 1]; ++p) damped += (kv_factor * k[p] + am * m[p]) * v[inner[p]];
    rhs_[j] = dt * (force_[j] - damped);
  }
}

double DeformableBody::total_mass() const { return M_.sum() / 3.0; }

double DeformableBody::kinetic_energy() const { return 0.5 * v.dot(M_ * v); }

Vec3 DeformableBody::momentum() const {
  const Eigen::VectorXd p = M_ * v;
  Vec3 total = Vec3::Zero();
  for (Index i = 0; i < p.size() / 3; ++i) total += p.segment<3>(3 * i);
  return total;
}

}  // namespace softinv
