#pragma once
/// @file circular.hpp
/// The circular robot of the paper (section IV, Fig. 6): a soft ring driven by 4 cables, resting on a slope
/// with sticking contacts; moving the target of its barycentre along the slope makes it roll up the slope
/// and back down. Also the ring's pieces shared with the contact-free `wheel` tutorial (robots/wheel.cpp).
///
/// Geometry: the ring lies in the x–y plane, axis +z, z ∈ [0, thickness]; gravity 9180 mm/s² along −y (the
/// published value). The slope is the plane whose normal is +y turned by slope_deg about +z: it rises along
///   u = (cos θ, sin θ, 0)   (uphill, toward +x),
/// and the ring initially touches it with its lowest node.

#include <vector>

#include "core/deformable_body.hpp"
#include "core/mesh.hpp"
#include "robots/robot.hpp"

namespace softinv::robots {

/// The ring: generate_mesh_scaled(RingParams{}, options.size) (746 nodes at size 1 within 15 %), or the
/// mesh file options.mesh (e.g. shared/meshes/wheel.vtk). Throws InvalidArgument on size ≤ 0 or a mesh
/// that is not a ring about the z axis (no node farther than 1 mm from the axis).
TetMesh ring_mesh(const RobotOptions& options);

/// The published wheel body: corotational, E = 500 kPa, ν = 0.3 (set at construction), uniform total mass
/// 0.042 kg, Rayleigh mass and stiffness 0.015 each, gravity (0, −9180, 0) mm/s².
BodySettings ring_body_settings();

/// Collision candidates on the ring's outer cylinder, as coarse as the published scene's collision surface
/// (wheel_collision.stl: 22 points around the rim): for each of `sectors` equally spaced angles and each of
/// `levels` evenly spaced heights z_min … z_max, the outer-surface node nearest (in mm along the surface) to
/// that angle and height. Sorted, unique.
/// @param[in] mesh     the ring, axis z
/// @param[in] sectors  number of angles around the rim, ≥ 3
/// @param[in] levels   number of heights, ≥ 2 (2: the rim's two edge circles)
std::vector<Index> ring_contact_nodes(const TetMesh& mesh, int sectors, int levels);

/// The circular robot's default scenario, times in steps of dt = 0.01 s.
struct CircularScenario {
  int settle_steps = 20;        ///< target held at the rest barycentre while the ring settles on the slope
  int ramp_up_steps = 150;      ///< the target moves uphill by `up_distance` over these steps
  double up_distance = 40.0;    ///< mm along u
  int hold_steps = 20;          ///< target held at the top
  int ramp_down_steps = 100;    ///< the target moves back down by `down_distance` over these steps
  double down_distance = 20.0;  ///< mm along −u
  int final_steps = 30;         ///< target held at the end
  /// Collision candidates (ring_contact_nodes): `collision_sectors` angles × `collision_levels` heights.
  /// 18 × 2 (every 20° on both rim edges) rolls and gives the paper's contact count. SOFA's collision surface
  /// has 22 angles; with 22 the flattened ring rests on two angles nearly always (4 contacts, 12 variables);
  /// with 16 the 22.5° polygon is too coarse for the cables to tip it over an edge (it stays on a face).
  int collision_sectors = 18;
  int collision_levels = 2;
  double alarm_distance = 0.1;  ///< proximity alarm distance at the step's start, mm
  /// ε, scaled by ‖Q‖∞ / ‖Waa‖∞ each step. The published 2 is for the reference's scaling, which divides by
  /// the norm of the whole actuator-and-contact block of W (SoftRobots.Inverse, actuatorsOnly = false);
  /// ours divides by the actuator block only, so 2 here regularises far more: the ring then only slows
  /// its roll down the slope. 0.02 tracks the target (see the test and the report).
  double energy_weight = 0.02;

  [[nodiscard]] int total_steps() const {
    return settle_steps + ramp_up_steps + hold_steps + ramp_down_steps + final_steps;
  }
  /// Target shift along u at `step` (1-based), mm.
  [[nodiscard]] double shift_at(int step) const;
};

/// The ring on the slope. Measures: plane_depth_max (mm, the deepest node below the slope over
/// all steps, core/collision_plane.hpp depth_below_plane; measured 1.95 mm, not investigated; one likely
/// cause: the 0.1 mm alarm is tested at the step's start, so a node that reaches the slope within a step is
/// constrained only from the next); rolled_distance (the barycentre's largest advance along u from its rest
/// position, mm: the target moves uphill first), rolled_turns (that advance over the outer circumference),
/// final_error (‖barycentre − target‖ in the x–y plane after the last step, mm), contact counts (mean and
/// max contacts; contact variables = 3 × contacts) and the count of steps whose QPCC was not solved.
class CircularRobot final : public Robot {
 public:
  /// @param[in] options   size, mesh and slope_deg (finite, in (−45, 45) degrees)
  /// @param[in] scenario  the target trajectory
  explicit CircularRobot(const RobotOptions& options, const CircularScenario& scenario = {});

  [[nodiscard]] std::string name() const override { return "circular"; }
  [[nodiscard]] int default_steps() const override { return scenario_.total_steps(); }
  void update_targets(int step, double time) override;
  void observe(const StepRecord& record) override;
  [[nodiscard]] nlohmann::json measures() const override;
  [[nodiscard]] std::vector<std::string> body_names() const override { return {"ring"}; }

  /// Uphill unit direction u along the slope.
  [[nodiscard]] const Vec3& uphill() const { return uphill_; }
  /// Barycentre at rest (before any step), mm.
  [[nodiscard]] const Vec3& rest_barycentre() const { return rest_barycentre_; }

 private:
  CircularScenario scenario_;
  Vec3 uphill_ = Vec3::UnitX();
  Vec3 rest_barycentre_ = Vec3::Zero();
  double outer_radius_ = 0.0;
  // measures
  int steps_ = 0;
  double rolled_ = 0.0;
  double final_error_ = 0.0;
  double final_advance_ = 0.0;
  Index contacts_sum_ = 0, contacts_max_ = 0;
  int unsolved_steps_ = 0;
  double max_tension_ = 0.0;
  /// mm, the deepest node below the ground plane over all steps (depth_below_plane)
  double plane_depth_max_ = 0.0;
};

}  // namespace softinv::robots
