#pragma once
/// @file random_qpcc.hpp
/// Seeded random QPCC instances shaped like a real constraint-space problem, for tests, benchmarks and
/// studies: W = J K⁻¹ Jᵀ with K random symmetric positive definite (a stiffness) and J a random
/// Jacobian, so W is positive semi-definite like a compliance (and rank-deficient when J has more rows
/// than K has DoFs).

#include <cstdint>

#include "solvers/qpcc_problem.hpp"

namespace softinv::qpcc {

/// Shape of a random instance.
struct RandomProblemShape {
  Index n_effector_rows = 3;
  Index n_actuators = 2;
  Index n_contacts = 3;
  Index n_dofs = 0;                 ///< DoFs of K; 0 means 2 m (full-rank W); below m gives a rank-deficient W
  double contact_gap_mean = 0.0;    ///< mean of the free normal gaps δn_free, mm (negative: penetrating)
  double tangential_scale = 0.2;   ///< free tangential displacements are this × N(0, 1), mm
  double actuator_scale = 0.3;     ///< free actuator displacements are this × N(0, 1), mm
  double energy_weight = 1e-3;      ///< ε
  bool scale_energy_weight = true;  ///< ε ‖Q‖∞ / ‖Waa‖∞
  bool force_bounds = true;         ///< 0 ≤ λa ≤ force_max (cables pull only)
  bool displacement_bounds = true;  ///< |δa| ≤ disp_max
};

/// A random instance; the same seed gives the same problem.
Problem random_problem(const RandomProblemShape& shape, std::uint64_t seed);

}  // namespace softinv::qpcc
