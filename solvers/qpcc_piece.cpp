/// @file qpcc_piece.cpp
#include "solvers/qpcc_piece.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace softinv::qpcc {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double value_or(const std::optional<double>& v, double fallback) { return v ? *v : fallback; }

const ActuatorLimits& limits_of(const Problem& p, Index a) {
  static const ActuatorLimits kNone{};
  return p.actuators.empty() ? kNone : p.actuators[static_cast<std::size_t>(a)];
}

/// H = Eᵀ D E + ε Waa (actuator block) + ε_c Wcc (contact block), g = Eᵀ D δe_free, with E = W_{e,x}; and the
/// constant of f.
void build_objective(const Problem& p, Workspace& ws) {
  const Index ne = p.n_effector_rows, na = p.n_actuators, n = p.n_variables();
  const auto E = p.W.block(0, ne, ne, n);
  if (p.effector_weights.size()) ws.weights = p.effector_weights;
  else ws.weights.setOnes(ne);
  const auto de = p.delta_free.head(ne);
  ws.weighted_E = ws.weights.asDiagonal() * E;
  ws.qp.H.resize(n, n);
  ws.qp.H.noalias() = E.transpose() * ws.weighted_E;
  ws.qp.g.resize(n);
  ws.qp.g.noalias() = ws.weighted_E.transpose() * de;
  ws.objective_constant = 0.5 * de.dot(ws.weights.cwiseProduct(de));
  ws.effective_energy_weight = effective_energy_weight(p, ws.qp.H);
  const double contact_weight = effective_contact_energy_weight(p, ws.qp.H);  // before H gains the ε terms
  ws.qp.H.topLeftCorner(na, na) += ws.effective_energy_weight * p.W.block(ne, ne, na, na);
  if (contact_weight > 0) {
    const Index nc3 = n - na;
    ws.qp.H.bottomRightCorner(nc3, nc3) += contact_weight * p.W.block(ne + na, ne + na, nc3, nc3);
  }
  ws.qp.h_norm = n ? ws.qp.H.lpNorm<Eigen::Infinity>() : 0.0;  // once per QPCC: every piece has this H
}

/// The tangential slip of contact i that sets its sliding direction: Problem::friction_slip, else the free
/// slip.
Eigen::Vector2d reference_slip(const Problem& p, Index i) {
  if (p.friction_slip.size() > 0) return p.friction_slip.segment<2>(2 * i);
  return p.delta_free.segment<2>(p.n_effector_rows + p.n_actuators + 3 * i + 1);
}

/// The unit sliding direction d of each contact, (d1, d2) in its (t1, t2) frame, along its reference slip
/// (reference_slip): t1 where that slip is zero (below 1e-12 of the largest, or exactly zero).
void compute_slip_directions(const Problem& p, Workspace& ws) {
  const Index nc = p.n_contacts;
  ws.slip_direction.resize(2 * nc);
  double largest = 0.0;
  for (Index i = 0; i < nc; ++i) largest = std::max(largest, reference_slip(p, i).norm());
  for (Index i = 0; i < nc; ++i) {
    const Eigen::Vector2d slip = reference_slip(p, i);
    const double norm = slip.norm();
    ws.slip_direction.segment<2>(2 * i) =
        norm > 1e-12 * largest && norm > 0 ? Eigen::Vector2d(slip / norm) : Eigen::Vector2d(1.0, 0.0);
  }
}

