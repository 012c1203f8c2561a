#include "core/implicit_euler.hpp"

#include <cmath>
#include <string>

#include "core/errors.hpp"

namespace softinv {

namespace {
void check_finite(const Eigen::VectorXd& v, const char* what) {
  if (!v.allFinite()) throw NumericalError(std::string("implicit Euler: non-finite ") + what);
}
}  // namespace

StepReport free_motion(DeformableBody& body, ComplianceBackend& backend, const ImplicitEulerSettings& settings,
                       Eigen::VectorXd& x_free, Eigen::VectorXd& v_free) {
  const double h = settings.dt;
  if (!(h > 0.0)) throw InvalidArgument("free_motion: expected dt > 0, got " + std::to_string(h));
  StepReport report;
  body.assemble(h);
  backend.factorize(body.system_matrix());
  Eigen::VectorXd dv;
  backend.solve(body.free_rhs(), dv);
  check_finite(dv, "velocity change (free motion)");
  report.newton_iterations = 1;
  const Eigen::VectorXd x0 = body.x;
  const Eigen::VectorXd v0 = body.v;
  if (settings.max_newton_iterations > 1) {
    // Residual of the nonlinear step: r(dv) = h (f(x₀ + h(v₀+dv)) + f_ext − D (v₀+dv)) − M dv.
    const double r0 = body.free_rhs().norm();
    for (int it = 1; it < settings.max_newton_iterations; ++it) {
      body.x = x0 + h * (v0 + dv);
      body.v = v0 + dv;
      body.assemble(h);  // b = h (f − (h + α_k) K v − α_m M v) at (x_k, v_k)
      Eigen::VectorXd r = body.free_rhs() + h * h * (body.stiffness() * body.v) - body.mass() * dv;
      body.project(r);
      report.residual_ratio = r0 > 0.0 ? r.norm() / r0 : 0.0;
      if (report.residual_ratio < settings.newton_tolerance) break;
      backend.factorize(body.system_matrix());
      Eigen::VectorXd delta;
      backend.solve(r, delta);
      check_finite(delta, "Newton correction");
      dv += delta;
      report.newton_iterations = it + 1;
    }
    body.x = x0;
    body.v = v0;
  }
  v_free = v0 + dv;
  x_free = x0 + h * v_free;
  return report;
}

StepReport implicit_euler_step(DeformableBody& body, ComplianceBackend& backend, const ImplicitEulerSettings& settings) {
  Eigen::VectorXd x_free, v_free;
  const StepReport report = free_motion(body, backend, settings, x_free, v_free);
  body.x = x_free;
  body.v = v_free;
  return report;
}

}  // namespace softinv
