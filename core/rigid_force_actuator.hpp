#pragma once
/// @file rigid_force_actuator.hpp
/// Force actuator on a rigid 3-DoF body (a fingertip whose DoFs are its position): one row per actuated
/// axis k, H = e_k on the body's DoF k, δ = the position coordinate x_k (mm, absolute), λ = the force along
/// e_k (mN): dx = A⁻¹ e_k λ moves the fingertip along +e_k for λ > 0. The displacement limits bound the
/// position coordinate itself, and max_displacement_change its change per step.

#include <vector>

#include "core/actuator_limits.hpp"
#include "core/constraint_rows.hpp"

namespace softinv {

class RigidForceActuator {
 public:
  /// @param[in] body    index of a 3-DoF body (≥ 0)
  /// @param[in] axis    0, 1 or 2 (x, y, z)
  /// @param[in] limits  on the force (mN) and the position coordinate (mm)
  RigidForceActuator(int body, int axis, const ActuatorLimits& limits);

  /// δ(x) = x_body[axis], mm.
  [[nodiscard]] double value(const std::vector<Eigen::VectorXd>& x) const;
  /// Appends one row: δ_free = value(x), H = e_axis.
  void add_rows(const std::vector<Eigen::VectorXd>& x, ConstraintRows& rows) const;

  [[nodiscard]] int body() const { return body_; }
  [[nodiscard]] int axis() const { return axis_; }
  [[nodiscard]] const ActuatorLimits& limits() const { return limits_; }
  void set_limits(const ActuatorLimits& limits);

 private:
  int body_;
  int axis_;
  ActuatorLimits limits_;
};

/// The three actuators (x, y, z) of a fingertip body, with the same limits.
std::vector<RigidForceActuator> rigid_force_actuators(int body, const ActuatorLimits& limits);

}  // namespace softinv
