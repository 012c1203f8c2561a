#pragma once
/// @file constraint_rows.hpp
/// The constraint rows of one time step over all bodies of a scene: their free values δ_free and their
/// Jacobian H = ∂δ/∂x, split per body.
///
/// A scene has bodies 0..B−1, each with a flattened DoF vector (3 per node for a deformable body; a rigid
/// 3-DoF fingertip is a body whose 3 DoFs are its position). Each constraint type appends its rows in call
/// order; the simulation loop adds the effectors first, then the actuators, then the contacts (normal, first
/// tangent, second tangent per contact). With the correction dx_b = A_b⁻¹ H_bᵀ λ of each body b, the rows
/// satisfy δ = δ_free + Σ_b H_b dx_b = δ_free + W λ, W = Σ_b H_b A_b⁻¹ H_bᵀ (paper, eq. 4).
///
/// Entries are kept per body as (row, DoF, value) triplets; jacobian() turns them into CSR once per step
/// with two counting sorts (no comparison sort), summing duplicates and dropping fixed DoFs. clear() keeps
/// every buffer's capacity, so a step allocates nothing once the scene has warmed up.

#include <vector>

#include "core/contact_point.hpp"

namespace softinv {

class ConstraintRows {
 public:
  ConstraintRows() = default;
  /// @param[in] body_dofs  (B) number of DoFs of each body, ≥ 0
  explicit ConstraintRows(std::vector<Index> body_dofs);

  /// Replaces the bodies and removes every row.
  void reset(std::vector<Index> body_dofs);
  /// Removes every row; keeps the bodies and the buffers' capacity.
  void clear();

  /// Appends an empty row with free value δ_free (finite) and returns its index.
  Index add_row(double delta_free);
  /// H_body(row, dof) += value. Zero values are skipped. Throws InvalidArgument on a row, body or DoF out of
  /// range or a non-finite value.
  void add_entry(Index row, int body, Index dof, double value);
  /// H(row) += sign · dir ⊗ (weights of the point's nodes): the row of sign · dir · p(x) for the point
  /// p = Σ w_i x_{node_i}. Nothing for a rigid obstacle (p.body < 0); entries of unused nodes (−1) skipped.
  void add_point(Index row, const BodyPoint& p, const Vec3& dir, double sign = 1.0);

  /// Jacobian of one body, (m × n_body) CSR, columns sorted, duplicates summed, no entry on fixed DoFs.
  /// @param[in]  body   in [0, B)
  /// @param[in]  fixed  (n_body) true at fixed DoFs (DeformableBody::fixed_dofs()), or empty: none fixed
  /// @param[out] H      resized; its storage is reused when large enough
  void jacobian(int body, const std::vector<bool>& fixed, SparseRowMatrix& H) const;
  [[nodiscard]] SparseRowMatrix jacobian(int body, const std::vector<bool>& fixed = {}) const;

  /// (m) free values δ_free.
  [[nodiscard]] Eigen::VectorXd delta() const;
  [[nodiscard]] double delta(Index row) const { return delta_[static_cast<std::size_t>(row)]; }
  [[nodiscard]] Index num_rows() const { return static_cast<Index>(delta_.size()); }
  [[nodiscard]] int num_bodies() const { return static_cast<int>(body_dofs_.size()); }
  [[nodiscard]] Index body_dofs(int body) const { return body_dofs_[static_cast<std::size_t>(body)]; }
  /// Number of stored entries of a body (before summing duplicates).
  [[nodiscard]] Index num_entries(int body) const {
    return static_cast<Index>(entries_[static_cast<std::size_t>(body)].size());
  }

 private:
  struct Entry {
    int row;
    int dof;
    double value;
  };
  void check_body(int body, const char* where) const;

  std::vector<Index> body_dofs_;
  std::vector<std::vector<Entry>> entries_;  // per body
  std::vector<double> delta_;
};

}  // namespace softinv
