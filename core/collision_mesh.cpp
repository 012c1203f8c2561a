/// @file collision_mesh.cpp
#include "core/collision_mesh.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <string>
#include <vector>

#include "core/collision_point_triangle.hpp"
#include "core/contact_frame.hpp"
#include "core/errors.hpp"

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

ContactPoint make_contact(const Vec3& p, Index node, int body_a, const Closest& best, const CollisionSurface& b,
                          const ProximityParams& params) {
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
  const double s = nf.dot(d) < 0.0 ? -1.0 : 1.0;
  const bool use_face = best.result.feature == TriangleFeature::Face || dist == 0.0;
  c.normal = use_face ? nf : Vec3(s * d / dist);
  if (c.normal.squaredNorm() == 0.0) c.normal = Vec3(d / dist);  // degenerate triangle: no face normal
  if (!c.normal.allFinite()) c.normal = Vec3::UnitZ();           // node on a degenerate triangle
  c.gap = s * dist - params.contact_distance;
  set_default_tangents(c);
  return c;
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
  const double alarm2 = params.alarm_distance * params.alarm_distance;
  ContactList contacts;
  std::vector<Index> tris;
  for (const Index node : nodes_a) {
    const Vec3 p = node_position(x_a, node);
    tris.clear();
    surface_b.candidates(p, params.alarm_distance, tris);
    Closest best;
    for (const Index f : tris) keep_closer(best, f, point_to(surface_b, p, f));
    if (best.triangle >= 0 && best.result.distance_squared < alarm2) {
      contacts.push_back(make_contact(p, node, body_a, best, surface_b, params));
    }
  }
  return contacts;
}

ContactList mesh_contacts_brute_force(const Eigen::VectorXd& x_a, std::span<const Index> nodes_a, int body_a,
                                      const CollisionSurface& surface_b, const ProximityParams& params) {
  check_inputs(x_a, nodes_a, body_a, surface_b, params);
  const double alarm2 = params.alarm_distance * params.alarm_distance;
  ContactList contacts;
  for (const Index node : nodes_a) {
    const Vec3 p = node_position(x_a, node);
    Closest best;
    for (Index f = 0; f < surface_b.triangles().rows(); ++f) keep_closer(best, f, point_to(surface_b, p, f));
    if (best.triangle >= 0 && best.result.distance_squared < alarm2) {
      contacts.push_back(make_contact(p, node, body_a, best, surface_b, params));
    }
  }
  return contacts;
}

}  // namespace softinv
