#pragma once
/// @file qpcc_workspace.hpp
/// Buffers of a QPCC solve, sized on the first solve and reused, and the previous solution (warm start
/// of the next time step).

#include <chrono>
#include <cstdint>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "solvers/qp.hpp"

namespace softinv::qpcc {

/// The QP piece of one contact mode has a fixed layout, so only bounds change between modes:
/// variables x = [λa (na); λc (3 nc)]; rows [actuator displacement rows (na); Σ λn row (1);
/// contact rows (n, t1, t2) per contact (3 nc); with friction, kFrictionRows per contact (qpcc_piece.hpp)].
struct Workspace {
  qp::Problem qp;              ///< the current piece
  qp::Workspace qp_workspace;  ///< its solver's buffers
  qp::Result qp_result;        ///< its solution (and the warm start of the next piece)
  qp::Result qp_saved;         ///< the best piece's solution while a pivot is tried
  /// (n × n) and (n) zeros: the objective of the relaxation check's feasibility problem, swapped into qp
  Eigen::MatrixXd feasibility_H;
  Eigen::VectorXd feasibility_g;
  double objective_constant = 0.0;        ///< ½ Σ w_i (δe,i^free)²: f = QP objective + this
  double effective_energy_weight = 0.0;   ///< ε as used
  std::vector<std::uint8_t> sticking;     ///< (nc) the current contact modes (kInactive … kSlidingBack)
  /// (2 nc) with friction: each contact's unit sliding direction d in (t1, t2), along its reference slip
  Eigen::VectorXd slip_direction;
  std::vector<std::uint8_t> released;     ///< (na) 1 where the displacement bound is released
  Eigen::VectorXd actuation;              ///< (na) the initialisation's fixed actuation (held forces)
  Eigen::VectorXd lambda_c;               ///< (3 nc) Gauss-Seidel iterate
  std::vector<Eigen::Matrix3d> contact_inverse;  ///< (nc) pseudo-inverses of the 3 × 3 W_ii blocks
  Eigen::VectorXd row_values;                    ///< (the piece's rows) C x at the point being examined
  Eigen::VectorXd weights;                ///< (ne) effector weights as used
  Eigen::MatrixXd weighted_E;             ///< (ne × (na + 3 nc)) diag(w) W_{e,x}
  std::vector<std::uint8_t> modes, kept_modes;  ///< (nc) modes being tried, modes kept while one is tried
  /// A pivot candidate: contact `contact` to mode `mode`, by the dual of the bound or row that asks for it.
  struct Candidate {
    double dual = 0.0;
    Eigen::Index contact = 0;
    std::uint8_t mode = 0;
  };
  std::vector<Candidate> candidates;  ///< pivot candidates
  /// modes tried (packed, 2 bits a contact), one packed key
  std::vector<std::uint64_t> visited_modes, mode_key;
  /// The end of this solve's time budget (Settings::max_time_ms), time_point::max() when none
  std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max();
  bool timed_out = false;  ///< set when a loop stopped at the deadline

  /// Starts a solve's time budget: the deadline max_time_ms after `start` (none when max_time_ms ≤ 0).
  void start_budget(std::chrono::steady_clock::time_point start, double max_time_ms) {
    timed_out = false;
    deadline = max_time_ms > 0 ? start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                             std::chrono::duration<double, std::milli>(max_time_ms))
                               : std::chrono::steady_clock::time_point::max();
  }

  /// Whether the deadline has passed (then timed_out is set).
  bool past_deadline() {
    if (!timed_out && std::chrono::steady_clock::now() >= deadline) timed_out = true;
    return timed_out;
  }

  // The previous solve, reused when the next problem has the same sizes.
  bool has_previous = false;
  Eigen::Index previous_actuators = -1, previous_contacts = -1;
  Eigen::VectorXd previous_lambda;
  std::vector<std::uint8_t> previous_sticking;
  std::vector<qp::Active> previous_row_state, previous_bound_state;
};

}  // namespace softinv::qpcc
