#pragma once
/// @file deformable_body.hpp
/// A deformable tetrahedral body: mesh, material, mass, damping, gravity, fixed nodes, loads, state, and
/// the assembly of its implicit-Euler system A = (1 + h α_m) M + h (h + α_k) K (pattern computed once,
/// values refilled in place each step).

#include <vector>

#include "core/elastic_force.hpp"

namespace softinv {

/// How the mass is distributed.
enum class MassModel {
  Uniform,     ///< total mass spread equally over the nodes (SOFA's UniformMass)
  Lumped,      ///< ρ × (a quarter of the volume of each adjacent tet)
  Consistent,  ///< ρ V/20 (1 + δᵢⱼ) per tet
};

/// Everything of a body that is not its mesh.
struct BodySettings {
  ElasticModel model = ElasticModel::Corotational;
  MassModel mass_model = MassModel::Uniform;
  double total_mass = 0.042;        ///< kg, for MassModel::Uniform
  double density = 1e-6;            ///< kg/mm³ (1000 kg/m³), for Lumped and Consistent
  double rayleigh_mass = 0.0;       ///< α_m, 1/s
  double rayleigh_stiffness = 0.0;  ///< α_k, s
  Vec3 gravity = Vec3::Zero();      ///< mm/s²
  TangentMode tangent = TangentMode::Corotated;
};

/// A deformable body. Positions and velocities are flattened: node i at [3i, 3i+3).
class DeformableBody {
 public:
  /// @param[in] mesh     rest mesh, mm
  /// @param[in] young    (#T) Young's modulus per tet, kPa
  /// @param[in] poisson  (#T) Poisson ratio per tet
  DeformableBody(const TetMesh& mesh, const Eigen::VectorXd& young, const Eigen::VectorXd& poisson,
                 const BodySettings& settings);
  /// Same E and ν for every tet.
  DeformableBody(const TetMesh& mesh, double young, double poisson, const BodySettings& settings);

  /// Fixes the 3 DoFs of each node (projected out: identity rows and columns of A, zero velocity).
  void fix_nodes(const std::vector<Index>& nodes);
  /// Adds a force on a node, mN (accumulates).
  void add_point_load(Index node, const Vec3& force);
  /// Spreads a total force equally over the given nodes, mN.
  void add_distributed_load(const std::vector<Index>& nodes, const Vec3& total_force);
  /// Adds a surface traction on triangles (each traction·area split in thirds onto its nodes), kPa.
  void add_surface_traction(const Eigen::MatrixX3i& triangles, const Vec3& traction);

  /// Assembles, at the current (x, v), the force f(x), K, the system matrix A and the free-motion
  /// right-hand side b = h (f + f_ext − h K v − D v), D = α_m M + α_k K. Fixed DoFs are projected.
  void assemble(double dt);

  /// Internal + external force at the current state minus damping, projected: the residual of statics
  /// when v = 0 (mN).
  [[nodiscard]] Eigen::VectorXd total_force(const Eigen::VectorXd& x, double load_factor = 1.0);

  /// Sets to zero the components of a DoF vector at fixed DoFs.
  void project(Eigen::VectorXd& dofs) const;

  [[nodiscard]] const SparseMatrix& system_matrix() const { return A_; }
  [[nodiscard]] const SparseMatrix& stiffness() const { return K_; }
  [[nodiscard]] const SparseMatrix& mass() const { return M_; }
  [[nodiscard]] const Eigen::VectorXd& free_rhs() const { return rhs_; }
  [[nodiscard]] const Eigen::VectorXd& external_force() const { return f_ext_; }
  [[nodiscard]] const std::vector<bool>& fixed_dofs() const { return fixed_; }
  [[nodiscard]] Index num_dofs() const { return x.size(); }
  [[nodiscard]] ElasticForce& elastic() { return elastic_; }
  [[nodiscard]] const ElasticForce& elastic() const { return elastic_; }
  [[nodiscard]] const TetMesh& mesh() const { return elastic_.mesh(); }
  [[nodiscard]] const BodySettings& settings() const { return settings_; }
  [[nodiscard]] const Eigen::VectorXd& rest_positions() const { return x_rest_; }
  /// Total mass, kg.
  [[nodiscard]] double total_mass() const;
  /// Kinetic energy ½ vᵀ M v, mN·mm.
  [[nodiscard]] double kinetic_energy() const;
  /// Linear momentum M v summed per axis, kg·mm/s.
  [[nodiscard]] Vec3 momentum() const;

  Eigen::VectorXd x;  ///< (3#V) positions, mm
  Eigen::VectorXd v;  ///< (3#V) velocities, mm/s

 private:
  /// rhs_ = h (force_ − (h + α_k) K v − α_m M v), the free motion's right-hand side before projection.
  void set_free_motion_rhs(double dt);
  void build_mass();
  void apply_fixed(SparseMatrix& A) const;

  BodySettings settings_;
  ElasticForce elastic_;
  SparseMatrix M_, K_, A_;
  Eigen::VectorXd x_rest_, f_ext_, gravity_force_, rhs_, force_;
  std::vector<bool> fixed_;
  std::vector<Index> fixed_entries_;  // value indices in fixed rows or columns
};

}  // namespace softinv