/// Contact i's kFrictionRows rows (with friction): F1 = λd + μ λn, F2 = μ λn − λd, F3 = μ λn − λe,
/// F4 = μ λn + λe, E = λe, D = δd − δd,free (the slip along d).
void build_friction_rows(const Problem& p, Index i, Workspace& ws) {
  const Index na = p.n_actuators, nc = p.n_contacts;
  const double mu = *p.friction_coefficient;
  const Eigen::Vector2d d = ws.slip_direction.segment<2>(2 * i), e(-d.y(), d.x());
  const Index r = friction_row(na, nc, i), col = na + 3 * i, t_row = na + 1 + 3 * i + 1;
  auto& C = ws.qp.C;
  const std::array<Eigen::Vector2d, 4> tangential{d, Eigen::Vector2d(-d), Eigen::Vector2d(-e), e};
  for (Index k = 0; k < 4; ++k) {
    C(r + k, col) = mu;
    C.block<1, 2>(r + k, col + 1) = tangential[static_cast<std::size_t>(k)].transpose();
  }
  C.block<1, 2>(r + 4, col + 1) = e.transpose();
  C.row(r + 5) = d.x() * C.row(t_row) + d.y() * C.row(t_row + 1);
}

/// Rows: actuator displacements, Σ λn, contact (n, t1, t2), friction rows (with friction); actuator force
/// bounds.
void build_rows(const Problem& p, Workspace& ws) {
  const Index ne = p.n_effector_rows, na = p.n_actuators, nc = p.n_contacts, n = p.n_variables();
  const Index rows = piece_rows(p);
  ws.qp.C.setZero(rows, n);
  ws.qp.C.topRows(na) = p.W.block(ne, ne, na, n);
  for (Index i = 0; i < nc; ++i) ws.qp.C(na, na + 3 * i) = 1.0;
  ws.qp.C.middleRows(na + 1, 3 * nc) = p.W.block(ne + na, ne, 3 * nc, n);
  if (p.has_friction()) {
    compute_slip_directions(p, ws);
    for (Index i = 0; i < nc; ++i) build_friction_rows(p, i, ws);
  }
  ws.qp.c_lower.setConstant(rows, -kInf);
  ws.qp.c_upper.setConstant(rows, kInf);
  ws.qp.x_lower.setConstant(n, -kInf);
  ws.qp.x_upper.setConstant(n, kInf);
  for (Index a = 0; a < na; ++a) {
    const ActuatorLimits& l = limits_of(p, a);
    const double df = p.delta_free[ne + a];
    ws.qp.c_lower[a] = value_or(l.disp_min, -kInf) - df;
    ws.qp.c_upper[a] = value_or(l.disp_max, kInf) - df;
    ws.qp.x_lower[a] = value_or(l.force_min, -kInf);
    ws.qp.x_upper[a] = value_or(l.force_max, kInf);
  }
  if (p.min_total_normal_force) ws.qp.c_lower[na] = *p.min_total_normal_force;
  qp::row_inf_norms(ws.qp.C, ws.qp.row_norms);  // once per QPCC: every piece has this C
}

/// The not-yet-released actuator whose displacement row is most violated at the least infeasible point
/// of the failed piece; -1 if none is violated.
Index most_violated_displacement(const Problem& p, const Workspace& ws) {
  Index best = -1;
  double worst = 0.0;
  for (Index a = 0; a < p.n_actuators; ++a) {
    if (ws.released[static_cast<std::size_t>(a)]) continue;
    const double lo = ws.qp.c_lower[a], hi = ws.qp.c_upper[a];
    if (!std::isfinite(lo) && !std::isfinite(hi)) continue;
    const double v = ws.qp.C.row(a).dot(ws.qp_result.x);
    const double scale = std::max({std::isfinite(lo) ? std::abs(lo) : 0.0, std::isfinite(hi) ? std::abs(hi) : 0.0,
                                   ws.qp.C.row(a).lpNorm<Eigen::Infinity>() * ws.qp_result.x.lpNorm<Eigen::Infinity>(),
                                   std::numeric_limits<double>::min()});
    const double viol = std::max({lo - v, v - hi, 0.0}) / scale;
    if (viol > std::max(worst, 10 * std::numeric_limits<double>::epsilon())) worst = viol, best = a;
  }
  return best;
}

