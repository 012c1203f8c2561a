/// @file qp.cpp
/// The primal active-set method of qp.hpp: null-space steps from a Householder QR of the active rows
/// restricted to the free variables, Newton steps on a positive definite reduced Hessian, rays of zero
/// curvature on a semi-definite one, a ratio test for the blocking constraint, and the most violated
/// multiplier dropped at a stationary point of the working set.

#include "solvers/qp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>

#include "core/errors.hpp"

namespace softinv::qp {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;
constexpr double kInf = std::numeric_limits<double>::infinity();
/// A direction component below this × ‖p‖∞ ‖row‖∞ is round-off: it cannot block.
constexpr double kDirectionEps = 1e3 * std::numeric_limits<double>::epsilon();
/// A row whose part orthogonal to the working set is below this × its norm is dependent on it.
constexpr double kDependenceEps = 1e-10;

void check_sizes(const Problem& p) {
  const Index n = p.H.rows();
  auto expect = [](bool ok, const std::string& what, Index want, Index got) {
    if (!ok) {
      throw InvalidArgument("qp::solve: expected " + what + " of size " + std::to_string(want) + ", got " +
                            std::to_string(got));
    }
  };
  expect(p.H.cols() == n, "H columns", n, p.H.cols());
  expect(p.g.size() == n, "g", n, p.g.size());
  expect(p.x_lower.size() == n, "x_lower", n, p.x_lower.size());
  expect(p.x_upper.size() == n, "x_upper", n, p.x_upper.size());
  expect(p.C.cols() == n, "C columns", n, p.C.cols());
  expect(p.c_lower.size() == p.C.rows(), "c_lower", p.C.rows(), p.c_lower.size());
  expect(p.c_upper.size() == p.C.rows(), "c_upper", p.C.rows(), p.c_upper.size());
}

double violation(double v, double lo, double hi) { return std::max({lo - v, v - hi, 0.0}); }

double finite_abs(double v) { return std::isfinite(v) ? std::abs(v) : 0.0; }

/// The active-set iteration on one problem; phase 1 and phase 2 each run one.
class ActiveSet {
 public:
  ActiveSet(const Problem& p, const Settings& s, Buffers& ws, Result& r) : p_(p), s_(s), ws_(ws), r_(r) {}

  void set_tolerances();
  bool feasible() const;
  void init_working_set(bool use_states);
  void iterate(int max_iterations);

 private:
  void collect_sets();
  bool factorise();
  bool compute_step();
  void scatter_step();
  void take_step();
  bool drop_violated_multiplier();
  bool curvature_is_nonnegative();
  void add_row_if_independent(Index i, Active state, MatrixXd& basis, Index& k);

