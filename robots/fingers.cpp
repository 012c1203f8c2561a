#include "robots/fingers.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/errors.hpp"
#include "core/mesh.hpp"
#include "core/mesh_generation.hpp"
#include "core/mesh_io.hpp"
#include "core/point_embedding.hpp"
#include "core/surface_signed_distance.hpp"
#include "robots/robot_catalog.hpp"

namespace softinv::robots {

namespace {

constexpr double kBarYoung = 600.0;  // kPa
constexpr double kBarPoisson = 0.45;
constexpr double kFingertipContactDistance = 1.0;  // mm: "contact when closer than 1"
constexpr double kAlarmDistance = 6.0;     // mm
// ε, unscaled. The published 1e-3 goes with the reference's scaling (by the whole actuator-and-contact block
// of W). Measured on the default scenario (generated bar; controlled points then on the axis): scaled by
// our actuator block (the fingertips' h²/m), the QPCC lets the first finger go and bends the bar with the
// shear of the other two (forces at their limits, 1.8 mm mean error); 1e-3 unscaled keeps all three but the
// bar sags 1.5 mm and barely bends (2.1 mm); 1e-6 dropped a finger there (1.2 mm). With the points on the
// surface: 1e-5 0.87 mm, 3e-6 0.60 mm, 1e-6 0.53 mm, all three fingers sticking; 3e-6 keeps a margin from
// the finger-dropping local optimum.
constexpr double kFingersEnergyWeight = 3e-6;
// Contact patch of a fingertip: its local-minimum contact plus every bar surface node within this distance of
// the sphere (twice the contact distance). Measured on the default scenario (mean contact variables, paper 12;
// mean tracking error): 0 (local minima only) 9.0, 0.603 mm; 1 mm (the contact distance) 10.3, 0.603 mm;
// 2 mm 13.0, 0.599 mm; 6 mm (the alarm distance: every node the proximity method sees) 40, 0.608 mm.
// The extra contacts are mostly inactive (3.0 sticking on average in all four).
constexpr double kPatchDistance = 2.0;     // mm
constexpr double kMinNormalForce = 20.0;   // mN (0.02 N)
constexpr double kFingersMaxTargetShift = 5.0;  // mm per step
constexpr double kEffectorInset = 0.1;     // controlled points at 10 % of the length from each end

/// The normal of the long face that faces +y most (+y itself for an axis-aligned box).
Vec3 side_face_normal(const TetMesh& mesh) {
  Vec3 best = Vec3::UnitY();
  double best_dot = -2.0;
  for (Index f = 0; f < mesh.surface.rows(); ++f) {
    const Vec3 n = surface_triangle_normal(mesh, f);
    if (n.y() > best_dot + 1e-9) {
      best_dot = n.y();
      best = n;
    }
  }
  return best;
}

/// A fingertip body touching the bar from the side of unit normal `side` (the face's outward normal) at
/// abscissa x: its centre lies on the normal through the section's centre, radius + contact distance off
/// the face, so the detected gap is 0.
Vec3 fingertip_centre(const TetMesh& mesh, const Vec3& section_centre, double x, const Vec3& side, double radius) {
  const double face = (mesh.V * side).maxCoeff();
  const Vec3 p0(x, section_centre.y(), section_centre.z());
  return p0 + (face - side.dot(p0) + radius + kFingertipContactDistance) * side;
}

ActuatorLimits fingertip_limits(const FingersScenario& sc, double start) {
  ActuatorLimits l;
  l.force_min = -sc.max_force;
  l.force_max = sc.max_force;
  l.displacement_min = start - sc.travel;
  l.displacement_max = start + sc.travel;
  l.max_displacement_change = sc.max_step;
  return l;
}

}  // namespace

TetMesh bar_mesh(const RobotOptions& options) {
  if (!(options.size > 0.0) || !std::isfinite(options.size)) {
    throw InvalidArgument("bar_mesh: expected a finite size > 0, got " + std::to_string(options.size));
  }
  TetMesh mesh = options.mesh.empty() ? generate_mesh_scaled(BoxParams{}, options.size).mesh : read_mesh(options.mesh);
  if (mesh.num_nodes() == 0 || mesh.surface.rows() == 0) {
    throw InvalidArgument("bar_mesh: expected a mesh with nodes and a surface, got " +
                          std::to_string(mesh.num_nodes()) + " nodes");
  }
  const Vec3 extent = mesh.V.colwise().maxCoeff() - mesh.V.colwise().minCoeff();
  if (!(extent.x() > extent.y() && extent.x() > extent.z())) {
    throw InvalidArgument("bar_mesh: expected a bar along x (largest extent along x), got extents " +
                          std::to_string(extent.x()) + ", " + std::to_string(extent.y()) + ", " +
                          std::to_string(extent.z()) + " mm");
  }
  return mesh;
}

BodySettings bar_body_settings() {
  BodySettings s;
  s.model = ElasticModel::Corotational;
  s.mass_model = MassModel::Uniform;
  s.total_mass = 0.1;
  s.gravity = Vec3(kStandardGravity, 0.0, 0.0);
  return s;
}

double FingersScenario::bend_at(int step) const {
  const auto ramp = [](int s, int len) { return len > 0 ? std::clamp(static_cast<double>(s) / len, 0.0, 1.0) : 1.0; };
  const int down_start = settle_steps + bend_steps + hold_steps;
  return ramp(step - settle_steps, bend_steps) - ramp(step - down_start, straighten_steps);
}

FingersRobot::FingersRobot(const RobotOptions& options, const FingersScenario& scenario) : scenario_(scenario) {
  const TetMesh mesh = bar_mesh(options);
  auto body = std::make_unique<DeformableBody>(mesh, kBarYoung, kBarPoisson, bar_body_settings());
  rest_barycentre_ = mean_position(body->x);
  normal_ = side_face_normal(mesh);
  const double x_min = mesh.V.col(0).minCoeff(), x_max = mesh.V.col(0).maxCoeff(), length = x_max - x_min;
  const Vec3 centre = rest_barycentre_;

  // Three-point bending: the pair on the −normal face at 1/4 and 3/4 of the length, one finger on the
  // +normal face at mid-length.
  const double r = scenario.sphere_radius;
  const std::vector<Vec3> tips = {fingertip_centre(mesh, centre, x_min + 0.25 * length, -normal_, r),
                                  fingertip_centre(mesh, centre, x_min + 0.75 * length, -normal_, r),
                                  fingertip_centre(mesh, centre, x_min + 0.5 * length, normal_, r)};
  bar_surface_ = std::make_unique<CollisionSurface>(0, mesh.surface, body->x);
  scene_.deformables.push_back(std::move(body));
  for (const Vec3& tip : tips) {
    const int index = scene_.num_bodies();
    scene_.rigid_points.emplace_back(tip, scenario.fingertip_mass);
    for (int axis = 0; axis < 3; ++axis) {
      scene_.actuators.emplace_back(RigidForceActuator(index, axis, fingertip_limits(scenario, tip(axis))));
    }
    SphereObstacle sphere;
    sphere.radius = r;
    sphere.body = index;
    sphere.node = 0;
    sphere.patch_distance = kPatchDistance;
    scene_.sphere_contacts.push_back({0, sphere});
  }
  scene_.proximity = {kAlarmDistance, kFingertipContactDistance};

  // Controlled points on the surface (as the paper's), on the long face no finger touches, in the bar's
  // mid-plane: near both ends (they rise toward +normal as the bar bends round the single finger) and at the
  // middle (it moves away from it).
  const Vec3 side = Vec3::UnitX().cross(normal_).normalized();
  const double side_face = (mesh.V * side).maxCoeff();
  const std::vector<double> xs = {x_min + kEffectorInset * length, x_min + 0.5 * length,
                                  x_max - kEffectorInset * length};
  shifts_ = {scenario.end_shift, -scenario.middle_shift, scenario.end_shift};
  for (const double x : xs) {
    const Vec3 on_axis(x, centre.y(), centre.z());
    const Vec3 p = on_axis + (side_face - side.dot(on_axis)) * side;
    PositionEffector effector = PositionEffector::at_point(embed_point(mesh, p, 0, "fingers: controlled point"));
    effector.set_max_target_shift(kFingersMaxTargetShift);
    effector.set_target(p);
    rest_points_.push_back(p);
    scene_.effectors.push_back(std::move(effector));
  }
  scene_.control.energy_weight = kFingersEnergyWeight;
  scene_.control.scale_energy_weight = false;  // see kFingersEnergyWeight
  scene_.control.min_total_normal_force = kMinNormalForce;
  scene_.dt = 0.01;
}

void FingersRobot::update_targets(int step, double /*time*/) {
  const double s = scenario_.bend_at(step);
  for (std::size_t i = 0; i < scene_.effectors.size(); ++i) {
    scene_.effectors[i].set_target(rest_points_[i] + s * shifts_[i] * normal_);
  }
}

void FingersRobot::observe(const StepRecord& record) {
  ++steps_;
  const Vec3 g = bar_body_settings().gravity.normalized();
  const double drift = std::abs((mean_position(scene_.deformables.front()->x) - rest_barycentre_).dot(g));
  max_drift_ = std::max(max_drift_, drift);
  double error = 0.0;
  for (std::size_t i = 0; i < record.effector_positions.size(); ++i) {
    const double e = (record.effector_positions[i] - record.effector_targets[i]).norm();
    error_sum_ += e;
    error_max_ = std::max(error_max_, e);
    error = std::max(error, e);
    ++error_count_;
  }
  final_error_ = error;
  contacts_sum_ += record.contacts;
  contacts_max_ = std::max(contacts_max_, record.contacts);
  sticking_sum_ += record.sticking;
  if (record.status != qpcc::Status::solved) ++unsolved_steps_;
  if (record.actuation.size() > 0) max_force_ = std::max(max_force_, record.actuation.cwiseAbs().maxCoeff());
  bar_surface_->update(scene_.deformables.front()->x);
  for (const RigidPointBody& tip : scene_.rigid_points) {
    // The sphere's clearance from the bar: the centre's signed distance to the surface less the radius
    // (negative: the sphere is into the bar).
    const double r = scenario_.sphere_radius;
    const auto d = signed_distance_to_surface(*bar_surface_, tip.x.head<3>(), 3.0 * r);
    if (d) fingertip_clearance_min_ = std::min(fingertip_clearance_min_, d->signed_distance - r);
  }
}

nlohmann::json FingersRobot::measures() const {
  const double n = steps_ > 0 ? static_cast<double>(steps_) : 1.0;
  const double mean_contacts = static_cast<double>(contacts_sum_) / n;
  nlohmann::json m;
  m["bar_dropped"] = max_drift_ > scenario_.drop_band;
  m["max_drift"] = max_drift_;
  m["tracking_error_mean"] = error_count_ > 0 ? error_sum_ / static_cast<double>(error_count_) : 0.0;
  m["tracking_error_max"] = error_max_;
  m["final_error"] = final_error_;
  m["mean_contacts"] = mean_contacts;
  m["mean_contact_variables"] = 3.0 * mean_contacts;
  m["max_contacts"] = contacts_max_;
  m["mean_sticking"] = static_cast<double>(sticking_sum_) / n;
  m["unsolved_steps"] = unsolved_steps_;
  m["max_fingertip_force"] = max_force_;
  m["fingertip_clearance_min"] =
      std::isfinite(fingertip_clearance_min_) ? nlohmann::json(fingertip_clearance_min_) : nlohmann::json();
  return m;
}

std::unique_ptr<Robot> make_fingers_robot(const RobotOptions& options) {
  return std::make_unique<FingersRobot>(options);
}

}  // namespace softinv::robots
