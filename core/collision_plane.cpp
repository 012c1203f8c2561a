/// @file collision_plane.cpp
#include "core/collision_plane.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "core/contact_frame.hpp"
#include "core/errors.hpp"

namespace softinv {
namespace {

Vec3 unit_plane_normal(const PlaneObstacle& plane) {
  const double len = plane.normal.norm();
  if (!(std::isfinite(len) && len > 0.0) || !plane.point.allFinite()) {
    std::ostringstream msg;
    msg << "plane_contacts: expected a finite point and a finite nonzero normal, got point ("
        << plane.point.transpose() << "), normal (" << plane.normal.transpose() << ")";
    throw InvalidArgument(msg.str());
  }
  return plane.normal / len;
}

}  // namespace

PlaneObstacle tilted_plane(const Vec3& point, const Vec3& up, const Vec3& axis, double angle) {
  const double len = axis.norm();
  if (!(std::isfinite(len) && len > 0.0)) {
    throw InvalidArgument("tilted_plane: expected a finite nonzero rotation axis, got norm " + std::to_string(len));
  }
  return PlaneObstacle{point, Eigen::AngleAxisd(angle, axis / len) * up};
}

ContactList plane_contacts(const Eigen::VectorXd& x, std::span<const Index> nodes, int body,
                           const PlaneObstacle& plane, const ProximityParams& params) {
  validate_proximity(params);
  const Vec3 n = unit_plane_normal(plane);
  if (body < 0) throw InvalidArgument("plane_contacts: expected body >= 0, got " + std::to_string(body));
  check_node_positions(x, nodes, body, "plane_contacts");
  ContactList contacts;
  for (const Index i : nodes) {
    const Vec3 p = node_position(x, i);
    const double d = n.dot(p - plane.point);
    if (!(d < params.alarm_distance)) continue;
    ContactPoint c;
    c.a.body = body;
    c.a.nodes = {i, -1, -1, -1};
    c.a.weights = {1, 0, 0, 0};
    c.a.fixed_position = p;
    c.b.body = -1;
    c.b.fixed_position = p - (d - params.contact_distance) * n;  // n·(p − b) = gap
    c.normal = n;
    c.gap = d - params.contact_distance;
    set_default_tangents(c);
    contacts.push_back(c);
  }
  return contacts;
}

double depth_below_plane(const Eigen::VectorXd& x, const PlaneObstacle& plane) {
  const Vec3 n = plane.normal.normalized();
  double depth = 0.0;
  for (Index i = 0; i < x.size() / 3; ++i) depth = std::max(depth, -n.dot(x.segment<3>(3 * i) - plane.point));
  return depth;
}

}  // namespace softinv
