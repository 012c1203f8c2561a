/// @file branch_and_bound.cpp
#include "solvers/branch_and_bound.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "solvers/pivoting.hpp"
#include "solvers/qpcc_piece.hpp"

namespace softinv::qpcc {
namespace {

constexpr std::uint8_t kFree = 2;  ///< a node's contact in ContactBounds::relaxed (0 inactive, 1 sticking)
constexpr double kModeTolerance = 1e-9;  ///< relative distance to a mode below which a free contact is in it

/// The search's state: the open nodes (depth first, nc bytes each) and the incumbent.
struct Search {
  std::vector<std::uint8_t> open, node, closest, best_modes;
  double best = std::numeric_limits<double>::infinity();
  double tolerance = 0.0;  ///< pruning margin on f
  qp::Status failure = qp::Status::infeasible;
  bool stopped = false;  ///< by the node limit or the time budget
};

void set_node_bounds(const Problem& p, const std::vector<std::uint8_t>& node, Workspace& ws) {
  for (Index i = 0; i < p.n_contacts; ++i) {
    const std::uint8_t m = node[static_cast<std::size_t>(i)];
    set_contact_bounds(p, i,
                       m == kFree ? ContactBounds::relaxed
                       : m        ? ContactBounds::sticking
                                  : ContactBounds::inactive,
                       ws);
  }
}

/// At the node's solution: each contact's closest mode (its own where fixed) into `closest`, and the free
/// contact farthest from both of its modes, with that distance (max |λ| relative to ‖x‖∞ for inactive,
/// max |δ| relative to its row's scale for sticking, the smaller of the two); (-1, 0) without free contacts.
std::pair<Index, double> branching_contact(const Problem& p, Workspace& ws,
                                           const std::vector<std::uint8_t>& node,
                                           std::vector<std::uint8_t>& closest) {
  const Index ne = p.n_effector_rows, na = p.n_actuators;
  const Eigen::VectorXd& x = ws.qp_result.x;
  ws.row_values.noalias() = ws.qp.C * x;
  const double xs = std::max(x.lpNorm<Eigen::Infinity>(), std::numeric_limits<double>::min());
  std::pair<Index, double> worst{-1, 0.0};
  closest = node;
  for (Index i = 0; i < p.n_contacts; ++i) {
    if (node[static_cast<std::size_t>(i)] != kFree) continue;
    double force = 0.0, gap = 0.0;
    for (Index k = 0; k < 3; ++k) {
      const Index row = na + 1 + 3 * i + k;
      const double free = p.delta_free[ne + na + 3 * i + k];
      force = std::max(force, std::abs(x[na + 3 * i + k]) / xs);
      const double scale =
          std::max(ws.qp.row_norms[row] * xs + std::abs(free), std::numeric_limits<double>::min());
      gap = std::max(gap, std::abs(ws.row_values[row] + free) / scale);
    }
    closest[static_cast<std::size_t>(i)] = gap < force ? 1 : 0;
    if (worst.first < 0 || std::min(force, gap) > worst.second) worst = {i, std::min(force, gap)};
  }
  return worst;
}

/// The piece of `modes` (solved warm) as incumbent if it is solved and better.
void try_incumbent(const Problem& p, const Settings& s, Workspace& ws, Result& result, Search& search,
                   const std::vector<std::uint8_t>& modes) {
  set_contact_modes(p, modes, ws);
  const qp::Status st = solve_piece(p, s, ws, result, true, false);
  if (st != qp::Status::solved) {
    if (st != qp::Status::infeasible) search.failure = st;
    return;
  }
  if (piece_objective(ws) < search.best - search.tolerance) {
    search.best = piece_objective(ws);
    search.best_modes = modes;
    ws.qp_saved = ws.qp_result;
  }
}

/// Solves the node in search.node and prunes it, takes its modes as incumbent, or opens its two children.
void visit(const Problem& p, const Settings& s, Workspace& ws, Result& result, Search& search) {
  set_node_bounds(p, search.node, ws);
  const qp::Status st = solve_piece(p, s, ws, result, result.nodes > 1, false);
  if (st != qp::Status::solved) {
    if (st != qp::Status::infeasible) search.failure = st;
    return;
  }
  if (piece_objective(ws) >= search.best - search.tolerance) return;  // no mode below does better
  const auto [i, distance] = branching_contact(p, ws, search.node, search.closest);
  if (i < 0 || distance <= kModeTolerance) {
    const std::vector<std::uint8_t> modes = search.closest;
    try_incumbent(p, s, ws, result, search, modes);
    if (i < 0 || (!search.best_modes.empty() && search.best_modes == modes)) return;
    // the modes it is within tolerance of are not feasible (or no better): branch as usual
  }
  const auto at = static_cast<std::size_t>(i);
  for (const std::uint8_t mode : {static_cast<std::uint8_t>(1 - search.closest[at]), search.closest[at]}) {
    search.node[at] = mode;  // the closer mode is pushed last: explored first
    search.open.insert(search.open.end(), search.node.begin(), search.node.end());
  }
}

void run_search(const Problem& p, const Settings& s, Workspace& ws, Result& result, Search& search) {
  const auto nc = static_cast<std::size_t>(p.n_contacts);
  search.open.assign(nc, kFree);  // the root: every contact relaxed
  while (!search.open.empty()) {
    if (result.nodes >= s.branch_and_bound_max_nodes || ws.past_deadline()) {
      search.stopped = true;
      return;
    }
    search.node.assign(search.open.end() - static_cast<std::ptrdiff_t>(nc), search.open.end());
    search.open.resize(search.open.size() - nc);
    ++result.nodes;
    visit(p, s, ws, result, search);
  }
}

}  // namespace

void BranchAndBoundSolver::solve(const Problem& problem, const Settings& settings, Workspace& ws,
                                 Result& result) const {
  const auto start = std::chrono::steady_clock::now();
  if (problem.has_sliding()) {
    throw InvalidArgument(
        "qpcc branch_and_bound: friction_sliding: expected false with a friction coefficient (its branching "
        "has two modes a contact: sticking within the pyramid, inactive), got true; use the pivoting or "
        "enumerate solver");
  }
  Settings seed = settings;
  seed.release_infeasible_displacement = false;
  PivotingSolver().solve(problem, seed, ws, result);  // prepares the pieces; its point seeds the incumbent
  Search search;
  search.tolerance =
      settings.improvement_tolerance * std::max(ws.objective_constant, std::numeric_limits<double>::min());
  if (result.status == Status::solved || result.status == Status::local_optimum_at_pivot_limit) {
    search.best = piece_objective(ws);
    search.best_modes = ws.sticking;
    ws.qp_saved = ws.qp_result;
  }
  result.nodes = 0;
  ws.start_budget(start, settings.max_time_ms);
  run_search(problem, settings, ws, result, search);
  if (std::isfinite(search.best)) {
    set_contact_modes(problem, search.best_modes, ws);
    ws.qp_result = ws.qp_saved;
    result.status = search.stopped ? Status::local_optimum_at_pivot_limit : Status::solved;
  } else {
    result.status = search.stopped ? Status::time_limit : status_of(search.failure);
  }
  result.time_limit_reached = ws.timed_out;
  finish_result(problem, ws, result);
  result.time_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace softinv::qpcc
