/// @file rigid_force_actuator.cpp
#include "core/rigid_force_actuator.hpp"

#include <string>

#include "core/errors.hpp"

namespace softinv {

RigidForceActuator::RigidForceActuator(int body, int axis, const ActuatorLimits& limits) : body_(body), axis_(axis) {
  if (body < 0 || axis < 0 || axis > 2) {
    throw InvalidArgument("RigidForceActuator: expected a body ≥ 0 and an axis in {0, 1, 2}, got body " +
                          std::to_string(body) + ", axis " + std::to_string(axis));
  }
  set_limits(limits);
}

void RigidForceActuator::set_limits(const ActuatorLimits& limits) {
  validate_limits(limits, "RigidForceActuator (body " + std::to_string(body_) + ")");
  limits_ = limits;
}

double RigidForceActuator::value(const std::vector<Eigen::VectorXd>& x) const {
  if (body_ >= static_cast<int>(x.size()) || x[static_cast<std::size_t>(body_)].size() != 3) {
    throw InvalidArgument("RigidForceActuator: expected a 3-DoF body " + std::to_string(body_) + ", got " +
                          (body_ < static_cast<int>(x.size())
                               ? std::to_string(x[static_cast<std::size_t>(body_)].size()) + " DoFs"
                               : std::string("no such body")));
  }
  return x[static_cast<std::size_t>(body_)][axis_];
}

void RigidForceActuator::add_rows(const std::vector<Eigen::VectorXd>& x, ConstraintRows& rows) const {
  const Index row = rows.add_row(value(x));
  rows.add_entry(row, body_, axis_, 1.0);
}

std::vector<RigidForceActuator> rigid_force_actuators(int body, const ActuatorLimits& limits) {
  return {RigidForceActuator(body, 0, limits), RigidForceActuator(body, 1, limits),
          RigidForceActuator(body, 2, limits)};
}

}  // namespace softinv
