#include "robots/circular.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "core/cable_actuator.hpp"
#include "core/collision_plane.hpp"
#include "core/collision_surface.hpp"
#include "core/errors.hpp"
#include "core/mesh.hpp"
#include "core/mesh_generation.hpp"
#include "core/mesh_io.hpp"
#include "robots/robot_catalog.hpp"

namespace softinv::robots {

namespace {

constexpr double kRingYoung = 500.0;  // kPa
constexpr double kRingPoisson = 0.3;
constexpr double kRingMaxTargetShift = 5.0;    // mm per step (SoftRobots.Inverse maxShiftToTarget)
constexpr double kSlopeContactDistance = 0.0;  // mm

double radius_xy(const TetMesh& mesh, Index i) { return std::hypot(mesh.V(i, 0), mesh.V(i, 1)); }

double max_radius(const TetMesh& mesh) {
  double r = 0.0;
  for (Index i = 0; i < mesh.num_nodes(); ++i) r = std::max(r, radius_xy(mesh, i));
  return r;
}

/// The outer-surface node nearest (along the surface, mm) to angle `theta` and height `z`.
Index nearest_rim_node(const TetMesh& mesh, const std::vector<Index>& rim, double radius, double theta,
                       double z) {
  Index best = rim.front();
  double best_d = std::numeric_limits<double>::infinity();
  for (const Index i : rim) {
    double dtheta = std::remainder(std::atan2(mesh.V(i, 1), mesh.V(i, 0)) - theta, 2.0 * std::numbers::pi);
    const double d = std::hypot(radius * dtheta, mesh.V(i, 2) - z);
    if (d < best_d) {
      best_d = d;
      best = i;
    }
  }
  return best;
}

}  // namespace

TetMesh ring_mesh(const RobotOptions& options) {
  if (!(options.size > 0.0) || !std::isfinite(options.size)) {
    throw InvalidArgument("ring_mesh: expected a finite size > 0, got " + std::to_string(options.size));
  }
  TetMesh mesh =
      options.mesh.empty() ? generate_mesh_scaled(RingParams{}, options.size).mesh : read_mesh(options.mesh);
  if (mesh.num_nodes() == 0 || max_radius(mesh) < 1.0) {
    throw InvalidArgument("ring_mesh: expected a ring about the z axis, got " +
                          std::to_string(mesh.num_nodes()) + " nodes within 1 mm of the axis");
  }
  return mesh;
}

BodySettings ring_body_settings() {
  BodySettings s;
  s.model = ElasticModel::Corotational;
  s.mass_model = MassModel::Uniform;
  s.total_mass = 0.042;
  s.rayleigh_mass = 0.015;
  s.rayleigh_stiffness = 0.015;
  s.gravity = Vec3(0.0, -9180.0, 0.0);
  return s;
}

std::vector<Index> ring_contact_nodes(const TetMesh& mesh, int sectors, int levels) {
  if (sectors < 3)
    throw InvalidArgument("ring_contact_nodes: expected sectors >= 3, got " + std::to_string(sectors));
  if (levels < 2)
    throw InvalidArgument("ring_contact_nodes: expected levels >= 2, got " + std::to_string(levels));
  const double radius = max_radius(mesh);
  // Outer-cylinder nodes: within 2 % of the outer radius (gmsh puts them on the cylinder to round-off).
  std::vector<Index> rim;
  for (const Index i : surface_nodes(mesh.surface)) {
    if (radius_xy(mesh, i) > 0.98 * radius) rim.push_back(i);
  }
  if (rim.empty()) throw MeshError("ring_contact_nodes: the ring has no surface node on its outer cylinder");
  const double z_min = mesh.V.col(2).minCoeff(), z_max = mesh.V.col(2).maxCoeff();
  std::vector<Index> nodes;
  for (int k = 0; k < sectors; ++k) {
    const double theta = 2.0 * std::numbers::pi * k / sectors;
    for (int l = 0; l < levels; ++l) {
      const double z = z_min + (z_max - z_min) * l / (levels - 1);
      nodes.push_back(nearest_rim_node(mesh, rim, radius, theta, z));
    }
  }
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  return nodes;
}

double CircularScenario::shift_at(int step) const {
  const auto ramp = [](int s, int len) {
    return len > 0 ? std::clamp(static_cast<double>(s) / len, 0.0, 1.0) : 1.0;
  };
  const int up_start = settle_steps, down_start = settle_steps + ramp_up_steps + hold_steps;
  return up_distance * ramp(step - up_start, ramp_up_steps) -
         down_distance * ramp(step - down_start, ramp_down_steps);
}

CircularRobot::CircularRobot(const RobotOptions& options, const CircularScenario& scenario)
    : scenario_(scenario) {
  if (!std::isfinite(options.slope_deg) || std::abs(options.slope_deg) >= 45.0) {
    throw InvalidArgument("circular: expected a slope in (-45, 45) degrees, got " +
                          std::to_string(options.slope_deg));
  }
  const TetMesh mesh = ring_mesh(options);
  outer_radius_ = max_radius(mesh);
  auto body = std::make_unique<DeformableBody>(mesh, kRingYoung, kRingPoisson, ring_body_settings());
  const double slope = options.slope_deg * std::numbers::pi / 180.0;
  uphill_ = Vec3(std::cos(slope), std::sin(slope), 0.0);
  rest_barycentre_ = mean_position(body->x);

  // The slope through the ring's lowest node (along its normal): the ring rests on it at gap 0.
  PlaneObstacle plane = tilted_plane(Vec3::Zero(), Vec3::UnitY(), Vec3::UnitZ(), slope);
  const Vec3 n = plane.normal.normalized();
  const Eigen::VectorXd heights = mesh.V * n;
  plane.point = heights.minCoeff() * n;
  scene_.plane_contacts.push_back(
      {0, ring_contact_nodes(mesh, scenario.collision_sectors, scenario.collision_levels), plane});
  scene_.proximity = {scenario.alarm_distance, kSlopeContactDistance};
  // As SOFA: candidates within the alarm distance at the step's start, not those that gravity's free fall
  // (h² g = 0.9 mm a step) brings near the slope, which would add the rim's next angle most of the time.
  scene_.contact_detection = ContactDetection::StepStart;

  for (auto& cable : wheel_cables(mesh, 0)) scene_.actuators.emplace_back(std::move(cable));
  PositionEffector effector = PositionEffector::at_centre(0, mesh.num_nodes());
  effector.set_axes({true, true, false});  // the ring moves in its plane; nothing drives z
  effector.set_max_target_shift(kRingMaxTargetShift);
  effector.set_target(rest_barycentre_);
  scene_.effectors.push_back(std::move(effector));
  scene_.deformables.push_back(std::move(body));
  scene_.control.energy_weight = scenario.energy_weight;
  scene_.control.scale_energy_weight = true;
  scene_.dt = 0.01;
}

void CircularRobot::update_targets(int step, double /*time*/) {
  scene_.effectors.front().set_target(rest_barycentre_ + scenario_.shift_at(step) * uphill_);
}

void CircularRobot::observe(const StepRecord& record) {
  ++steps_;
  for (const PlaneContactModel& c : scene_.plane_contacts) {
    plane_depth_max_ =
        std::max(plane_depth_max_,
                 depth_below_plane(scene_.deformables[static_cast<std::size_t>(c.body)]->x, c.plane));
  }
  const Vec3& p = record.effector_positions.front();
  const Vec3& t = record.effector_targets.front();
  rolled_ = std::max(rolled_, (p - rest_barycentre_).dot(uphill_));
  final_advance_ = (p - rest_barycentre_).dot(uphill_);
  final_error_ = (p - t).head<2>().norm();
  contacts_sum_ += record.contacts;
  contacts_max_ = std::max(contacts_max_, record.contacts);
  if (record.status != qpcc::Status::solved) ++unsolved_steps_;
  if (record.actuation.size() > 0) max_tension_ = std::max(max_tension_, record.actuation.maxCoeff());
}

nlohmann::json CircularRobot::measures() const {
  const double mean_contacts = steps_ > 0 ? static_cast<double>(contacts_sum_) / steps_ : 0.0;
  return {{"plane_depth_max", plane_depth_max_},
          {"rolled_distance", rolled_},
          {"rolled_turns", rolled_ / (2.0 * std::numbers::pi * outer_radius_)},
          {"final_advance", final_advance_},
          {"final_error", final_error_},
          {"mean_contacts", mean_contacts},
          {"mean_contact_variables", 3.0 * mean_contacts},
          {"max_contacts", contacts_max_},
          {"unsolved_steps", unsolved_steps_},
          {"max_cable_tension", max_tension_}};
}

std::unique_ptr<Robot> make_circular_robot(const RobotOptions& options) {
  return std::make_unique<CircularRobot>(options);
}

}  // namespace softinv::robots
