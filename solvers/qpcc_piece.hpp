#pragma once
/// @file qpcc_piece.hpp
/// The QP piece of a contact mode (section III-D): building it, solving it with the temporary release of
/// infeasible actuator displacement bounds (section III-E), and filling the Result. Shared by the solver
/// variants.

#include <cstdint>
#include <vector>

#include "solvers/qpcc_problem.hpp"
#include "solvers/qpcc_result.hpp"
#include "solvers/qpcc_settings.hpp"
#include "solvers/qpcc_workspace.hpp"

namespace softinv::qpcc {

/// Validates the problem, builds the mode-independent parts of the piece (H, g, rows, actuator bounds),
/// the effective ε, and clears the releases. Resets the warm start if the sizes changed.
void prepare_pieces(const Problem& problem, Workspace& workspace);

/// The bounds of one contact in a piece: a mode, or the convex hull of all.
enum class ContactBounds : std::uint8_t {
  inactive,      ///< λ = 0, δn ≥ 0
  sticking,      ///< λn ≥ 0, δ = 0; with friction also the pyramid |λd| ≤ μ λn, |λe| ≤ μ λn
  sliding,       ///< friction only: λn ≥ 0, δn = 0, λd = −μ λn, λe = 0, δd ≥ 0
  sliding_back,  ///< friction only: λn ≥ 0, δn = 0, λd = +μ λn, λe = 0, δd ≤ 0
  relaxed,       ///< λn ≥ 0, δn ≥ 0, λt and δt free, no pyramid (holds every mode's set)
};

/// Friction rows per contact (with friction): F1 = λd + μ λn, F2 = μ λn − λd, F3 = μ λn − λe,
/// F4 = μ λn + λe, E = λe, D = δd − δd,free (qpcc_problem.hpp's d and e).
inline constexpr Index kFrictionRows = 6;
/// The first friction row of contact i in a piece: after the na + 1 + 3 nc rows of the paper's layout.
inline Index friction_row(Index n_actuators, Index n_contacts, Index i) {
  return n_actuators + 1 + 3 * n_contacts + kFrictionRows * i;
}
/// The piece's row count: na + 1 + 3 nc, plus kFrictionRows nc with friction.
inline Index piece_rows(const Problem& p) {
  return p.n_actuators + 1 + (3 + (p.has_friction() ? kFrictionRows : 0)) * p.n_contacts;
}

/// Sets the bounds of contact i's three variables and its rows in the piece (workspace.sticking is left
/// as it was).
void set_contact_bounds(const Problem& problem, Index i, ContactBounds kind, Workspace& workspace);

/// Sets the contact bounds of the piece for the given modes.
/// @param[in] modes  (nc) kInactive, kSticking, kSliding or kSlidingBack (qpcc_problem.hpp)
void set_contact_modes(const Problem& problem, const std::vector<std::uint8_t>& modes, Workspace& workspace);

/// Sets the contact bounds of the piece to the QPCC's convex relaxation: for every contact λn ≥ 0 and
/// δn ≥ 0, its tangential forces and displacements free, no pyramid (the union of every mode's sets, and
/// its convex hull). workspace.sticking is left as it was.
void set_relaxed_contacts(const Problem& problem, Workspace& workspace);

/// Solves the current piece (warm from workspace.qp_result if warm), releasing displacement bounds that
/// make it infeasible when allow_release and the settings allow it (each release is recorded in
/// result.releases). Counts QP solves and iterations in result.
qp::Status solve_piece(const Problem& problem, const Settings& settings, Workspace& workspace, Result& result,
                       bool warm, bool allow_release);

/// Clears the counters, releases and status of result before a solve.
void reset_result(Result& result);

/// f of the current piece's solution.
double piece_objective(const Workspace& workspace);

/// The QPCC status of a failed piece.
Status status_of(qp::Status status);

/// Fills result from workspace.qp_result and the modes (λ, δ, duals, residuals, objective) and stores
/// the solution as the warm start of the next solve.
void finish_result(const Problem& problem, Workspace& workspace, Result& result);

}  // namespace softinv::qpcc
