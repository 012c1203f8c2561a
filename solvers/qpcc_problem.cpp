/// @file qpcc_problem.cpp
#include "solvers/qpcc_problem.hpp"

#include <cmath>
#include <string>
#include <string_view>

#include "core/errors.hpp"

namespace softinv::qpcc {
namespace {

/// Throws InvalidArgument naming the field; the message is built only on failure (a valid problem is
/// checked without allocating).
template <typename Expected, typename Got>
void expect(bool ok, const std::string_view field, Expected&& expected, Got&& got) {
  if (!ok) {
    throw InvalidArgument("qpcc problem: " + std::string(field) + ": expected " + std::string(expected()) +
                          ", got " + std::string(got()));
  }
}

std::string str(Index v) { return std::to_string(v); }

void validate_actuator(const ActuatorLimits& a, std::size_t i) {
  auto finite = [&](const std::optional<double>& v, const char* field) {
    if (v && std::isnan(*v)) {
      throw InvalidArgument("qpcc problem: actuators[" + std::to_string(i) + "]." + field +
                            ": expected a number or no bound, got NaN");
    }
  };
  finite(a.force_min, "force_min");
  finite(a.force_max, "force_max");
  finite(a.disp_min, "disp_min");
  finite(a.disp_max, "disp_max");
}

}  // namespace

void validate(const Problem& p) {
  expect(p.n_effector_rows >= 0 && p.n_actuators >= 0 && p.n_contacts >= 0, "n_effector_rows/n_actuators/n_contacts",
         [] { return "non-negative counts"; },
         [&] { return str(p.n_effector_rows) + "/" + str(p.n_actuators) + "/" + str(p.n_contacts); });
  const Index m = p.size();
  expect(p.W.rows() == m && p.W.cols() == m, "W", [&] { return str(m) + "×" + str(m) + " (ne + na + 3 nc)"; },
         [&] { return str(p.W.rows()) + "×" + str(p.W.cols()); });
  expect(p.delta_free.size() == m, "delta_free", [&] { return str(m) + " numbers"; },
         [&] { return str(p.delta_free.size()); });
  expect(p.W.allFinite(), "W", [] { return "finite entries"; }, [] { return "a NaN or infinity"; });
  expect(p.delta_free.allFinite(), "delta_free", [] { return "finite entries"; }, [] { return "a NaN or infinity"; });
  if (m > 0) {
    const double asym = (p.W - p.W.transpose()).lpNorm<Eigen::Infinity>();
    const double scale = p.W.lpNorm<Eigen::Infinity>();
    // W comes from H A⁻¹ Hᵀ in floating point: symmetric to round-off, not bit-exactly.
    expect(asym <= 1e-8 * scale, "W", [] { return "a symmetric matrix"; },
           [&] { return "asymmetry " + std::to_string(asym); });
  }
  const Index ne = p.n_effector_rows;
  expect(p.effector_weights.size() == 0 || p.effector_weights.size() == ne, "effector_weights",
         [&] { return str(ne) + " numbers or none"; }, [&] { return str(p.effector_weights.size()); });
  expect(p.effector_weights.size() == 0 || (p.effector_weights.array() >= 0).all(), "effector_weights",
         [] { return "non-negative weights"; }, [] { return "a negative or NaN weight"; });
  expect(p.actuators.empty() || static_cast<Index>(p.actuators.size()) == p.n_actuators, "actuators",
         [&] { return str(p.n_actuators) + " entries or none"; },
         [&] { return str(static_cast<Index>(p.actuators.size())); });
  for (std::size_t i = 0; i < p.actuators.size(); ++i) validate_actuator(p.actuators[i], i);
  expect(std::isfinite(p.energy_weight) && p.energy_weight >= 0, "energy_weight", [] { return "a finite ε ≥ 0"; },
         [&] { return std::to_string(p.energy_weight); });
  expect(
      std::isfinite(p.contact_energy_weight) && p.contact_energy_weight >= 0, "contact_energy_weight",
      [] { return "a finite ε_c ≥ 0"; }, [&] { return std::to_string(p.contact_energy_weight); });
  expect(!p.min_total_normal_force || std::isfinite(*p.min_total_normal_force), "min_total_normal_force",
         [] { return "a finite number or none"; }, [] { return "a NaN or infinity"; });
  expect(
      !p.friction_coefficient || (std::isfinite(*p.friction_coefficient) && *p.friction_coefficient > 0),
      "friction_coefficient", [] { return "a finite μ > 0 or none"; },
      [&] { return std::to_string(*p.friction_coefficient); });
  expect(
      p.friction_slip.size() == 0 || p.friction_slip.size() == 2 * p.n_contacts, "friction_slip",
      [&] { return str(2 * p.n_contacts) + " numbers (2 nc) or none"; },
      [&] { return str(p.friction_slip.size()); });
  expect(
      p.friction_slip.allFinite(), "friction_slip", [] { return "finite entries"; },
      [] { return "a NaN or infinity"; });
}

namespace {

/// `weight` times ‖Q‖∞ / ‖W(b, b)‖∞ for the diagonal block b = [begin, begin + size) of W, when the problem
/// scales its energy weights; `weight` unscaled otherwise, for an empty or zero block, or a zero weight.
double scaled_weight(const Problem& p, double weight, const Eigen::MatrixXd& Q, Index begin, Index size) {
  if (!p.scale_energy_weight || weight == 0.0 || size == 0) return weight;
  const double block = p.W.block(begin, begin, size, size).lpNorm<Eigen::Infinity>();
  return block > 0 ? weight * Q.lpNorm<Eigen::Infinity>() / block : weight;
}

}  // namespace

double effective_energy_weight(const Problem& p, const Eigen::MatrixXd& Q) {
  return scaled_weight(p, p.energy_weight, Q, p.n_effector_rows, p.n_actuators);  // no actuators: unscaled
}

double effective_contact_energy_weight(const Problem& p, const Eigen::MatrixXd& Q) {
  return scaled_weight(p, p.contact_energy_weight, Q, p.n_effector_rows + p.n_actuators, 3 * p.n_contacts);
}

namespace {

/// Q = W_{e,x}ᵀ diag(w) W_{e,x} (allocates).
Eigen::MatrixXd effector_hessian(const Problem& p) {
  const Index ne = p.n_effector_rows, n = p.n_variables();
  const auto E = p.W.block(0, ne, ne, n);
  const Eigen::VectorXd w = p.effector_weights.size() ? p.effector_weights : Eigen::VectorXd::Ones(ne);
  return E.transpose() * w.asDiagonal() * E;
}

}  // namespace

double effective_energy_weight(const Problem& p) { return effective_energy_weight(p, effector_hessian(p)); }

double effective_contact_energy_weight(const Problem& p) {
  return effective_contact_energy_weight(p, effector_hessian(p));
}

}  // namespace softinv::qpcc
