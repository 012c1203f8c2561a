#pragma once
/// @file trunk_cup.hpp
/// The trunk-cup robot of the paper (section IV, Fig. 8 and 10, Table I): a cable-driven trunk holds a
/// deformable cup against gravity through mesh-against-mesh sticking contacts and re-orients it; and the
/// trunk pieces shared with the contact-free `trunk` tutorial (robots/trunk.cpp).
///
/// Geometry. The trunk lies along +z (base z = 0, tip z ≈ 195), its base box [−20, 20]² × [0, 20] fixed;
/// gravity 9810 mm/s² along −y. The cup (generate_cup, axis +z, bottom at z ∈ [0, bottom]) is turned by 180°
/// about y so that its opening faces the base, and slid over the trunk's distal part: its bottom's inner face
/// `tip_clearance` mm beyond the trunk's tip, its axis parallel to the trunk's and lowered until the inner
/// wall (less a 0.15 mm margin) touches the highest trunk node under it. The cup thus hangs on the trunk as a
/// ring on a finger, within the alarm distance from the first step, with its barycentre below the supporting
/// line (a stable set-up; resting it on top of the trunk is not: nothing resists its roll about the contact
/// line).
///
/// Control: 4 controlled points on the cup (nodes nearest to the bottom's outer centre and to three points
/// of its rim); the trunk's 8 published cables; Σ λn ≥ min_total_normal_force keeps the grasp.
///
/// Contacts: the cup's surface nodes against the trunk's surface triangles. At size ≤ 1 every surface node is
/// a candidate; on a refined cup (size > 1) a 3 mm Poisson-disk sample of them
/// (RobotOptions::contact_spacing, core/point_subsampling.hpp), the paper's contact resolution, so that the
/// contact variables stay near the paper's while the DoFs grow (--contact-spacing 0 keeps every node).
///
/// Target trajectory (Table I's "target"). Settle phase (settle_steps): the targets are the cup's rest
/// positions, which the loaded trunk cannot hold (the cables only shorten the trunk: lifting the cup against
/// gravity also pulls it 2-5 mm back toward the base, and the cup swings onto its support line); ε =
/// energy_weight keeps the QP gentle while it does (smaller ε through the settle throws the cup off: measured
/// 1e-4 and 3e-3 both lose it). At the end of the settle phase (steady by step 40: settling 45 or 75 steps
/// gives the same trajectory) the targets, the reference barycentre and axis are re-anchored to the held
/// pose (anchor_after_settle), and the trajectory re-orients the cup from there, as the paper's Fig. 8 and 10
/// start from a grasp: the rest positions turned by a pitch θ(t) about the x-parallel axis through the
/// trunk's axis at the cup's barycentre (0 → tilt_deg → 0), with ε = tracking_energy_weight. The measures
/// com_error_* and orientation_error_* are over this trajectory (the steps after the settle phase); the
/// settle phase's own errors (against the unreachable rest pose) are settle_com_error_mean and
/// settle_orientation_error_mean_deg. The default tilt lowers the cup's bottom (tilt_deg < 0): lifting it
/// by 10° (tilt_deg = +10) leaves the top short cable slack at about 6°, beyond which the pull-only cables
/// cannot pitch the loaded tip (measured: com 0.90 mm, orientation 1.97°; +7°: 0.49 mm, 0.76°).
///
/// With the shared tutorial trunk (`--mesh ../shared/meshes/trunk.vtk`) this scenario drops the cup
/// (2026-12-16: com error 35 mm, 12 of 215 steps infeasible): the cup hangs on a single node near its
/// opening, the trunk sags under it (tip 26 mm down in the first 6 steps) faster than the cables (≤ 1 mm a
/// step) take the load. Tried and left out: pitching the cup onto two supports (the trunk's upper hull)
/// dropped it too, and made the generated trunk's Table I worse (com 0.93 mm against 0.55).
/// Why (2026-12-21): the shared trunk is far softer in bending than the generated one. Its static
/// equilibrium under its own weight (solve_static, cables slack) has its lowest node at y = −154 mm, the tip
/// hanging down, against −35 mm for the generated trunk. From the straight rest shape both bodies fall at g
/// together for the first 7 steps, so the cup's only alarm contact opens in the free motion (δn = +0.47 mm
/// at step 1: the minimum normal force is infeasible) and no contact closes until the cup has fallen 25 mm.
/// Also tried and left out: gravity ramped from 0 over 20 or 40 steps (the cables do not lift the trunk
/// while no contact couples them to the cup's targets), a tip effector on the trunk (weights 1 and 0.3: com
/// error 18 and 7 mm, dropped), and starting from that static equilibrium (the cup is held, com 1.80 mm,
/// but threaded on a trunk that hangs down through it; on the generated trunk it jolts the cup 6 mm
/// sideways in the first steps).

