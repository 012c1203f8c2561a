#pragma once
/// @file point_embedding.hpp
/// Points embedded in a body: finding the tetrahedron that contains a point and its barycentric weights, and
/// evaluating a BodyPoint (core/contact_point.hpp) at given positions.

#include <optional>
#include <string>
#include <vector>

#include "core/contact_point.hpp"
#include "core/mesh.hpp"

namespace softinv {

/// Barycentric weights of p in tetrahedron (a, b, c, d): p = w0 a + w1 b + w2 c + w3 d, Σ w = 1.
/// Requires a non-degenerate tetrahedron.
Eigen::Vector4d barycentric_weights(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, const Vec3& p);

/// The point p as a BodyPoint of `body`: the tetrahedron of `mesh` (at its rest positions V) that contains
/// p, with p's barycentric weights in it. Among the tets whose smallest weight is ≥ −1e-9 (p inside or on a
/// face, within round-off) the one with the largest smallest weight is chosen, so a point on a shared face
/// gets weights ≥ 0 in either. With max_outside > 0 a point outside every tet is embedded in the tet it is
/// least outside of, with extrapolated weights (some negative), when that distance (the largest of its
/// distances to the planes of the faces it lies beyond, mm) is ≤ max_outside: SOFA's BarycentricMapping
/// likewise maps outside points through their nearest element. Brute force over the tets with a
/// bounding-box test: O(#T) per point.
/// @param[in] mesh         V (#V × 3) mm, T (#T × 4)
/// @param[in] p            the point, mm
/// @param[in] body         body index stored in the result
/// @param[in] max_outside  ≥ 0, mm
/// @return nullopt when no tetrahedron contains p (or lies within max_outside of it)
std::optional<BodyPoint> try_embed_point(const TetMesh& mesh, const Vec3& p, int body = 0, double max_outside = 0.0);

/// As try_embed_point, but throws InvalidArgument naming `what`, the point and its distance to the mesh's
/// bounding box when p is outside the mesh.
BodyPoint embed_point(const TetMesh& mesh, const Vec3& p, int body, const std::string& what,
                      double max_outside = 0.0);

/// A node as a BodyPoint (one weight of 1).
BodyPoint node_point(int body, Index node);

/// Position of p at the positions x (one flattened DoF vector per body), mm: Σ w_i x_body[3 node_i ..], or
/// p.fixed_position when p.body < 0. Throws InvalidArgument on a body or node out of range.
Vec3 point_position(const BodyPoint& p, const std::vector<Eigen::VectorXd>& x);

}  // namespace softinv
