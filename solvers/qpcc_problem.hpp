#pragma once
/// @file qpcc_problem.hpp
/// The QPCC of the paper (sections III-C to III-E) in constraint space: the compliance W and the free
/// displacements δ_free of effectors, actuators and contacts, the actuator limits and the well-posedness
/// terms. Independent of the FEM: the simulation fills it from its W_ij blocks.
///
/// Variables λ = [λa; λc], λc = (λn, λt1, λt2) per contact. Minimise
///     f(λ) = ½ Σ_i w_i (δe,i)² + ½ ε λaᵀ Waa λa,   δ = W_{·,x} λ + δ_free   (x: actuator and contact
///     columns)
/// subject to the actuator force and displacement bounds, Σ λn ≥ λc,min (optional), and per contact
/// either inactive (λn = λt = 0, δn ≥ 0) or sticking (λn ≥ 0, δn = δt1 = δt2 = 0).
///
/// Variant with Coulomb friction (Problem::friction_coefficient μ, a solver variant beyond the paper, whose
/// section V names the missing sliding contacts as its main limit): a sticking contact's force lies in the
/// friction pyramid |λd| ≤ μ λn, |λe| ≤ μ λn, and two more modes slide: forward, δn = 0, λd = −μ λn,
/// λe = 0 and a slip δd ≥ 0; back, the same with λd = +μ λn and δd ≤ 0. Here d is the unit direction of a
/// reference slip (Problem::friction_slip, else the free slip (δt1, δt2)_free; t1 where it is zero) and
/// e ⟂ d, both in the contact's tangent plane; λd = d · (λt1, λt2), δd likewise. The sliding line is thus
/// fixed per QPCC (one linearisation per time step): a contact slides along ±d, and its slip across d (δe)
/// is free.

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

namespace softinv::qpcc {

using Index = Eigen::Index;

/// A contact's mode in a QP piece (Result::sticking and the warm start hold these values).
inline constexpr std::uint8_t kInactive = 0;  ///< λ = 0, δn ≥ 0
inline constexpr std::uint8_t kSticking = 1;  ///< λn ≥ 0, δ = 0 (and λ in the friction pyramid with friction)
/// Friction only: λn ≥ 0, δn = 0, λd = −μ λn, λe = 0, δd ≥ 0 (sliding forward along d).
inline constexpr std::uint8_t kSliding = 2;
/// Friction only: λn ≥ 0, δn = 0, λd = +μ λn, λe = 0, δd ≤ 0 (sliding back).
inline constexpr std::uint8_t kSlidingBack = 3;

/// Limits of one actuator; an empty optional is no bound. Per-step variation limits are folded in by the
/// caller.
struct ActuatorLimits {
  std::optional<double> force_min;  ///< λa ≥ force_min (force units, mN for cables)
  std::optional<double> force_max;  ///< λa ≤ force_max
  std::optional<double> disp_min;   ///< δa ≥ disp_min (displacement units, mm for cables)
  std::optional<double> disp_max;   ///< δa ≤ disp_max
};

/// One QPCC instance. m = n_effector_rows + n_actuators + 3 n_contacts.
struct Problem {
  /// (m × m) symmetric positive semi-definite compliance; rows and columns ordered effectors, actuators,
  /// contacts as (normal, tangent 1, tangent 2) per contact; mm/mN
  Eigen::MatrixXd W;
  Eigen::VectorXd delta_free;        ///< (m) free-motion shifts, displacements and gaps, mm
  Index n_effector_rows = 0;         ///< ne
  Index n_actuators = 0;             ///< na
  Index n_contacts = 0;              ///< nc
  Eigen::VectorXd effector_weights;  ///< (ne) w_i ≥ 0; empty means all 1
  std::vector<ActuatorLimits> actuators;  ///< (na) limits; empty means none
  double energy_weight = 0.0;        ///< ε ≥ 0 of the mechanical-work term ½ ε λaᵀ Waa λa
  /// Use ε ‖Q‖∞ / ‖Waa‖∞ instead of ε, Q = W_{e,x}ᵀ diag(w) W_{e,x} (the reference implementation's scaling,
  /// see solvers/README.md); the default, as core::ControlSettings. A problem read from a file has it off.
  bool scale_energy_weight = true;
  /// ε_c ≥ 0 of a contact-work term ½ ε_c λcᵀ Wcc λc, Wcc the contact block of W (a variant:
  /// SoftRobots.Inverse can put its energy term on the actuator and contact block). It keeps contact forces
  /// from growing where they barely move the effectors. Scaled like ε, by ‖Q‖∞ / ‖Wcc‖∞, when
  /// scale_energy_weight. 0 (the default): the paper's QPCC.
  double contact_energy_weight = 0.0;
  std::optional<double> min_total_normal_force;  ///< Σ λn ≥ this (force units), or none
  /// Coulomb friction coefficient μ > 0 (dimensionless): sticking within the friction pyramid, and the
  /// sliding modes (see the file comment). None: the paper's sticking-or-inactive contacts, no cone.
  std::optional<double> friction_coefficient;
  /// (2 nc) or empty, mm: with friction, a tangential slip (δt1, δt2) per contact whose direction is the
  /// sliding modes' d; empty: the free slip δt,free. The loop passes the slip that the free motion makes
  /// with the previous step's actuation, δt,free + W_{t,a} λa,prev: the free motion of a cable robot
  /// carries no tension, so its own slip can point anywhere (the trunk uncurls by several mm a step).
  Eigen::VectorXd friction_slip;

  /// With friction: whether a contact may slide (the two sliding modes). False: it sticks within the
  /// pyramid or is inactive, so the actuation found keeps every closed contact from slipping (a grasp that
  /// must hold).
  bool friction_sliding = true;

  [[nodiscard]] bool has_friction() const { return friction_coefficient.has_value(); }
  [[nodiscard]] bool has_sliding() const { return has_friction() && friction_sliding; }
  /// The modes a contact can take: 2, or 4 with friction and sliding.
  [[nodiscard]] int n_modes() const { return has_sliding() ? 4 : 2; }

  [[nodiscard]] Index size() const { return n_effector_rows + n_actuators + 3 * n_contacts; }
  [[nodiscard]] Index n_variables() const { return n_actuators + 3 * n_contacts; }
};

/// Checks sizes and values; throws InvalidArgument naming the field ("expected X, got Y"). Allocates
/// nothing when the problem is valid.
void validate(const Problem& problem);

/// ε as used: energy_weight, times ‖Q‖∞ / ‖Waa‖∞ when scale_energy_weight (norms: the largest entry
/// magnitude; unscaled when Waa is zero or there are no actuators).
/// @param[in] Q  ((na + 3 nc) × (na + 3 nc)) W_{e,x}ᵀ diag(w) W_{e,x}, mm²/mN²
double effective_energy_weight(const Problem& problem, const Eigen::MatrixXd& Q);
/// The same, forming Q (allocates): for dumps, which store ε as used.
double effective_energy_weight(const Problem& problem);
/// ε_c as used: contact_energy_weight, times ‖Q‖∞ / ‖Wcc‖∞ when scale_energy_weight (unscaled when Wcc is
/// zero or there are no contacts). @param[in] Q  as for effective_energy_weight
double effective_contact_energy_weight(const Problem& problem, const Eigen::MatrixXd& Q);
/// The same, forming Q (allocates).
double effective_contact_energy_weight(const Problem& problem);

}  // namespace softinv::qpcc
