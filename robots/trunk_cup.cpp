#include "robots/trunk_cup.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <variant>

#include "core/cable_actuator.hpp"
#include "core/collision_surface.hpp"
#include "core/errors.hpp"
#include "core/mesh.hpp"
#include "core/mesh_generation.hpp"
#include "core/mesh_io.hpp"
#include "core/point_subsampling.hpp"
#include "core/surface_signed_distance.hpp"
#include "robots/gripper_trunk.hpp"
#include "robots/robot_catalog.hpp"
#include "robots/trunk_wrap.hpp"

namespace softinv::robots {

namespace {

constexpr double kCupYoung = 1000.0;  // kPa: a stiff rubber, stiffer than the trunk so that the trunk does the bending
constexpr double kCupPoisson = 0.3;
constexpr double kCupMass = 0.01;     // kg
constexpr double kRayleigh = 0.1;     // α_m and α_k, as the trunk
constexpr double kBaseBox = 20.0;     // mm: the fixed box [−20, 20]² × [0, 20]
constexpr double kMinTrunkLength = 100.0;  // mm: a mesh shorter than this is not a trunk along +z
// Chord sagitta of the cup's inner wall between surface nodes (h² / 8r ≈ 4.3² / 176 ≈ 0.1 mm): the cup's wall
// starts this much above the highest trunk node under it, so that no trunk node starts inside the wall between
// two of its nodes (the alarm distance, 0.6 mm, still makes them contacts from the first step).
constexpr double kPlacementMargin = 0.15;  // mm
// mm: the depth to which the measures see one body's nodes inside the other (the gripper's radius)
constexpr double kPenetrationSearch = 11.0;

Vec3 mean_of(const Eigen::VectorXd& x, const std::vector<Index>& nodes) {
  Vec3 s = Vec3::Zero();
  for (const Index i : nodes) s += x.segment<3>(3 * i);
  return s / static_cast<double>(nodes.size());
}

/// Smooth 0 → 1 over [0, len] steps (cubic smoothstep, zero slope at both ends).
double smooth_ramp(int s, int len) {
  if (len <= 0) return s >= 0 ? 1.0 : 0.0;
  const double u = std::clamp(static_cast<double>(s) / len, 0.0, 1.0);
  return u * u * (3.0 - 2.0 * u);
}

/// The paper's contact resolution on the cup, mm: its size-1 surface nodes are a median 3.28 mm from their
/// nearest neighbour, and a 3 mm sample keeps 1235 of its 1257 surface nodes. On the refined cups
/// (subsample_nodes, nodes in index order) it keeps 813 of 2479, 1502 of 5035, 1760 of 7697 and 1608 of 15081
/// surface nodes at sizes 2, 4, 8, 16. The full scenario (215 steps, 2026-12-18) holds the cup at every size
/// with it: com error 0.98, 0.14, 0.15, 0.11 mm at sizes 2, 4, 8, 16 (contact variables 58, 134, 145, 143).
/// Measured and left out: 2.5 mm (the size-8 grasp chatters and drops the cup; with every node it chatters
/// too, com error 6.3 mm in 80 steps) and 2 mm (size 16: 387 contact variables, com error 0.59 mm, step
/// 2.1 s against 1.6 s, one thread).
constexpr double kPaperContactSpacing = 3.0;

/// Spacing of the contact candidate nodes, mm: options.contact_spacing, or where it is < 0 the paper's
/// contact resolution (0 at size ≤ 1: every surface node; kPaperContactSpacing on a refined cup).
double contact_spacing(const RobotOptions& options) {
  if (options.contact_spacing >= 0.0) return options.contact_spacing;
  return options.size <= 1.0 ? 0.0 : kPaperContactSpacing;
}

/// Cradle: the +y long and short cables (gripper_cables' indices), which curl the trunk up around the cup.
constexpr std::array<std::size_t, 2> kCradleCables = {0, 4};

/// The gripper at options.size; a --mesh file is refused (its cables are routed for the generated gripper).
TetMesh gripper_mesh(const RobotOptions& options) {
  if (!options.mesh.empty()) {
    throw InvalidArgument(
        "trunk-cup-wrap: expected no --mesh (the gripper trunk is generated, its cables routed for it), got "
        "'" +
        options.mesh + "'");
  }
  return generate_mesh_scaled(gripper_trunk_params(), options.size).mesh;  // it refuses a bad size
}

}  // namespace

TetMesh trunk_mesh(const RobotOptions& options) {
  if (!(options.size > 0.0) || !std::isfinite(options.size)) {
    throw InvalidArgument("trunk_mesh: expected a finite size > 0, got " + std::to_string(options.size));
  }
  TetMesh mesh = options.mesh.empty() ? generate_mesh_scaled(TrunkParams{}, options.size).mesh : read_mesh(options.mesh);
  if (mesh.num_nodes() == 0 || mesh.V.col(2).maxCoeff() < kMinTrunkLength) {
    throw InvalidArgument("trunk_mesh: expected a trunk along +z reaching z >= " + std::to_string(kMinTrunkLength) +
                          " mm, got " + std::to_string(mesh.num_nodes()) + " nodes reaching z = " +
                          std::to_string(mesh.num_nodes() > 0 ? mesh.V.col(2).maxCoeff() : 0.0));
  }
  return mesh;
}

BodySettings trunk_body_settings() {
  BodySettings s;
  s.model = ElasticModel::Corotational;
  s.mass_model = MassModel::Uniform;
  s.total_mass = 0.042;
  s.rayleigh_mass = kRayleigh;
  s.rayleigh_stiffness = kRayleigh;
  s.gravity = Vec3(0.0, -kStandardGravity, 0.0);
  return s;
}

std::vector<Index> trunk_base_nodes(const TetMesh& mesh) {
  std::vector<Index> nodes;
  for (Index i = 0; i < mesh.num_nodes(); ++i) {
    const Vec3 p = mesh.V.row(i).transpose();
    if (std::abs(p.x()) <= kBaseBox && std::abs(p.y()) <= kBaseBox && p.z() >= 0.0 && p.z() <= kBaseBox) {
      nodes.push_back(i);
    }
  }
  if (nodes.empty()) throw MeshError("trunk_base_nodes: no node in the base box [-20, 20]^2 x [0, 20]");
  return nodes;
}

TrunkCupScenario TrunkCupScenario::cradle() {
  TrunkCupScenario s;
  s.grasp = TrunkCupGrasp::Cradle;
  s.tilt_axis = Vec3::UnitY();
  s.detect_at_step_start = true;
  return s;
}

double TrunkCupScenario::pitch_at(int step) const {
  const int tilt_start = settle_steps, back_start = settle_steps + tilt_steps + hold_steps;
  const double up = smooth_ramp(step - tilt_start, tilt_steps), down = smooth_ramp(step - back_start, back_steps);
  return (up - down) * tilt_deg * std::numbers::pi / 180.0;
}

void TrunkCupRobot::place_cup(TetMesh& cup, const TetMesh& trunk) const {
  const CupParams params;
  const double inner_radius = params.outer_radius - params.wall;
  const double reach = inner_radius - kPlacementMargin;
  const double tip = trunk.V.col(2).maxCoeff();
  // Turn by 180° about y (x → −x, z → −z): the opening faces the base, the bottom's inner face at z = −bottom.
  cup.V.col(0) *= -1.0;
  cup.V.col(2) *= -1.0;
  const double dz = tip + scenario_.tip_clearance + params.bottom;
  const double z_open = dz - params.height;
  // The axis height at which the wall (radius R − margin) first touches a trunk node under the cup: a node
  // at (x, y) touches it when the axis is at y − √((R − m)² − x²).
  double y_axis = -std::numeric_limits<double>::infinity();
  for (Index i = 0; i < trunk.num_nodes(); ++i) {
    const double x = trunk.V(i, 0);
    if (trunk.V(i, 2) >= z_open && std::abs(x) < reach) y_axis = std::max(y_axis, trunk.V(i, 1) - std::sqrt(reach * reach - x * x));
  }
  const Vec3 shift(0.0, y_axis, dz);
  cup.V.rowwise() += shift.transpose();
}

void TrunkCupRobot::wrap_and_place(TetMesh& cup, DeformableBody& trunk) {
  const CupParams params;
  const CableActuator& cable = std::get<CableActuator>(scene_.actuators[kCradleCables[0]]);
  const Eigen::Vector2d centre =
      free_curl_centre(trunk, cable, scenario_.wrap_tension, CurlPlane::YZ, scenario_.wrap_from_z);
  WrapSettings wrap;
  wrap.tension = scenario_.wrap_tension;
  const WrapResult w =
      wrap_around_cylinder(trunk, cable, CurlPlane::YZ, centre, params.outer_radius + kPlacementMargin, wrap);
  if (w.statics.status != StaticStatus::Converged || w.contact_nodes == 0) {
    throw NumericalError("trunk-cup-wrap: the pre-grasp around the cup did not converge (" +
                         std::to_string(w.contact_nodes) + " pressed nodes, residual " +
                         std::to_string(w.statics.residual) + ")");
  }
  // Lying along x, its opening toward −x: (x, y, z) → (−z, y, x), centred on the pressed nodes' mean x.
  const Eigen::VectorXd x0 = cup.V.col(0);
  cup.V.col(0) = -cup.V.col(2);
  cup.V.col(2) = x0;
  const Vec3 shift(w.axial_mean + 0.5 * params.height, centre.x(), centre.y());
  cup.V.rowwise() += shift.transpose();
  for (const std::size_t k : kCradleCables) {
    auto& c = std::get<CableActuator>(scene_.actuators[k]);
    ActuatorLimits limits = c.limits();
    limits.displacement_min = c.value({trunk.x}) - scenario_.wrap_hold;
    c.set_limits(limits);
  }
}

Vec3 TrunkCupRobot::pivot_for(const Vec3& b) const {
  return scenario_.grasp == TrunkCupGrasp::Cradle ? b : Vec3(0.0, 0.0, b.z());
}

void TrunkCupRobot::select_cup_nodes(const TetMesh& cup) {
  const CupParams params;
  for (Index i = 0; i < cup.num_nodes(); ++i) {
    if (cup.V(i, 2) <= params.bottom) cup_bottom_.push_back(i);
    if (cup.V(i, 2) >= params.height - 1e-6 * params.height) cup_rim_.push_back(i);
  }
  if (cup_bottom_.empty() || cup_rim_.empty()) throw MeshError("trunk-cup: the cup has no bottom or rim node");
  controlled_ = {nearest_node(cup.V, Vec3::Zero())};
  for (int k = 0; k < 3; ++k) {
    const double a = 2.0 * std::numbers::pi * k / 3.0;
    controlled_.push_back(nearest_node(
        cup.V, Vec3(params.outer_radius * std::cos(a), params.outer_radius * std::sin(a), params.height)));
  }
}

void TrunkCupRobot::add_contacts(const TetMesh& trunk, const TetMesh& cup, double spacing) {
  // The cup's surface nodes against the trunk's triangles; optionally (trunk_nodes_against_cup) also the
  // trunk's distal surface nodes (those that can reach the cup) against the cup's triangles: measured 60
  // contacts at alarm 1 mm both ways against 37 one way, the paper's mean being 27. On a refined mesh both
  // node sets are sampled at the paper's contact resolution (contact_spacing): the refined cup's every
  // surface node made 1115 contact variables at size 16, whose QPCC hit its 3 s budget (paper/README.md,
  // Scaling).
  scene_.mesh_contacts.push_back({1, subsample_nodes(cup.V, surface_nodes(cup.surface), spacing), 0});
  if (scenario_.trunk_nodes_against_cup) {
    std::vector<Index> trunk_nodes;
    const double z_open = cup.V.col(2).minCoeff() - scenario_.alarm_distance;
    for (const Index i : surface_nodes(trunk.surface)) {
      if (trunk.V(i, 2) >= z_open) trunk_nodes.push_back(i);
    }
    scene_.mesh_contacts.push_back({0, subsample_nodes(trunk.V, trunk_nodes, spacing), 1});
  }
  scene_.proximity = {scenario_.alarm_distance, scenario_.contact_distance};
  // StepStart, as SOFA: pairs within the alarm distance at the step's start, not those the free fall (h² g ≈
  // 1 mm a step) brings together, so that a small alarm distance keeps the resting contacts without adding
  // new ones.
  if (scenario_.detect_at_step_start) scene_.contact_detection = ContactDetection::StepStart;
}

TrunkCupRobot::TrunkCupRobot(const RobotOptions& options, const TrunkCupScenario& scenario)
    : scenario_(scenario) {
  const bool cradle = scenario.grasp == TrunkCupGrasp::Cradle;
  const TetMesh trunk = cradle ? gripper_mesh(options) : trunk_mesh(options);
  TetMesh cup = generate_mesh_scaled(CupParams{}, options.size).mesh;
  select_cup_nodes(cup);  // in the cup's own frame

  auto trunk_body = std::make_unique<DeformableBody>(trunk, trunk_young, trunk_poisson, trunk_body_settings());
  trunk_body->fix_nodes(trunk_base_nodes(trunk));
  for (auto& cable : cradle ? gripper_cables(trunk, gripper_trunk_params()) : trunk_cables(trunk, 0)) {
    scene_.actuators.emplace_back(std::move(cable));
  }
  if (cradle) {
    wrap_and_place(cup, *trunk_body);
  } else {
    place_cup(cup, trunk);
  }
  BodySettings cup_settings = trunk_body_settings();
  cup_settings.total_mass = kCupMass;
  auto cup_body = std::make_unique<DeformableBody>(cup, kCupYoung, kCupPoisson, cup_settings);

  rest_barycentre_ = cup.V.colwise().mean().transpose();
  rest_axis_ = (mean_of(cup_body->x, cup_bottom_) - mean_of(cup_body->x, cup_rim_)).normalized();
  pivot_ = pivot_for(rest_barycentre_);
  for (const Index i : controlled_) {
    PositionEffector e = PositionEffector::at_node(1, i);
    rest_targets_.push_back(cup.V.row(i).transpose());
    e.set_target(rest_targets_.back());
    scene_.effectors.push_back(std::move(e));
  }
  add_contacts(trunk, cup, contact_spacing(options));
  trunk_surface_ = std::make_unique<CollisionSurface>(0, trunk.surface, trunk_body->x);
  cup_surface_nodes_ = surface_nodes(cup.surface);
  cup_surface_ = std::make_unique<CollisionSurface>(1, cup.surface, cup_body->x);
  trunk_surface_nodes_ = surface_nodes(trunk.surface);
  initial_penetration_ = penetration(*trunk_surface_, cup_body->x, cup_surface_nodes_, kPenetrationSearch);
  scene_.deformables.push_back(std::move(trunk_body));
  scene_.deformables.push_back(std::move(cup_body));
  scene_.control.energy_weight = scenario.energy_weight;
  scene_.control.scale_energy_weight = true;
  scene_.control.min_total_normal_force = scenario.min_normal_force;
  scene_.dt = 0.01;
}

Vec3 TrunkCupRobot::rotated(const Vec3& p, double pitch) const {
  // Positive pitch lifts the cup's bottom (at +z of the pivot): a rotation by −pitch about +x.
  return pivot_ + Eigen::AngleAxisd(-pitch, scenario_.tilt_axis) * (p - pivot_);
}

Vec3 TrunkCupRobot::cup_barycentre() const { return mean_position(scene_.deformables[1]->x); }

Vec3 TrunkCupRobot::cup_axis() const {
  const Eigen::VectorXd& x = scene_.deformables[1]->x;
  return (mean_of(x, cup_bottom_) - mean_of(x, cup_rim_)).normalized();
}

void TrunkCupRobot::anchor_targets() {
  const Eigen::VectorXd& x = scene_.deformables[1]->x;
  for (std::size_t k = 0; k < controlled_.size(); ++k) rest_targets_[k] = x.segment<3>(3 * controlled_[k]);
  rest_barycentre_ = cup_barycentre();
  rest_axis_ = cup_axis();
  pivot_ = pivot_for(rest_barycentre_);
}

void TrunkCupRobot::update_targets(int step, double /*time*/) {
  if (step == scenario_.settle_steps + 1) {
    if (scenario_.anchor_after_settle) anchor_targets();
    scene_.control.energy_weight = scenario_.tracking_energy_weight;
  }
  pitch_ = scenario_.pitch_at(step);
  for (std::size_t k = 0; k < rest_targets_.size(); ++k) scene_.effectors[k].set_target(rotated(rest_targets_[k], pitch_));
}

void TrunkCupRobot::ErrorStat::add(double e) {
  ++n;
  sum += e;
  sq += e * e;
  max = std::max(max, e);
}

double TrunkCupRobot::ErrorStat::mean() const { return n > 0 ? sum / n : 0.0; }

double TrunkCupRobot::ErrorStat::stddev() const {
  return n > 0 ? std::sqrt(std::max(0.0, sq / n - mean() * mean())) : 0.0;
}

double in_plane_angle_deg(const Vec3& a, const Vec3& b, const Vec3& n) {
  const Vec3 u = n.normalized();
  const Vec3 pa = a - a.dot(u) * u;
  const Vec3 pb = b - b.dot(u) * u;
  if (pa.norm() == 0.0 || pb.norm() == 0.0) return 90.0;
  return std::atan2(pa.cross(pb).norm(), pa.dot(pb)) * 180.0 / std::numbers::pi;
}

void TrunkCupRobot::observe(const StepRecord& record) {
  ++steps_;
  const Vec3 target = rotated(rest_barycentre_, pitch_);
  const Vec3 c = cup_barycentre();
  const Vec3 target_axis = Eigen::AngleAxisd(-pitch_, scenario_.tilt_axis) * rest_axis_;
  const Vec3 axis = cup_axis();
  const double o = std::atan2(axis.cross(target_axis).norm(), axis.dot(target_axis)) * 180.0 / std::numbers::pi;
  const bool settling = steps_ <= scenario_.settle_steps;
  (settling ? settle_com_ : com_).add((c - target).norm());
  (settling ? settle_ori_ : ori_).add(o);
  if (!settling) ori_plane_.add(in_plane_angle_deg(axis, target_axis, scenario_.tilt_axis));
  trunk_surface_->update(scene_.deformables[0]->x);
  const Penetration pen =
      penetration(*trunk_surface_, scene_.deformables[1]->x, cup_surface_nodes_, kPenetrationSearch);
  penetration_depth_.add(pen.max_depth);
  penetrating_nodes_max_ = std::max(penetrating_nodes_max_, pen.nodes);
  cup_surface_->update(scene_.deformables[1]->x);
  const Penetration back =
      penetration(*cup_surface_, scene_.deformables[0]->x, trunk_surface_nodes_, kPenetrationSearch);
  trunk_penetration_depth_.add(back.max_depth);
  trunk_penetrating_nodes_max_ = std::max(trunk_penetrating_nodes_max_, back.nodes);
  if (target.y() - c.y() > scenario_.drop_band) dropped_ = true;
  contacts_sum_ += record.contacts;
  contacts_max_ = std::max(contacts_max_, record.contacts);
  contacts_min_ = contacts_min_ < 0 ? record.contacts : std::min(contacts_min_, record.contacts);
  sticking_sum_ += record.sticking;
  if (record.status != qpcc::Status::solved) ++unsolved_steps_;
  if (record.actuator_values.size() > 0) max_shortening_ = std::max(max_shortening_, record.actuator_values.maxCoeff());
}

nlohmann::json TrunkCupRobot::measures() const {
  const double n = std::max(steps_, 1);
  const double mean_contacts = static_cast<double>(contacts_sum_) / n;
  return {{"cup_dropped", dropped_},
          {"com_error_mean", com_.mean()},
          {"com_error_std", com_.stddev()},
          {"com_error_max", com_.max},
          {"orientation_error_mean_deg", ori_.mean()},
          {"orientation_error_std_deg", ori_.stddev()},
          {"orientation_error_max_deg", ori_.max},
          {"orientation_error_plane_mean_deg", ori_plane_.mean()},
          {"orientation_error_plane_std_deg", ori_plane_.stddev()},
          {"orientation_error_plane_max_deg", ori_plane_.max},
          {"trajectory_steps", com_.n},
          {"settle_com_error_mean", settle_com_.mean()},
          {"settle_orientation_error_mean_deg", settle_ori_.mean()},
          {"mean_contacts", mean_contacts},
          {"mean_contact_variables", 3.0 * mean_contacts},
          {"mean_sticking", static_cast<double>(sticking_sum_) / n},
          {"max_contacts", contacts_max_},
          {"min_contacts", std::max<Index>(contacts_min_, 0)},
          {"unsolved_steps", unsolved_steps_},
          {"max_cable_shortening", max_shortening_},
          {"initial_penetration_depth", initial_penetration_.max_depth},
          {"initial_penetrating_nodes", initial_penetration_.nodes},
          {"penetration_depth_mean", penetration_depth_.mean()},
          {"penetration_depth_max", penetration_depth_.max},
          {"penetrating_nodes_max", penetrating_nodes_max_},
          {"trunk_penetration_depth_mean", trunk_penetration_depth_.mean()},
          {"trunk_penetration_depth_max", trunk_penetration_depth_.max},
          {"trunk_penetrating_nodes_max", trunk_penetrating_nodes_max_}};
}

std::unique_ptr<Robot> make_trunk_cup_robot(const RobotOptions& options) {
  return std::make_unique<TrunkCupRobot>(options);
}

std::unique_ptr<Robot> make_trunk_cup_wrap_robot(const RobotOptions& options) {
  return std::make_unique<TrunkCupRobot>(options, TrunkCupScenario::cradle());
}

}  // namespace softinv::robots
