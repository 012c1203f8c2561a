#pragma once
/// @file spherical.hpp
/// The spherical robot of the paper (section IV-A, Fig. 4 and 7): an icosahedral soft body with a central
/// cavity, its 20 outer cells of controllable stiffness (StiffnessActuator per region) and the cavity's
/// pressure (PressureActuator), resting on a face on a ground plane with sticking contacts. The controlled
/// points are the barycentre and two surface nodes; their targets follow a rigid sphere that rolls without
/// slipping toward a goal on the ground, so the body is asked to roll over its edges.
///
/// Frame: the generated body (generate_icosahedral_body, centred at the origin) is turned so that one outer
/// face lies flat under it; the ground's normal is +z and gravity 9810 mm/s² points along −z. The rolling
/// direction d (horizontal) goes from a vertex of that face through its centroid, perpendicular to the
/// opposite edge: the first roll is over that edge, at the face's inradius (0.19 R) ahead of the centroid.
///
/// What rolls it (measured on the default scenario, see the report): neither actuator alone. With the
/// pressure held at 0, softening the front cells to E0/10 only lets the body sag under its weight (≈ 1 kPa
/// of stress on the bottom face): the barycentre advances 2.3 mm, short of the edge 12.1 mm ahead. With the
/// moduli fixed, the QP leaves the pressure at 0 (a uniform body inflates symmetrically and its barycentre
/// does not move forward). Together, the cavity pressure (up to 20 kPa, far above the weight's stress)
/// swells the softened cells more than the stiffened ones, which tips the body over the edge. The tipping
/// is a fall and the outcome is sensitive: with E0 = 200 kPa, ε = 1e-3 and a 5 mm clamp, or ε = 0.3 or 1
/// and a 2 mm clamp, the QP switched both actuators bang-bang and the body leapt off the ground and rolled
/// away; with E0 = 100 kPa and a 2 mm clamp, ε = 0.03 … 0.3 rolls it onto the next face (0.03 slowly).

#include <vector>

#include "core/mesh.hpp"
#include "robots/robot.hpp"

namespace softinv::robots {

/// The spherical robot's material, limits, contacts and scenario (dt = 0.01 s).
struct SphericalScenario {
  int settle_steps = 20;        ///< targets held at rest while the body settles on the ground
  int roll_steps = 150;         ///< the targets roll toward the goal over these steps
  int hold_steps = 80;          ///< targets held at the goal (the fall onto the next face ends slowly)
  /// mm along d from the rest barycentre; ≤ 0: one roll over the first edge, to the next face (the distance
  /// between the two faces' centroids, twice the face inradius: 24.3 mm at R = 40)
  double goal_distance = 0.0;
  double young = 100.0;         ///< initial E of every cell, kPa
  double poisson = 0.4;
  double young_ratio = 10.0;    ///< each cell's E stays in [young / ratio, young · ratio]
  double max_relative_change = 0.2;  ///< |ΔE| ≤ 0.2 E per step
  double max_pressure = 20.0;   ///< cavity pressure in [0, max_pressure], kPa
  double total_mass = 0.1;      ///< kg
  double rayleigh_mass = 0.1;   ///< α_m, 1/s
  double rayleigh_stiffness = 0.1;   ///< α_k, s
  int candidate_count = 180;         ///< collision candidates: this many outer-surface nodes, spread out (spread_nodes)
  double alarm_distance = 0.5;       ///< mm
  double energy_weight = 0.1;        ///< ε (scaled by ‖Q‖∞ / ‖Waa‖∞); see the report on its range
  double max_target_shift = 2.0;     ///< effector target clamp per step, mm

  [[nodiscard]] int total_steps() const { return settle_steps + roll_steps + hold_steps; }
  /// Fraction of the goal distance rolled by the target sphere at `step` (1-based): 0, then linear, then 1.
  [[nodiscard]] double progress_at(int step) const;
};

/// Farthest-point sampling: `count` of `nodes`, starting from the first, each next one the node farthest
/// from those already chosen (ties: the first in `nodes`). All of `nodes` when count ≥ their number.
/// @param[in] V      (#V × 3) positions, mm
/// @param[in] nodes  candidate node indices (rows of V)
/// @param[in] count  ≥ 1, else InvalidArgument
/// @return  the chosen nodes, sorted
std::vector<Index> spread_nodes(const Eigen::MatrixX3d& V, const std::vector<Index>& nodes, int count);

/// Position of a point p attached to a rigid sphere of radius r whose centre moved from c0 by s along the
/// ground direction d without slipping on the ground of normal n: c0 + s d + R (p0 − c0), R the rotation
/// by s / r about n × d. @param[in] d, n unit and orthogonal; r > 0
Vec3 rolled_point(const Vec3& p0, const Vec3& c0, const Vec3& d, const Vec3& n, double r, double s);

/// The spherical robot. Measures: plane_depth_max (mm, the deepest node below the floor over
/// all steps, core/collision_plane.hpp depth_below_plane; measured 2.66 mm: not investigated);
/// rolled_distance (the barycentre's advance along d from rest after the last step, mm), final_error
/// (‖barycentre − goal‖ after the last step, mm), max_advance, contact counts (mean and max; contact
/// variables = 3 × contacts), unsolved_steps, and the final pressure and moduli range.
class SphericalRobot final : public Robot {
 public:
  /// @param[in] options   size (> 0, finite); options.mesh is not supported (the cells need the generator's
  ///                      region ids and cavity): a non-empty mesh throws InvalidArgument
  /// @param[in] scenario  material, limits, contacts and target trajectory
  explicit SphericalRobot(const RobotOptions& options, const SphericalScenario& scenario = {});

  [[nodiscard]] std::string name() const override { return "spherical"; }
  [[nodiscard]] int default_steps() const override { return scenario_.total_steps(); }
  void update_targets(int step, double time) override;
  void observe(const StepRecord& record) override;
  [[nodiscard]] nlohmann::json measures() const override;
  [[nodiscard]] std::vector<std::string> body_names() const override { return {"icosahedron"}; }

  /// Horizontal rolling direction d (unit).
  [[nodiscard]] const Vec3& direction() const { return direction_; }
  /// The barycentre's goal: rest barycentre + goal_distance · d, mm.
  [[nodiscard]] Vec3 goal() const { return rest_barycentre_ + goal_distance_ * direction_; }
  /// The goal's distance from the rest barycentre along d, mm.
  [[nodiscard]] double goal_distance() const { return goal_distance_; }
  [[nodiscard]] const Vec3& rest_barycentre() const { return rest_barycentre_; }

 private:
  SphericalScenario scenario_;
  Vec3 direction_ = Vec3::UnitX();
  Vec3 rest_barycentre_ = Vec3::Zero();
  double rolling_radius_ = 0.0;  // barycentre height at rest, mm
  double goal_distance_ = 0.0;   // mm
  std::vector<Vec3> rest_points_;  // rest positions of the effectors, mm
  // measures
  int steps_ = 0;
  double advance_ = 0.0, max_advance_ = 0.0, final_error_ = 0.0;
  Index contacts_sum_ = 0, contacts_max_ = 0;
  int unsolved_steps_ = 0;
  double pressure_ = 0.0, young_min_ = 0.0, young_max_ = 0.0;
  /// mm, the deepest node below the ground plane over all steps (depth_below_plane)
  double plane_depth_max_ = 0.0;
};

}  // namespace softinv::robots
