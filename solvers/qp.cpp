/// @file qp.cpp
/// The primal active-set method of qp.hpp. Fixed variables (x_lower = x_upper) are eliminated; on the
/// others the working set's normals (active rows and active bounds) have a QR kept up to date by Givens
/// rotations (qp_factor.hpp), so an iteration costs O(n²) rather than a refactorisation's O(n³): Newton
/// steps on the reduced Hessian Zᵀ H Z (Cholesky), rays of zero curvature where it is singular, a ratio
/// test for the blocking constraint, the most violated multiplier dropped at a stationary point.

#include "solvers/qp.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "core/errors.hpp"

namespace softinv::qp {

// A loop over columns rather than C.rowwise().lpNorm<Infinity>() or C.cwiseAbs().rowwise().maxCoeff():
// measured 0.48 ms against 2.3 and 1.1 ms at 1263 × 1262 (Eigen 3.4, -O2), same values.
void row_inf_norms(const Eigen::MatrixXd& C, Eigen::VectorXd& norms) {
  norms.setZero(C.rows());
  for (Eigen::Index j = 0; j < C.cols(); ++j) norms = norms.cwiseMax(C.col(j).cwiseAbs());
}

namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;
constexpr double kInf = std::numeric_limits<double>::infinity();
/// A direction component below this × ‖p‖∞ ‖row‖∞ is round-off: it cannot block.
constexpr double kDirectionEps = 1e3 * std::numeric_limits<double>::epsilon();
/// A normal whose part orthogonal to the working set is below this × its norm is dependent on it.
constexpr double kDependenceEps = 1e-10;
/// The gradient and the row values, updated along each step, are recomputed exactly this often
/// (iterations): it bounds the drift of the updates at a cost of one O(n²) product per period.
constexpr int kRefreshPeriod = 16;
/// After this many consecutive steps that leave x where it is (a degenerate point: the blocking
/// constraint is met at step length 0), the multiplier to drop is chosen by Bland's smallest-index rule
/// instead of the most violated one, until a step moves x again. The ratio test takes the first of equal
/// step lengths in the same fixed order (bounds by variable, then rows), so both choices then follow one
/// order and the iteration cannot cycle among the working sets of that point. (With the most violated
/// multiplier, the phase 1 of a warm-started trunk-cup QPCC piece, 564 contact variables, went round 15
/// working sets of one vertex until the safety cap: 11,550 iterations.)
constexpr int kBlandAfter = 20;

void check_sizes(const Problem& p) {
  const Index n = p.H.rows();
  auto expect = [](bool ok, const char* what, Index want, Index got) {
    if (!ok) {
      throw InvalidArgument(std::string("qp::solve: expected ") + what + " of size " + std::to_string(want) +
                            ", got " + std::to_string(got));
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

  void prepare();
  void refresh();
  void set_tolerances();
  [[nodiscard]] bool feasible() const;
  void build_working_set(bool use_states, bool require_on_bound);
  /// build_working_set's rows and bounds, added with the factor's H Z deferred.
  void add_working_rows(bool use_states, bool require_on_bound);
  bool project_onto_working_set();
  void iterate(int max_iterations);

 private:
  [[nodiscard]] bool is_row(Index entry) const { return entry >= 0; }
  /// The used parts of the buffers, stored at capacity n: H and C on the free variables, the gradient.
  auto HF() { return ws_.HF.topLeftCorner(nf_, nf_); }
  auto CT() { return ws_.CT.topRows(nf_); }
  auto grad_free() { return ws_.grad_free.head(nf_); }
  [[nodiscard]] Index var_of(Index entry) const { return ws_.free_vars[static_cast<std::size_t>(-1 - entry)]; }
  bool add_row(Index i, Active state);
  bool add_bound(Index p, Active state);
  bool reduced_hessian_cholesky(double shift);
  bool compute_step();
  void take_step();
  void move(double alpha);
  bool drop_violated_multiplier();
  bool curvature_is_nonnegative();

  const Problem& p_;
  const Settings& s_;
  Buffers& ws_;
  Result& r_;
  double dual_tol_ = 0, curvature_tol_ = 0;
  double h_norm_ = 0;  ///< ‖H‖∞ (largest entry), from prepare()
  bool ray_ = false, zero_hessian_ = false;
  int stalled_ = 0;  ///< consecutive steps that did not move x (kBlandAfter)
  Index nf_ = 0;  ///< free variables
};

/// Free variables, H and C on them, row scales, the empty working set; fixed variables set to their value.
void ActiveSet::prepare() {
  const Index n = p_.H.rows(), m = p_.C.rows();
  ws_.free_vars.clear();
  ws_.free_pos.assign(static_cast<std::size_t>(n), -1);
  for (Index j = 0; j < n; ++j) {
    if (p_.x_lower[j] == p_.x_upper[j]) {
      r_.x[j] = p_.x_lower[j];
      continue;
    }
    ws_.free_pos[static_cast<std::size_t>(j)] = static_cast<Index>(ws_.free_vars.size());
    ws_.free_vars.push_back(j);
  }
  const auto nf = static_cast<Index>(ws_.free_vars.size());
  h_norm_ = p_.h_norm >= 0.0 ? p_.h_norm : (n ? p_.H.lpNorm<Eigen::Infinity>() : 0.0);
  assert(p_.h_norm < 0.0 || p_.h_norm == (n ? p_.H.lpNorm<Eigen::Infinity>() : 0.0));
  zero_hessian_ = h_norm_ == 0.0;
  nf_ = nf;
  stalled_ = 0;
  // Storage at the capacity n (the free count changes with the contact modes): no allocation then.
  if (ws_.HF.rows() != n) ws_.HF.resize(n, n);
  if (ws_.CT.rows() != n || ws_.CT.cols() != m) ws_.CT.resize(n, m);
  if (ws_.Hz.rows() != n) ws_.Hz.resize(n, n);
  for (auto* v : {&ws_.grad_free, &ws_.gz, &ws_.pz, &ws_.pf, &ws_.hp, &ws_.tmp, &ws_.mu, &ws_.g_fixed}) {
    if (v->size() != n) v->resize(n);
  }
  for (Index b = 0; b < nf; ++b) {
    const Index jb = ws_.free_vars[static_cast<std::size_t>(b)];
    if (!zero_hessian_) {
      for (Index a = 0; a < nf; ++a) ws_.HF(a, b) = p_.H(ws_.free_vars[static_cast<std::size_t>(a)], jb);
    }
    if (m > 0) ws_.CT.row(b) = p_.C.col(jb).transpose();  // m = 0: CT has no storage (a null data pointer)
  }
  if (zero_hessian_) HF().setZero();
  if (p_.row_norms.size() == m) {
    ws_.row_scale = p_.row_norms;
#ifndef NDEBUG
    for (Index i = 0; i < m; ++i) assert(n == 0 || p_.row_norms[i] == p_.C.row(i).lpNorm<Eigen::Infinity>());
#endif
  } else {
    row_inf_norms(p_.C, ws_.row_scale);
  }
  // The fixed variables' constant parts of the gradient on the free ones and of the row values.
  for (Index b = 0; b < nf; ++b) ws_.g_fixed[b] = p_.g[ws_.free_vars[static_cast<std::size_t>(b)]];
  ws_.c_fixed.setZero(m);
  for (Index j = 0; j < n; ++j) {
    if (ws_.free_pos[static_cast<std::size_t>(j)] >= 0 || r_.x[j] == 0.0) continue;
    ws_.c_fixed += r_.x[j] * p_.C.col(j);
    if (zero_hessian_) continue;
    for (Index b = 0; b < nf; ++b) ws_.g_fixed[b] += p_.H(ws_.free_vars[static_cast<std::size_t>(b)], j) * r_.x[j];
  }
  ws_.factor.reset(HF(), zero_hessian_, n);
  ws_.working.clear();
  ws_.ignored.assign(static_cast<std::size_t>(m + n), 0);
  r_.row_state.assign(static_cast<std::size_t>(m), Active::inactive);
  r_.bound_state.assign(static_cast<std::size_t>(n), Active::inactive);
  for (Index j = 0; j < n; ++j) {
    if (ws_.free_pos[static_cast<std::size_t>(j)] < 0) r_.bound_state[static_cast<std::size_t>(j)] = Active::equality;
  }
}

/// The exact gradient H x + g on the free variables and the row values C x (uses tmp).
void ActiveSet::refresh() {
  for (std::size_t b = 0; b < ws_.free_vars.size(); ++b) ws_.tmp[static_cast<Index>(b)] = r_.x[ws_.free_vars[b]];
  grad_free() = ws_.g_fixed.head(nf_);
  if (!zero_hessian_) grad_free().noalias() += HF() * ws_.tmp.head(nf_);
  ws_.cx = ws_.c_fixed;
  ws_.cx.noalias() += CT().transpose() * ws_.tmp.head(nf_);
}

void ActiveSet::set_tolerances() {
  const Index n = p_.H.rows(), m = p_.C.rows();
  double xs = r_.x.size() ? r_.x.lpNorm<Eigen::Infinity>() : 0.0;
  for (Index j = 0; j < n; ++j) xs = std::max({xs, finite_abs(p_.x_lower[j]), finite_abs(p_.x_upper[j])});
  ws_.row_tol.resize(m);
  for (Index i = 0; i < m; ++i) {
    const double b = std::max(finite_abs(p_.c_lower[i]), finite_abs(p_.c_upper[i]));
    ws_.row_tol[i] = s_.feasibility_tolerance * std::max({b, ws_.row_scale[i] * xs, std::numeric_limits<double>::min()});
  }
  ws_.bound_tol.resize(n);
  for (Index j = 0; j < n; ++j) {
    const double b = std::max(finite_abs(p_.x_lower[j]), finite_abs(p_.x_upper[j]));
    ws_.bound_tol[j] = s_.feasibility_tolerance * std::max({b, xs, std::numeric_limits<double>::min()});
  }
  const double h = h_norm_;  // prepare()'s ‖H‖∞
  const double gs = n ? p_.g.lpNorm<Eigen::Infinity>() : 0.0;
  dual_tol_ = s_.optimality_tolerance * std::max(gs + h * xs, std::numeric_limits<double>::min());
  curvature_tol_ = s_.curvature_tolerance * std::max(h, std::numeric_limits<double>::min());
}

/// Uses ws_.cx: call refresh() first.
bool ActiveSet::feasible() const {
  for (Index j = 0; j < r_.x.size(); ++j) {
    if (violation(r_.x[j], p_.x_lower[j], p_.x_upper[j]) > ws_.bound_tol[j]) return false;
  }
  for (Index i = 0; i < p_.C.rows(); ++i) {
    if (violation(ws_.cx[i], p_.c_lower[i], p_.c_upper[i]) > ws_.row_tol[i]) return false;
  }
  return true;
}

bool ActiveSet::add_row(Index i, Active state) {
  if (!ws_.factor.add(CT().col(i), kDependenceEps)) return false;
  ws_.working.push_back(i);
  r_.row_state[static_cast<std::size_t>(i)] = state;
  return true;
}

bool ActiveSet::add_bound(Index p, Active state) {
  if (!ws_.factor.add_unit(p, kDependenceEps)) return false;
  ws_.working.push_back(-1 - p);
  r_.bound_state[static_cast<std::size_t>(ws_.free_vars[static_cast<std::size_t>(p)])] = state;
  return true;
}

/// Working set: the equality rows always (those independent of the ones before); with use_states the
/// bounds and rows of the preferred working set (ws_.saved_rows/saved_bounds, saved by the caller before
/// prepare()), and with require_on_bound only those x is on. Dependent ones are left out.
void ActiveSet::build_working_set(bool use_states, bool require_on_bound) {
  ws_.factor.begin_batch();
  add_working_rows(use_states, require_on_bound);
  ws_.factor.end_batch(HF());
}

void ActiveSet::add_working_rows(bool use_states, bool require_on_bound) {
  const Index m = p_.C.rows();
  for (Index i = 0; i < m; ++i) {
    if (p_.c_lower[i] == p_.c_upper[i] && std::isfinite(p_.c_lower[i])) add_row(i, Active::equality);
  }
  if (!use_states) return;
  const std::vector<Active>& rows = ws_.saved_rows;
  const std::vector<Active>& bounds = ws_.saved_bounds;
  for (std::size_t b = 0; b < ws_.free_vars.size() && !bounds.empty(); ++b) {
    const Index j = ws_.free_vars[b];
    const Active want = bounds[static_cast<std::size_t>(j)];
    if (want != Active::lower && want != Active::upper) continue;
    const double v = want == Active::lower ? p_.x_lower[j] : p_.x_upper[j];
    if (!std::isfinite(v) || (require_on_bound && std::abs(r_.x[j] - v) > ws_.bound_tol[j])) continue;
    add_bound(static_cast<Index>(b), want);
  }
  for (Index i = 0; i < m && !rows.empty(); ++i) {
    const Active want = rows[static_cast<std::size_t>(i)];
    if (p_.c_lower[i] == p_.c_upper[i] || (want != Active::lower && want != Active::upper)) continue;
    const double v = want == Active::lower ? p_.c_lower[i] : p_.c_upper[i];
    if (!std::isfinite(v) || (require_on_bound && std::abs(ws_.cx[i] - v) > ws_.row_tol[i])) continue;
    add_row(i, want);
  }
}

/// Moves x by the least-norm correction that puts it on every constraint of the working set. False if
/// the result is not finite.
bool ActiveSet::project_onto_working_set() {
  const Index k = ws_.factor.k();
  if (k == 0) return true;
  for (Index c = 0; c < k; ++c) {
    const Index e = ws_.working[static_cast<std::size_t>(c)];
    if (is_row(e)) {
      const Active st = r_.row_state[static_cast<std::size_t>(e)];
      ws_.tmp[c] = (st == Active::upper ? p_.c_upper[e] : p_.c_lower[e]) - ws_.cx[e];
    } else {
      const Index j = var_of(e);
      const Active st = r_.bound_state[static_cast<std::size_t>(j)];
      ws_.tmp[c] = (st == Active::upper ? p_.x_upper[j] : p_.x_lower[j]) - r_.x[j];
    }
  }
  ws_.factor.least_norm(ws_.tmp, ws_.pf);
  for (std::size_t b = 0; b < ws_.free_vars.size(); ++b) r_.x[ws_.free_vars[b]] += ws_.pf[static_cast<Index>(b)];
  for (Index c = 0; c < k; ++c) {  // exactly on the active bounds
    const Index e = ws_.working[static_cast<std::size_t>(c)];
    if (is_row(e)) continue;
    const Index j = var_of(e);
    r_.x[j] = r_.bound_state[static_cast<std::size_t>(j)] == Active::upper ? p_.x_upper[j] : p_.x_lower[j];
  }
  refresh();
  return r_.x.allFinite();
}

/// Zᵀ H Z + shift I into ws_.Hz and its Cholesky in place. False if not positive definite.
bool ActiveSet::reduced_hessian_cholesky(double shift) {
  const Index nz = ws_.factor.n() - ws_.factor.k();
  auto Hz = ws_.Hz.topLeftCorner(nz, nz);
  Hz.noalias() = ws_.factor.Z().transpose() * ws_.factor.HZ();
  Hz.diagonal().array() += shift;
  Eigen::Ref<MatrixXd> ref(Hz);
  const Eigen::LLT<Eigen::Ref<MatrixXd>> llt(ref);  // in place: no allocation
  return llt.info() == Eigen::Success;
}

/// At a KKT point: no negative curvature on the working set's null space (else a saddle, not a minimum).
bool ActiveSet::curvature_is_nonnegative() {
  const Index nz = ws_.factor.n() - ws_.factor.k();
  if (nz == 0 || zero_hessian_) return true;
  if (reduced_hessian_cholesky(curvature_tol_)) return true;  // zero curvature allowed: the shift keeps it positive
  const MatrixXd Hz = ws_.factor.Z().transpose() * ws_.factor.HZ();
  return Eigen::SelfAdjointEigenSolver<MatrixXd>(Hz, Eigen::EigenvaluesOnly).eigenvalues().minCoeff() >= -curvature_tol_;
}

/// Newton step on the reduced Hessian, or a descending ray where it is singular. False: indefinite.
/// Fills pz (nz), pf = Z pz and hp = H pf on the free variables.
bool ActiveSet::compute_step() {
  const Index nz = ws_.factor.n() - ws_.factor.k();
  auto pz = ws_.pz.head(nz);
  const auto gz = ws_.gz.head(nz);
  ray_ = false;
  if (zero_hessian_) {
    ray_ = true;
    pz = -gz;
  } else if (reduced_hessian_cholesky(0.0) &&
             ws_.Hz.topLeftCorner(nz, nz).diagonal().minCoeff() > std::sqrt(curvature_tol_)) {
    pz = -gz;
    ws_.Hz.topLeftCorner(nz, nz).triangularView<Eigen::Lower>().solveInPlace(pz);
    ws_.Hz.topLeftCorner(nz, nz).triangularView<Eigen::Lower>().transpose().solveInPlace(pz);
  } else {  // semi-definite or indefinite: the eigen-decomposition (this path allocates)
    const MatrixXd Hz = ws_.factor.Z().transpose() * ws_.factor.HZ();
    const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(Hz);
    const VectorXd& ev = eig.eigenvalues();
    if (ev.minCoeff() < -curvature_tol_) return false;
    const VectorXd gv = eig.eigenvectors().transpose() * gz;
    VectorXd pv = VectorXd::Zero(nz), rv = VectorXd::Zero(nz);
    for (Index c = 0; c < nz; ++c) {
      if (ev[c] > curvature_tol_) pv[c] = -gv[c] / ev[c];
      else rv[c] = -gv[c];
    }
    ray_ = rv.lpNorm<Eigen::Infinity>() > dual_tol_;
    pz = eig.eigenvectors() * (ray_ ? rv : pv);
  }
  ws_.pf.head(nf_).noalias() = ws_.factor.Z() * pz;
  if (zero_hessian_) ws_.hp.head(nf_).setZero();
  else ws_.hp.head(nf_).noalias() = ws_.factor.HZ() * pz;
  return true;
}

void ActiveSet::move(double alpha) {
  for (std::size_t b = 0; b < ws_.free_vars.size(); ++b) r_.x[ws_.free_vars[b]] += alpha * ws_.pf[static_cast<Index>(b)];
  grad_free() += alpha * ws_.hp.head(nf_);
  ws_.cx += alpha * ws_.cp;
}

/// Ratio test along pf, the move, and the blocking bound or row added to the working set (or marked
/// ignored when it turns out dependent on it).
void ActiveSet::take_step() {
  const auto p = ws_.pf.head(nf_);
  const Index m = p_.C.rows();
  const double pn = p.size() ? p.lpNorm<Eigen::Infinity>() : 0.0;
  double alpha = ray_ ? kInf : 1.0;
  Index block = 0;
  bool blocked = false;
  Active block_state = Active::inactive;
  auto consider = [&](double v, double dv, double lo, double hi, double scale, Index entry) {
    if (std::abs(dv) <= kDirectionEps * pn * scale) return;
    const double b = dv < 0 ? lo : hi;
    if (!std::isfinite(b)) return;
    const double a = std::max(0.0, (b - v) / dv);
    if (a < alpha) {
      alpha = a, block = entry, blocked = true;
      block_state = lo == hi ? Active::equality : (dv < 0 ? Active::lower : Active::upper);
    }
  };
  for (std::size_t b = 0; b < ws_.free_vars.size(); ++b) {
    const Index j = ws_.free_vars[b];
    if (r_.bound_state[static_cast<std::size_t>(j)] != Active::inactive || ws_.ignored[static_cast<std::size_t>(m + j)]) continue;
    consider(r_.x[j], p[static_cast<Index>(b)], p_.x_lower[j], p_.x_upper[j], 1.0, -1 - static_cast<Index>(b));
  }
  ws_.cp.noalias() = CT().transpose() * p;
  for (Index i = 0; i < m; ++i) {
    if (r_.row_state[static_cast<std::size_t>(i)] != Active::inactive || ws_.ignored[static_cast<std::size_t>(i)]) continue;
    consider(ws_.cx[i], ws_.cp[i], p_.c_lower[i], p_.c_upper[i], ws_.row_scale[i], i);
  }
  if (!std::isfinite(alpha)) {
    r_.status = Status::unbounded;
    return;
  }
  const double xs = r_.x.size() ? r_.x.lpNorm<Eigen::Infinity>() : 0.0;
  stalled_ = alpha * pn > std::numeric_limits<double>::epsilon() * xs ? 0 : stalled_ + 1;
  move(alpha);
  if (!blocked) return;
  if (is_row(block)) {
    if (!add_row(block, block_state)) ws_.ignored[static_cast<std::size_t>(block)] = 1;
    return;
  }
  const Index b = -1 - block, j = var_of(block);
  r_.x[j] = block_state == Active::upper ? p_.x_upper[j] : p_.x_lower[j];
  if (!add_bound(b, block_state)) ws_.ignored[static_cast<std::size_t>(m + j)] = 1;
}

/// Multipliers of the working set at a stationary point; drops the most violated (at a degenerate point,
/// kBlandAfter, the violated one of smallest index). False: optimal.
bool ActiveSet::drop_violated_multiplier() {
  const Index k = ws_.factor.k(), n = p_.H.rows();
  r_.y.setZero(p_.C.rows());
  r_.z.setZero(n);
  ws_.factor.range_solve(grad_free(), ws_.tmp, ws_.mu);
  const bool bland = stalled_ >= kBlandAfter;
  double worst = dual_tol_;
  Index drop = -1, drop_key = std::numeric_limits<Index>::max();
  for (Index c = 0; c < k; ++c) {
    const Index e = ws_.working[static_cast<std::size_t>(c)];
    const double mu = ws_.mu[c];
    Active st = Active::inactive;
    double scale = 1.0;
    if (is_row(e)) {
      r_.y[e] = mu;
      st = r_.row_state[static_cast<std::size_t>(e)];
      scale = ws_.row_scale[e];
    } else {
      r_.z[var_of(e)] = mu;
      st = r_.bound_state[static_cast<std::size_t>(var_of(e))];
    }
    const double v = st == Active::lower ? -mu * scale : (st == Active::upper ? mu * scale : 0.0);
    const Index key = is_row(e) ? n + e : var_of(e);  // the ratio test's order: bounds, then rows
    if (v > dual_tol_ && (bland ? key < drop_key : v > worst)) worst = v, drop = c, drop_key = key;
  }
  if (drop < 0) return false;
  const Index e = ws_.working[static_cast<std::size_t>(drop)];
  (is_row(e) ? r_.row_state[static_cast<std::size_t>(e)] : r_.bound_state[static_cast<std::size_t>(var_of(e))]) =
      Active::inactive;
  ws_.factor.remove(drop, HF());
  ws_.working.erase(ws_.working.begin() + drop);
  std::fill(ws_.ignored.begin(), ws_.ignored.end(), std::uint8_t{0});
  return true;
}

void ActiveSet::iterate(int max_iterations) {
  bool fresh = false;
  for (int it = 0;; ++it) {
    if (it >= max_iterations) {
      r_.status = Status::iteration_limit;
      return;
    }
    if (it % kRefreshPeriod == 0 && !fresh) refresh(), fresh = true;
    if (!grad_free().allFinite() || !r_.x.allFinite()) {
      r_.status = Status::numerical_failure;
      return;
    }
    const Index nz = ws_.factor.n() - ws_.factor.k();
    ws_.gz.head(nz).noalias() = ws_.factor.Z().transpose() * grad_free();
    const bool stationary = nz == 0 || ws_.gz.head(nz).lpNorm<Eigen::Infinity>() <= dual_tol_;
    if (!stationary) {
      if (!compute_step()) {
        r_.status = Status::indefinite;
        return;
      }
      take_step();
      fresh = false;
      ++r_.iterations;
      if (r_.status == Status::unbounded) return;
      continue;
    }
    if (!fresh) {  // the multipliers from the exact gradient: re-check stationarity with it
      refresh(), fresh = true;
      --it;
      continue;
    }
    if (!drop_violated_multiplier()) {
      r_.status = curvature_is_nonnegative() ? Status::solved : Status::indefinite;
      return;
    }
    ++r_.iterations;
  }
}

/// Phase-1 problem at the start point x0 (clamped to its bounds; ws.main.cx = C x0): variables (x, t),
/// minimise t over 0 ≤ t ≤ 1 with each row shifted by its violation v_i at x0, C_i x + t v_i within
/// [c_lower, c_upper] (v_i > 0 below, < 0 above, 0 when satisfied). At t = 1 x0 is feasible and on every
/// violated row, at t = 0 the problem is the original one; the constraints x0 is on stay a valid
/// working set (equality rows stay equalities), so a warm start stays a warm start.
void build_phase1(const Problem& p, Workspace& ws) {
  const Index n = p.H.rows(), m = p.C.rows();
  const Buffers& b = ws.main;
  Problem& q = ws.phase1;
  if (q.H.rows() != n + 1) q.H.setZero(n + 1, n + 1);  // stays zero: nothing writes it
  q.h_norm = 0.0;
  q.g.setZero(n + 1);
  q.g[n] = 1.0;
  q.x_lower.resize(n + 1);
  q.x_upper.resize(n + 1);
  q.x_lower << p.x_lower, 0.0;
  q.x_upper << p.x_upper, 1.0;
  q.C.resize(m, n + 1);
  q.C.leftCols(n) = p.C;
  q.c_lower = p.c_lower;
  q.c_upper = p.c_upper;
  for (Index i = 0; i < m; ++i) {
    const double below = p.c_lower[i] - b.cx[i], above = b.cx[i] - p.c_upper[i];
    q.C(i, n) = below > b.row_tol[i] ? below : (above > b.row_tol[i] ? -above : 0.0);
  }
  q.row_norms = b.row_scale.cwiseMax(q.C.col(n).cwiseAbs());  // the main problem's, with the t column
}

/// Phase 1 from r.x (ws.main.cx = C r.x, tolerances set) with the preferred working set of the
/// constraints r.x is on (ws.main.saved_rows/saved_bounds, phase 2's states). Moves r.x to the least
/// infeasible point and leaves its working set in ws.main.saved_rows/saved_bounds.
/// Returns solved, infeasible (inconsistent bounds, an unsatisfiable zero row), or a failure.
Status phase1(const Problem& p, const Settings& s, Workspace& ws, Result& r, int max_iterations) {
  const Index n = p.H.rows(), m = p.C.rows();
  Buffers& b = ws.main;
  if (b.saved_bounds.size() != static_cast<std::size_t>(n)) b.saved_bounds.assign(static_cast<std::size_t>(n), Active::inactive);
  if (b.saved_rows.size() != static_cast<std::size_t>(m)) b.saved_rows.assign(static_cast<std::size_t>(m), Active::inactive);
  for (Index j = 0; j < n; ++j) {
    if (p.x_lower[j] > p.x_upper[j]) return Status::infeasible;
    const double v = std::clamp(r.x[j], std::max(p.x_lower[j], -std::numeric_limits<double>::max()),
                                std::min(p.x_upper[j], std::numeric_limits<double>::max()));
    if (v != r.x[j]) b.saved_bounds[static_cast<std::size_t>(j)] = v == p.x_lower[j] ? Active::lower : Active::upper;
    r.x[j] = v;
  }
  b.cx.noalias() = p.C * r.x;
  for (Index i = 0; i < m; ++i) {
    if (p.c_lower[i] > p.c_upper[i]) return Status::infeasible;
    if (b.row_scale[i] == 0.0 && violation(b.cx[i], p.c_lower[i], p.c_upper[i]) > b.row_tol[i]) return Status::infeasible;
  }
  build_phase1(p, ws);
  Result& q = ws.phase1_result;
  q.x.resize(n + 1);
  q.x << r.x, 1.0;
  Buffers& b1 = ws.phase1_buffers;
  b1.saved_rows = b.saved_rows;
  for (Index i = 0; i < m; ++i) {  // every violated row starts on its shifted bound
    const double t_coef = ws.phase1.C(i, n);
    if (t_coef > 0) b1.saved_rows[static_cast<std::size_t>(i)] = Active::lower;
    if (t_coef < 0) b1.saved_rows[static_cast<std::size_t>(i)] = Active::upper;
  }
  b1.saved_bounds.assign(b.saved_bounds.begin(), b.saved_bounds.end());
  b1.saved_bounds.push_back(Active::inactive);  // t starts at 1, its upper bound
  q.iterations = 0;
  q.status = Status::numerical_failure;
  ActiveSet solver(ws.phase1, s, b1, q);
  solver.prepare();
  solver.refresh();
  solver.set_tolerances();
  solver.build_working_set(true, true);
  solver.iterate(max_iterations);
  r.iterations += q.iterations;
  if (q.status != Status::solved) return q.status == Status::unbounded ? Status::numerical_failure : q.status;
  r.x = q.x.head(n);
  b.saved_rows.assign(q.row_state.begin(), q.row_state.end());
  b.saved_bounds.assign(q.bound_state.begin(), q.bound_state.begin() + n);
  return Status::solved;
}

/// Objective, residuals and the multipliers of the fixed variables, from the exact products.
void finish(const Problem& p, Buffers& b, Result& r) {
  const Index n = p.H.rows(), m = p.C.rows();
  if (r.y.size() != m) r.y.setZero(m);
  if (r.z.size() != n) r.z.setZero(n);
  if (r.status != Status::solved) {
    r.y.setZero();
    r.z.setZero();
  }
  b.grad.noalias() = p.H * r.x;
  r.objective = 0.5 * r.x.dot(b.grad) + p.g.dot(r.x);
  b.grad += p.g;
  b.x0.noalias() = p.C.transpose() * r.y;
  for (Index j = 0; j < n; ++j) {
    if (r.status == Status::solved && p.x_lower[j] == p.x_upper[j]) r.z[j] = b.grad[j] - b.x0[j];
  }
  r.dual_residual = n ? (b.grad - b.x0 - r.z).lpNorm<Eigen::Infinity>() : 0.0;
  b.cx.noalias() = p.C * r.x;
  r.primal_residual = 0;
  for (Index j = 0; j < n; ++j) r.primal_residual = std::max(r.primal_residual, violation(r.x[j], p.x_lower[j], p.x_upper[j]));
  for (Index i = 0; i < m; ++i) r.primal_residual = std::max(r.primal_residual, violation(b.cx[i], p.c_lower[i], p.c_upper[i]));
  if (!r.x.allFinite() || !std::isfinite(r.objective)) r.status = Status::numerical_failure;
}

/// The start: the preferred working set (warm) or the equality rows (cold), x moved onto it by the
/// least-norm correction; phase 1 if that point is infeasible. False when the solve ends there.
bool start(const Problem& problem, const Settings& settings, Workspace& ws, Result& result, ActiveSet& solver,
           bool warm, int max_it) {
  solver.prepare();
  solver.refresh();
  solver.set_tolerances();
  ws.main.x0 = result.x;
  solver.build_working_set(warm, false);
  const bool projected = solver.project_onto_working_set();
  if (projected && solver.feasible()) return true;
  if (!projected) {
    result.x = ws.main.x0;
    solver.refresh();
  }
  // Phase 1 keeps the constraints the (projected) point is on: the working set just built.
  ws.main.saved_rows = result.row_state;
  ws.main.saved_bounds = result.bound_state;
  const Status s1 = phase1(problem, settings, ws, result, max_it);
  if (s1 == Status::solved) {
    solver.prepare();
    solver.refresh();
    solver.set_tolerances();
    if (solver.feasible()) {
      solver.build_working_set(true, true);
      return true;
    }
  }
  result.status = s1 == Status::solved ? Status::infeasible : s1;  // the least infeasible point is kept
  std::fill(result.row_state.begin(), result.row_state.end(), Active::inactive);
  std::fill(result.bound_state.begin(), result.bound_state.end(), Active::inactive);
  return false;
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
  Buffers& b = workspace.main;
  b.saved_rows.reserve(static_cast<std::size_t>(m));  // capacities for every later solve of this size
  b.saved_bounds.reserve(static_cast<std::size_t>(n));
  workspace.phase1_buffers.saved_bounds.reserve(static_cast<std::size_t>(n + 1));
  if (warm_start && static_cast<Index>(result.row_state.size()) == m) b.saved_rows = result.row_state;
  else b.saved_rows.clear();
  if (warm_start && static_cast<Index>(result.bound_state.size()) == n) b.saved_bounds = result.bound_state;
  else b.saved_bounds.clear();
  ActiveSet solver(problem, settings, b, result);
  if (start(problem, settings, workspace, result, solver, warm_start, max_it)) solver.iterate(max_it);
  finish(problem, b, result);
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
