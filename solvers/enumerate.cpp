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
namespace {

/// The modes of enumeration step k: a reflected Gray code in base `base` (2, or 4 with friction), so that
/// consecutive steps differ in one contact and the warm starts stay close.
void modes_of(std::uint64_t k, int base, std::vector<std::uint8_t>& modes) {
  const auto b = static_cast<std::uint64_t>(base);
  bool reflect = false;
  std::uint64_t rest = k;
  std::vector<std::uint64_t> digits(modes.size());
  for (auto& d : digits) d = rest % b, rest /= b;
  for (std::size_t i = modes.size(); i-- > 0;) {
    const std::uint64_t d = reflect ? b - 1 - digits[i] : digits[i];
    modes[i] = static_cast<std::uint8_t>(d);
    if (digits[i] % 2 == 1) reflect = !reflect;
  }
}

}  // namespace

void EnumerateSolver::solve(const Problem& problem, const Settings& settings, Workspace& ws, Result& result) const {
  const auto start = std::chrono::steady_clock::now();
  const Index nc = problem.n_contacts;
  const int base = problem.n_modes();  // 2, or 4 with friction
  if (nc > settings.enumerate_max_contacts || nc > (base == 2 ? 30 : 15)) {
    throw InvalidArgument("qpcc enumerate: expected at most " +
                          std::to_string(settings.enumerate_max_contacts) + " contacts (" +
                          std::to_string(base) + "^nc QPs), got " + std::to_string(nc));
  }
  reset_result(result);
  prepare_pieces(problem, ws);
  ws.qp_result.x.setZero(problem.n_variables());
  std::vector<std::uint8_t> modes(static_cast<std::size_t>(nc)), best_modes;
  double best = std::numeric_limits<double>::infinity();
  qp::Status failure = qp::Status::infeasible;
  std::uint64_t count = 1;
  for (Index i = 0; i < nc; ++i) count *= static_cast<std::uint64_t>(base);
  for (std::uint64_t k = 0; k < count; ++k) {
    modes_of(k, base, modes);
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