  const Problem& p_;
  const Settings& s_;
  Buffers& ws_;
  Result& r_;
  Eigen::HouseholderQR<MatrixXd> qr_;
  double dual_tol_ = 0, curvature_tol_ = 0;
  bool ray_ = false, zero_hessian_ = false;
};

void ActiveSet::set_tolerances() {
  const Index n = p_.H.rows(), m = p_.C.rows();
  double xs = r_.x.size() ? r_.x.lpNorm<Eigen::Infinity>() : 0.0;
  for (Index j = 0; j < n; ++j) xs = std::max({xs, finite_abs(p_.x_lower[j]), finite_abs(p_.x_upper[j])});
  ws_.row_tol.resize(m);
  for (Index i = 0; i < m; ++i) {
    const double b = std::max(finite_abs(p_.c_lower[i]), finite_abs(p_.c_upper[i]));
    const double row = n ? p_.C.row(i).lpNorm<Eigen::Infinity>() : 0.0;
    ws_.row_tol[i] = s_.feasibility_tolerance * std::max({b, row * xs, std::numeric_limits<double>::min()});
  }
  ws_.bound_tol.resize(n);
  for (Index j = 0; j < n; ++j) {
    const double b = std::max(finite_abs(p_.x_lower[j]), finite_abs(p_.x_upper[j]));
    ws_.bound_tol[j] = s_.feasibility_tolerance * std::max({b, xs, std::numeric_limits<double>::min()});
  }
  const double h = n ? p_.H.lpNorm<Eigen::Infinity>() : 0.0;
  const double gs = n ? p_.g.lpNorm<Eigen::Infinity>() : 0.0;
  dual_tol_ = s_.optimality_tolerance * std::max(gs + h * xs, std::numeric_limits<double>::min());
  curvature_tol_ = s_.curvature_tolerance * std::max(h, std::numeric_limits<double>::min());
  zero_hessian_ = h == 0.0;
}

bool ActiveSet::feasible() const {
  for (Index j = 0; j < r_.x.size(); ++j) {
    if (violation(r_.x[j], p_.x_lower[j], p_.x_upper[j]) > ws_.bound_tol[j]) return false;
  }
  for (Index i = 0; i < p_.C.rows(); ++i) {
    if (violation(p_.C.row(i).dot(r_.x), p_.c_lower[i], p_.c_upper[i]) > ws_.row_tol[i]) return false;
  }
  return true;
}

void ActiveSet::add_row_if_independent(Index i, Active state, MatrixXd& basis, Index& k) {
  const auto& F = ws_.free_vars;
  VectorXd v(static_cast<Index>(F.size()));
  for (std::size_t a = 0; a < F.size(); ++a) v[static_cast<Index>(a)] = p_.C(i, F[a]);
  const double norm0 = v.norm();
  for (int pass = 0; pass < 2; ++pass) v -= basis.leftCols(k) * (basis.leftCols(k).transpose() * v);
  const double norm = v.norm();
  if (norm0 == 0.0 || norm <= kDependenceEps * norm0 || k >= basis.cols()) return;
  basis.col(k++) = v / norm;
  r_.row_state[static_cast<std::size_t>(i)] = state;
}

/// Working set at a feasible x: fixed variables and equality rows always; with use_states, the bounds
/// and rows marked active in r_ where x is on them (x is snapped onto the bound). Rows are kept only
/// if independent of those already taken.
void ActiveSet::init_working_set(bool use_states) {
  const Index n = p_.H.rows(), m = p_.C.rows();
  std::vector<Active> rows = use_states && static_cast<Index>(r_.row_state.size()) == m
                                 ? r_.row_state : std::vector<Active>(static_cast<std::size_t>(m), Active::inactive);
  const bool bounds_given = use_states && static_cast<Index>(r_.bound_state.size()) == n;
  r_.bound_state.resize(static_cast<std::size_t>(n));
  for (Index j = 0; j < n; ++j) {
    const auto sj = static_cast<std::size_t>(j);
    const Active want = bounds_given ? r_.bound_state[sj] : Active::inactive;
    Active state = Active::inactive;
    if (p_.x_lower[j] == p_.x_upper[j]) state = Active::equality;
    else if (want == Active::lower && std::abs(r_.x[j] - p_.x_lower[j]) <= ws_.bound_tol[j]) state = Active::lower;
    else if (want == Active::upper && std::abs(r_.x[j] - p_.x_upper[j]) <= ws_.bound_tol[j]) state = Active::upper;
    if (state == Active::equality || state == Active::lower) r_.x[j] = p_.x_lower[j];
    if (state == Active::upper) r_.x[j] = p_.x_upper[j];
    r_.bound_state[sj] = state;
  }
  collect_sets();
  r_.row_state.assign(static_cast<std::size_t>(m), Active::inactive);
  MatrixXd basis(static_cast<Index>(ws_.free_vars.size()), static_cast<Index>(ws_.free_vars.size()));
  Index k = 0;
  for (Index i = 0; i < m; ++i) {
    if (p_.c_lower[i] == p_.c_upper[i]) add_row_if_independent(i, Active::equality, basis, k);
  }
  for (Index i = 0; i < m; ++i) {
    const Active want = rows[static_cast<std::size_t>(i)];
    if (p_.c_lower[i] == p_.c_upper[i] || (want != Active::lower && want != Active::upper)) continue;
    const double v = p_.C.row(i).dot(r_.x), b = want == Active::lower ? p_.c_lower[i] : p_.c_upper[i];
    if (std::isfinite(b) && std::abs(v - b) <= ws_.row_tol[i]) add_row_if_independent(i, want, basis, k);
  }
}

void ActiveSet::collect_sets() {
  ws_.free_vars.clear();
  ws_.bound_vars.clear();
  ws_.active_rows.clear();
  for (std::size_t j = 0; j < r_.bound_state.size(); ++j) {
    (r_.bound_state[j] == Active::inactive ? ws_.free_vars : ws_.bound_vars).push_back(static_cast<Index>(j));
  }
  for (std::size_t i = 0; i < r_.row_state.size(); ++i) {
    if (r_.row_state[i] != Active::inactive) ws_.active_rows.push_back(static_cast<Index>(i));
  }
}

/// QR of the active rows restricted to the free variables, null-space basis Z, reduced gradient gz.
bool ActiveSet::factorise() {
  const auto& F = ws_.free_vars;
  const auto& R = ws_.active_rows;
  const auto nF = static_cast<Index>(F.size()), k = static_cast<Index>(R.size());
  if (k > nF) return false;
  ws_.AF.resize(nF, k);
  for (Index a = 0; a < k; ++a) {
    for (Index b = 0; b < nF; ++b) ws_.AF(b, a) = p_.C(R[static_cast<std::size_t>(a)], F[static_cast<std::size_t>(b)]);
  }
  // Only the null-space columns of Q are formed: Z = Q [0; I] costs O(nF k nz), not O(nF² k).
  ws_.Z.setZero(nF, nF - k);
  ws_.Z.bottomRows(nF - k).setIdentity();
  if (k > 0) {
    qr_.compute(ws_.AF);
    ws_.Z.applyOnTheLeft(qr_.householderQ());
  }
  ws_.xf.resize(nF);
  for (Index b = 0; b < nF; ++b) ws_.xf[b] = ws_.grad[F[static_cast<std::size_t>(b)]];
  ws_.gz.noalias() = ws_.Z.transpose() * ws_.xf;
  return true;
}

/// At a KKT point: no negative curvature on the working set's null space (else a saddle, not a minimum).
bool ActiveSet::curvature_is_nonnegative() {
  const auto& F = ws_.free_vars;
  const auto nF = static_cast<Index>(F.size()), nz = nF - static_cast<Index>(ws_.active_rows.size());
  if (nz == 0 || zero_hessian_) return true;
  const auto& Z = ws_.Z;
  ws_.HF.resize(nF, nF);
  for (Index b = 0; b < nF; ++b) {
    for (Index a = 0; a < nF; ++a) ws_.HF(a, b) = p_.H(F[static_cast<std::size_t>(a)], F[static_cast<std::size_t>(b)]);
  }
  ws_.HZ.noalias() = ws_.HF * Z;
  ws_.Hz.noalias() = Z.transpose() * ws_.HZ;
  ws_.Hz.diagonal().array() += curvature_tol_;  // zero curvature is allowed: the shift keeps it positive
  if (Eigen::LLT<MatrixXd>(ws_.Hz).info() == Eigen::Success) return true;
  ws_.Hz.diagonal().array() -= curvature_tol_;
  return Eigen::SelfAdjointEigenSolver<MatrixXd>(ws_.Hz, Eigen::EigenvaluesOnly).eigenvalues().minCoeff() >= -curvature_tol_;
}

/// Newton step on the reduced Hessian, or a descending ray where it is singular. False: indefinite.
bool ActiveSet::compute_step() {
  const auto& F = ws_.free_vars;
  const auto nF = static_cast<Index>(F.size()), nz = nF - static_cast<Index>(ws_.active_rows.size());
  const auto& Z = ws_.Z;
  ray_ = false;
  if (zero_hessian_) {
    ray_ = true;
    ws_.pz = -ws_.gz;
    ws_.xf.noalias() = Z * ws_.pz;
    scatter_step();
    return true;
  }
  ws_.HF.resize(nF, nF);
  for (Index b = 0; b < nF; ++b) {
    for (Index a = 0; a < nF; ++a) ws_.HF(a, b) = p_.H(F[static_cast<std::size_t>(a)], F[static_cast<std::size_t>(b)]);
  }
  ws_.HZ.noalias() = ws_.HF * Z;
  ws_.Hz.noalias() = Z.transpose() * ws_.HZ;
  Eigen::LLT<MatrixXd> llt(ws_.Hz);
  if (llt.info() == Eigen::Success && llt.matrixLLT().diagonal().minCoeff() > std::sqrt(curvature_tol_)) {
    ws_.pz = -llt.solve(ws_.gz);
  } else {
    Eigen::SelfAdjointEigenSolver<MatrixXd> eig(ws_.Hz);
    const VectorXd& ev = eig.eigenvalues();
    if (ev.minCoeff() < -curvature_tol_) return false;
    const VectorXd gv = eig.eigenvectors().transpose() * ws_.gz;
    VectorXd pv = VectorXd::Zero(nz), rv = VectorXd::Zero(nz);
    for (Index c = 0; c < nz; ++c) {
      if (ev[c] > curvature_tol_) pv[c] = -gv[c] / ev[c];
      else rv[c] = -gv[c];
    }
    ray_ = rv.lpNorm<Eigen::Infinity>() > dual_tol_;
    ws_.pz = eig.eigenvectors() * (ray_ ? rv : pv);
  }
  ws_.xf.noalias() = Z * ws_.pz;
  scatter_step();
  return true;
}

void ActiveSet::scatter_step() {
  const auto& F = ws_.free_vars;
  ws_.step.setZero(p_.H.rows());
  for (std::size_t b = 0; b < F.size(); ++b) ws_.step[F[b]] = ws_.xf[static_cast<Index>(b)];
}

/// Ratio test along ws_.step, the move, and the blocking bound or row added to the working set.
void ActiveSet::take_step() {
  const VectorXd& p = ws_.step;
  const double pn = p.lpNorm<Eigen::Infinity>();
  double alpha = ray_ ? kInf : 1.0;
  Index block = -1;
  bool block_is_row = false;
  Active block_state = Active::inactive;
  auto consider = [&](double v, double dv, double lo, double hi, double scale, Index idx, bool row) {
    if (std::abs(dv) <= kDirectionEps * pn * scale) return;
    const double b = dv < 0 ? lo : hi;
    if (!std::isfinite(b)) return;
    const double a = std::max(0.0, (b - v) / dv);
    if (a < alpha) {
      alpha = a, block = idx, block_is_row = row;
      block_state = lo == hi ? Active::equality : (dv < 0 ? Active::lower : Active::upper);
    }
  };
  for (Index j : ws_.free_vars) consider(r_.x[j], p[j], p_.x_lower[j], p_.x_upper[j], 1.0, j, false);
  ws_.Cp.noalias() = p_.C * p;
  for (Index i = 0; i < p_.C.rows(); ++i) {
    if (r_.row_state[static_cast<std::size_t>(i)] != Active::inactive) continue;
    consider(p_.C.row(i).dot(r_.x), ws_.Cp[i], p_.c_lower[i], p_.c_upper[i],
             p_.C.row(i).lpNorm<Eigen::Infinity>(), i, true);
  }
  if (!std::isfinite(alpha)) {
    r_.status = Status::unbounded;
    return;
  }
  r_.x += alpha * p;
  if (block < 0) return;
  if (block_is_row) {
    r_.row_state[static_cast<std::size_t>(block)] = block_state;
  } else {
    r_.bound_state[static_cast<std::size_t>(block)] = block_state;
    r_.x[block] = block_state == Active::upper ? p_.x_upper[block] : p_.x_lower[block];
  }
}

/// Multipliers of the working set at a stationary point; drops the most violated. False: optimal.
bool ActiveSet::drop_violated_multiplier() {
  const auto& F = ws_.free_vars;
  const auto& R = ws_.active_rows;
  const auto k = static_cast<Index>(R.size());
  r_.y.setZero(p_.C.rows());
  r_.z.setZero(p_.H.rows());
  if (k > 0) {
    for (std::size_t b = 0; b < F.size(); ++b) ws_.xf[static_cast<Index>(b)] = ws_.grad[F[b]];
    ws_.xf.applyOnTheLeft(qr_.householderQ().transpose());
    const VectorXd yR = qr_.matrixQR().topLeftCorner(k, k).triangularView<Eigen::Upper>().solve(ws_.xf.head(k));
    for (Index a = 0; a < k; ++a) r_.y[R[static_cast<std::size_t>(a)]] = yR[a];
  }
  for (Index j : ws_.bound_vars) r_.z[j] = ws_.grad[j] - p_.C.col(j).dot(r_.y);
  double worst = dual_tol_;
  Index drop = -1;
  bool drop_row = false;
  for (Index i : R) {
    const Active st = r_.row_state[static_cast<std::size_t>(i)];
    const double scale = p_.C.row(i).lpNorm<Eigen::Infinity>();
    const double v = st == Active::lower ? -r_.y[i] * scale : (st == Active::upper ? r_.y[i] * scale : 0.0);
    if (v > worst) worst = v, drop = i, drop_row = true;
  }
  for (Index j : ws_.bound_vars) {
    const Active st = r_.bound_state[static_cast<std::size_t>(j)];
    const double v = st == Active::lower ? -r_.z[j] : (st == Active::upper ? r_.z[j] : 0.0);
    if (v > worst) worst = v, drop = j, drop_row = false;
  }
  if (drop < 0) return false;
  (drop_row ? r_.row_state : r_.bound_state)[static_cast<std::size_t>(drop)] = Active::inactive;
  return true;
}

void ActiveSet::iterate(int max_iterations) {
  for (int it = 0;; ++it) {
    if (it >= max_iterations) {
      r_.status = Status::iteration_limit;
      return;
    }
    collect_sets();
    ws_.grad.noalias() = p_.H * r_.x;
    ws_.grad += p_.g;
    if (!ws_.grad.allFinite() || !factorise()) {
      r_.status = Status::numerical_failure;
      return;
    }
    const bool stationary = ws_.gz.size() == 0 || ws_.gz.lpNorm<Eigen::Infinity>() <= dual_tol_;
    if (!stationary) {
      if (!compute_step()) {
        r_.status = Status::indefinite;
        return;
      }
      take_step();
      ++r_.iterations;
      if (r_.status == Status::unbounded) return;
      continue;
    }
    if (!drop_violated_multiplier()) {
      r_.status = curvature_is_nonnegative() ? Status::solved : Status::indefinite;
      return;
    }
    ++r_.iterations;
  }
}

/// Phase-1 problem: variables (x, t), every finite row side relaxed by t ‖C_i‖∞, minimise t.
void build_phase1(const Problem& p, Workspace& ws) {
  const Index n = p.H.rows(), m = p.C.rows();
  Problem& q = ws.phase1;
  q.H.setZero(n + 1, n + 1);
  q.g.setZero(n + 1);
  q.g[n] = 1.0;
  q.x_lower.resize(n + 1);
  q.x_upper.resize(n + 1);
  q.x_lower << p.x_lower, 0.0;
  q.x_upper << p.x_upper, kInf;
  q.C.setZero(2 * m, n + 1);
  q.c_lower.setConstant(2 * m, -kInf);
  q.c_upper.setConstant(2 * m, kInf);
  for (Index i = 0; i < m; ++i) {
    const double s = p.C.row(i).lpNorm<Eigen::Infinity>();
    if (s == 0.0) continue;
    if (std::isfinite(p.c_lower[i])) {
      q.C.row(2 * i) << p.C.row(i), s;
      q.c_lower[2 * i] = p.c_lower[i];
    }
    if (std::isfinite(p.c_upper[i])) {
      q.C.row(2 * i + 1) << p.C.row(i), -s;
      q.c_upper[2 * i + 1] = p.c_upper[i];
    }
  }
}

/// Moves r.x to a feasible point. Returns the status: solved (feasible), infeasible, or a failure.
Status phase1(const Problem& p, const Settings& s, Workspace& ws, Result& r, int max_iterations) {
  const Index n = p.H.rows();
  for (Index j = 0; j < n; ++j) {
    if (p.x_lower[j] > p.x_upper[j]) return Status::infeasible;
    r.x[j] = std::clamp(r.x[j], std::max(p.x_lower[j], -std::numeric_limits<double>::max()),
                        std::min(p.x_upper[j], std::numeric_limits<double>::max()));
  }
  build_phase1(p, ws);
  Result& q = ws.phase1_result;
  q.x.resize(n + 1);
  q.x.head(n) = r.x;
  double t = 0;
  for (Index i = 0; i < p.C.rows(); ++i) {
    if (p.c_lower[i] > p.c_upper[i]) return Status::infeasible;
    const double sc = p.C.row(i).lpNorm<Eigen::Infinity>(), v = violation(p.C.row(i).dot(r.x), p.c_lower[i], p.c_upper[i]);
    if (sc == 0.0 && v > ws.row_tol[i]) return Status::infeasible;
    if (sc > 0.0) t = std::max(t, v / sc);
  }
  q.x[n] = t;
  q.iterations = 0;
  q.status = Status::numerical_failure;
  ActiveSet solver(ws.phase1, s, ws, q);
  solver.set_tolerances();
  solver.init_working_set(false);
  solver.iterate(max_iterations);
  r.iterations += q.iterations;
  if (q.status != Status::solved) return q.status == Status::unbounded ? Status::numerical_failure : q.status;
  r.x = q.x.head(n);  // the least infeasible point when the problem is infeasible
  // Phase 1's working set, mapped back (relaxed row 2i: lower side of row i, 2i + 1: upper side), is
  // phase 2's preferred one: those constraints are tight at the new point.
  r.row_state.assign(static_cast<std::size_t>(p.C.rows()), Active::inactive);
  for (Index i = 0; i < p.C.rows(); ++i) {
    const auto si = static_cast<std::size_t>(i);
    if (q.row_state[2 * si] != Active::inactive) r.row_state[si] = Active::lower;
    if (q.row_state[2 * si + 1] != Active::inactive) r.row_state[si] = Active::upper;
  }
  r.bound_state.assign(q.bound_state.begin(), q.bound_state.begin() + n);
  ActiveSet check(p, s, ws, r);
  check.set_tolerances();
  return check.feasible() ? Status::solved : Status::infeasible;
}

void finish(const Problem& p, Result& r) {
  const Index n = p.H.rows(), m = p.C.rows();
  if (r.y.size() != m) r.y.setZero(m);
  if (r.z.size() != n) r.z.setZero(n);
  if (r.status != Status::solved) {
    r.y.setZero();
    r.z.setZero();
  }
  r.objective = 0.5 * r.x.dot(p.H * r.x) + p.g.dot(r.x);
  r.dual_residual = n ? (p.H * r.x + p.g - p.C.transpose() * r.y - r.z).lpNorm<Eigen::Infinity>() : 0.0;
  r.primal_residual = 0;
  for (Index j = 0; j < n; ++j) r.primal_residual = std::max(r.primal_residual, violation(r.x[j], p.x_lower[j], p.x_upper[j]));
  for (Index i = 0; i < m; ++i) {
    r.primal_residual = std::max(r.primal_residual, violation(p.C.row(i).dot(r.x), p.c_lower[i], p.c_upper[i]));
  }
  if (!r.x.allFinite() || !std::isfinite(r.objective)) r.status = Status::numerical_failure;
}

/// Warm start: moves x by the least-norm correction that puts it on the preferred working set (the given
/// states and the equality rows), keeping the move only if the point stays feasible.
void project_onto_working_set(const Problem& p, const Settings& s, Workspace& ws, Result& r) {
  const Index n = p.H.rows(), m = p.C.rows();
  if (static_cast<Index>(r.row_state.size()) != m || static_cast<Index>(r.bound_state.size()) != n) return;
  const VectorXd x0 = r.x;
  std::vector<Index> free, rows;
  for (Index j = 0; j < n; ++j) {
    const Active st = r.bound_state[static_cast<std::size_t>(j)];
    const double b = st == Active::upper ? p.x_upper[j] : p.x_lower[j];
    if (st != Active::inactive && std::isfinite(b)) r.x[j] = b;
    else free.push_back(j);
  }
  for (Index i = 0; i < m; ++i) {
    const Active st = r.row_state[static_cast<std::size_t>(i)];
    if (p.c_lower[i] == p.c_upper[i] || (st == Active::lower && std::isfinite(p.c_lower[i])) ||
        (st == Active::upper && std::isfinite(p.c_upper[i]))) rows.push_back(i);
  }
  if (!rows.empty() && !free.empty()) {
    MatrixXd A(static_cast<Index>(rows.size()), static_cast<Index>(free.size()));
    VectorXd res(A.rows());
    for (Index a = 0; a < A.rows(); ++a) {
      const Index i = rows[static_cast<std::size_t>(a)];
      const Active st = r.row_state[static_cast<std::size_t>(i)];
      res[a] = (st == Active::upper ? p.c_upper[i] : p.c_lower[i]) - p.C.row(i).dot(r.x);
      for (Index b = 0; b < A.cols(); ++b) A(a, b) = p.C(i, free[static_cast<std::size_t>(b)]);
    }
    const VectorXd dx = A.completeOrthogonalDecomposition().solve(res);
    for (Index b = 0; b < A.cols(); ++b) r.x[free[static_cast<std::size_t>(b)]] += dx[b];
  }
  ActiveSet check(p, s, ws, r);
  check.set_tolerances();
  if (!r.x.allFinite() || !check.feasible()) r.x = x0;
}

}  // namespace