/// The wrap grasp (`trunk-cup-wrap`, TrunkCupScenario::cradle(); 2026-12-25). The trunk wraps around the cup
/// and holds it against gravity, as in the paper's Fig. 8; neither the tutorial trunk nor our generated copy
/// can (robots/experiments/README.md: a constant-tension cable curls their tapered tips tightest, touching a
/// cylinder at 2 nodes), so this grasp uses a gripper trunk of our design (robots/gripper_trunk.hpp: longer,
/// uniform, deeper notches, parallel cables). The pre-grasp (robots/trunk_wrap.hpp) pulls its +y long cable
/// at wrap_tension; the cup, lying along x, is put at the centre of the free curl's fitted circle, and the
/// trunk is wrapped around its wall (a static solve against a penalty cylinder). The scenario then starts
/// from that shape with the two +y cables held within wrap_hold of their wrapped shortening, and runs the
/// default's phases, the pitch turning the cup about y (its axis swings in the horizontal plane). Measured
/// (2026-12-25, cpu, 215 steps): held, centre of mass 0.82 ± 0.41 mm, but orientation 3.78 ± 2.28° (largest
/// 7.5° for the 10° tilt): the curl follows the tilt only in part (paper/README.md). gpu-multifrontal and
/// gpu-cudss on the H100 give the same (0.81 and 0.80 mm, 3.78 and 3.80°; W 0.85 and 1.37 ms against cpu's
/// 2.08 on that host). A curl moved out on a long stem turns the cup, but holds it only at one setting
/// (robots/experiments/README.md).
/// **Not a valid grasp** (found 2026-12-25, twenty-fourth session, with the penetration measures): the curl's
/// fitted centre puts the cup over the gripper's solid stem next to the fixed base, and at the start 71 of
/// the cup's surface nodes are inside the trunk, 6.2 mm deep at most (the penalty cylinder cannot push the
/// fixed nodes out of the way). During the run up to 129 nodes are inside, 10.0 mm deep. SOFA's proximity
/// method (contacts within the 0.6 mm alarm distance) never sees them, and the cup is held by the overlap.
/// With those nodes made contacts (`--penetration-depth 5`) the trunk throws the cup out and drops it; so
/// does every long-stem variant, which starts clear (0.4 mm) but sinks 10 mm in. The numbers above are those
/// of the overlapping run; the scenario stays as a benchmark of the backends and the QPCC at the paper's
/// trunk-and-cup size, not as a grasp.

#include <memory>
#include <vector>

#include "core/collision_surface.hpp"
#include "core/deformable_body.hpp"
#include "core/mesh.hpp"
#include "core/surface_signed_distance.hpp"
#include "robots/robot.hpp"

