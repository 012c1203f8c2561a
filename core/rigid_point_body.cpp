#include "core/rigid_point_body.hpp"

#include <string>

#include "core/errors.hpp"

namespace softinv {

RigidPointBody::RigidPointBody(const Vec3& position, double mass, const Vec3& gravity)
    : x(position), v(Eigen::VectorXd::Zero(3)), mass_(mass), gravity_(gravity) {
  if (!(mass > 0.0)) throw InvalidArgument("RigidPointBody: expected mass > 0, got " + std::to_string(mass));
  A_.resize(3, 3);
  for (int i = 0; i < 3; ++i) A_.insert(i, i) = mass;
  A_.makeCompressed();
  rhs_ = Eigen::VectorXd::Zero(3);
}

void RigidPointBody::assemble(double dt) { rhs_ = dt * mass_ * gravity_; }

}  // namespace softinv