void solve(const Problem& problem, const Settings& settings, Workspace& workspace, Result& result, bool warm_start) {
  check_sizes(problem);
  const Index n = problem.H.rows(), m = problem.C.rows();
  const int max_it = settings.max_iterations > 0 ? settings.max_iterations : static_cast<int>(10 * (n + m) + 100);
  if (!warm_start || result.x.size() != n || !result.x.allFinite()) {
    result.x.setZero(n);
    warm_start = false;
  }
  result.iterations = 0;
  result.status = Status::numerical_failure;
  if (warm_start) project_onto_working_set(problem, settings, workspace, result);
  ActiveSet solver(problem, settings, workspace, result);
  solver.set_tolerances();
  if (!solver.feasible()) {
    const Status s1 = phase1(problem, settings, workspace, result, max_it);
    if (s1 != Status::solved) {
      result.status = s1;
      result.row_state.assign(static_cast<std::size_t>(m), Active::inactive);
      result.bound_state.assign(static_cast<std::size_t>(n), Active::inactive);
      finish(problem, result);
      return;
    }
    solver.set_tolerances();
    warm_start = true;  // start from phase 1's working set
  }
  solver.init_working_set(warm_start);
  solver.iterate(max_it);
  finish(problem, result);
}

const char* to_string(Status status) {
  switch (status) {
    case Status::solved: return "solved";
    case Status::infeasible: return "infeasible";
    case Status::unbounded: return "unbounded";
    case Status::indefinite: return "indefinite";
    case Status::iteration_limit: return "iteration_limit";
    case Status::numerical_failure: return "numerical_failure";
  }
  return "unknown";
}

}  // namespace softinv::qp
