#pragma once
/// @file test_constraint_fd.hpp
/// Helpers of the constraint tests: random deformations and a central finite-difference check of the
/// Jacobians that ConstraintRows assembles against the δ(x) of a constraint.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "core/constraint_rows.hpp"
#include "core/mesh.hpp"

namespace softinv::test {

using Positions = std::vector<Eigen::VectorXd>;

/// Flattened rest positions of a mesh (3#V).
inline Eigen::VectorXd flat_positions(const TetMesh& mesh) {
  Eigen::VectorXd x(mesh.num_dofs());
  for (Index i = 0; i < mesh.num_nodes(); ++i) x.segment<3>(3 * i) = mesh.V.row(i).transpose();
  return x;
}

/// x + uniform noise in [−amplitude, amplitude] on every DoF (seeded).
inline Eigen::VectorXd perturbed(const Eigen::VectorXd& x, double amplitude, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-amplitude, amplitude);
  Eigen::VectorXd y = x;
  for (Index i = 0; i < y.size(); ++i) y[i] += u(rng);
  return y;
}

/// Largest |H_b(r, j) − (δ_r(x + h e_j) − δ_r(x − h e_j)) / 2h| over all bodies, rows and DoFs.
/// @param[in] delta  δ(x): one value per row of `rows`, in row order
inline double max_fd_error(const std::function<Eigen::VectorXd(const Positions&)>& delta, const Positions& x,
                           const ConstraintRows& rows, double h) {
  double worst = 0.0;
  for (int b = 0; b < rows.num_bodies(); ++b) {
    const Eigen::MatrixXd H = Eigen::MatrixXd(rows.jacobian(b));
    Positions y = x;
    for (Index j = 0; j < rows.body_dofs(b); ++j) {
      y[static_cast<std::size_t>(b)][j] = x[static_cast<std::size_t>(b)][j] + h;
      const Eigen::VectorXd plus = delta(y);
      y[static_cast<std::size_t>(b)][j] = x[static_cast<std::size_t>(b)][j] - h;
      const Eigen::VectorXd minus = delta(y);
      y[static_cast<std::size_t>(b)][j] = x[static_cast<std::size_t>(b)][j];
      worst = std::max(worst, (H.col(j) - (plus - minus) / (2.0 * h)).cwiseAbs().maxCoeff());
    }
  }
  return worst;
}

/// DoF counts of the bodies of x.
inline std::vector<Index> dof_counts(const Positions& x) {
  std::vector<Index> n;
  for (const auto& xb : x) n.push_back(xb.size());
  return n;
}

}  // namespace softinv::test
