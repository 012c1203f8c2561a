#pragma once
/// @file qp_factor.hpp
/// The factorisation behind the active-set QP: the QR of the working set's constraint normals on the free
/// variables, A = Q [R; 0] (A: n × k, Q: n × n orthogonal, R: k × k upper triangular), with
/// Z = Q(:, k:n) a basis of the working set's null space, and the product H Q(:, k:n) kept beside it. A
/// constraint entering or leaving the working set updates Q, R and H Z by Givens rotations, O(n²), instead
/// of refactoring, O(n³). Storage is sized once per n: no allocation while n is unchanged.

#include <Eigen/Core>

namespace softinv::qp {

class WorkingSetFactor {
 public:
  using Index = Eigen::Index;

  /// Empty working set on n variables: Q = I, k = 0, and H Z = H. Storage is kept at capacity × capacity
  /// (capacity ≥ n): a later reset with another n up to it allocates nothing.
  /// @param[in] H  (n × n) the Hessian on the free variables; a zero one skips the H Z bookkeeping
  void reset(const Eigen::Ref<const Eigen::MatrixXd>& H, bool zero_hessian, Index capacity);

  /// Appends the normal a (n) as column k. False (and nothing changes) when a lies in the span of the
  /// working set to a relative tolerance: ‖Z(:)ᵀ a‖ ≤ dependence_tolerance × ‖a‖.
  bool add(const Eigen::Ref<const Eigen::VectorXd>& a, double dependence_tolerance);
  /// Appends the unit normal e_p (a bound of free variable p).
  bool add_unit(Index p, double dependence_tolerance);
  /// Between begin_batch() and end_batch(H), add() and add_unit() leave H Z stale, and end_batch computes
  /// it once, H Z = H Q(:, k:n), O(n² (n − k)): cheaper than rotating it with every column added when a
  /// working set is built from scratch (Givens rotations of H Q cost O(n (n − k)) for each of the k columns'
  /// up to n − k rotations). Nothing else may read HZ() in between.
  void begin_batch() { batch_ = true; }
  /// @param[in] H  the Hessian given to reset()
  void end_batch(const Eigen::Ref<const Eigen::MatrixXd>& H);
  /// Removes column j (0 ≤ j < k); the columns after it move down by one.
  /// @param[in] H  the Hessian given to reset() (for the column of H Z that the removal adds)
  void remove(Index j, const Eigen::Ref<const Eigen::MatrixXd>& H);

  [[nodiscard]] Index n() const { return n_; }
  [[nodiscard]] Index k() const { return k_; }
  /// (n × (n − k)) null-space basis of the working set.
  [[nodiscard]] auto Z() const { return Q_.block(0, k_, n_, n_ - k_); }
  /// (n × k) range-space basis.
  [[nodiscard]] auto Y() const { return Q_.block(0, 0, n_, k_); }
  /// (n × (n − k)) the product H Z.
  [[nodiscard]] auto HZ() const { return HQ_.block(0, k_, n_, n_ - k_); }
  /// (k × k) the triangular factor.
  [[nodiscard]] auto R() const { return R_.topLeftCorner(k_, k_).triangularView<Eigen::Upper>(); }

  /// Multipliers mu (k) of A mu = v for v in the range of A: mu = R⁻¹ Yᵀ v. Uses the buffer tmp (n).
  void range_solve(const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::VectorXd& tmp, Eigen::VectorXd& mu) const;
  /// Least-norm dx (first n entries) with Aᵀ dx = r (first k entries): dx = Y R⁻ᵀ r. Overwrites r with R⁻ᵀ r.
  void least_norm(Eigen::VectorXd& r, Eigen::VectorXd& dx) const;

 private:
  void append_rotated();
  void rotate_columns(Index i, Index j, double c, double s, bool hessian_too);

  Eigen::MatrixXd Q_, R_, HQ_;  ///< (capacity²) each, used (n × n); HQ_ holds H Q only in its columns k..n−1
  Eigen::VectorXd w_;           ///< (capacity) Qᵀ a of the column being added
  Index n_ = 0, k_ = 0;
  bool zero_hessian_ = false;
  bool batch_ = false;  ///< between begin_batch() and end_batch(): H Z not kept
};

}  // namespace softinv::qp
