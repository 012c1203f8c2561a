/// @file collision_mesh.cpp
#include "core/collision_mesh.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/collision_point_triangle.hpp"
#include "core/contact_frame.hpp"
#include "core/errors.hpp"
#include "core/surface_signed_distance.hpp"

namespace softinv {
namespace {

struct Closest {
  Index triangle = -1;
  PointTriangleResult result;
};

/// Keeps r on triangle f when it is closer than the best so far (ties: lower triangle index).
void keep_closer(Closest& best, Index f, const PointTriangleResult& r) {
  if (best.triangle < 0 || r.distance_squared < best.result.distance_squared ||
      (r.distance_squared == best.result.distance_squared && f < best.triangle)) {
    best.triangle = f;
    best.result = r;
  }
}

PointTriangleResult point_to(const CollisionSurface& s, const Vec3& p, Index f) {
  return closest_point_on_triangle(p, s.corner(f, 0), s.corner(f, 1), s.corner(f, 2));
}

/// The contact of node p on its closest triangle. `inside`: p is inside body b (pseudo-normal sign): the
/// gap is −|p − q| and the normal points from p to the surface; otherwise the side is the face normal's.
ContactPoint make_contact(const Vec3& p, Index node, int body_a, const Closest& best,
                          const CollisionSurface& b, const ProximityParams& params, bool inside = false) {
  ContactPoint c;
  c.a.body = body_a;
  c.a.nodes = {node, -1, -1, -1};
  c.a.weights = {1, 0, 0, 0};
  c.a.fixed_position = p;
  c.b.body = b.body();
  for (int j = 0; j < 3; ++j) {
    c.b.nodes[static_cast<std::size_t>(j)] = b.triangles()(best.triangle, j);
    c.b.weights[static_cast<std::size_t>(j)] = best.result.weights[static_cast<std::size_t>(j)];
  }
  const Vec3 q = best.result.closest;
  c.b.fixed_position = q;
  const Vec3 nf = b.triangle_normal(best.triangle);
  const Vec3 d = p - q;
  const double dist = std::sqrt(best.result.distance_squared);
  const double s = inside || nf.dot(d) < 0.0 ? -1.0 : 1.0;
  const bool use_face = best.result.feature == TriangleFeature::Face || dist == 0.0;
  c.normal = use_face ? nf : Vec3(s * d / dist);
  if (c.normal.squaredNorm() == 0.0) c.normal = Vec3(d / dist);  // degenerate triangle: no face normal
  if (!c.normal.allFinite()) c.normal = Vec3::UnitZ();           // node on a degenerate triangle
  c.gap = s * dist - params.contact_distance;
  set_default_tangents(c);
  return c;
}

/// Whether a node beyond the alarm distance is a deep contact: within params.penetration_depth of its
/// closest triangle and inside body b.
bool is_deep(const Vec3& p, const Closest& best, const CollisionSurface& b, const ProximityParams& params) {
  if (!(params.penetration_depth > 0.0) || best.triangle < 0) return false;
  if (best.result.distance_squared > params.penetration_depth * params.penetration_depth) return false;
  return pseudo_normal(b, best.triangle, best.result.feature).dot(p - best.result.closest) < 0.0;
}

/// Appends node's contact when it is within the alarm distance or a deep contact.
void add_if_contact(const Vec3& p, Index node, int body_a, const Closest& best, const CollisionSurface& b,
                    const ProximityParams& params, ContactList& contacts) {
  if (best.triangle < 0) return;
  if (best.result.distance_squared < params.alarm_distance * params.alarm_distance) {
    contacts.push_back(make_contact(p, node, body_a, best, b, params));
  } else if (is_deep(p, best, b, params)) {
    contacts.push_back(make_contact(p, node, body_a, best, b, params, true));
  }
}

void check_inputs(const Eigen::VectorXd& x_a, std::span<const Index> nodes_a, int body_a,
                  const CollisionSurface& surface_b, const ProximityParams& params) {
  validate_proximity(params);
  if (body_a < 0 || body_a == surface_b.body()) {
    throw InvalidArgument("mesh_contacts: expected body_a >= 0 and different from body_b " +
                          std::to_string(surface_b.body()) + ", got " + std::to_string(body_a));
  }
  check_node_positions(x_a, nodes_a, body_a, "mesh_contacts");
}

}  // namespace

ContactList mesh_contacts(const Eigen::VectorXd& x_a, std::span<const Index> nodes_a, int body_a,
                          const CollisionSurface& surface_b, const ProximityParams& params) {
  check_inputs(x_a, nodes_a, body_a, surface_b, params);
  const double radius = std::max(params.alarm_distance, params.penetration_depth);
  ContactList contacts;
  for (const Index node : nodes_a) {
    const Vec3 p = node_position(x_a, node);
    // The nearest triangle within the radius (ties to the lower index, as keep_closer over every triangle).
    const Index f =
        surface_b.tree()
            .nearest(p, radius, [&](Index g) { return point_to(surface_b, p, g).distance_squared; })
            .first;
    Closest best;
    if (f >= 0) keep_closer(best, f, point_to(surface_b, p, f));
    add_if_contact(p, node, body_a, best, surface_b, params, contacts);
  }
  return contacts;
}

ContactList mesh_contacts_brute_force(const Eigen::VectorXd& x_a, std::span<const Index> nodes_a, int body_a,
                                      const CollisionSurface& surface_b, const ProximityParams& params) {
  check_inputs(x_a, nodes_a, body_a, surface_b, params);
  ContactList contacts;
  for (const Index node : nodes_a) {
    const Vec3 p = node_position(x_a, node);
    Closest best;
    for (Index f = 0; f < surface_b.triangles().rows(); ++f) keep_closer(best, f, point_to(surface_b, p, f));
    add_if_contact(p, node, body_a, best, surface_b, params, contacts);
  }
  return contacts;
}

}  // namespace softinv
