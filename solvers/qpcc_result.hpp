#pragma once
/// @file qpcc_result.hpp
/// What a QPCC solve returns.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace softinv::qpcc {

/// How a QPCC solve ended.
enum class Status : std::uint8_t {
  solved,  ///< no pivot improves (pivoting: a local optimum) / the global optimum (enumerate)
  /// the pivot limit (or Settings::max_time_ms, Result::time_limit_reached, or branch-and-bound's node
  /// limit) stopped the iteration; λ is the best point found
  local_optimum_at_pivot_limit,
  /// no contact mode admits a feasible QP: a proof from enumerate and branch-and-bound (the problem as
  /// stated) and from pivoting's relaxation check (Result::relaxation_infeasible); otherwise pivoting's
  /// search, displacement releases included, found none (it can miss one: tests/solvers/
  /// test_qpcc_branch_and_bound.cpp)
  infeasible,
  indefinite,         ///< a QP piece has negative curvature (W not PSD, or negative weights)
  numerical_failure,  ///< a NaN, an unbounded piece, or the QP's safety cap
  /// Settings::max_time_ms (or branch-and-bound's node limit) was spent before a feasible piece was
  /// found: no point, and no proof that none exists
  time_limit,
};

/// An actuator displacement bound released because it made the QP infeasible; the actuator keeps its
/// force for this solve.
struct ReleaseEvent {
  Eigen::Index actuator = 0;   ///< index among the actuators
  double held_force = 0.0;     ///< the force it keeps (its current force, clamped to its force bounds)
  std::string reason;          ///< why, in words
};

struct Result {
  Eigen::VectorXd lambda;              ///< (na + 3 nc) actuator forces, then (λn, λt1, λt2) per contact
  std::vector<std::uint8_t> sticking;  ///< (nc) modes: kInactive, kSticking, kSliding, kSlidingBack
  Eigen::VectorXd delta;               ///< (m) δ = W_{·,x} λ + δ_free at the solution
  /// (na + 1 + 3 nc) multipliers of the final QP's rows: actuator displacement rows, the total normal
  /// force row, then the (n, t1, t2) rows of each contact; sign convention of qp.hpp
  Eigen::VectorXd duals;
  Eigen::VectorXd bound_duals;         ///< (na + 3 nc) multipliers of the variable bounds
  Status status = Status::numerical_failure;
  int pivots = 0;                      ///< accepted pivots
  int qp_solves = 0;                   ///< QP pieces solved (rejected pivots included)
  int qp_iterations = 0;               ///< working-set changes over every QP piece
  int nodes = 0;                       ///< branch-and-bound nodes solved (0 for the other variants)
  int gauss_seidel_sweeps = 0;         ///< sweeps of the initialisation
  /// 1 when the warm-started attempt (Settings::warm_start with a previous solution) ended neither solved
  /// nor at the pivot limit and the problem was solved again from a cold start, as from a fresh
  /// Workspace; the result is then the cold attempt's (pivots too), and qp_solves, qp_iterations and
  /// gauss_seidel_sweeps add both attempts
  int cold_restarts = 0;
  /// Settings::max_time_ms stopped the solve (Status::time_limit, or local_optimum_at_pivot_limit when it
  /// stopped the pivots)
  bool time_limit_reached = false;
  /// The first piece's convex relaxation (Settings::relaxation_check) was infeasible: no contact mode is
  /// feasible with the actuators' displacement bounds, and the mode search was skipped
  bool relaxation_infeasible = false;
  double objective = 0.0;              ///< f(λ)
  double primal_residual = 0.0;        ///< max bound or row violation of the final QP
  double dual_residual = 0.0;          ///< ‖∇ − Cᵀ y − z‖∞ of the final QP
  double complementarity = 0.0;        ///< max over contacts of |λn δn| (work units)
  double time_ms = 0.0;                ///< wall time of the solve
  double effective_energy_weight = 0.0;  ///< ε as used (after the optional ‖Q‖∞/‖Waa‖∞ scaling)
  std::vector<ReleaseEvent> releases;  ///< displacement bounds released in this solve
};

/// "solved", "local_optimum_at_pivot_limit", "infeasible", "indefinite", "numerical_failure", "time_limit".
const char* to_string(Status status);

}  // namespace softinv::qpcc