void release(const Problem& p, Index a, Workspace& ws, Result& result) {
  const auto sa = static_cast<std::size_t>(a);
  ws.released[sa] = 1;
  ws.qp.c_lower[a] = -kInf;
  ws.qp.c_upper[a] = kInf;
  const ActuatorLimits& l = limits_of(p, a);
  const double held = std::clamp(ws.actuation[a], value_or(l.force_min, -kInf), value_or(l.force_max, kInf));
  ws.qp.x_lower[a] = ws.qp.x_upper[a] = held;
  result.releases.push_back({a, held, "its displacement bound makes the QP piece infeasible"});
}

}  // namespace

void prepare_pieces(const Problem& problem, Workspace& ws) {
  validate(problem);
  const Index na = problem.n_actuators, nc = problem.n_contacts;
  if (ws.previous_actuators != na || ws.previous_contacts != nc) ws.has_previous = false;
  build_objective(problem, ws);
  build_rows(problem, ws);
  ws.released.assign(static_cast<std::size_t>(na), 0);
  ws.sticking.resize(static_cast<std::size_t>(nc));
  ws.actuation.setZero(na);
}

void set_contact_bounds(const Problem& problem, Index i, ContactBounds kind, Workspace& ws) {
  const Index ne = problem.n_effector_rows, na = problem.n_actuators;
  const Index row = na + 1 + 3 * i, col = na + 3 * i;
  const bool stick = kind == ContactBounds::sticking, back = kind == ContactBounds::sliding_back;
  const bool slide = kind == ContactBounds::sliding || back;
  const bool pressed = stick || slide || kind == ContactBounds::relaxed;
  for (Index k = 0; k < 3; ++k) {
    const double gap = -problem.delta_free[ne + na + 3 * i + k];
    // δn ≥ 0 in every kind, δn = 0 when sticking or sliding, δt = 0 when sticking
    ws.qp.c_lower[row + k] = stick || k == 0 ? gap : -kInf;
    ws.qp.c_upper[row + k] = stick || (slide && k == 0) ? gap : kInf;
    ws.qp.x_lower[col + k] = pressed ? (k == 0 ? 0.0 : -kInf) : 0.0;  // λn ≥ 0, λ = 0 when inactive
    ws.qp.x_upper[col + k] = pressed ? kInf : 0.0;
  }
  if (!problem.has_friction()) return;
  const Index r = friction_row(na, problem.n_contacts, i);
  for (Index k = 0; k < kFrictionRows; ++k) ws.qp.c_lower[r + k] = -kInf, ws.qp.c_upper[r + k] = kInf;
  if (stick) {
    for (Index k = 0; k < 4; ++k) ws.qp.c_lower[r + k] = 0.0;  // the pyramid's four faces
  } else if (slide) {
    const Index face = back ? r + 1 : r;
    ws.qp.c_lower[face] = ws.qp.c_upper[face] = 0.0;    // λd = −μ λn (forward), +μ λn (back)
    ws.qp.c_lower[r + 4] = ws.qp.c_upper[r + 4] = 0.0;  // λe = 0
    // δd ≥ 0 (forward), ≤ 0 (back): D against −d · δt,free
    const double free_d =
        ws.slip_direction.segment<2>(2 * i).dot(problem.delta_free.segment<2>(ne + na + 3 * i + 1));
    (back ? ws.qp.c_upper : ws.qp.c_lower)[r + 5] = -free_d;
  }
}

void set_contact_modes(const Problem& problem, const std::vector<std::uint8_t>& modes, Workspace& ws) {
  ws.sticking = modes;
  for (Index i = 0; i < problem.n_contacts; ++i) {
    const std::uint8_t m = modes[static_cast<std::size_t>(i)];
    set_contact_bounds(problem, i,
                       m == kSticking      ? ContactBounds::sticking
                       : m == kSliding     ? ContactBounds::sliding
                       : m == kSlidingBack ? ContactBounds::sliding_back
                                           : ContactBounds::inactive,
                       ws);
  }
}

