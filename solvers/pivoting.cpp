/// @file pivoting.cpp
#include "solvers/pivoting.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "core/errors.hpp"
#include "solvers/gauss_seidel.hpp"
#include "solvers/qpcc_piece.hpp"

namespace softinv::qpcc {
namespace {

/// The contact modes already tried in this solve, each packed 32 contacts (2 bits each) to a word, kept
/// flat in the workspace (no allocation once its capacity is reached); a linear search, over at most the
/// pivot limit's worth of modes.
class Visited {
 public:
  Visited(Workspace& ws, std::size_t n_contacts)
      : keys_(ws.visited_modes), key_(ws.mode_key), words_((2 * n_contacts + 63) / 64) {
    keys_.clear();
    key_.assign(words_, 0);
  }
  /// Whether the modes with contact i set to `mode` (i < 0: no change) were tried.
  bool contains(const std::vector<std::uint8_t>& modes, Index i, std::uint8_t mode) {
    return find(pack(modes, i, mode));
  }
  /// Records the modes with contact i set to `mode` (i < 0: no change); false if already recorded.
  bool insert(const std::vector<std::uint8_t>& modes, Index i, std::uint8_t mode) {
    if (find(pack(modes, i, mode))) return false;
    keys_.insert(keys_.end(), key_.begin(), key_.end());
    return true;
  }
  bool insert(const std::vector<std::uint8_t>& modes) { return insert(modes, -1, 0); }

 private:
  const std::vector<std::uint64_t>& pack(const std::vector<std::uint8_t>& modes, Index changed,
                                         std::uint8_t mode) {
    std::fill(key_.begin(), key_.end(), std::uint64_t{0});
    for (std::size_t c = 0; c < modes.size(); ++c) {
      const std::uint64_t m = static_cast<Index>(c) == changed ? mode : modes[c];
      key_[c / 32] |= m << (2 * (c % 32));
    }
    return key_;
  }
  bool find(const std::vector<std::uint64_t>& key) const {
    for (std::size_t at = 0; words_ > 0 && at < keys_.size(); at += words_) {
      if (std::equal(key.begin(), key.end(), keys_.begin() + static_cast<std::ptrdiff_t>(at))) return true;
    }
    return words_ == 0 && !keys_.empty();
  }

