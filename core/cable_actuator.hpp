#pragma once
/// @file cable_actuator.hpp
/// Cable actuator: an inextensible cable along a polyline through points embedded in the body (and an
/// optional pull point fixed in the world), as SoftRobots' CableConstraint.
///
/// Sign convention (SOFA's): the displacement is the cable's shortening,
///   δ(x) = L₀ − L(x),   L(x) = Σ_segments ‖q_{j+1}(x) − q_j(x)‖,
/// so δ > 0 when the cable is pulled in. λ is the tension (mN): the force on the body is Hᵀ λ with
/// H = ∂δ/∂x = −∂L/∂x, which for λ > 0 pulls consecutive points toward each other (shortening the cable,
/// increasing δ: W_aa > 0). "Pull only" is force_min = 0; "max positive displacement 12" is
/// displacement_max = 12 mm: the cable is pulled in by at most 12 mm.
///
/// A segment shorter than 1e-12 mm at x contributes no row entries (its direction is undefined; its length
/// term is 0 and does not vary to first order in any direction that keeps it degenerate).

#include <optional>
#include <vector>

#include "core/actuator_limits.hpp"
#include "core/constraint_rows.hpp"
#include "core/mesh.hpp"

namespace softinv {

class CableActuator {
 public:
  /// @param[in] points       (P) the cable's points in order from the pulled end; BodyPoints of bodies
  ///                         with DoFs (embedded or nodes); P ≥ 1 with a pull point, P ≥ 2 without
  /// @param[in] pull_point   fixed point (world, mm) before points[0], where the cable leaves the robot
  /// @param[in] rest_length  L₀ > 0, mm
  /// @param[in] limits       bounds on the tension λ (mN) and the shortening δ (mm)
  CableActuator(std::vector<BodyPoint> points, std::optional<Vec3> pull_point, double rest_length,
                const ActuatorLimits& limits);

  /// Cable length L(x), mm.
  [[nodiscard]] double length(const std::vector<Eigen::VectorXd>& x) const;
  /// Displacement δ(x) = L₀ − L(x), mm.
  [[nodiscard]] double value(const std::vector<Eigen::VectorXd>& x) const { return rest_length_ - length(x); }
  /// Appends one row: δ_free = value(x), H = ∂δ/∂x at x.
  void add_rows(const std::vector<Eigen::VectorXd>& x, ConstraintRows& rows) const;

  [[nodiscard]] const std::vector<BodyPoint>& points() const { return points_; }
  [[nodiscard]] const std::optional<Vec3>& pull_point() const { return pull_point_; }
  [[nodiscard]] double rest_length() const { return rest_length_; }
  [[nodiscard]] const ActuatorLimits& limits() const { return limits_; }
  void set_limits(const ActuatorLimits& limits);

 private:
  /// The points' positions at x, the pull point first when there is one.
  [[nodiscard]] std::vector<Vec3> polyline(const std::vector<Eigen::VectorXd>& x) const;

  std::vector<BodyPoint> points_;
  std::optional<Vec3> pull_point_;
  double rest_length_;
  ActuatorLimits limits_;
};

/// A cable through `points` (world positions at rest, mm), each embedded in a tet of `mesh` (throws
/// InvalidArgument naming the point's index and position when one lies outside the mesh); its rest length
/// is its length at the mesh's rest positions.
/// @param[in] mesh        rest mesh of `body`
/// @param[in] points      (P) points in order from the pulled end
/// @param[in] pull_point  optional fixed point before points[0], mm
/// @param[in] max_outside  points up to this far outside the mesh are embedded in their nearest tet
///                         (embed_point), mm; 0: every point must lie inside
CableActuator make_cable(const TetMesh& mesh, int body, const std::vector<Vec3>& points,
                         const std::optional<Vec3>& pull_point, const ActuatorLimits& limits,
                         double max_outside = 0.0);

/// The trunk's 8 published cables (shared/meshes/README.md), long ones first: cable k ∈ 0..3 is the route of
/// k = 0 turned by k·90° about +z. Route 0: fixed pull point (0, 10, 0) on the (fixed) base, then pairs
/// (0, 10, 21) + 17.5 j d and (0, 10, 27) + 17.5 j d, d = (0, 2 − 10, 195)/‖·‖: j = 0..9 for a long cable
/// (20 points, displacement_max 70), j = 0..4 for a short one, of which the first 9 points (displacement_max
/// 40). All: pull only (force_min 0), max displacement change 1 mm per step.
/// On the coarse reference trunk.vtk several route points lie outside every tet, by up to 0.8 mm (measured:
/// 0.75 mm is not enough); points within max_outside are embedded in their nearest tet with extrapolated
/// weights, as SOFA's BarycentricMapping maps them. On the generated trunk every point lies inside.
std::vector<CableActuator> trunk_cables(const TetMesh& mesh, int body = 0, double max_outside = 1.0);

/// The wheel's 4 published cables: straight segments at z = 5 between (16, 0)–(−16, 0), (0, 16)–(0, −16),
/// (11, 11)–(−11, −11), (11, −11)–(−11, 11), both ends embedded (no pull point); pull only, displacement_max
/// 12 mm, max displacement change 1.5 mm per step.
std::vector<CableActuator> wheel_cables(const TetMesh& mesh, int body = 0);

}  // namespace softinv
