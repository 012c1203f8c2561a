#include "core/static_solver.hpp"

#include <Eigen/SparseCholesky>
#include <algorithm>

namespace softinv {

namespace {

/// Tangent stiffness at x with fixed DoFs as identity rows and columns.
SparseMatrix tangent(DeformableBody& body, const Eigen::VectorXd& x, TangentMode mode) {
  SparseMatrix K = body.elastic().pattern().zero_matrix();
  body.elastic().update_rotations(x);
  body.elastic().assemble_stiffness(x, mode, K);
  const auto& fixed = body.fixed_dofs();
  for (Index c = 0; c < K.outerSize(); ++c) {
    for (SparseMatrix::InnerIterator it(K, c); it; ++it) {
      if (fixed[static_cast<std::size_t>(it.row())] || fixed[static_cast<std::size_t>(c)]) {
        it.valueRef() = it.row() == c ? 1.0 : 0.0;
      }
    }
  }
  return K;
}

/// Newton on one load level; returns false when the tangent is singular.
bool newton(DeformableBody& body, double load, double scale, const StaticSettings& s, StaticResult& out) {
  Eigen::SimplicialLDLT<SparseMatrix> ldlt;
  Eigen::VectorXd r = body.total_force(body.x, load);
  for (int it = 0; it < s.max_iterations; ++it) {
    out.residual = r.norm() / scale;
    if (out.residual < s.tolerance) return true;
    const TangentMode mode = body.elastic().model() == ElasticModel::Linear ? TangentMode::Corotated : TangentMode::Exact;
    ldlt.compute(tangent(body, body.x, mode));
    if (ldlt.info() != Eigen::Success) return false;
    const Eigen::VectorXd dx = ldlt.solve(r);
    if (!dx.allFinite()) return false;
    if (dx.norm() <= s.step_tolerance * (body.x.norm() + 1.0)) return true;
    double alpha = 1.0;
    Eigen::VectorXd trial_r;
    for (int ls = 0; ls < s.max_line_search; ++ls, alpha *= 0.5) {
      trial_r = body.total_force(body.x + alpha * dx, load);
      if (trial_r.allFinite() && trial_r.norm() < (1.0 - 1e-4 * alpha) * r.norm()) break;
    }
    body.x += alpha * dx;
    r = body.total_force(body.x, load);
    ++out.iterations;
  }
  out.residual = r.norm() / scale;
  return out.residual < s.tolerance;
}

}  // namespace

StaticResult solve_static(DeformableBody& body, const StaticSettings& settings) {
  body.v.setZero();
  const Eigen::VectorXd x0 = body.x;
  Eigen::VectorXd f_load = body.total_force(body.x, 1.0) - body.total_force(body.x, 0.0);
  const double scale = std::max(f_load.norm(), 1e-300);
  StaticResult result;
  for (int steps = std::max(1, settings.load_steps); steps <= 64 * std::max(1, settings.load_steps); steps *= 2) {
    body.x = x0;
    result = StaticResult{};
    result.load_steps = steps;
    bool ok = true;
    for (int k = 1; k <= steps && ok; ++k) ok = newton(body, static_cast<double>(k) / steps, scale, settings, result);
    if (ok) {
      result.status = StaticStatus::Converged;
      return result;
    }
  }
  result.status = StaticStatus::MaxIterations;
  return result;
}

}  // namespace softinv