  std::vector<std::uint64_t>& keys_;
  std::vector<std::uint64_t>& key_;
  std::size_t words_;
};

/// Sets the piece's modes to the current ones with contact i set to `mode`.
void set_contact_mode(const Problem& p, Index i, std::uint8_t mode, Workspace& ws) {
  ws.modes = ws.sticking;
  ws.modes[static_cast<std::size_t>(i)] = mode;
  set_contact_modes(p, ws.modes, ws);
}

/// Without friction the other mode of contact i; with friction the next of the three (for the repair's
/// neighbourhood, `k` = 1 or 2 steps round).
std::uint8_t other_mode(const Problem& p, std::uint8_t mode, int k = 1) {
  return static_cast<std::uint8_t>((mode + k) % p.n_modes());
}

/// The fixed actuation of the initialisation (Settings::initial_actuation).
void initial_actuation(const Problem& p, const Settings& s, Workspace& ws, bool warm) {
  const Index na = p.n_actuators;
  if (s.initial_actuation == InitialActuation::given) {
    if (s.given_actuation.size() != na) {
      throw InvalidArgument("qpcc: given_actuation: expected " + std::to_string(na) + " numbers, got " +
                            std::to_string(s.given_actuation.size()));
    }
    ws.actuation = s.given_actuation;
  } else if (s.initial_actuation == InitialActuation::previous && warm) {
    ws.actuation = ws.previous_lambda.head(na);
  } else {
    ws.actuation.setZero(na);
  }
}

/// The start of the first piece: the initialisation's point [λa; λc], with the previous solve's QP working
/// set as the preferred one when with_working_set, else none.
void start_point(Workspace& ws, bool with_working_set) {
  ws.qp_result.x.resize(ws.actuation.size() + ws.lambda_c.size());
  ws.qp_result.x << ws.actuation, ws.lambda_c;
  if (with_working_set) {
    ws.qp_result.row_state = ws.previous_row_state;
    ws.qp_result.bound_state = ws.previous_bound_state;
  } else {
    ws.qp_result.row_state.clear();
    ws.qp_result.bound_state.clear();
  }
}

/// With friction: the Gauss-Seidel sticking contacts whose force lies beyond the pyramid's face
/// λd = −μ λn (+μ λn) start as sliding forward (back); the Gauss-Seidel contacts have no cone. Needs
/// ws.slip_direction.
void slide_beyond_pyramid(const Problem& p, Workspace& ws) {
  const double mu = *p.friction_coefficient;
  for (Index i = 0; i < p.n_contacts; ++i) {
    auto& mode = ws.modes[static_cast<std::size_t>(i)];
    const double lambda_d = ws.slip_direction.segment<2>(2 * i).dot(ws.lambda_c.segment<2>(3 * i + 1));
    if (mode == kSticking && lambda_d < -mu * ws.lambda_c[3 * i]) mode = kSliding;
    if (mode == kSticking && lambda_d > mu * ws.lambda_c[3 * i]) mode = kSlidingBack;
  }
}

/// Gauss-Seidel modes and the start point of the first piece (with the previous working set when warm).
void initialise(const Problem& p, const Settings& s, Workspace& ws, Result& result, bool warm) {
  const Index nc = p.n_contacts;
  initial_actuation(p, s, ws, warm);
  if (warm) ws.lambda_c = ws.previous_lambda.tail(3 * nc);
  else ws.lambda_c.setZero(3 * nc);
  const GaussSeidelStats gs = gauss_seidel_contacts(p, ws.actuation, ws.lambda_c, ws.modes, s.gauss_seidel_sweeps,
                                                    s.gauss_seidel_tolerance, ws.contact_inverse);
  result.gauss_seidel_sweeps += gs.sweeps;
  if (p.has_sliding()) slide_beyond_pyramid(p, ws);
  set_contact_modes(p, ws.modes, ws);
  start_point(ws, warm);
}

/// The dual of row `row` when it is active at its lower bound (scaled by the row's norm), else 0.
double lower_row_dual(const Workspace& ws, Index row) {
  const qp::Result& q = ws.qp_result;
  return q.row_state[static_cast<std::size_t>(row)] == qp::Active::lower ? q.y[row] * ws.qp.row_norms[row]
                                                                         : 0.0;
}

/// The dual of row `row` when it is active at its upper bound (scaled by the row's norm, sign turned), else
/// 0.
double upper_row_dual(const Workspace& ws, Index row) {
  const qp::Result& q = ws.qp_result;
  return q.row_state[static_cast<std::size_t>(row)] == qp::Active::upper ? -q.y[row] * ws.qp.row_norms[row]
                                                                         : 0.0;
}

/// Mode changes whose bound or row is active in the working set with a positive dual, by decreasing dual:
/// a sticking or sliding contact with λn = 0 to inactive, an inactive one with δn = 0 to sticking; with
/// friction, a sticking one on the pyramid's face λd = −μ λn (+μ λn) to sliding forward (back), a sliding
/// one to sticking (by the dual of δd = 0 where that is active, else last).
void collect_candidates(const Problem& p, const Settings& s, const Workspace& ws,
                        std::vector<Workspace::Candidate>& candidates) {
  const Index na = p.n_actuators, nc = p.n_contacts;
  const qp::Result& q = ws.qp_result;
  const double scale = ws.qp.g.lpNorm<Eigen::Infinity>() +
                       ws.qp.h_norm * q.x.lpNorm<Eigen::Infinity>();
  const double tol = s.candidate_tolerance * std::max(scale, std::numeric_limits<double>::min());
  candidates.clear();
  const auto add = [&](double dual, Index i, std::uint8_t mode) {
    if (dual > tol) candidates.push_back({dual, i, mode});
  };
  for (Index i = 0; i < nc; ++i) {
    const std::uint8_t mode = ws.sticking[static_cast<std::size_t>(i)];
    const Index col = na + 3 * i;
    if (mode == kInactive) {
      add(lower_row_dual(ws, na + 1 + 3 * i), i, kSticking);
      continue;
    }
    if (q.bound_state[static_cast<std::size_t>(col)] == qp::Active::lower) add(q.z[col], i, kInactive);
    if (!p.has_sliding()) continue;
    const Index r = friction_row(na, nc, i);
    if (mode == kSticking) {
      add(lower_row_dual(ws, r), i, kSliding);
      add(lower_row_dual(ws, r + 1), i, kSlidingBack);
    } else {
      // A sliding contact whose slip is not zero is a local optimum of its piece, yet its sticking piece may
      // be feasible and better: it is tried too, after the candidates with a dual (on the random problems of
      // tests/solvers/test_qpcc_friction.cpp the global optimum is then found on 88 of 95, against 86).
      const double d = mode == kSliding ? lower_row_dual(ws, r + 5) : upper_row_dual(ws, r + 5);
      if (d > tol)
        add(d, i, kSticking);
      else
        candidates.push_back({0.0, i, kSticking});
    }
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const auto& a, const auto& b) { return a.dual > b.dual; });
}

/// One contact's change of mode; contact < 0: none.
struct ModeChange {
  Index contact = -1;
  std::uint8_t mode = kInactive;
};

/// When the total normal force row is violated: the unvisited inactive contact of smallest gap δn, to
/// sticking. Uses ws.row_values = C x (most_violated_contact sets it).
ModeChange closest_inactive_contact(const Problem& p, const Workspace& ws, Visited& visited) {
  const Index na = p.n_actuators;
  if (!(ws.row_values[na] < ws.qp.c_lower[na])) return {};
  ModeChange best;
  double gap = std::numeric_limits<double>::infinity();
  for (Index i = 0; i < p.n_contacts; ++i) {
    if (ws.sticking[static_cast<std::size_t>(i)] != kInactive || visited.contains(ws.sticking, i, kSticking))
      continue;
    const Index row = na + 1 + 3 * i;
    const double g = ws.row_values[row] - ws.qp.c_lower[row];
    if (g < gap) gap = g, best = {i, kSticking};
  }
  return best;
}

/// The violation of rows [first, first + count) at x, relative to each row's scale.
double rows_violation(const Workspace& ws, Index first, Index count, double x_norm) {
  double v = 0.0;
  for (Index row = first; row < first + count; ++row) {
    const double cx = ws.row_values[row];
    const double scale = ws.qp.row_norms[row] * x_norm;
    v = std::max(v,
                 std::max({ws.qp.c_lower[row] - cx, cx - ws.qp.c_upper[row], 0.0}) / std::max(scale, 1e-300));
  }
  return v;
}

/// The mode change for contact i from its violations at a failed piece's least infeasible point, and their
/// size: inactive to sticking; sticking to sliding where its pyramid is violated more than its contact rows
/// and λn ≥ 0 (back where the face λd ≤ μ λn is the violated one), else to inactive; sliding to sticking
/// where its slip's sign is violated most, else to inactive.
std::pair<double, std::uint8_t> violation_of(const Problem& p, const Workspace& ws, Index i, double x_norm) {
  const Index na = p.n_actuators;
  const std::uint8_t mode = ws.sticking[static_cast<std::size_t>(i)];
  double v = rows_violation(ws, na + 1 + 3 * i, 3, x_norm);
  if (mode == kInactive) return {v, kSticking};
  v = std::max(v, -ws.qp_result.x[na + 3 * i] / x_norm);
  const Index r = friction_row(na, p.n_contacts, i);
  if (p.has_friction() && !p.has_sliding()) v = std::max(v, rows_violation(ws, r, 4, x_norm));  // the pyramid
  if (!p.has_sliding()) return {v, kInactive};
  if (mode == kSticking) {
    const double forward = rows_violation(ws, r, 1, x_norm), back = rows_violation(ws, r + 1, 1, x_norm);
    const double cone = rows_violation(ws, r, 4, x_norm);
    if (cone <= v) return {v, kInactive};
    return {cone, back > forward ? kSlidingBack : kSliding};
  }
  const double slip = rows_violation(ws, r + 5, 1, x_norm);
  return {std::max({v, slip, rows_violation(ws, r, 5, x_norm)}), slip >= v ? kSticking : kInactive};
}

/// The contact whose mode is most violated at the least infeasible point of a failed piece (violation_of),
/// with the change not yet tried; else, if Σ λn is short, the closest inactive contact; none if neither.
ModeChange most_violated_contact(const Problem& p, Workspace& ws, Visited& visited) {
  const Eigen::VectorXd& x = ws.qp_result.x;
  ws.row_values.noalias() = ws.qp.C * x;  // one column-major product, not a strided dot per row
  const double x_norm = std::max(x.lpNorm<Eigen::Infinity>(), 1e-300);
  ModeChange best;
  double worst = 0.0;
  for (Index i = 0; i < p.n_contacts; ++i) {
    const auto [v, mode] = violation_of(p, ws, i, x_norm);
    if (v > worst && !visited.contains(ws.sticking, i, mode)) worst = v, best = {i, mode};
  }
  return best.contact >= 0 ? best : closest_inactive_contact(p, ws, visited);
}

/// The repair's merit of the current piece: 0 if it is feasible, else the largest bound or row violation
/// of its least infeasible point (+∞ on a QP failure, such as the safety cap). Solved cold (from λ = 0),
/// so the merit is a function of the modes alone, not of the order in which they were tried.
double piece_infeasibility(const Problem& p, const Settings& s, Workspace& ws, Result& result) {
  const qp::Status st = solve_piece(p, s, ws, result, false, false);
  if (st == qp::Status::solved) return 0.0;
  if (st == qp::Status::infeasible && std::isfinite(ws.qp_result.primal_residual)) return ws.qp_result.primal_residual;
  return std::numeric_limits<double>::infinity();
}

/// Repair of an infeasible first piece: a best-improvement descent of piece_infeasibility over the modes
/// one contact flip away (each not yet visited), stopped at the first feasible piece, at a local minimum
/// of the merit, or after s.max_pivots QP solves. Returns solved (the feasible piece is the current one)
/// or infeasible.
///
/// Why a full neighbourhood: on stiff contact sets few modes are feasible (the spherical robot's step
/// 245 dump, 14 contacts all penetrating by ~0.8 mm: 3 of the 2^14 modes), and flipping the single most
/// violated contact wandered through 50 infeasible modes without finding one; the descent reaches a
/// feasible mode in 2 to 7 steps from the Gauss-Seidel, all-inactive and all-sticking modes there.
qp::Status repair_modes(const Problem& p, const Settings& s, Workspace& ws, Result& result, Visited& visited) {
  const Index nc = p.n_contacts;
  double merit = piece_infeasibility(p, s, ws, result);
  if (merit == 0.0) return qp::Status::solved;
  for (int budget = s.max_pivots; budget > 0 && !ws.past_deadline();) {
    ws.kept_modes = ws.sticking;
    ModeChange best;
    double best_merit = merit;
    for (Index i = 0; i < nc && budget > 0; ++i) {
      for (int k = 1; k < p.n_modes() && budget > 0; ++k) {
        if (ws.past_deadline()) break;
        const std::uint8_t mode = other_mode(p, ws.kept_modes[static_cast<std::size_t>(i)], k);
        if (!visited.insert(ws.kept_modes, i, mode)) continue;
        ws.modes = ws.kept_modes;
        ws.modes[static_cast<std::size_t>(i)] = mode;
        set_contact_modes(p, ws.modes, ws);
        --budget;
        const double m = piece_infeasibility(p, s, ws, result);
        if (m == 0.0) return qp::Status::solved;
        if (m < best_merit) best_merit = m, best = {i, mode};
      }
    }
    if (best.contact < 0 || ws.timed_out)
      break;  // a local minimum of the merit (or the budget or the time spent)
    ws.modes = ws.kept_modes;
    ws.modes[static_cast<std::size_t>(best.contact)] = best.mode;
    set_contact_modes(p, ws.modes, ws);
    merit = best_merit;
  }
  set_contact_modes(p, ws.kept_modes, ws);
  return qp::Status::infeasible;
}

/// A piece that the repair may still replace: infeasible, or a QP stopped by its safety cap or a failure
/// (retried cold by repair_modes).
bool repairable(qp::Status st) {
  return st == qp::Status::infeasible || st == qp::Status::iteration_limit || st == qp::Status::numerical_failure;
}

/// Whether the QPCC's convex relaxation (set_relaxed_contacts) is infeasible, solved cold: it holds every
/// mode's feasible set, so then no mode is feasible. Solved as a feasibility problem (H = 0, g = 0: phase 1
/// decides it), because with the piece's objective the free tangential forces give rays of zero curvature
/// that the active-set iteration may follow to its safety cap (measured on the trunk-cup's settle phase:
/// 1,442 working-set changes, 0.2 s in Release and past the 3 s budget under the sanitizers). The current
/// piece (bounds, H, g) and its point (ws.qp_result, the least infeasible point that steers the flips) are
/// left as they were.
bool relaxation_infeasible(const Problem& p, const Settings& s, Workspace& ws, Result& result) {
  ws.qp_saved = ws.qp_result;
  set_relaxed_contacts(p, ws);
  const Index n = p.n_variables();
  ws.feasibility_H.setZero(n, n);
  ws.feasibility_g.setZero(n);
  ws.qp.H.swap(ws.feasibility_H);
  ws.qp.g.swap(ws.feasibility_g);
  const double h_norm = std::exchange(ws.qp.h_norm, 0.0);
  const qp::Status st = solve_piece(p, s, ws, result, false, false);
  ws.qp.H.swap(ws.feasibility_H);
  ws.qp.g.swap(ws.feasibility_g);
  ws.qp.h_norm = h_norm;
  set_contact_modes(p, ws.sticking, ws);
  ws.qp_result = ws.qp_saved;
  return st == qp::Status::infeasible;
}

/// The search for a feasible mode from an infeasible piece of the Gauss-Seidel modes (ws.kept_modes):
/// the most violated contact is flipped (to modes not yet tried, at most max_pivots times: cheap, and
/// enough in most cases); if that fails, the modes are repaired by the descent of repair_modes from the
/// Gauss-Seidel modes; then the uniform modes are tried.
qp::Status search_modes(const Problem& p, const Settings& s, Workspace& ws, Result& result, Visited& visited,
                        qp::Status st) {
  for (int k = 0; k < s.max_pivots && st == qp::Status::infeasible && !ws.past_deadline(); ++k) {
    const ModeChange change = most_violated_contact(p, ws, visited);
    if (change.contact < 0) break;
    visited.insert(ws.sticking, change.contact, change.mode);
    set_contact_mode(p, change.contact, change.mode, ws);
    st = solve_piece(p, s, ws, result, true, false);
  }
  if (repairable(st) && !ws.past_deadline()) {
    // A fresh record in the same storage (the flips above were chosen by another measure); the uniform
    // modes below then skip what the descent tried.
    Visited descent(ws, ws.sticking.size());
    set_contact_modes(p, ws.kept_modes, ws);
    descent.insert(ws.sticking);
    st = repair_modes(p, s, ws, result, descent);
  }
  // The uniform modes, all contacts inactive, all sticking (and, with friction, all sliding forward, all
  // back), before any displacement bound is released.
  for (const std::uint8_t mode : {kInactive, kSticking, kSliding, kSlidingBack}) {
    if (st != qp::Status::infeasible || ws.past_deadline() || mode >= p.n_modes()) break;
    ws.modes.assign(ws.sticking.size(), mode);
    if (!visited.insert(ws.modes)) continue;
    set_contact_modes(p, ws.modes, ws);
    st = solve_piece(p, s, ws, result, true, false);
  }
  return st;
}

/// The first piece: the Gauss-Seidel modes (from the previous working set when warm, then without it if
/// that fails); if their QP is infeasible, the convex relaxation is checked (Settings::relaxation_check)
/// and, unless it proves that no mode is feasible, search_modes looks for a feasible one; where none is
/// found, displacement bounds are released if that is allowed, from the last piece tried (the
/// all-sticking one after a proof, as at the end of the search).
qp::Status first_piece(const Problem& p, const Settings& s, Workspace& ws, Result& result, bool warm) {
  Visited visited(ws, ws.sticking.size());
  ws.kept_modes = ws.sticking;  // the Gauss-Seidel modes
  visited.insert(ws.sticking);
  qp::Status st = solve_piece(p, s, ws, result, true, false);
  if (warm && st != qp::Status::solved && !ws.previous_row_state.empty()) {
    // The previous step's working set is a hint for a piece near the previous solution. Where it fails,
    // the piece is solved again from the start point alone, so that the least infeasible point that
    // steers the repair below does not depend on the previous step's working set.
    start_point(ws, false);
    st = solve_piece(p, s, ws, result, true, false);
  }
  if (st == qp::Status::infeasible && s.relaxation_check && !ws.past_deadline() &&
      relaxation_infeasible(p, s, ws, result)) {
    result.relaxation_infeasible = true;
    ws.modes.assign(ws.sticking.size(), kSticking);
    set_contact_modes(p, ws.modes, ws);
    st = solve_piece(p, s, ws, result, false, false);
  } else {
    st = search_modes(p, s, ws, result, visited, st);
  }
  if (st == qp::Status::infeasible && !ws.past_deadline()) st = solve_piece(p, s, ws, result, true, true);
  return st;
}

/// Pivots until no candidate improves f or the limit is reached.
Status pivot(const Problem& p, const Settings& s, Workspace& ws, Result& result) {
  Visited visited(ws, ws.sticking.size());
  visited.insert(ws.sticking);
  auto& candidates = ws.candidates;
  double best = piece_objective(ws);
  const double ftol = s.improvement_tolerance * std::max({ws.objective_constant, std::abs(best),
                                                          std::numeric_limits<double>::min()});
  for (;;) {
    collect_candidates(p, s, ws, candidates);
    bool improved = false;
    for (const auto& c : candidates) {
      if (!visited.insert(ws.sticking, c.contact, c.mode)) continue;
      if (result.pivots >= s.max_pivots || ws.past_deadline()) return Status::local_optimum_at_pivot_limit;
      ws.qp_saved = ws.qp_result;
      ws.kept_modes = ws.sticking;
      set_contact_mode(p, c.contact, c.mode, ws);
      const qp::Status st = solve_piece(p, s, ws, result, true, false);
      if (st == qp::Status::solved && piece_objective(ws) < best - ftol) {
        best = piece_objective(ws);
        ++result.pivots;
        improved = true;
        break;
      }
      ws.qp_result = ws.qp_saved;
      set_contact_modes(p, ws.kept_modes, ws);
    }
    if (!improved) return Status::solved;
  }
}

/// One attempt: the initialisation (warm or cold), the first piece, the pivots, the result.
void attempt(const Problem& problem, const Settings& settings, Workspace& ws, Result& result, bool warm) {
  initialise(problem, settings, ws, result, warm);
  const qp::Status first = first_piece(problem, settings, ws, result, warm);
  if (first == qp::Status::solved) result.status = pivot(problem, settings, ws, result);
  else result.status = ws.timed_out ? Status::time_limit : status_of(first);
  result.time_limit_reached = ws.timed_out;
  finish_result(problem, ws, result);
}

/// Whether the point of a solve may be applied.
bool usable(Status s) { return s == Status::solved || s == Status::local_optimum_at_pivot_limit; }

}  // namespace

void PivotingSolver::solve(const Problem& problem, const Settings& settings, Workspace& ws, Result& result) const {
  const auto start = std::chrono::steady_clock::now();
  reset_result(result);
  prepare_pieces(problem, ws);
  const auto nc = static_cast<std::size_t>(problem.n_contacts);
  // Capacities for every later solve of this size, no allocation then: up to three candidates a contact, and
  // keys of 2 bits a contact.
  ws.candidates.reserve(3 * nc);
  ws.visited_modes.reserve((static_cast<std::size_t>(std::max(settings.max_pivots, 0)) + 3) * ((2 * nc + 63) / 64));
  const bool warm = settings.warm_start && ws.has_previous;
  ws.start_budget(start, settings.max_time_ms);
  attempt(problem, settings, ws, result, warm);
  if (warm && !usable(result.status) && !ws.timed_out) {
    // A warm start must not lose what a cold solve finds: the same solve again as from a fresh workspace
    // (prepare_pieces also undoes the warm attempt's displacement releases).
    ++result.cold_restarts;
    result.pivots = 0;  // the pivot limit applies to the cold attempt alone
    result.releases.clear();
    prepare_pieces(problem, ws);
    attempt(problem, settings, ws, result, false);
  }
  result.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace softinv::qpcc
