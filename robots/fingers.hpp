#pragma once
/// @file fingers.hpp
/// The fingers robot of the paper (section IV, Fig. 11): a soft bar with no fixed node, held against gravity
/// and shaped by three rigid 3-DoF fingertips. Each fingertip is a RigidPointBody whose position is the
/// actuation (one RigidForceActuator per axis) and which carries a sphere contacting the bar's surface; the
/// contacts stick (no sliding), so the QPCC must use the contact forces to keep the bar from falling.
///
/// Geometry: the bar lies along x (bar.vtk: 180 long, a 35 × 35 section turned by 45° about x; or a
/// generated box of the same size); gravity 9810 mm/s² along +x, as the published scene. The fingertips
/// pinch the bar across its section in a three-point-bending layout: two on one long face (at a quarter and
/// three quarters of the length), one on the opposite face at mid-length. Three controlled points on the
/// surface (a long face no finger touches; near both ends and at the middle) get targets that bend the bar
/// into an arc across those faces and straighten it back.
///
/// Published settings kept: E = 600 kPa, ν = 0.45, mass 0.1 kg, dt = 0.01 s, contact distance 1 mm, alarm
/// 6 mm, Σ λn ≥ 20 mN, sticking contacts (the QPCC has no friction cone, so the published friction
/// coefficient 3 plays no part). Changed: the energy weight, 3e-6 unscaled instead of 1e-3 scaled (see
/// fingers.cpp: with ours the published value drops a finger or stops the bend). Contacts: each fingertip's
/// local minimum of the distance plus the bar's surface nodes within 2 mm of the sphere (its contact patch,
/// SphereObstacle::patch_distance): 13.0 contact variables on average, the paper's 12.

#include <limits>
#include <memory>
#include <vector>

#include "core/collision_surface.hpp"
#include "core/deformable_body.hpp"
#include "core/mesh.hpp"
#include "robots/robot.hpp"

namespace softinv::robots {

/// The bar: generate_mesh_scaled(BoxParams{}, options.size) (445 nodes at size 1 within 15 %), or the mesh
/// file options.mesh (e.g. shared/meshes/bar.vtk). Throws InvalidArgument on size ≤ 0 or a mesh that is not
/// a bar along x (its x extent must be the largest of the three).
TetMesh bar_mesh(const RobotOptions& options);

/// The published bar body: corotational, E = 600 kPa, ν = 0.45 (set at construction), uniform total mass
/// 0.1 kg, gravity (9810, 0, 0) mm/s², no Rayleigh damping (the published scene gives none).
BodySettings bar_body_settings();

/// The fingers robot's default scenario, times in steps of dt = 0.01 s.
struct FingersScenario {
  int settle_steps = 20;         ///< targets held at the rest positions while the grasp settles
  int bend_steps = 60;           ///< the targets move to the arc over these steps
  int hold_steps = 20;           ///< targets held on the arc
  int straighten_steps = 60;     ///< the targets move back to the straight bar
  int final_steps = 20;          ///< targets held at the end
  double end_shift = 4.0;        ///< the end points' target shift along +bend_normal() on the arc, mm
  double middle_shift = 2.0;     ///< the middle point's along −bend_normal(), mm
  double sphere_radius = 5.0;    ///< fingertip radius, mm
  double fingertip_mass = 0.01;  ///< kg
  double max_force = 20000.0;    ///< |fingertip force| per axis, mN
  double travel = 20.0;          ///< each fingertip coordinate stays within ± this of its start, mm
  double max_step = 0.5;         ///< change of a fingertip coordinate per step, mm
  double drop_band = 10.0;       ///< the bar is dropped once its barycentre leaves this band along gravity, mm

  [[nodiscard]] int total_steps() const {
    return settle_steps + bend_steps + hold_steps + straighten_steps + final_steps;
  }
  /// Fraction of the arc at `step` (1-based): 0 straight, 1 fully bent.
  [[nodiscard]] double bend_at(int step) const;
};

/// The bar in the fingertips' grasp. Measures: bar_dropped (the barycentre left the band of ± drop_band
/// mm along gravity around its rest position), max_drift (that distance's largest value, mm),
/// tracking_error_mean and tracking_error_max (‖p − t‖ of the controlled points over all steps, mm),
/// final_error, contact counts (mean and max; contact variables = 3 × contacts), sticking contacts (mean),
/// the count of steps whose QPCC was not solved, the largest fingertip force, mN, and fingertip_clearance_min
/// (mm, the smallest distance between a fingertip sphere and the bar's surface over all steps, negative when
/// a sphere went into the bar; null when no sphere came within 3 radii). Measured 0.83 mm: the contact
/// distance of 1 mm is kept to 0.17 mm.
class FingersRobot final : public Robot {
 public:
  /// @param[in] options   size and mesh (RobotOptions::slope_deg is unused)
  /// @param[in] scenario  the target trajectory, fingertip and actuator settings
  explicit FingersRobot(const RobotOptions& options, const FingersScenario& scenario = {});

  [[nodiscard]] std::string name() const override { return "fingers"; }
  [[nodiscard]] int default_steps() const override { return scenario_.total_steps(); }
  void update_targets(int step, double time) override;
  void observe(const StepRecord& record) override;
  [[nodiscard]] nlohmann::json measures() const override;
  [[nodiscard]] std::vector<std::string> body_names() const override { return {"bar"}; }

  /// Unit normal of the face the single finger touches (outward); the pair touches the opposite face.
  [[nodiscard]] const Vec3& bend_normal() const { return normal_; }
  /// Barycentre of the bar at rest, mm.
  [[nodiscard]] const Vec3& rest_barycentre() const { return rest_barycentre_; }

 private:
  FingersScenario scenario_;
  Vec3 normal_ = Vec3::UnitY();
  Vec3 rest_barycentre_ = Vec3::Zero();
  std::vector<Vec3> rest_points_;  // controlled points at rest
  std::vector<double> shifts_;     // their target shift along normal_ when fully bent, mm
  // measures
  int steps_ = 0;
  double max_drift_ = 0.0;
  double error_sum_ = 0.0, error_max_ = 0.0, final_error_ = 0.0;
  Index error_count_ = 0;
  Index contacts_sum_ = 0, contacts_max_ = 0, sticking_sum_ = 0;
  int unsolved_steps_ = 0;
  double max_force_ = 0.0;
  // the fingertips' smallest clearance from the bar (core/surface_signed_distance.hpp; < 0: into it), mm,
  // searched to 3 radii (beyond: the initial 2 r)
  std::unique_ptr<CollisionSurface> bar_surface_;
  double fingertip_clearance_min_ = std::numeric_limits<double>::infinity();
};

}  // namespace softinv::robots
