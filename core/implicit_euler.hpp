#pragma once
/// @file implicit_euler.hpp
/// Backward Euler for one deformable body (paper, eq. 3): one linearisation per step, as SOFA does, or
/// Newton iterations on the nonlinear step until a residual tolerance.

#include "core/compliance_backend.hpp"
#include "core/deformable_body.hpp"

namespace softinv {

struct ImplicitEulerSettings {
  double dt = 0.01;                 ///< time step h, s
  int max_newton_iterations = 1;    ///< 1: one linearisation per step (SOFA); > 1: Newton until tolerance
  double newton_tolerance = 1e-8;   ///< on ‖r‖ / ‖r₀‖
};

/// What one step did.
struct StepReport {
  int newton_iterations = 0;
  double residual_ratio = 0.0;  ///< ‖r_final‖ / ‖r₀‖ (0 for the single linearisation)
};

/// Solves the free motion of one step: assembles (body.assemble), factorises A with `backend` and solves
/// A dv = b. The body's x, v are left unchanged; x_free = x + h (v + dv), v_free = v + dv are returned.
/// The backend must have analysed A's pattern (analyze(body.system_matrix()) once after the first assemble).
/// @param[out] x_free  (3#V) mm
/// @param[out] v_free  (3#V) mm/s
StepReport free_motion(DeformableBody& body, ComplianceBackend& backend, const ImplicitEulerSettings& settings,
                       Eigen::VectorXd& x_free, Eigen::VectorXd& v_free);

/// One unconstrained step: free_motion, then x ← x_free, v ← v_free. Throws NumericalError on a NaN.
StepReport implicit_euler_step(DeformableBody& body, ComplianceBackend& backend, const ImplicitEulerSettings& settings);

}  // namespace softinv
