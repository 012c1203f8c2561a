#pragma once
/// @file rigid_point_body.hpp
/// A rigid 3-DoF point body: a fingertip whose position is driven by a force actuator (paper, Fig. 11).
/// Its system matrix is A = m I₃ (implicit Euler of a free point mass).

#include <vector>

#include "core/types.hpp"

namespace softinv {

class RigidPointBody {
 public:
  /// @param[in] position  initial position, mm
  /// @param[in] mass      kg (> 0)
  /// @param[in] gravity   mm/s² (zero for a fingertip held by its actuator)
  RigidPointBody(const Vec3& position, double mass, const Vec3& gravity = Vec3::Zero());

  /// A = m I₃; b = h m g (the free motion keeps the velocity and adds gravity).
  void assemble(double dt);
  [[nodiscard]] const SparseMatrix& system_matrix() const { return A_; }
  [[nodiscard]] const Eigen::VectorXd& free_rhs() const { return rhs_; }
  [[nodiscard]] const std::vector<bool>& fixed_dofs() const { return fixed_; }
  [[nodiscard]] double mass() const { return mass_; }

  Eigen::VectorXd x;  ///< (3) position, mm
  Eigen::VectorXd v;  ///< (3) velocity, mm/s

 private:
  double mass_;
  Vec3 gravity_;
  SparseMatrix A_;
  Eigen::VectorXd rhs_;
  std::vector<bool> fixed_{false, false, false};
};

}  // namespace softinv