namespace softinv::robots {

/// The trunk: generate_mesh_scaled(TrunkParams{}, options.size) (709 nodes at size 1 within 15 %), or the
/// mesh file options.mesh (e.g. shared/meshes/trunk.vtk). Throws InvalidArgument on a size ≤ 0 or a mesh
/// that does not reach z ≥ 100 mm (not a trunk along +z).
TetMesh trunk_mesh(const RobotOptions& options);

/// The published trunk body: corotational, E = 450 kPa, ν = 0.45 (set at construction, trunk_young /
/// trunk_poisson), uniform total mass 0.042 kg, Rayleigh mass and stiffness 0.1 each, gravity (0, −9810, 0).
BodySettings trunk_body_settings();
inline constexpr double trunk_young = 450.0;  ///< kPa
inline constexpr double trunk_poisson = 0.45;

/// The published fixed base: nodes in the box [−20, 20] × [−20, 20] × [0, 20] mm. Throws MeshError when
/// the box holds no node.
std::vector<Index> trunk_base_nodes(const TetMesh& mesh);

/// How the trunk holds the cup.
enum class TrunkCupGrasp {
  Hang,    ///< `trunk-cup`: the cup, upside down, hangs on the trunk's distal part as a ring on a finger
  Cradle,  ///< `trunk-cup-wrap`: the gripper trunk (robots/gripper_trunk.hpp) curls up around the cup lying
           ///< across it
};

/// The trunk-cup default scenario, times in steps of dt = 0.01 s.
struct TrunkCupScenario {
  TrunkCupGrasp grasp = TrunkCupGrasp::Hang;
  /// The target's pitch turns the cup about this axis (unit) through pivot_ (Hang: the x-parallel axis
  /// through the trunk's axis at the cup's barycentre; Cradle: through the barycentre).
  Vec3 tilt_axis = Vec3::UnitX();
  // Cradle only (robots/trunk_wrap.hpp): the pre-grasp pulls the +y long cable at wrap_tension; the circle
  // fit of the free curl beyond rest z = wrap_from_z places the cup; the two +y cables may then give at most
  // wrap_hold mm of their wrapped shortening, so that the curl stays closed (the 4 controlled points on the
  // cup do not see the squeeze, and the QP would otherwise trade it away).
  double wrap_tension = 5000.0;  ///< mN
  double wrap_from_z = 60.0;     ///< mm
  double wrap_hold = 0.5;        ///< mm
  int settle_steps = 45;       ///< targets at the cup's rest pose while the trunk takes the load
  int tilt_steps = 60;         ///< the pitch goes 0 → tilt_deg over these steps (smooth ramp)
  int hold_steps = 20;         ///< held at tilt_deg
  int back_steps = 60;         ///< tilt_deg → 0
  int final_steps = 30;        ///< held at 0
  double tilt_deg = -10.0;     ///< largest pitch of the cup, degrees (+: the cup's bottom goes up)
  double tip_clearance = 1.0;  ///< mm between the trunk's tip and the cup's inner bottom face
  double alarm_distance = 0.6;     ///< proximity alarm, mm (1: 37 contacts, 0.6: 28, the paper's 27; below, contacts flicker)
  double contact_distance = 0.0;   ///< mm
  bool trunk_nodes_against_cup = false;  ///< also the trunk's distal surface nodes against the cup's triangles
  bool detect_at_step_start = false;    ///< ContactDetection::StepStart (else FreePositions)
  double min_normal_force = 100.0; ///< Σ λn ≥ this, mN (the cup weighs 98 mN)
  double energy_weight = 1e-3;     ///< ε of the settle phase, scaled by ‖Q‖∞ / ‖Waa‖∞ (the published 0.1 assumes SOFA's scaling by the whole W: here it lets the trunk sag)
  /// ε after the settle phase (scaled as energy_weight): the seated cup follows its targets to within ε's
  /// steady sag (measured com error 1e-3: 3.0 mm, 1e-4: 1.0 mm, 3e-5: 0.55 mm, 1e-5: 0.86 mm, 3e-6: 0.86 mm)
  double tracking_energy_weight = 3e-5;
  double drop_band = 10.0;         ///< mm: the cup is dropped once its barycentre is this far below its target
  bool anchor_after_settle = true; ///< targets re-anchored to the held pose at the end of the settle phase (else the rest pose throughout)

  [[nodiscard]] int total_steps() const { return settle_steps + tilt_steps + hold_steps + back_steps + final_steps; }
  /// Target pitch at `step` (1-based), radians.
  [[nodiscard]] double pitch_at(int step) const;

  /// The wrap grasp's scenario: Cradle, tilt about y (the cup's axis, along x, turns in the horizontal
  /// plane), contacts detected at the step's start (the free motion carries no cable tension and uncurls the
  /// trunk away from the cup), everything else as the default.
  [[nodiscard]] static TrunkCupScenario cradle();
};

/// The angle (degrees, in [0, 180]) between the projections of a and b onto the plane normal to n: Table I's
/// orientation error "calculated on the plan of the greater displacement", where n is the axis the target
/// turns about (the target's axis sweeps the plane normal to it). 90 where either projection is zero (an
/// axis along n has no direction in that plane).
/// @param[in] a, b  (3) axes, any length > 0
/// @param[in] n  (3) the plane's normal, any length > 0
double in_plane_angle_deg(const Vec3& a, const Vec3& b, const Vec3& n);

/// The cup (chosen, the paper gives none): E = 1000 kPa, ν = 0.3, total mass 0.01 kg, Rayleigh 0.1 each,
/// the trunk's gravity; generate_mesh_scaled(CupParams{}, size) (1255 nodes at size 1 within 15 %).
/// Measures: cup_dropped, com_error_mean / _std / _max (‖cup barycentre − its target‖, mm),
/// orientation_error_mean_deg / _std_deg / _max_deg (angle between the cup's axis, bottom-barycentre minus
/// rim-barycentre, and the target's, in 3-D), orientation_error_plane_mean_deg / _std_deg / _max_deg (Table
/// I's definition: the same axes projected onto the plane the target's axis sweeps, in_plane_angle_deg), all
/// over the trajectory after the settle phase (trajectory_steps);
/// settle_com_error_mean and settle_orientation_error_mean_deg over the settle phase; contact counts over all
/// steps (contact variables = 3 × contacts), mean sticking contacts, unsolved steps and the largest cable
/// shortening; penetration_depth_mean / _max (mm, each step's deepest cup surface node inside the trunk,
/// searched to kPenetrationSearch = 11 mm, the gripper's radius) and penetrating_nodes_max: a contact model
/// that loses nodes shows here; initial_penetration_depth and initial_penetrating_nodes at the start;
/// trunk_penetration_depth_mean / _max and trunk_penetrating_nodes_max the same for the trunk's surface nodes
/// inside the cup, which the one-way contacts (the cup's nodes against the trunk's triangles) do not test.

class TrunkCupRobot final : public Robot {
 public:
  explicit TrunkCupRobot(const RobotOptions& options, const TrunkCupScenario& scenario = {});

