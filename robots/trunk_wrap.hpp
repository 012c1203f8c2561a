#pragma once
/// @file trunk_wrap.hpp
/// The wrap grasp's pre-grasp (robots/trunk_cup.hpp, `trunk-cup-wrap`): static equilibria of the trunk
/// under gravity and one cable pulled at a fixed tension, free or wrapped around a rigid cylinder (the cup's
/// outer wall) by a frictionless penalty on its nodes. The scenario starts from the wrapped shape with the
/// cup put in the curl, as the paper's Fig. 8 starts from a trunk already holding its cup. Lengths in mm,
/// forces in mN (the mesh units, mm-kg-s).

#include "core/cable_actuator.hpp"
#include "core/deformable_body.hpp"
#include "core/static_solver.hpp"

namespace softinv::robots {

/// The plane in which the trunk (along +z) curls: z and a lateral axis; the cylinder's axis is the third.
enum class CurlPlane {
  XZ,  ///< lateral x, the cylinder parallel to y
  YZ,  ///< lateral y, the cylinder parallel to x
};

/// Index (0 or 1) of the plane's lateral coordinate.
[[nodiscard]] int lateral_axis(CurlPlane plane);

/// The cable pulled at a constant tension T as a conservative field for solve_static, at load factor s:
/// energy s T (L(x) − L₀) (mN·mm), force s T ∂δ/∂xᵀ (mN), and its exact stiffness, the Hessian of s T L(x):
/// Σ over the route's segments of s T / ℓ (I − u uᵀ) on the segment's two (embedded) points, positive
/// semi-definite. `cable` must outlive the field.
/// @param[in] cable    a cable on the body (body 0 of its points)
/// @param[in] dofs     the body's DoFs (3 #V)
/// @param[in] tension  T, mN (≥ 0)
/// @throws InvalidArgument on a negative or non-finite tension
[[nodiscard]] ExtraField cable_tension_field(const CableActuator& cable, Index dofs, double tension);

/// A rigid cylinder of radius `radius` whose axis is perpendicular to `plane` through `centre` (lateral, z),
/// as a penalty field: each node at depth d > 0 inside it adds ½ k d² (k = penalty, mN/mm) and is pushed out
/// along the radial direction within the plane. Independent of the load factor.
/// @throws InvalidArgument on a non-positive radius or penalty
[[nodiscard]] ExtraField cylinder_penalty_field(CurlPlane plane, const Eigen::Vector2d& centre, double radius,
                                                double penalty);

/// The sum of two fields.
[[nodiscard]] ExtraField sum_of(ExtraField a, ExtraField b);

/// The centre (lateral, z) of the least-squares circle (Kåsa's fit) through the trunk's centreline slices
/// (the mean of its nodes in 5 mm slices of rest z beyond from_z) when it curls freely under gravity with
/// `cable` at `tension`; trunk.x is restored on return.
/// @throws NumericalError when the static solve does not converge; InvalidArgument when fewer than 3 slices
/// lie beyond from_z
[[nodiscard]] Eigen::Vector2d free_curl_centre(DeformableBody& trunk, const CableActuator& cable,
                                               double tension, CurlPlane plane, double from_z);

struct WrapSettings {
  double tension = 4500.0;   ///< mN: the cable's tension at the end of the load stepping
  double penalty = 5000.0;   ///< mN/mm per node: a node pressed by f sits f / penalty inside the cylinder
  int load_steps = 20;       ///< increments of tension and gravity together (StaticSettings::load_steps)
  int max_iterations = 200;  ///< Newton iterations per increment
  double tolerance = 1e-5;   ///< relative force residual
};

struct WrapResult {
  StaticResult statics;
  Index contact_nodes = 0;       ///< nodes inside the cylinder at equilibrium (pressed against it)
  double max_penetration = 0.0;  ///< mm, the largest depth of a node inside the cylinder
  double axial_mean = 0.0;  ///< mm, the pressed nodes' mean coordinate along the cylinder's axis (0 if none)
};

/// Moves trunk.x to its equilibrium with `cable` at settings.tension against the cylinder (trunk.v = 0).
/// @param[in,out] trunk  body 0 of `cable`
/// @param[in] centre     the cylinder's axis (lateral, z), mm
/// @param[in] radius     the cylinder's radius, mm (> 0)
/// @throws InvalidArgument on a non-positive radius, tension or penalty
WrapResult wrap_around_cylinder(DeformableBody& trunk, const CableActuator& cable, CurlPlane plane,
                                const Eigen::Vector2d& centre, double radius,
                                const WrapSettings& settings = {});

}  // namespace softinv::robots
