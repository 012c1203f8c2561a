#pragma once
/// @file surface_signed_distance.hpp
/// Which side of a body's closed surface a point lies on, and how deep: the closest surface point and the
/// angle-weighted pseudo-normal of its feature (Bærentzen & Aanæs, "Signed distance computation using the
/// angle weighted pseudonormal", IEEE TVCG 2005), whose sign is exact for a closed, outward-oriented
/// manifold surface. Used to find the nodes of one body inside another: deeper than the alarm distance,
/// SOFA's proximity method loses them (core/collision_mesh.hpp, ProximityParams::penetration_depth).

#include <optional>
#include <span>

#include "core/collision_point_triangle.hpp"
#include "core/collision_surface.hpp"

namespace softinv {

/// The angle-weighted pseudo-normal (unit, outward) of `feature` of surface triangle f at the surface's
/// current positions: the face normal for Face; the sum of the two incident faces' normals for an edge; the
/// sum of the incident faces' normals weighted by their angles at the node for a vertex. Zero where every
/// incident triangle is degenerate.
/// @param[in] surface  the body's surface (closed, outward triangles)
/// @param[in] f        triangle index in [0, #F)
/// @param[in] feature  the feature of f holding a closest point (closest_point_on_triangle)
Vec3 pseudo_normal(const CollisionSurface& surface, Index f, TriangleFeature feature);

/// The closest point of a surface to p, and its signed distance.
struct SurfaceDistance {
  Index triangle = -1;           ///< the surface triangle holding the closest point
  PointTriangleResult closest;   ///< closest point, weights and feature on that triangle
  double signed_distance = 0.0;  ///< mm: |p − q|, negative where p is inside the surface
};

/// The surface's closest point to p among the triangles within `radius` of p (AABB tree), signed by the
/// pseudo-normal of its feature; std::nullopt when no triangle is within `radius`. A point deeper inside
/// than `radius` is therefore not seen.
/// @param[in] surface  closed, outward-oriented surface at its current positions
/// @param[in] p        (3) the point, mm
/// @param[in] radius   search radius, mm (finite, ≥ 0)
std::optional<SurfaceDistance> signed_distance_to_surface(const CollisionSurface& surface, const Vec3& p,
                                                          double radius);

/// The nodes of body A inside body B's surface, at most `radius` deep.
struct Penetration {
  Index nodes = 0;         ///< how many of the given nodes are inside
  double max_depth = 0.0;  ///< mm, the deepest of them (0 when none)
};

/// Counts the nodes of A inside B (signed_distance_to_surface < 0 within `radius`) and their largest depth.
/// @param[in] surface_b  B's closed surface at its current positions
/// @param[in] x_a        (3n_a) flattened positions of A, mm
/// @param[in] nodes_a    nodes of A to test, each in [0, n_a)
/// @param[in] radius     search radius, mm: deeper nodes are not counted (e.g. B's largest half-thickness)
Penetration penetration(const CollisionSurface& surface_b, const Eigen::VectorXd& x_a,
                        std::span<const Index> nodes_a, double radius);

}  // namespace softinv
