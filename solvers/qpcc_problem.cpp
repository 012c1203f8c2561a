/// @file qpcc_problem.cpp
#include "solvers/qpcc_problem.hpp"

#include <cmath>
#include <string>

#include "core/errors.hpp"

namespace softinv::qpcc {
namespace {

void expect(bool ok, const std::string& field, const std::string& expected, const std::string& got) {
  if (!ok) throw InvalidArgument("qpcc problem: " + field + ": expected " + expected + ", got " + got);
}

std::string str(Index v) { return std::to_string(v); }

void validate_actuator(const ActuatorLimits& a, std::size_t i) {
  const std::string name = "actuators[" + std::to_string(i) + "]";
  auto finite = [&](const std::optional<double>& v, const char* field) {
    expect(!v || !std::isnan(*v), name + "." + field, "a number or no bound", "NaN");
  };
  finite(a.force_min, "force_min");
  finite(a.force_max, "force_max");
  finite(a.disp_min, "disp_min");
  finite(a.disp_max, "disp_max");
}

}  // namespace

void validate(const Problem& p) {
  expect(p.n_effector_rows >= 0 && p.n_actuators >= 0 && p.n_contacts >= 0, "n_effector_rows/n_actuators/n_contacts",
         "non-negative counts", str(p.n_effector_rows) + "/" + str(p.n_actuators) + "/" + str(p.n_contacts));
  const Index m = p.size();
  expect(p.W.rows() == m && p.W.cols() == m, "W", str(m) + "×" + str(m) + " (ne + na + 3 nc)",
         str(p.W.rows()) + "×" + str(p.W.cols()));
  expect(p.delta_free.size() == m, "delta_free", str(m) + " numbers", str(p.delta_free.size()));
  expect(p.W.allFinite(), "W", "finite entries", "a NaN or infinity");
  expect(p.delta_free.allFinite(), "delta_free", "finite entries", "a NaN or infinity");
  if (m > 0) {
    const double asym = (p.W - p.W.transpose()).lpNorm<Eigen::Infinity>();
    const double scale = p.W.lpNorm<Eigen::Infinity>();
    // W comes from H A⁻¹ Hᵀ in floating point: symmetric to round-off, not bit-exactly.
    expect(asym <= 1e-8 * scale, "W", "a symmetric matrix", "asymmetry " + std::to_string(asym));
  }
  const Index ne = p.n_effector_rows;
  expect(p.effector_weights.size() == 0 || p.effector_weights.size() == ne, "effector_weights",
         str(ne) + " numbers or none", str(p.effector_weights.size()));
  expect(p.effector_weights.size() == 0 || (p.effector_weights.array() >= 0).all(), "effector_weights",
         "non-negative weights", "a negative or NaN weight");
  expect(p.actuators.empty() || static_cast<Index>(p.actuators.size()) == p.n_actuators, "actuators",
         str(p.n_actuators) + " entries or none", str(static_cast<Index>(p.actuators.size())));
  for (std::size_t i = 0; i < p.actuators.size(); ++i) validate_actuator(p.actuators[i], i);
  expect(std::isfinite(p.energy_weight) && p.energy_weight >= 0, "energy_weight", "a finite ε ≥ 0",
         std::to_string(p.energy_weight));
  expect(!p.min_total_normal_force || std::isfinite(*p.min_total_normal_force), "min_total_normal_force",
         "a finite number or none", "a NaN or infinity");
}

}  // namespace softinv::qpcc
