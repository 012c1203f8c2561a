#pragma once
/// @file position_effector.hpp
/// Position effector (paper, eq. 4): rows δ_e = w_k (p_k(x) − t_k) for the controlled point p of a body and
/// its target t, one row per controlled axis k ∈ {x, y, z} with weight w_k. The QP minimises ‖δ_e‖², so
/// w_k² weighs axis k in the objective; H = ∂δ_e/∂x = w_k e_k ⊗ (the point's node weights).
///
/// The controlled point is p(x) = Σ_i c_i x_{node_i}: a node (c = 1), a point embedded barycentrically in
/// a tetrahedron (see point_embedding.hpp), or the barycentre of a node set (c_i = 1/N), as the circular and
/// spherical robots control their geometric centre.
///
/// Target shift clamp (SoftRobots.Inverse's maxShiftToTarget): with a clamp s, each axis' free value is
///   δ_free,k = w_k · clamp(p_k(x_free) − t_k, −s, s),
/// i.e. the effective target t_eff,k = p_k + clamp(t_k − p_k, −s, s) lies at most s from the current
/// position on each axis (a box of half-width s around p, not a ball). The wheel's "target shift clamped to
/// 5 per step" is s = 5 mm. Without a clamp (s = ∞) t_eff = t.

#include <array>
#include <vector>

#include "core/constraint_rows.hpp"

namespace softinv {

class PositionEffector {
 public:
  /// The point Σ c_i x_{node_i} of `body`.
  /// @param[in] nodes         (N ≥ 1) node indices, ≥ 0
  /// @param[in] coefficients  (N) finite coefficients (barycentric weights: summing to 1)
  /// Throws InvalidArgument on an empty or mismatched set, a negative node or a non-finite coefficient.
  PositionEffector(int body, std::vector<Index> nodes, std::vector<double> coefficients);

  /// The position of one node.
  static PositionEffector at_node(int body, Index node);
  /// An embedded point (from embed_point) or any BodyPoint of a body with DoFs.
  static PositionEffector at_point(const BodyPoint& point);
  /// The barycentre of `nodes` (weights 1/N); throws InvalidArgument naming the body on an empty set.
  static PositionEffector at_barycentre(int body, std::vector<Index> nodes);
  /// The barycentre of all nodes 0..num_nodes−1 (the geometric centre of a deformable body).
  static PositionEffector at_centre(int body, Index num_nodes);

  /// Target position t, mm (finite).
  void set_target(const Vec3& target);
  /// Which axes get a row (at least one).
  void set_axes(const std::array<bool, 3>& axes);
  /// Weight of each axis' row, finite and > 0.
  void set_weights(const Vec3& weights);
  /// Clamp s > 0 on the target shift per axis, mm; ∞ removes it.
  void set_max_target_shift(double shift);

  /// Controlled point at x (one DoF vector per body), mm.
  [[nodiscard]] Vec3 position(const std::vector<Eigen::VectorXd>& x) const;
  /// Effective target at x: p + clamp(t − p, −s, s) per axis, mm.
  [[nodiscard]] Vec3 effective_target(const std::vector<Eigen::VectorXd>& x) const;
  /// Number of rows add_rows() appends (controlled axes).
  [[nodiscard]] Index num_rows() const;
  /// Appends one row per controlled axis, in the order x, y, z: δ_free,k = w_k (p_k − t_eff,k), H = ∂δ/∂x.
  void add_rows(const std::vector<Eigen::VectorXd>& x, ConstraintRows& rows) const;

  [[nodiscard]] int body() const { return body_; }
  [[nodiscard]] const std::vector<Index>& nodes() const { return nodes_; }
  [[nodiscard]] const std::vector<double>& coefficients() const { return coefficients_; }
  [[nodiscard]] const Vec3& target() const { return target_; }
  [[nodiscard]] const std::array<bool, 3>& axes() const { return axes_; }
  [[nodiscard]] const Vec3& weights() const { return weights_; }
  [[nodiscard]] double max_target_shift() const { return max_shift_; }

 private:
  int body_;
  std::vector<Index> nodes_;
  std::vector<double> coefficients_;
  Vec3 target_ = Vec3::Zero();
  std::array<bool, 3> axes_{true, true, true};
  Vec3 weights_ = Vec3::Ones();
  double max_shift_;
};

}  // namespace softinv
