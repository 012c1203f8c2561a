#pragma once
/// @file static_solver.hpp
/// Static equilibrium f(x) + f_ext = 0 of one body: Newton's method on the exact tangent, with load stepping
/// and a backtracking line search, for large deformations.

#include <functional>

#include "core/deformable_body.hpp"

namespace softinv {

struct StaticSettings {
  int load_steps = 1;            ///< initial number of equal load increments (halved on failure, up to 64×)
  int max_iterations = 50;       ///< Newton iterations per load step
  double tolerance = 1e-8;       ///< on ‖r‖ / ‖f_ext‖ (relative force residual)
  /// Also converged when a Newton step is below this fraction of ‖x‖ (the round-off floor of f(x)).
  double step_tolerance = 1e-13;
  int max_line_search = 20;      ///< backtracking halvings
};

enum class StaticStatus { Converged, MaxIterations, SingularTangent };

struct StaticResult {
  StaticStatus status = StaticStatus::MaxIterations;
  int load_steps = 0;        ///< increments actually used
  int iterations = 0;        ///< Newton iterations over all increments
  double residual = 0.0;     ///< final ‖r‖ / ‖f_ext‖
};

/// A conservative force field added to the body's (a cable's pull, a penalty obstacle), at load factor
/// `load` ∈ [0, 1] of the load stepping (the field decides what the factor scales). Each member is given
/// the (3#V) positions, mm.
struct ExtraField {
  std::function<double(const Eigen::VectorXd& x, double load)> energy;  ///< mN·mm
  std::function<void(const Eigen::VectorXd& x, double load, Eigen::VectorXd& f)>
      add_force;  ///< f += its force, mN
  /// K += a positive semi-definite approximation of its stiffness −∂f/∂x, mN/mm (K's pattern may grow).
  std::function<void(const Eigen::VectorXd& x, double load, SparseMatrix& K)> add_stiffness;
};

/// Moves body.x to static equilibrium under its external loads and gravity (body.v is set to zero).
StaticResult solve_static(DeformableBody& body, const StaticSettings& settings = {});
/// The same with an extra force field, e.g. a cable pulled at a fixed tension against an obstacle.
StaticResult solve_static(DeformableBody& body, const ExtraField& extra, const StaticSettings& settings = {});

}  // namespace softinv
