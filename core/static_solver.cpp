#include "core/static_solver.hpp"

#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>

#include "core/errors.hpp"

namespace softinv {

namespace {

/// Force of the body and of the extra field at x, fixed DoFs projected out.
Eigen::VectorXd force(DeformableBody& body, const ExtraField* extra, const Eigen::VectorXd& x, double load) {
  Eigen::VectorXd f = body.total_force(x, load);
  if (extra != nullptr) {
    extra->add_force(x, load, f);
    body.project(f);
  }
  return f;
}

/// Tangent stiffness at x with fixed DoFs as identity rows and columns.
SparseMatrix tangent(DeformableBody& body, const ExtraField* extra, const Eigen::VectorXd& x, double load,
                     TangentMode mode) {
  SparseMatrix K = body.elastic().pattern().zero_matrix();
  body.elastic().update_rotations(x);
  body.elastic().assemble_stiffness(x, mode, K);
  if (extra != nullptr) extra->add_stiffness(x, load, K);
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

/// Total potential Π(x) = E(x) − load · f_extᵀ x (loads and gravity are constant forces).
double potential(DeformableBody& body, const ExtraField* extra, const Eigen::VectorXd& x,
                 const Eigen::VectorXd& f_load, double load) {
  return body.elastic().energy(x) - load * f_load.dot(x) + (extra != nullptr ? extra->energy(x, load) : 0.0);
}

/// A descent direction of Π: Newton's on the exact tangent, or on the SPD co-rotated tangent when the
/// exact one is indefinite there. Empty when both factorisations fail.
Eigen::VectorXd descent_direction(DeformableBody& body, const ExtraField* extra, double load,
                                  const Eigen::VectorXd& r) {
  Eigen::SimplicialLDLT<SparseMatrix> ldlt;
  const bool linear = body.elastic().model() == ElasticModel::Linear;
  for (TangentMode mode : {TangentMode::Exact, TangentMode::Corotated}) {
    if (linear && mode == TangentMode::Exact) continue;
    ldlt.compute(tangent(body, extra, body.x, load, mode));
    if (ldlt.info() != Eigen::Success) continue;
    Eigen::VectorXd dx = ldlt.solve(r);
    if (dx.allFinite() && r.dot(dx) > 0.0) return dx;
  }
  return {};
}

/// Newton on one load level with an Armijo line search on Π; false when no descent direction exists.
bool newton(DeformableBody& body, const ExtraField* extra, double load, const Eigen::VectorXd& f_load,
            double scale, const StaticSettings& s, StaticResult& out) {
  Eigen::VectorXd r = force(body, extra, body.x, load);
  for (int it = 0; it < s.max_iterations; ++it) {
    out.residual = r.norm() / scale;
    if (out.residual < s.tolerance) return true;
    const Eigen::VectorXd dx = descent_direction(body, extra, load, r);
    if (dx.size() == 0) return false;
    if (dx.norm() <= s.step_tolerance * (body.x.norm() + 1.0)) return true;
    const double pi0 = potential(body, extra, body.x, f_load, load);
    const double slope = r.dot(dx);  // −dΠ/dα at α = 0
    double alpha = 1.0;
    for (int ls = 0; ls < s.max_line_search; ++ls, alpha *= 0.5) {
      const double pi = potential(body, extra, body.x + alpha * dx, f_load, load);
      if (std::isfinite(pi) && pi <= pi0 - 1e-4 * alpha * slope) break;
    }
    body.x += alpha * dx;
    r = force(body, extra, body.x, load);
    ++out.iterations;
  }
  out.residual = r.norm() / scale;
  return out.residual < s.tolerance;
}

StaticResult solve(DeformableBody& body, const ExtraField* extra, const StaticSettings& settings) {
  body.v.setZero();
  const Eigen::VectorXd x0 = body.x;
  Eigen::VectorXd f_load = body.total_force(body.x, 1.0) - body.total_force(body.x, 0.0);
  const double scale =
      std::max((force(body, extra, body.x, 1.0) - force(body, extra, body.x, 0.0)).norm(), 1e-300);
  StaticResult result;
  for (int steps = std::max(1, settings.load_steps); steps <= 64 * std::max(1, settings.load_steps); steps *= 2) {
    body.x = x0;
    result = StaticResult{};
    result.load_steps = steps;
    bool ok = true;
    for (int k = 1; k <= steps && ok; ++k) {
      ok = newton(body, extra, static_cast<double>(k) / steps, f_load, scale, settings, result);
    }
    if (ok) {
      result.status = StaticStatus::Converged;
      return result;
    }
  }
  result.status = StaticStatus::MaxIterations;
  return result;
}

}  // namespace

StaticResult solve_static(DeformableBody& body, const StaticSettings& settings) {
  return solve(body, nullptr, settings);
}

StaticResult solve_static(DeformableBody& body, const ExtraField& extra, const StaticSettings& settings) {
  if (!extra.energy || !extra.add_force || !extra.add_stiffness) {
    throw InvalidArgument(
        "solve_static: expected an ExtraField with energy, add_force and add_stiffness, got an empty member");
  }
  return solve(body, &extra, settings);
}

}  // namespace softinv