void set_relaxed_contacts(const Problem& problem, Workspace& ws) {
  for (Index i = 0; i < problem.n_contacts; ++i) set_contact_bounds(problem, i, ContactBounds::relaxed, ws);
}

qp::Status solve_piece(const Problem& problem, const Settings& settings, Workspace& ws, Result& result, bool warm,
                       bool allow_release) {
  for (;;) {
    qp::solve(ws.qp, settings.qp, ws.qp_workspace, ws.qp_result, warm);
    ++result.qp_solves;
    result.qp_iterations += ws.qp_result.iterations;
    if (ws.qp_result.status != qp::Status::infeasible || !allow_release || !settings.release_infeasible_displacement) {
      return ws.qp_result.status;
    }
    const Index a = most_violated_displacement(problem, ws);
    if (a < 0 || ws.past_deadline()) return qp::Status::infeasible;
    release(problem, a, ws, result);
    warm = true;
  }
}

void reset_result(Result& result) {
  result.status = Status::numerical_failure;
  result.pivots = result.qp_solves = result.qp_iterations = result.gauss_seidel_sweeps =
      result.cold_restarts = result.nodes = 0;
  result.releases.clear();
  result.time_limit_reached = false;
  result.relaxation_infeasible = false;
}

double piece_objective(const Workspace& ws) { return ws.qp_result.objective + ws.objective_constant; }

Status status_of(qp::Status status) {
  switch (status) {
    case qp::Status::solved: return Status::solved;
    case qp::Status::infeasible: return Status::infeasible;
    case qp::Status::indefinite: return Status::indefinite;
    default: return Status::numerical_failure;
  }
}

void finish_result(const Problem& p, Workspace& ws, Result& result) {
  const Index ne = p.n_effector_rows, na = p.n_actuators, nc = p.n_contacts;
  const qp::Result& q = ws.qp_result;
  result.lambda = q.x;
  result.sticking = ws.sticking;
  result.delta = p.delta_free;
  result.delta.noalias() += p.W.middleCols(ne, p.n_variables()) * q.x;
  result.duals = q.y;
  result.bound_duals = q.z;
  result.objective = piece_objective(ws);
  result.primal_residual = q.primal_residual;
  result.dual_residual = q.dual_residual;
  result.complementarity = 0.0;
  for (Index i = 0; i < nc; ++i) {
    const double work = std::abs(q.x[na + 3 * i] * result.delta[ne + na + 3 * i]);
    result.complementarity = std::max(result.complementarity, work);
  }
  result.effective_energy_weight = ws.effective_energy_weight;
  // Never a "solved" point that violates its piece: the QP's relative tolerances (1e-9) with room for
  // the conditioning of W, relative to the scale of the bounds and of the rows at the solution.
  if (result.status == Status::solved || result.status == Status::local_optimum_at_pivot_limit) {
    double scale = 1.0;
    for (Index r = 0; r < ws.qp.C.rows(); ++r) {
      for (const double b : {ws.qp.c_lower[r], ws.qp.c_upper[r]}) scale = std::isfinite(b) ? std::max(scale, std::abs(b)) : scale;
    }
    scale = std::max(scale, ws.qp.C.lpNorm<Eigen::Infinity>() * q.x.lpNorm<Eigen::Infinity>());
    if (!(q.primal_residual <= 1e-6 * scale) || !q.x.allFinite()) result.status = Status::numerical_failure;
  }
  ws.has_previous = result.status == Status::solved || result.status == Status::local_optimum_at_pivot_limit;
  ws.previous_actuators = na;
  ws.previous_contacts = nc;
  ws.previous_lambda = q.x;
  ws.previous_sticking = ws.sticking;
  ws.previous_row_state = q.row_state;
  ws.previous_bound_state = q.bound_state;
}

}  // namespace softinv::qpcc
