#pragma once
/// @file actuator_limits.hpp
/// Bounds of one actuator row: on its force λ, on its displacement δ, and on the change of δ in one step.
///
/// δ is the actuator's own displacement (cable shortening, cavity volume growth, fingertip coordinate) and λ
/// its effort (cable tension, pressure, fingertip force, change of Young's modulus); see each actuator's
/// header for the units. The QP receives λ_min ≤ λ ≤ λ_max and lower ≤ δ ≤ upper with the bounds of
/// displacement_bounds() below.

#include <cmath>
#include <limits>
#include <string>

#include "core/errors.hpp"

namespace softinv {

/// Limits of one actuator row. Infinite values mean "no limit".
struct ActuatorLimits {
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  double force_min = -kInf;                ///< λ_min (0 for a cable that can only pull)
  double force_max = kInf;                 ///< λ_max
  double displacement_min = -kInf;         ///< δ_min, absolute (not relative to the previous step)
  double displacement_max = kInf;          ///< δ_max, absolute
  double max_displacement_change = kInf;   ///< Δ ≥ 0: |δ − δ_prev| ≤ Δ within one step
};

/// A closed interval [lower, upper]; empty when lower > upper.
struct Bounds {
  double lower = -ActuatorLimits::kInf;
  double upper = ActuatorLimits::kInf;
  [[nodiscard]] bool empty() const { return lower > upper; }
};

/// Throws InvalidArgument naming `what` and the field when a limit is NaN, a minimum exceeds its maximum, or
/// the change per step is negative.
inline void validate_limits(const ActuatorLimits& limits, const std::string& what) {
  const auto fail = [&](const std::string& field, const std::string& expected, double a, double b) {
    throw InvalidArgument(what + ": expected " + expected + " for " + field + ", got " + std::to_string(a) +
                          (std::isnan(b) ? std::string() : ", " + std::to_string(b)));
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (std::isnan(limits.force_min) || std::isnan(limits.force_max) || !(limits.force_min <= limits.force_max))
    fail("force_min, force_max", "min ≤ max", limits.force_min, limits.force_max);
  if (std::isnan(limits.displacement_min) || std::isnan(limits.displacement_max) ||
      !(limits.displacement_min <= limits.displacement_max))
    fail("displacement_min, displacement_max", "min ≤ max", limits.displacement_min, limits.displacement_max);
  if (!(limits.max_displacement_change >= 0.0))
    fail("max_displacement_change", "a value ≥ 0", limits.max_displacement_change, nan);
}

/// The force bounds [λ_min, λ_max].
inline Bounds force_bounds(const ActuatorLimits& limits) { return {limits.force_min, limits.force_max}; }

namespace detail {
/// [max(δ_min, δ_prev − Δ), min(δ_max, δ_prev + Δ)]: the course and the step's change together.
inline Bounds course_and_step(const ActuatorLimits& limits, double previous_displacement) {
  return {std::fmax(limits.displacement_min, previous_displacement - limits.max_displacement_change),
          std::fmin(limits.displacement_max, previous_displacement + limits.max_displacement_change)};
}
}  // namespace detail

/// Whether displacement_bounds() relaxes the course limit this step (δ_prev farther than Δ outside it).
inline bool course_recovery(const ActuatorLimits& limits, double previous_displacement) {
  return detail::course_and_step(limits, previous_displacement).empty();
}

/// The displacement bounds of this step: [max(δ_min, δ_prev − Δ), min(δ_max, δ_prev + Δ)], where δ_prev is
/// the actuator's displacement at the end of the previous step (its value() at the step's start positions).
/// That interval is empty when δ_prev lies farther than Δ outside [δ_min, δ_max]: a contact pushed the
/// actuator past its course, or a step solved without the actuation's limits (a fallback that held its
/// force) let it drift there. The paper then removes the course limit for a while (Sec. III-C); here it is
/// relaxed to where the actuator is, so that it may not go farther out and comes back toward its course by
/// at most Δ a step: [δ_prev, δ_prev + Δ] below δ_min, [δ_prev − Δ, δ_prev] above δ_max (course_recovery()
/// tells the two cases). An empty interval is left to the QPCC solver's release of the bound (the actuator
/// keeps its force, so it can drift farther out); on a held wrap grasp with contacts (robots/experiments)
/// that left 127 of 215 steps infeasible, the convex relaxation included.
inline Bounds displacement_bounds(const ActuatorLimits& limits, double previous_displacement) {
  const Bounds b = detail::course_and_step(limits, previous_displacement);
  if (!b.empty()) return b;
  const double d = limits.max_displacement_change;
  return previous_displacement < limits.displacement_min
             ? Bounds{previous_displacement, previous_displacement + d}
             : Bounds{previous_displacement - d, previous_displacement};
}

}  // namespace softinv
