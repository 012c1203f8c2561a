/// @file random_qpcc.cpp
#include "solvers/random_qpcc.hpp"

#include <random>

#include <Eigen/Cholesky>

namespace softinv::qpcc {

Problem random_problem(const RandomProblemShape& s, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.5, 1.5);
  Problem p;
  p.n_effector_rows = s.n_effector_rows;
  p.n_actuators = s.n_actuators;
  p.n_contacts = s.n_contacts;
  const Index m = p.size(), d = s.n_dofs > 0 ? s.n_dofs : 2 * m;
  const Eigen::MatrixXd B = Eigen::MatrixXd::NullaryExpr(d, d, [&] { return normal(rng); });
  const Eigen::MatrixXd K = B * B.transpose() / static_cast<double>(d) + Eigen::MatrixXd::Identity(d, d);
  const Eigen::MatrixXd J = Eigen::MatrixXd::NullaryExpr(m, d, [&] { return normal(rng); });
  p.W = J * K.llt().solve(J.transpose());
  p.W = 0.5 * (p.W + p.W.transpose()).eval();
  p.delta_free = Eigen::VectorXd::NullaryExpr(m, [&] { return normal(rng); });
  const Index c0 = p.n_effector_rows + p.n_actuators;
  for (Index i = 0; i < p.n_contacts; ++i) {
    p.delta_free[c0 + 3 * i] += s.contact_gap_mean;
    p.delta_free.segment<2>(c0 + 3 * i + 1) *= s.tangential_scale;
  }
  p.delta_free.segment(p.n_effector_rows, p.n_actuators) *= s.actuator_scale;
  for (Index a = 0; a < p.n_actuators; ++a) {
    ActuatorLimits l;
    if (s.force_bounds) l.force_min = 0.0, l.force_max = 2.0 * uniform(rng);
    if (s.displacement_bounds) l.disp_min = -1.5 * uniform(rng), l.disp_max = 1.5 * uniform(rng);
    p.actuators.push_back(l);
  }
  p.energy_weight = s.energy_weight;
  p.scale_energy_weight = s.scale_energy_weight;
  return p;
}

}  // namespace softinv::qpcc
