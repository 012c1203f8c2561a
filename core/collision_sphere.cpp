/// @file collision_sphere.cpp
#include "core/collision_sphere.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <unordered_map>

#include "core/collision_point_triangle.hpp"
#include "core/contact_frame.hpp"
#include "core/errors.hpp"

namespace softinv {
namespace {

struct Candidate {
  Index triangle;
  PointTriangleResult closest;
  double distance;  ///< |q − c|, mm
};

Vec3 sphere_centre(const SphereObstacle& sphere, const Eigen::VectorXd& centre_positions) {
  if (!(std::isfinite(sphere.radius) && sphere.radius > 0.0)) {
    throw InvalidArgument("sphere_contacts: expected a finite radius > 0, got " + std::to_string(sphere.radius));
  }
  if (sphere.body < 0) {
    if (!sphere.centre.allFinite()) {
      std::ostringstream msg;
      msg << "sphere_contacts: expected a finite fixed centre, got (" << sphere.centre.transpose() << ")";
      throw InvalidArgument(msg.str());
    }
    return sphere.centre;
  }
  const Index node = sphere.node;
  check_node_positions(centre_positions, std::span<const Index>(&node, 1), sphere.body, "sphere_contacts");
  return node_position(centre_positions, node);
}

/// Candidates closer than radius + alarm, keyed by triangle.
std::unordered_map<Index, Candidate> near_triangles(const CollisionSurface& surface, const Vec3& c, double reach) {
  std::vector<Index> tris;
  surface.candidates(c, reach, tris);
  std::unordered_map<Index, Candidate> near;
  for (const Index f : tris) {
    const PointTriangleResult r =
        closest_point_on_triangle(c, surface.corner(f, 0), surface.corner(f, 1), surface.corner(f, 2));
    const double d = std::sqrt(r.distance_squared);
    if (d < reach) near.emplace(f, Candidate{f, r, d});
  }
  return near;
}

/// True when no candidate sharing a node with `c` is closer (ties: lower triangle index wins).
bool is_local_minimum(const Candidate& c, const CollisionSurface& surface,
                      const std::unordered_map<Index, Candidate>& near) {
  for (const Index g : surface.neighbours(c.triangle)) {
    if (g == c.triangle) continue;
    const auto it = near.find(g);
    if (it == near.end()) continue;
    const double dg = it->second.distance;
    if (dg < c.distance || (dg == c.distance && g < c.triangle)) return false;
  }
  return true;
}

void set_sphere_point(ContactPoint& c, const SphereObstacle& sphere, const Vec3& centre,
                      const ProximityParams& params);

ContactPoint make_contact(const Candidate& cand, const CollisionSurface& surface, const SphereObstacle& sphere,
                          const Vec3& centre, const ProximityParams& params) {
  ContactPoint c;
  const Index f = cand.triangle;
  c.a.body = surface.body();
  for (int j = 0; j < 3; ++j) {
    c.a.nodes[static_cast<std::size_t>(j)] = surface.triangles()(f, j);
    c.a.weights[static_cast<std::size_t>(j)] = cand.closest.weights[static_cast<std::size_t>(j)];
  }
  c.a.fixed_position = cand.closest.closest;
  // Normal from the sphere toward the surface point; at the centre itself, against the triangle's normal.
  const Vec3 towards = cand.closest.closest - centre;
  c.normal = cand.distance > 0.0 ? Vec3(towards / cand.distance) : Vec3(-surface.triangle_normal(f));
  if (c.normal.squaredNorm() == 0.0) c.normal = Vec3::UnitZ();  // degenerate triangle through the centre
  set_sphere_point(c, sphere, centre, params);
  c.gap = cand.distance - sphere.radius - params.contact_distance;
  set_default_tangents(c);
  return c;
}

/// Sphere-side point b of a contact whose normal n points from the centre toward the surface point.
void set_sphere_point(ContactPoint& c, const SphereObstacle& sphere, const Vec3& centre,
                      const ProximityParams& params) {
  c.b.body = sphere.body;
  if (sphere.body >= 0) {
    c.b.nodes = {sphere.node, -1, -1, -1};
    c.b.weights = {1, 0, 0, 0};
  }
  // Fixed sphere: b on the sphere grown by the contact distance, so n·(p_a − p_b) = gap. A sphere carried
  // by a node has b = that node (weight 1), at the centre: see the header on the offset.
  c.b.fixed_position = centre + (sphere.radius + params.contact_distance) * c.normal;
}

/// The node of a local-minimum contact whose closest point is a triangle corner, or −1.
Index corner_node(const Candidate& cand, const CollisionSurface& surface) {
  switch (cand.closest.feature) {
    case TriangleFeature::VertexA: return surface.triangles()(cand.triangle, 0);
    case TriangleFeature::VertexB: return surface.triangles()(cand.triangle, 1);
    case TriangleFeature::VertexC: return surface.triangles()(cand.triangle, 2);
    default: return -1;
  }
}

/// Contacts of the patch nodes (see the header), in node order, skipping `taken` (sorted).
void add_patch_contacts(const CollisionSurface& surface, const SphereObstacle& sphere, const Vec3& centre,
                        const ProximityParams& params, const std::unordered_map<Index, Candidate>& near,
                        const std::vector<Index>& taken, ContactList& contacts) {
  std::vector<Index> nodes;
  for (const auto& [f, cand] : near) {
    for (int j = 0; j < 3; ++j) nodes.push_back(surface.triangles()(f, j));
  }
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  for (const Index i : nodes) {
    if (std::binary_search(taken.begin(), taken.end(), i)) continue;
    const Vec3 p = node_position(surface.positions(), i);
    const double d = (p - centre).norm();
    if (!(d - sphere.radius < sphere.patch_distance) || d == 0.0) continue;
    ContactPoint c;
    c.a.body = surface.body();
    c.a.nodes = {i, -1, -1, -1};
    c.a.weights = {1, 0, 0, 0};
    c.a.fixed_position = p;
    c.normal = (p - centre) / d;
    set_sphere_point(c, sphere, centre, params);
    c.gap = d - sphere.radius - params.contact_distance;
    set_default_tangents(c);
    contacts.push_back(c);
  }
}

}  // namespace

std::vector<ContactPoint> sphere_contacts(const CollisionSurface& surface, const SphereObstacle& sphere,
                                          const Eigen::VectorXd& centre_positions, const ProximityParams& params) {
  validate_proximity(params);
  if (!(std::isfinite(sphere.patch_distance) && sphere.patch_distance >= 0.0)) {
    throw InvalidArgument("sphere_contacts: expected a finite patch distance >= 0, got " +
                          std::to_string(sphere.patch_distance));
  }
  const Vec3 centre = sphere_centre(sphere, centre_positions);
  const auto near = near_triangles(surface, centre, sphere.radius + params.alarm_distance);
  std::vector<Index> kept;
  for (const auto& [f, cand] : near) {
    if (is_local_minimum(cand, surface, near)) kept.push_back(f);
  }
  std::sort(kept.begin(), kept.end());
  ContactList contacts;
  contacts.reserve(kept.size());
  std::vector<Index> taken;
  for (const Index f : kept) {
    contacts.push_back(make_contact(near.at(f), surface, sphere, centre, params));
    if (const Index corner = corner_node(near.at(f), surface); corner >= 0) taken.push_back(corner);
  }
  if (sphere.patch_distance > 0.0) {
    std::sort(taken.begin(), taken.end());
    add_patch_contacts(surface, sphere, centre, params, near, taken, contacts);
  }
  return contacts;
}

std::vector<ContactPoint> sphere_contacts(const CollisionSurface& surface, const SphereObstacle& sphere,
                                          const ProximityParams& params) {
  if (sphere.body >= 0) {
    throw InvalidArgument("sphere_contacts: expected a fixed sphere (body < 0) without positions, got body " +
                          std::to_string(sphere.body));
  }
  return sphere_contacts(surface, sphere, Eigen::VectorXd(), params);
}

}  // namespace softinv
