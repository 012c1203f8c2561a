/// @file gauss_seidel.cpp
#include "solvers/gauss_seidel.hpp"

#include <algorithm>
#include <limits>

#include <Eigen/QR>

namespace softinv::qpcc {

GaussSeidelStats gauss_seidel_contacts(const Problem& p, const Eigen::VectorXd& lambda_a, Eigen::VectorXd& lambda_c,
                                       std::vector<std::uint8_t>& sticking, int max_sweeps, double tolerance,
                                       std::vector<Eigen::Matrix3d>& inverses) {
  const Index ne = p.n_effector_rows, na = p.n_actuators, nc = p.n_contacts, c0 = ne + na;
  sticking.assign(static_cast<std::size_t>(nc), 0);
  inverses.resize(static_cast<std::size_t>(nc));
  for (Index i = 0; i < nc; ++i) {
    // A singular block (a contact row dependent on another) gets the least-squares correction.
    inverses[static_cast<std::size_t>(i)] =
        Eigen::Matrix3d(p.W.block<3, 3>(c0 + 3 * i, c0 + 3 * i)).completeOrthogonalDecomposition().pseudoInverse();
  }
  GaussSeidelStats stats;
  if (nc == 0) {
    stats.converged = true;
    return stats;
  }
  for (stats.sweeps = 1; stats.sweeps <= max_sweeps; ++stats.sweeps) {
    double change = 0.0;
    for (Index i = 0; i < nc; ++i) {
      const Index r = c0 + 3 * i;
      // Fixed-height blocks: the 3-vector products need no heap temporary.
      const Eigen::Vector3d delta = p.delta_free.segment<3>(r) + p.W.block<3, Eigen::Dynamic>(r, ne, 3, na) * lambda_a +
                                    p.W.block<3, Eigen::Dynamic>(r, c0, 3, 3 * nc) * lambda_c;
      const Eigen::Vector3d old = lambda_c.segment<3>(3 * i);
      Eigen::Vector3d next = old - inverses[static_cast<std::size_t>(i)] * delta;
      const bool stick = next[0] > 0.0;
      if (!stick) next.setZero();
      sticking[static_cast<std::size_t>(i)] = stick ? 1 : 0;
      lambda_c.segment<3>(3 * i) = next;
      change = std::max(change, (next - old).lpNorm<Eigen::Infinity>());
    }
    const double scale = std::max(lambda_c.lpNorm<Eigen::Infinity>(), std::numeric_limits<double>::min());
    if (change <= tolerance * scale) {
      stats.converged = true;
      return stats;
    }
  }
  stats.sweeps = max_sweeps;
  return stats;
}

}  // namespace softinv::qpcc
