#pragma once
/// @file contact_point.hpp
/// A detected contact: the data that flows from collision detection (core/collision_*) to the contact
/// constraint rows (core/contact_rows.*).

#include <array>
#include <vector>

#include "core/types.hpp"

namespace softinv {

/// A point of a body: a node (one weight of 1) or a barycentric point of a triangle or tetrahedron.
/// body < 0 means a rigid obstacle (plane or sphere) that has no DoFs and so no Jacobian.
struct BodyPoint {
  int body = -1;                          ///< body index in the scene, −1 for a fixed rigid obstacle
  std::array<Index, 4> nodes{-1, -1, -1, -1};  ///< node indices in the body; unused entries −1
  std::array<double, 4> weights{0, 0, 0, 0};   ///< barycentric weights, summing to 1
  Vec3 fixed_position = Vec3::Zero();     ///< the point itself when body < 0, mm
};

/// One contact between point a (on a deformable body) and point b (another body or a rigid obstacle).
struct ContactPoint {
  BodyPoint a;
  BodyPoint b;
  Vec3 normal = Vec3::UnitZ();    ///< unit normal, pointing from b toward a
  Vec3 tangent1 = Vec3::UnitX();  ///< unit, ⟂ normal
  Vec3 tangent2 = Vec3::UnitY();  ///< normal × tangent1
  /// Gap at detection: distance − contact distance (− the sphere radius for sphere obstacles), mm;
  /// negative means interpenetration. The constraint δ_n ≥ 0 keeps the points at the contact distance.
  double gap = 0.0;
  /// gap − normal·(a − b) at detection, mm (the contact distance and radius the positions do not show);
  /// contact rows evaluate δ_n(x) = normal·(a(x) − b(x)) + gap_offset. Set by the simulation loop.
  double gap_offset = 0.0;
};

using ContactList = std::vector<ContactPoint>;

}  // namespace softinv
