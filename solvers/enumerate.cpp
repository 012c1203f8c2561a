/// @file enumerate.cpp
#include "solvers/enumerate.hpp"

#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "solvers/qpcc_piece.hpp"

namespace softinv::qpcc {

void EnumerateSolver::solve(const Problem& problem, const Settings& settings, Workspace& ws, Result& result) const {
  const auto start = std::chrono::steady_clock::now();
  const Index nc = problem.n_contacts;
  if (nc > settings.enumerate_max_contacts || nc > 30) {
    throw InvalidArgument("qpcc enumerate: expected at most " + std::to_string(settings.enumerate_max_contacts) +
                          " contacts (2^nc QPs), got " + std::to_string(nc));
  }
  reset_result(result);
  prepare_pieces(problem, ws);
  ws.qp_result.x.setZero(problem.n_variables());
  std::vector<std::uint8_t> modes(static_cast<std::size_t>(nc)), best_modes;
  double best = std::numeric_limits<double>::infinity();
  qp::Status failure = qp::Status::infeasible;
  const std::uint64_t count = std::uint64_t{1} << nc;
  for (std::uint64_t k = 0; k < count; ++k) {
    const std::uint64_t gray = k ^ (k >> 1);  // neighbours differ in one contact: warm starts stay close
    for (Index i = 0; i < nc; ++i) modes[static_cast<std::size_t>(i)] = (gray >> i) & 1U;
    set_contact_modes(problem, modes, ws);
    const qp::Status st = solve_piece(problem, settings, ws, result, k > 0, false);
    if (st != qp::Status::solved) {
      if (st != qp::Status::infeasible) failure = st;
      continue;
    }
    if (piece_objective(ws) < best) {
      best = piece_objective(ws);
      best_modes = modes;
      ws.qp_saved = ws.qp_result;
    }
  }
  if (std::isinf(best)) {
    result.status = status_of(failure);
  } else {
    set_contact_modes(problem, best_modes, ws);
    ws.qp_result = ws.qp_saved;
    result.status = Status::solved;
  }
  finish_result(problem, ws, result);
  result.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace softinv::qpcc
