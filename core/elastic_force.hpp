#pragma once
/// @file elastic_force.hpp
/// Internal elastic forces of a tetrahedral body, co-rotational or small-strain linear, with per-element
/// Young's modulus and Poisson ratio, and the assembly of K = −∂f/∂x into a fixed pattern.

#include <vector>

#include <Eigen/Geometry>

#include "core/block_pattern.hpp"
#include "core/mesh.hpp"
#include "core/tet_element.hpp"

namespace softinv {

/// The element formulation.
enum class ElasticModel {
  Linear,        ///< small strain: f = −K₀ (x − X)
  Corotational,  ///< f = −R K₀ (Rᵀ x − X), R from the polar decomposition of F
};

/// Which tangent the assembly returns for the co-rotational model.
enum class TangentMode {
  Corotated,  ///< R K₀ Rᵀ, as SOFA does (SPD; one linearisation per step)
  Exact,      ///< the consistent tangent, rotation derivative included (for Newton's method)
};

/// Elastic forces of one body. Positions are flattened: node i at x[3i .. 3i+2].
class ElasticForce {
 public:
  /// @param[in] mesh     rest mesh (V (#V × 3) mm, T positively oriented); throws MeshError on bad tets
  /// @param[in] model    element formulation
  /// @param[in] young    (#T) Young's modulus per tet, kPa
  /// @param[in] poisson  (#T) Poisson ratio per tet, in (−1, 0.5)
  ElasticForce(const TetMesh& mesh, ElasticModel model, const Eigen::VectorXd& young, const Eigen::VectorXd& poisson);

  /// Updates the element rotations at positions x (3#V); call before force() and stiffness().
  void update_rotations(const Eigen::VectorXd& x);

  /// f += internal force at x (with the rotations of the last update_rotations), mN; returns the energy.
  double add_force(const Eigen::VectorXd& x, Eigen::VectorXd& f) const;

  /// Elastic energy at x, mN·mm (rotations recomputed locally; does not change the state).
  [[nodiscard]] double energy(const Eigen::VectorXd& x) const;

  /// Fills K's values (K must have pattern().zero_matrix()'s pattern) with −∂f/∂x at x.
  void assemble_stiffness(const Eigen::VectorXd& x, TangentMode mode, SparseMatrix& K);

  /// add_force and assemble_stiffness in one parallel pass over the elements (colour by colour: each tet's
  /// nodes are read once, and the force is summed in parallel too), without the energy.
  /// @param[in]     x  (3#V) positions, mm (the rotations of the last update_rotations)
  /// @param[in,out] f  (3#V) += the internal force at x, mN
  /// @param[out]    K  values overwritten with −∂f/∂x (pattern().zero_matrix()'s pattern), mN/mm
  void add_force_and_assemble_stiffness(const Eigen::VectorXd& x, TangentMode mode, Eigen::VectorXd& f,
                                        SparseMatrix& K) const;

  /// f += the force of the tets of `region` at x with their Young's modulus set to 1 (mN per kPa): the
  /// stiffness actuator's row, since the elastic force is linear in E.
  void add_region_force_per_unit_young(int region, const Eigen::VectorXd& x, Eigen::VectorXd& f) const;

  /// Sets the Young's modulus of every tet of `region`, kPa (> 0).
  void set_region_young(int region, double young);
  /// Sets the Young's modulus of one tet, kPa (> 0).
  void set_young(Index tet, double young);

  [[nodiscard]] const BlockPattern& pattern() const { return pattern_; }
  [[nodiscard]] const Eigen::VectorXd& young() const { return young_; }
  [[nodiscard]] const Eigen::VectorXd& poisson() const { return poisson_; }
  [[nodiscard]] ElasticModel model() const { return model_; }
  [[nodiscard]] const TetMesh& mesh() const { return mesh_; }
  /// Current rotation of tet e.
  [[nodiscard]] Mat3 rotation(Index e) const;

  /// Per-tet von Mises stress of the linear stress in the corotated frame, kPa (for output).
  [[nodiscard]] Eigen::VectorXd von_mises_stress(const Eigen::VectorXd& x) const;

 private:
  [[nodiscard]] std::array<Vec3, 4> rest_nodes(Index e) const;
  [[nodiscard]] std::array<Vec3, 4> current_nodes(Index e, const Eigen::VectorXd& x) const;
  /// Tet e's 12 × 12 stiffness at x under `mode`, with its rotation R.
  [[nodiscard]] Mat12 element_stiffness(Index e, const std::array<Vec3, 4>& x_e, const Mat3& R,
                                        TangentMode mode, const Lame& lame) const;

  TetMesh mesh_;
  ElasticModel model_;
  Eigen::VectorXd young_;
  Eigen::VectorXd poisson_;
  std::vector<TetRest> rest_;
  std::vector<Eigen::Quaterniond> rotation_;
  BlockPattern pattern_;
};

}  // namespace softinv
