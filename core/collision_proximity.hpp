#pragma once
/// @file collision_proximity.hpp
/// The proximity method's two distances (SOFA's MinProximityIntersection / LocalMinDistance) and the checks
/// shared by every detector: position vectors of the right size, finite node positions.
///
/// Semantics: a pair of features closer than `alarm_distance` becomes a contact; the gap reported in
/// ContactPoint::gap is (signed distance − contact_distance), so the constraint δ_n ≥ 0 keeps the pair at
/// the contact distance (contact_distance = 0: touching). Signed distance is negative when a point is
/// behind the surface (inside the obstacle or body), so interpenetration by more than nothing is detected
/// as long as the point is within the alarm distance of the surface.

#include <span>
#include <string>

#include "core/types.hpp"

namespace softinv {

/// Alarm and contact distances, mm: 0 ≤ contact_distance ≤ alarm_distance, both finite.
struct ProximityParams {
  double alarm_distance = 1.0;    ///< pairs closer than this become contacts, mm
  double contact_distance = 0.0;  ///< distance the contact constraint keeps, mm
  /// Mesh against mesh only (mesh_contacts): a node inside the other body, farther than the alarm distance
  /// from its surface but at most this deep, also becomes a contact, with a negative gap, so that a node
  /// that went through the surface in one step is pushed back out rather than lost. 0 (default): SOFA's
  /// proximity method, nodes within the alarm distance only. mm, finite, ≥ 0.
  double penetration_depth = 0.0;
};

/// Throws InvalidArgument unless 0 ≤ contact_distance ≤ alarm_distance < ∞ and 0 ≤ penetration_depth < ∞.
void validate_proximity(const ProximityParams& params);

/// Position of node i in a flattened position vector: x[3i, 3i + 3), mm.
inline Vec3 node_position(const Eigen::VectorXd& x, Index i) { return x.segment<3>(3 * i); }

/// Throws InvalidArgument unless x has 3·n entries (n ≥ 1) and every index in `nodes` is in [0, n);
/// throws NumericalError naming the body and the first node with a non-finite coordinate.
/// @param[in] x      (3n) flattened positions, mm
/// @param[in] nodes  node indices to check
/// @param[in] body   body index (for the message)
/// @param[in] what   the caller, e.g. "plane_contacts" (for the message)
void check_node_positions(const Eigen::VectorXd& x, std::span<const Index> nodes, int body,
                          const std::string& what);

}  // namespace softinv