  [[nodiscard]] std::string name() const override {
    return scenario_.grasp == TrunkCupGrasp::Cradle ? "trunk-cup-wrap" : "trunk-cup";
  }
  [[nodiscard]] int default_steps() const override { return scenario_.total_steps(); }
  void update_targets(int step, double time) override;
  void observe(const StepRecord& record) override;
  [[nodiscard]] nlohmann::json measures() const override;
  [[nodiscard]] std::vector<std::string> body_names() const override { return {"trunk", "cup"}; }

  /// The cup's barycentre and axis (unit, bottom minus rim) at its current positions.
  [[nodiscard]] Vec3 cup_barycentre() const;
  [[nodiscard]] Vec3 cup_axis() const;

 private:
  /// Rotation by `pitch` (rad) about the x-parallel axis through pivot_.
  [[nodiscard]] Vec3 rotated(const Vec3& p, double pitch) const;
  void place_cup(TetMesh& cup, const TetMesh& trunk) const;
  /// Cradle: wraps the trunk (its x) around the cup's wall with the +y long cable and lays the cup (along
  /// x, opening toward −x) in the curl; then holds the +y cables (wrap_hold). Throws NumericalError when the
  /// pre-grasp does not converge or presses no node.
  void wrap_and_place(TetMesh& cup, DeformableBody& trunk);
  /// The pivot of the targets' pitch for the cup at barycentre b.
  [[nodiscard]] Vec3 pivot_for(const Vec3& b) const;
  /// Fills cup_bottom_, cup_rim_ and controlled_ (the nodes nearest the bottom's outer centre and three rim
  /// points) from the cup in its own frame. Throws MeshError when it has no bottom or rim node.
  void select_cup_nodes(const TetMesh& cup);
  /// The contact candidates (the cup's surface nodes against the trunk's triangles, and optionally the
  /// reverse), sampled at `spacing` mm (0: every node), and the proximity settings.
  void add_contacts(const TetMesh& trunk, const TetMesh& cup, double spacing);
  /// Re-anchors the rest targets, barycentre, axis and pivot to the cup's current (held) pose.
  void anchor_targets();

  TrunkCupScenario scenario_;
  Vec3 pivot_ = Vec3::Zero();
  std::vector<Vec3> rest_targets_;
  Vec3 rest_barycentre_ = Vec3::Zero();
  Vec3 rest_axis_ = Vec3::UnitZ();
  std::vector<Index> cup_bottom_, cup_rim_, controlled_;
  double pitch_ = 0.0;
  /// Mean, standard deviation and max of one error over steps.
  struct ErrorStat {
    int n = 0;
    double sum = 0.0, sq = 0.0, max = 0.0;
    void add(double e);
    [[nodiscard]] double mean() const;
    [[nodiscard]] double stddev() const;
  };
  // measures: the trajectory (steps after the settle phase) and the settle phase apart
  int steps_ = 0;
  bool dropped_ = false;
  ErrorStat com_, ori_, settle_com_, settle_ori_;
  ErrorStat ori_plane_;  ///< Table I's orientation error: in the plane of the target axis's sweep
  Index contacts_sum_ = 0, contacts_max_ = 0, contacts_min_ = -1, sticking_sum_ = 0;
  int unsolved_steps_ = 0;
  double max_shortening_ = 0.0;
  // the cup's surface nodes inside the trunk (core/surface_signed_distance.hpp), each step
  std::unique_ptr<CollisionSurface> trunk_surface_;
  std::vector<Index> cup_surface_nodes_;
  ErrorStat penetration_depth_;
  Penetration initial_penetration_;  ///< at the start (the placement)
  // and the trunk's surface nodes inside the cup (the contacts test only the cup's nodes)
  std::unique_ptr<CollisionSurface> cup_surface_;
  std::vector<Index> trunk_surface_nodes_;
  ErrorStat trunk_penetration_depth_;
  Index trunk_penetrating_nodes_max_ = 0;
  Index penetrating_nodes_max_ = 0;
};

}  // namespace softinv::robots
