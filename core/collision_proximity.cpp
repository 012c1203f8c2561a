/// @file collision_proximity.cpp
#include "core/collision_proximity.hpp"

#include <cmath>
#include <sstream>

#include "core/errors.hpp"

namespace softinv {

void validate_proximity(const ProximityParams& params) {
  const double alarm = params.alarm_distance;
  const double contact = params.contact_distance;
  if (!(std::isfinite(alarm) && std::isfinite(contact) && contact >= 0.0 && contact <= alarm)) {
    std::ostringstream msg;
    msg << "proximity: expected 0 <= contact_distance <= alarm_distance < inf, got contact_distance "
        << contact << ", alarm_distance " << alarm;
    throw InvalidArgument(msg.str());
  }
  if (!(std::isfinite(params.penetration_depth) && params.penetration_depth >= 0.0)) {
    std::ostringstream msg;
    msg << "proximity: expected 0 <= penetration_depth < inf, got " << params.penetration_depth;
    throw InvalidArgument(msg.str());
  }
}

void check_node_positions(const Eigen::VectorXd& x, std::span<const Index> nodes, int body,
                          const std::string& what) {
  if (x.size() == 0 || x.size() % 3 != 0) {
    throw InvalidArgument(what + ": expected body " + std::to_string(body) +
                          " positions of size 3n (n >= 1), got " + std::to_string(x.size()));
  }
  const Index n = x.size() / 3;
  for (const Index i : nodes) {
    if (i < 0 || i >= n) {
      throw InvalidArgument(what + ": expected node indices of body " + std::to_string(body) + " in [0, " +
                            std::to_string(n) + "), got " + std::to_string(i));
    }
    const Vec3 p = node_position(x, i);
    if (!p.allFinite()) {
      std::ostringstream msg;
      msg << what << ": body " << body << " node " << i << " has a non-finite position (" << p.x() << ", "
          << p.y() << ", " << p.z() << ")";
      throw NumericalError(msg.str());
    }
  }
}

}  // namespace softinv
