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

/// The sizes of the paper's four robots (Table II: effector rows, actuators, contacts = contact variables / 3,
/// in the order circular, spherical, trunk-cup, fingers), then 300 contact variables; contact gaps of mean
/// 0.3 mm. The benchmark's and the allocation test's problems.
inline constexpr int kPaperShapeCount = 5;
inline RandomProblemShape paper_shape(int k) {
  constexpr Index sizes[kPaperShapeCount][3] = {{3, 4, 3}, {9, 21, 13}, {12, 8, 27}, {9, 9, 4}, {12, 20, 100}};
  RandomProblemShape shape;
  shape.n_effector_rows = sizes[k][0];
  shape.n_actuators = sizes[k][1];
  shape.n_contacts = sizes[k][2];
  shape.contact_gap_mean = 0.3;
  return shape;
}

/// A random instance; the same seed gives the same problem.
Problem random_problem(const RandomProblemShape& shape, std::uint64_t seed);

}  // namespace softinv::qpcc
