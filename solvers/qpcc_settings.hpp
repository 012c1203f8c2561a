#pragma once
/// @file qpcc_settings.hpp
/// Settings of the QPCC solvers (pivoting and enumerate).

#include <Eigen/Core>

#include "solvers/qp.hpp"

namespace softinv::qpcc {

/// Where the Gauss-Seidel contact initialisation takes the (fixed) actuation from.
enum class InitialActuation : std::uint8_t {
  previous,  ///< the workspace's previous solution (the last time step), zero if there is none
  given,     ///< Settings::given_actuation
  zero,      ///< λa = 0
};

struct Settings {
  int max_pivots = 200;  ///< pivot limit; reaching it gives Status::local_optimum_at_pivot_limit
  /// A pivot is kept only if it lowers f by more than this × f(0) (f at λ = 0, the problem's scale)
  double improvement_tolerance = 1e-10;
  /// Candidate duals (in gradient units) below this × (‖g‖∞ + ‖H‖∞ ‖λ‖∞) of the piece are zero
  double candidate_tolerance = 1e-9;
  InitialActuation initial_actuation = InitialActuation::previous;
  Eigen::VectorXd given_actuation;  ///< (na) used with InitialActuation::given
  /// Start from the workspace's previous solution: its actuation (with InitialActuation::previous), its λc
  /// as the first Gauss-Seidel iterate, and its QP working set
  bool warm_start = true;
  int gauss_seidel_sweeps = 100;    ///< cap on the Gauss-Seidel sweeps of the initialisation
  double gauss_seidel_tolerance = 1e-10;  ///< stop when a sweep changes λc by less than this × ‖λc‖∞
  bool release_infeasible_displacement = true;  ///< release an actuator displacement bound that makes a QP infeasible
  int enumerate_max_contacts = 16;  ///< `enumerate` refuses more contacts (2^nc QPs)
  qp::Settings qp;                  ///< settings of every QP piece
};

}  // namespace softinv::qpcc
