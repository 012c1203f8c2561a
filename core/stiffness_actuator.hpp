#pragma once
/// @file stiffness_actuator.hpp
/// Stiffness actuator: the Young's modulus of one region of a body is the actuation (the spherical robot's
/// 20 jamming cells). λ = ΔE, the change of the region's modulus this step, kPa.
///
/// Sign convention. The internal elastic force is linear in E at fixed positions and rotations:
/// f(x; E + ΔE) − f(x; E) = ΔE · g(x), with g = ElasticForce::add_region_force_per_unit_young (mN per kPa).
/// The correction dx = A⁻¹ Hᵀ λ must be the response to that force change, so the row is H = gᵀ (the row
/// holds the region's force per unit modulus, not a derivative of a displacement).
///
/// What δ means. For this row δ = H (x − x_free) = g·dx: the work per unit modulus of the region's force
/// along the correction (mN·mm/kPa). It is not a physical displacement and has no bound: δ_free = 0 and the
/// displacement limits are infinite; the bounds act on λ only (limits()):
///   λ ∈ [max(E_min − E, −r E), min(E_max − E, r E)],
/// with E the region's current modulus and r the largest relative change per step (|ΔE| ≤ r E).
/// After the solve, apply() sets E ← E + λ.
///
/// g is evaluated with the rotations of the ElasticForce's last update_rotations() (the step's
/// linearisation, which the simulation loop computes before the free motion).

#include <vector>

#include "core/actuator_limits.hpp"
#include "core/constraint_rows.hpp"
#include "core/elastic_force.hpp"

namespace softinv {

/// Bounds of a region's Young's modulus, kPa, and of its relative change per step.
struct StiffnessLimits {
  double young_min = 0.0;                          ///< E_min ≥ 0
  double young_max = ActuatorLimits::kInf;         ///< E_max ≥ E_min
  double max_relative_change = ActuatorLimits::kInf;  ///< r > 0: |ΔE| ≤ r E per step
};

class StiffnessActuator {
 public:
  /// @param[in] body     body index (≥ 0) of `elastic`
  /// @param[in] elastic  the body's elastic force; must outlive the actuator
  /// @param[in] region   a region id with at least one tet (else InvalidArgument naming it)
  /// @param[in] limits   modulus bounds; the current modulus must lie within them
  StiffnessActuator(int body, const ElasticForce& elastic, int region, const StiffnessLimits& limits);

  /// The region's current Young's modulus (that of its first tet), kPa.
  [[nodiscard]] double young() const;
  /// The actuator's value: its current modulus E, kPa (δ of the row is not E; see the file comment).
  [[nodiscard]] double value(const std::vector<Eigen::VectorXd>& /*x*/) const { return young(); }
  /// Bounds of this step: force bounds on λ = ΔE as above, displacement unbounded.
  [[nodiscard]] ActuatorLimits limits() const;
  /// Appends one row: δ_free = 0, H = g(x_body)ᵀ (entries on the region's nodes only).
  void add_rows(const std::vector<Eigen::VectorXd>& x, ConstraintRows& rows) const;
  /// Applies the solution: the region's modulus becomes E + λ (must stay > 0).
  void apply(double lambda, ElasticForce& elastic) const;

  [[nodiscard]] int body() const { return body_; }
  [[nodiscard]] int region() const { return region_; }
  [[nodiscard]] const StiffnessLimits& stiffness_limits() const { return limits_; }

 private:
  int body_;
  const ElasticForce* elastic_;
  int region_;
  Index first_tet_ = -1;
  std::vector<Index> dofs_;  // DoFs of the region's nodes, ascending
  StiffnessLimits limits_;
};

}  // namespace softinv
