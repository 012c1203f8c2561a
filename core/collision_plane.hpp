#pragma once
/// @file collision_plane.hpp
/// A rigid plane (the floor, the circular robot's 10° slope) against the nodes of a body.

#include <span>

#include "core/collision_proximity.hpp"
#include "core/contact_point.hpp"

namespace softinv {

/// The half-space n·(x − point) ≥ 0 is free; its boundary plane is the obstacle.
struct PlaneObstacle {
  Vec3 point = Vec3::Zero();      ///< a point of the plane, mm
  Vec3 normal = Vec3::UnitZ();    ///< normal toward the free side (need not be unit; normalised), nonzero
};

/// The plane through `point` whose free side is the direction `up` tilted by `angle` radians about `axis`
/// (e.g. a slope: up = +z, axis = +x, angle = 10° in radians).
PlaneObstacle tilted_plane(const Vec3& point, const Vec3& up, const Vec3& axis, double angle);

/// One contact per node whose signed distance d = n·(x_i − point) is below the alarm distance.
///
/// Contact: a = node i of `body` (weight 1), b = the fixed point x_i − (d − contact_distance) n (body −1:
/// the node's projection on the plane moved out by the contact distance, so that n·(p_a − p_b), which the
/// contact rows evaluate, is the gap), normal = n (from the plane toward the node), gap = d −
/// contact_distance, tangents by set_default_tangents. Contacts are in the order of `nodes`.
/// @param[in] x      (3n) flattened positions of the body, mm
/// @param[in] nodes  nodes to test (e.g. surface_nodes(mesh.surface)); each in [0, n)
/// @param[in] body   the body's index in the scene, ≥ 0
/// Throws InvalidArgument on a zero or non-finite normal, a non-finite point or bad parameters, and
/// NumericalError naming the body and node on a non-finite position.
ContactList plane_contacts(const Eigen::VectorXd& x, std::span<const Index> nodes, int body,
                           const PlaneObstacle& plane, const ProximityParams& params);

/// The deepest of a body's nodes below the plane: max(0, max_i −n·(x_i − point)), mm (0 when none is below).
/// Every node counts, not only the contact candidates: a node that went deeper than the alarm distance is
/// no longer a contact, and shows here. @param[in] x  (3n) flattened positions, mm
double depth_below_plane(const Eigen::VectorXd& x, const PlaneObstacle& plane);

}  // namespace softinv
