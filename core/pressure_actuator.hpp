#pragma once
/// @file pressure_actuator.hpp
/// Surface pressure actuator: a closed cavity of a body given by its surface triangles, as SoftRobots'
/// SurfacePressureConstraint. δ is the cavity's volume growth (mm³) and λ the pressure (kPa): the force on the
/// body is Hᵀ λ with H = ∂V/∂x, the virtual work of a uniform pressure on the cavity's walls. λ > 0 inflates.
///
/// Orientation: by default the triangles are rows of the body's boundary surface (TetMesh::surface, outward
/// from the material), whose normals therefore point INTO the cavity; CavityOrientation::NormalsOutOfCavity
/// takes triangles whose normals point out of the enclosed volume (e.g. a closed body's outer surface).
///
/// V(x) = ∓ (1/6) Σ_f (a_f − o)·((b_f − o) × (c_f − o)) with o the centroid of the cavity's nodes; V does
/// not depend on o for a closed surface, o only keeps the terms small.

#include <vector>

#include "core/actuator_limits.hpp"
#include "core/constraint_rows.hpp"

namespace softinv {

/// Which way the cavity's triangles face.
enum class CavityOrientation {
  NormalsIntoCavity,   ///< boundary triangles of the surrounding material (TetMesh::surface rows)
  NormalsOutOfCavity,  ///< triangles oriented outward from the enclosed volume
};

class PressureActuator {
 public:
  /// @param[in] body         body index (≥ 0)
  /// @param[in] triangles    (#C × 3) node indices of the cavity's triangles; the surface must be closed and
  ///                         consistently oriented (each directed edge once, its reverse once), else throws
  ///                         InvalidArgument naming the first bad edge and the number of bad edges
  /// @param[in] rest_positions  (3#V) the body's rest positions, mm: gives the rest volume V₀ > 0
  /// @param[in] limits       bounds on the pressure λ (kPa) and the volume growth δ (mm³)
  PressureActuator(int body, const Eigen::MatrixX3i& triangles, const Eigen::VectorXd& rest_positions,
                   const ActuatorLimits& limits, CavityOrientation orientation = CavityOrientation::NormalsIntoCavity);

  /// Cavity volume at x, mm³.
  [[nodiscard]] double volume(const std::vector<Eigen::VectorXd>& x) const;
  /// Volume growth δ(x) = V(x) − V₀, mm³.
  [[nodiscard]] double value(const std::vector<Eigen::VectorXd>& x) const { return volume(x) - rest_volume_; }
  /// Appends one row: δ_free = value(x), H = ∂V/∂x at x.
  void add_rows(const std::vector<Eigen::VectorXd>& x, ConstraintRows& rows) const;

  [[nodiscard]] int body() const { return body_; }
  [[nodiscard]] double rest_volume() const { return rest_volume_; }
  [[nodiscard]] const ActuatorLimits& limits() const { return limits_; }
  void set_limits(const ActuatorLimits& limits);

 private:
  /// Volume at the body's DoF vector xb; adds ∂V/∂(node positions) to grad (#nodes_ × 3) when non-null.
  double volume_and_gradient(const Eigen::VectorXd& xb, Eigen::MatrixX3d* grad) const;
  [[nodiscard]] const Eigen::VectorXd& body_positions(const std::vector<Eigen::VectorXd>& x) const;

  int body_;
  std::vector<Index> nodes_;  // distinct nodes of the cavity
  Eigen::MatrixX3i local_;    // (#C × 3) triangles in indices into nodes_
  double sign_;               // +1: normals out of the cavity, −1: into it
  double rest_volume_ = 0.0;
  ActuatorLimits limits_;
};

}  // namespace softinv
