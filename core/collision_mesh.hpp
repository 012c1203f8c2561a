#pragma once
/// @file collision_mesh.hpp
/// Deformable against deformable (the trunk and the cup): the surface nodes of body A against the surface
/// triangles of body B, through B's AABB tree. Self-contact is not handled. Call it twice with the roles
/// swapped for a symmetric test.

#include <span>

#include "core/collision_proximity.hpp"
#include "core/collision_surface.hpp"
#include "core/contact_point.hpp"

namespace softinv {

/// At most one contact per node of A: the closest triangle of B (ties go to the lower triangle index),
/// when the unsigned distance to it is below the alarm distance; and, where params.penetration_depth > 0,
/// when the node is inside B (the angle-weighted pseudo-normal of the closest feature,
/// core/surface_signed_distance.hpp) at most penetration_depth from its surface. Such a deep node has s = −1
/// whatever n_f says (on an edge or corner n_f's sign can be wrong; the pseudo-normal's is not on a closed
/// surface).
///
/// Contact: a = the node (body_a, weight 1), b = the closest point q on B's triangle (barycentric on its
/// nodes). Sign and normal: s = sign(n_f·(p − q)) with n_f the triangle's outward normal (+ when 0); on the
/// triangle's face n = n_f, on an edge or corner n = s (p − q)/|p − q| (n_f when p = q); in both cases
/// n points from B toward the free side and gap = s |p − q| − contact_distance (negative: the node is
/// inside B, closer than the alarm distance to its surface). Both points are on bodies, so n·(p_a − p_b)
/// = gap + contact_distance: a consumer that evaluates the gap from positions must subtract the contact
/// distance (0 by default). Contacts are in the order of `nodes_a`.
/// @param[in] x_a      (3n_a) flattened positions of body A, mm
/// @param[in] nodes_a  nodes of A to test (e.g. surface_nodes(mesh_a.surface)), each in [0, n_a)
/// @param[in] body_a   body index of A, ≥ 0
/// @param[in] surface_b  B's surface at its current positions (CollisionSurface::update each step)
/// Throws NumericalError naming the body and node on a non-finite position of A.
ContactList mesh_contacts(const Eigen::VectorXd& x_a, std::span<const Index> nodes_a, int body_a,
                          const CollisionSurface& surface_b, const ProximityParams& params);

/// The same contacts by testing every triangle of B (no tree): the reference for tests and benchmarks.
ContactList mesh_contacts_brute_force(const Eigen::VectorXd& x_a, std::span<const Index> nodes_a, int body_a,
                                      const CollisionSurface& surface_b, const ProximityParams& params);

}  // namespace softinv
