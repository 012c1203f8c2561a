#pragma once
/// @file gauss_seidel.hpp
/// The contact initialisation of section III-D: with the actuation fixed, a projected block Gauss-Seidel
/// on the contact problem where a contact is either sticking (δ = 0, λn ≥ 0, with no friction cone, so a
/// sticking contact may lie outside it) or inactive (λ = 0). Its modes are the first I1/I2 of the pivoting.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "solvers/qpcc_problem.hpp"

namespace softinv::qpcc {

/// Outcome of the sweeps.
struct GaussSeidelStats {
  int sweeps = 0;          ///< sweeps done
  bool converged = false;  ///< the last sweep changed λc by less than the tolerance
};

/// Runs the sweeps.
/// @param[in]     problem     the QPCC (only W, δ_free and the sizes are read)
/// @param[in]     lambda_a    (na) the fixed actuation, force units
/// @param[in,out] lambda_c    (3 nc) contact forces (n, t1, t2) per contact; the input is the first iterate
/// @param[out]    sticking    (nc) 1 sticking, 0 inactive
/// @param[in]     max_sweeps  cap on the sweeps
/// @param[in]     tolerance   stop when max |Δλc| ≤ tolerance × max(‖λc‖∞, smallest normal)
/// @param[in,out] inverses    (nc) buffer for the pseudo-inverses of the 3 × 3 diagonal blocks W_ii
GaussSeidelStats gauss_seidel_contacts(const Problem& problem, const Eigen::VectorXd& lambda_a,
                                       Eigen::VectorXd& lambda_c, std::vector<std::uint8_t>& sticking,
                                       int max_sweeps, double tolerance, std::vector<Eigen::Matrix3d>& inverses);

}  // namespace softinv::qpcc
