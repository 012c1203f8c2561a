#pragma once
/// @file qp.hpp
/// A dense convex QP solved by a primal active-set method (null-space steps, warm start from a point and
/// a working set). The problem:
///
///     minimise   ½ xᵀ H x + gᵀ x
///     subject to x_lower ≤ x ≤ x_upper          (bounds; x_lower = x_upper fixes a variable)
///                c_lower ≤ C x ≤ c_upper        (general rows; c_lower = c_upper is an equality row)
///
/// H symmetric positive semi-definite. Infinite bounds (±∞) are absent bounds. Multipliers follow
/// H x + g = Cᵀ y + z: y_i ≥ 0 at an active lower bound, y_i ≤ 0 at an active upper bound, y_i = 0 when the
/// row is inactive; z likewise for the variable bounds. Phase 1 (a feasible point from an infeasible start)
/// is the same method applied to the problem with every row relaxed by one scaled slack, minimising it.
/// Outcomes are statuses, never exceptions: a wrong-sized problem is the only error thrown.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "solvers/qp_factor.hpp"

namespace softinv::qp {

/// How a QP solve ended.
enum class Status : std::uint8_t {
  solved,             ///< KKT conditions hold to tolerance
  infeasible,         ///< no point satisfies the constraints (phase 1 optimum has a positive slack)
  unbounded,          ///< a direction of zero curvature decreases the objective without limit
  indefinite,         ///< H has negative curvature on the working set's null space
  iteration_limit,    ///< the safety cap (Settings::max_iterations) was reached
  numerical_failure,  ///< a NaN or an inconsistent factorisation
};

/// The state of one bound or row in the working set.
enum class Active : std::uint8_t { inactive, lower, upper, equality };

/// The QP data; sizes n (variables) and m (rows).
struct Problem {
  Eigen::MatrixXd H;        ///< (n × n) symmetric positive semi-definite Hessian
  Eigen::VectorXd g;        ///< (n) linear term
  Eigen::VectorXd x_lower;  ///< (n) variable lower bounds, -∞ allowed
  Eigen::VectorXd x_upper;  ///< (n) variable upper bounds, +∞ allowed
  Eigen::MatrixXd C;        ///< (m × n) general constraint rows
  Eigen::VectorXd c_lower;  ///< (m) row lower bounds, -∞ allowed
  Eigen::VectorXd c_upper;  ///< (m) row upper bounds, +∞ allowed
  /// Optional norms for a caller that solves many problems with the same H and C and other bounds (the
  /// QPCC's pieces): (m) ‖C(i, :)‖∞ per row and ‖H‖∞ (largest entry magnitudes). Empty / negative: solve()
  /// computes them (two passes over H and C). When set they must be those of H and C (checked in debug builds).
  Eigen::VectorXd row_norms;
  double h_norm = -1.0;
};

/// ‖C(i, :)‖∞ of every row, column by column (C is column-major; a row-wise pass strides over all of it).
/// @param[in]  C  (m × n)
/// @param[out] norms  (m)
void row_inf_norms(const Eigen::MatrixXd& C, Eigen::VectorXd& norms);

/// Solver settings. Tolerances are relative: each is multiplied by the scale of the quantity it bounds.
struct Settings {
  double feasibility_tolerance = 1e-9;  ///< on |C x − b| relative to max(|b|, ‖C_i‖∞ ‖x‖∞)
  double optimality_tolerance = 1e-9;   ///< on multipliers and reduced gradients relative to ‖g‖∞ + ‖H‖∞ ‖x‖∞
  double curvature_tolerance = 1e-11;   ///< eigenvalues of the reduced Hessian below this × ‖H‖∞ are zero
  int max_iterations = 0;               ///< safety cap on working-set changes; 0 = 10 (n + m) + 100
};

/// The solution; on input, a warm start (x and the states) when solve() is told to use it.
struct Result {
  Eigen::VectorXd x;                ///< (n) primal solution
  Eigen::VectorXd y;                ///< (m) row multipliers
  Eigen::VectorXd z;                ///< (n) bound multipliers
  std::vector<Active> row_state;    ///< (m) working set of the rows at the solution
  std::vector<Active> bound_state;  ///< (n) working set of the bounds at the solution
  Status status = Status::numerical_failure;
  int iterations = 0;               ///< working-set changes, phase 1 included
  double objective = 0;             ///< ½ xᵀ H x + gᵀ x
  double primal_residual = 0;       ///< max violation of a bound or row
  double dual_residual = 0;         ///< ‖H x + g − Cᵀ y − z‖∞
};

/// The active-set iteration's buffers, sized on first use and reused: a solve of a problem of the same
/// size allocates nothing (except on the semi-definite path, whose eigen-decomposition allocates).
struct Buffers {
  WorkingSetFactor factor;            ///< QR of the working set on the free variables, and H Z
  Eigen::MatrixXd HF;                 ///< (nf × nf) H on the free (not fixed) variables
  Eigen::MatrixXd CT;                 ///< (nf × m) C on the free variables, transposed (rows are columns)
  Eigen::MatrixXd Hz;                 ///< (nf × nf) storage of the reduced Hessian Zᵀ H Z and its Cholesky
  Eigen::VectorXd grad, grad_free, cx, cp, row_scale, row_tol, bound_tol;  ///< (n), (nf), (m) ...
  Eigen::VectorXd gz, pz, pf, hp, tmp, mu, x0;                            ///< (nf) or (n)
  Eigen::VectorXd g_fixed, c_fixed;   ///< (nf) g + H x of the fixed variables, (m) C x of the fixed variables
  std::vector<Eigen::Index> free_vars;   ///< (nf) the variables whose bounds differ
  std::vector<Eigen::Index> free_pos;    ///< (n) position among free_vars, or -1 for a fixed variable
  std::vector<Eigen::Index> working;     ///< the working set in factor column order: row i, or −1 − p for free variable p's bound
  std::vector<std::uint8_t> ignored;     ///< (m + n) constraints found dependent on the working set, skipped by the ratio test
  std::vector<Active> saved_rows, saved_bounds;  ///< the preferred working set of a warm start
};

/// Buffers of solve(): the method's and those of its phase 1 (a relaxed problem of n + 1 variables and
/// 2 m rows). Reused between solves of problems of the same size.
struct Workspace {
  Buffers main;           ///< phase 2 (and the warm-start projection)
  Buffers phase1_buffers; ///< phase 1
  Problem phase1;         ///< the relaxed problem
  Result phase1_result;   ///< its solution
};

/// Solves the QP.
/// @param[in]     problem     the QP; sizes must agree (InvalidArgument otherwise)
/// @param[in]     settings    tolerances and the iteration cap
/// @param[in,out] workspace   buffers, resized on first use
/// @param[in,out] result      on input with warm_start: x (n) is the start point (phase 1 runs if it is
///                            infeasible) and row_state/bound_state (if sized) the preferred working set;
///                            on output the solution
/// @param[in]     warm_start  use result.x and result's states as the start
void solve(const Problem& problem, const Settings& settings, Workspace& workspace, Result& result,
           bool warm_start = false);

/// Human-readable status name ("solved", "infeasible", ...).
const char* to_string(Status status);

}  // namespace softinv::qp
