#pragma once
/// @file collision_sphere.hpp
/// Rigid spheres (fingertips) against the surface of a deformable body.

#include <vector>

#include "core/collision_proximity.hpp"
#include "core/collision_surface.hpp"
#include "core/contact_point.hpp"

namespace softinv {

/// A rigid sphere whose centre is either a fixed point (body < 0) or node `node` of body `body` (its three
/// DoFs; the sphere translates with them and does not rotate).
struct SphereObstacle {
  Vec3 centre = Vec3::Zero();  ///< centre when fixed (body < 0), mm; ignored otherwise
  double radius = 1.0;         ///< > 0, mm
  int body = -1;               ///< body carrying the centre, −1 for a fixed sphere
  Index node = -1;             ///< node of that body holding the centre
  /// Contact patch, mm: besides the local minima below, every other surface node whose distance to the
  /// sphere, |p − c| − radius, is below this becomes a contact of its own (a fingertip pressed into a soft
  /// surface touches it over a patch of nodes, not at one point). 0 (the default): local minima only.
  /// Finite, ≥ 0; at most the alarm distance has an effect (no node beyond it is looked at).
  double patch_distance = 0.0;
};

/// Contacts of a sphere with a surface: one per nearby surface region, plus the nodes of its contact patch.
///
/// Every triangle whose closest point q to the centre c has distance |q − c| − radius below the alarm
/// distance is a candidate; a candidate is kept only when it is the closest among the candidates that
/// share a node with it (ties go to the lower triangle index). So a sphere resting on a flat or convex
/// patch gives one contact, not one per triangle, and each separate local minimum of the distance (a
/// sphere in a groove) gives its own.
///
/// Contact: a = q on the surface's body (barycentric on the triangle's nodes), normal n from the sphere
/// toward the surface ((q − c)/|q − c|, or the triangle's outward normal flipped when q = c), gap =
/// |q − c| − radius − contact_distance. b: for a fixed sphere, the point c + (radius + contact_distance)·n
/// (body −1), so n·(p_a − p_b) = gap; for a sphere carried by a node, that node with weight 1, whose
/// position is the centre: then n·(p_a − p_b) = gap + radius + contact_distance, and a consumer that
/// evaluates the gap from positions must subtract that offset (ContactPoint has no field for it; the
/// detected gap is in ContactPoint::gap). b.fixed_position holds c + (radius + contact_distance)·n. The centre inside the body is not detected as such (the proximity method sees only
/// distances to the surface): use an alarm distance that the sphere cannot cross in one step.
/// Patch nodes (sphere.patch_distance > 0): each surface node of the candidate triangles with
/// |p − c| − radius < patch_distance, except a node that already carries a local-minimum contact (its closest
/// point at that corner: no duplicate), gives a contact with a = the node (weight 1), n = (p − c)/|p − c| and
/// gap = |p − c| − radius − contact_distance, b as above. They follow the local minima, by node index.
/// Local-minimum contacts are ordered by triangle index; a.fixed_position and b.fixed_position hold the points.
/// @param[in] surface         the body's surface at its current positions (CollisionSurface::update)
/// @param[in] centre_positions (3m) positions of the sphere's body when sphere.body ≥ 0, else unused
std::vector<ContactPoint> sphere_contacts(const CollisionSurface& surface, const SphereObstacle& sphere,
                                          const Eigen::VectorXd& centre_positions, const ProximityParams& params);

/// Overload for a fixed sphere (sphere.body < 0).
std::vector<ContactPoint> sphere_contacts(const CollisionSurface& surface, const SphereObstacle& sphere,
                                          const ProximityParams& params);

}  // namespace softinv
