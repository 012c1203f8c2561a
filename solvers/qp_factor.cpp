/// @file qp_factor.cpp
/// Givens updates of the working set's QR (Golub & Van Loan, section 12.5): a new column is rotated
/// into place from the bottom of Qᵀ a up; a removed column leaves R upper Hessenberg, restored by
/// rotations of adjacent rows. Q is updated by the same rotations, and H Z with those that act on Z.
#include "solvers/qp_factor.hpp"

#include <cmath>

#include <Eigen/Jacobi>

namespace softinv::qp {

void WorkingSetFactor::reset(const Eigen::Ref<const Eigen::MatrixXd>& H, bool zero_hessian, Index capacity) {
  n_ = H.rows();
  k_ = 0;
  zero_hessian_ = zero_hessian;
  if (Q_.rows() != capacity) {
    Q_.resize(capacity, capacity);
    R_.resize(capacity, capacity);
    HQ_.resize(capacity, capacity);
    w_.resize(capacity);
  }
  batch_ = false;
  Q_.topLeftCorner(n_, n_).setIdentity();
  if (zero_hessian_) HQ_.topLeftCorner(n_, n_).setZero();
  else HQ_.topLeftCorner(n_, n_) = H;  // H Q with Q = I
}

void WorkingSetFactor::rotate_columns(Index i, Index j, double c, double s, bool hessian_too) {
  // Columns (a, b) <- (c a + s b, -s a + c b): Eigen's rotation (c, -s) in its convention B J.
  const Eigen::JacobiRotation<double> rot(c, -s);
  auto Q = Q_.topLeftCorner(n_, n_);
  Q.applyOnTheRight(i, j, rot);
  if (hessian_too && !zero_hessian_) {
    auto HQ = HQ_.topLeftCorner(n_, n_);
    HQ.applyOnTheRight(i, j, rot);
  }
}

bool WorkingSetFactor::add(const Eigen::Ref<const Eigen::VectorXd>& a, double dependence_tolerance) {
  if (k_ >= n_) return false;
  auto w = w_.head(n_);
  w.noalias() = Q_.topLeftCorner(n_, n_).transpose() * a;
  const double norm_a = a.norm();
  if (norm_a == 0.0 || w.tail(n_ - k_).norm() <= dependence_tolerance * norm_a) return false;
  append_rotated();
  return true;
}

bool WorkingSetFactor::add_unit(Index p, double dependence_tolerance) {
  if (k_ >= n_) return false;
  w_.head(n_) = Q_.row(p).head(n_).transpose();
  if (w_.segment(k_, n_ - k_).norm() <= dependence_tolerance) return false;
  append_rotated();
  return true;
}

/// Rotates w = Qᵀ a (in w_) onto its first k + 1 entries, applying the rotations to Q and to H Z, and appends
/// it as R's column k.
void WorkingSetFactor::append_rotated() {
  for (Index i = n_ - 1; i > k_; --i) {
    if (w_[i] == 0.0) continue;  // unit normals and sparse rows: most rotations are identities
    const double r = std::hypot(w_[i - 1], w_[i]);
    const double c = w_[i - 1] / r, s = w_[i] / r;
    w_[i - 1] = r;
    w_[i] = 0.0;
    rotate_columns(i - 1, i, c, s, !batch_);
  }
  R_.col(k_).head(k_ + 1) = w_.head(k_ + 1);
  ++k_;
}

void WorkingSetFactor::end_batch(const Eigen::Ref<const Eigen::MatrixXd>& H) {
  batch_ = false;
  if (zero_hessian_) return;
  // Column by column: one matrix product H Q(:, k:n) allocates its blocking buffers (test_qpcc_alloc fails).
  for (Index c = k_; c < n_; ++c) HQ_.col(c).head(n_).noalias() = H * Q_.col(c).head(n_);
}

void WorkingSetFactor::remove(Index j, const Eigen::Ref<const Eigen::MatrixXd>& H) {
  for (Index c = j; c + 1 < k_; ++c) R_.col(c).head(c + 2) = R_.col(c + 1).head(c + 2);
  for (Index i = j; i + 1 < k_; ++i) {
    const double a = R_(i, i), b = R_(i + 1, i);
    if (b == 0.0) continue;
    const double r = std::hypot(a, b);
    const double c = a / r, s = b / r;
    for (Index col = i; col + 1 < k_; ++col) {
      const double u = R_(i, col), v = R_(i + 1, col);
      R_(i, col) = c * u + s * v;
      R_(i + 1, col) = -s * u + c * v;
    }
    R_(i + 1, i) = 0.0;
    rotate_columns(i, i + 1, c, s, false);  // range columns: H Z is not affected
  }
  --k_;
  if (!zero_hessian_) HQ_.col(k_).head(n_).noalias() = H * Q_.col(k_).head(n_);  // the column that joins Z
}

void WorkingSetFactor::range_solve(const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::VectorXd& tmp,
                                   Eigen::VectorXd& mu) const {
  tmp.head(k_).noalias() = Y().transpose() * v;
  mu.head(k_) = tmp.head(k_);
  R().solveInPlace(mu.head(k_));
}

void WorkingSetFactor::least_norm(Eigen::VectorXd& r, Eigen::VectorXd& dx) const {
  R_.topLeftCorner(k_, k_).transpose().triangularView<Eigen::Lower>().solveInPlace(r.head(k_));
  dx.head(n_).noalias() = Y() * r.head(k_);
}

}  // namespace softinv::qp
