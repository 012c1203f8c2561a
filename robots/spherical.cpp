#include "robots/spherical.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Geometry>

#include "core/collision_plane.hpp"
#include "core/collision_surface.hpp"
#include "core/errors.hpp"
#include "core/mesh.hpp"
#include "core/mesh_generation.hpp"
#include "robots/robot_catalog.hpp"

namespace softinv::robots {

namespace {

constexpr double kFloorContactDistance = 0.0;  // mm
constexpr double kFlatTolerance = 1e-3;   // mm: gmsh puts a flat face's nodes on its plane to round-off

/// Rows of mesh.surface on the outer icosahedron (not the cavity), as cavity_surface splits them.
std::vector<Index> outer_triangles(const TetMesh& mesh, const IcosahedralBodyParams& params) {
  const Eigen::MatrixX3i cavity = cavity_surface(mesh, params);
  double threshold = 0.0;  // largest cavity-triangle centroid norm
  for (Index f = 0; f < cavity.rows(); ++f) {
    const Vec3 c = (mesh.V.row(cavity(f, 0)) + mesh.V.row(cavity(f, 1)) + mesh.V.row(cavity(f, 2))) / 3.0;
    threshold = std::max(threshold, c.norm());
  }
  std::vector<Index> rows;
  for (Index f = 0; f < mesh.surface.rows(); ++f) {
    const Vec3 c =
        (mesh.V.row(mesh.surface(f, 0)) + mesh.V.row(mesh.surface(f, 1)) + mesh.V.row(mesh.surface(f, 2))) / 3.0;
    if (c.norm() > threshold) rows.push_back(f);
  }
  return rows;
}

/// Turns the mesh about the origin so that the outer face most facing −z faces exactly −z; returns the
/// outer-surface nodes.
std::vector<Index> rest_on_a_face(TetMesh& mesh, const IcosahedralBodyParams& params) {
  const std::vector<Index> outer = outer_triangles(mesh, params);
  if (outer.empty()) throw MeshError("spherical: the icosahedral body has no outer surface triangle");
  Index lowest = outer.front();
  for (const Index f : outer) {
    if (surface_triangle_normal(mesh, f).z() < surface_triangle_normal(mesh, lowest).z()) lowest = f;
  }
  const Eigen::Matrix3d R =
      Eigen::Quaterniond::FromTwoVectors(surface_triangle_normal(mesh, lowest), -Vec3::UnitZ())
          .toRotationMatrix();
  mesh.V = (mesh.V * R.transpose()).eval();
  Eigen::MatrixX3i F(static_cast<Index>(outer.size()), 3);
  for (Index i = 0; i < F.rows(); ++i) F.row(i) = mesh.surface.row(outer[static_cast<std::size_t>(i)]);
  return surface_nodes(F);
}

/// The node of `nodes` maximising a·x, ties (within the flat tolerance) broken by b·x.
Index extreme_node(const TetMesh& mesh, const std::vector<Index>& nodes, const Vec3& a, const Vec3& b) {
  Index best = nodes.front();
  for (const Index i : nodes) {
    const Vec3 p = mesh.V.row(i), q = mesh.V.row(best);
    const double da = a.dot(p - q);
    if (da > kFlatTolerance || (da > -kFlatTolerance && b.dot(p - q) > 0.0)) best = i;
  }
  return best;
}

/// The bottom face's farthest node from the vertical axis through its centroid: a vertex of the face (the
/// direction from it through the centroid is perpendicular to the opposite edge).
Index far_bottom_vertex(const TetMesh& mesh, const std::vector<Index>& outer_nodes, double z_min) {
  Index far_vertex = extreme_node(mesh, outer_nodes, -Vec3::UnitZ(), Vec3::UnitX());
  for (const Index i : outer_nodes) {
    if (mesh.V(i, 2) < z_min + kFlatTolerance &&
        mesh.V.row(i).head<2>().norm() > mesh.V.row(far_vertex).head<2>().norm())
      far_vertex = i;
  }
  return far_vertex;
}

/// The body's settings: corotational, uniform mass, the scenario's Rayleigh damping, gravity along −z.
BodySettings spherical_body_settings(const SphericalScenario& scenario) {
  BodySettings settings;
  settings.model = ElasticModel::Corotational;
  settings.mass_model = MassModel::Uniform;
  settings.total_mass = scenario.total_mass;
  settings.rayleigh_mass = scenario.rayleigh_mass;
  settings.rayleigh_stiffness = scenario.rayleigh_stiffness;
  settings.gravity = Vec3(0.0, 0.0, -kStandardGravity);
  return settings;
}

}  // namespace

double SphericalScenario::progress_at(int step) const {
  if (roll_steps <= 0) return step > settle_steps ? 1.0 : 0.0;
  return std::clamp(static_cast<double>(step - settle_steps) / roll_steps, 0.0, 1.0);
}

std::vector<Index> spread_nodes(const Eigen::MatrixX3d& V, const std::vector<Index>& nodes, int count) {
  if (count < 1) throw InvalidArgument("spread_nodes: expected count >= 1, got " + std::to_string(count));
  if (nodes.empty()) return {};
  std::vector<double> distance(nodes.size(), std::numeric_limits<double>::infinity());
  std::vector<Index> chosen;
  std::size_t next = 0;
  while (chosen.size() < std::min(nodes.size(), static_cast<std::size_t>(count))) {
    chosen.push_back(nodes[next]);
    for (std::size_t k = 0; k < nodes.size(); ++k) {
      distance[k] = std::min(distance[k], (V.row(nodes[k]) - V.row(nodes[next])).norm());
    }
    next = static_cast<std::size_t>(std::max_element(distance.begin(), distance.end()) - distance.begin());
  }
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

Vec3 rolled_point(const Vec3& p0, const Vec3& c0, const Vec3& d, const Vec3& n, double r, double s) {
  const Eigen::AngleAxisd rotation(s / r, n.cross(d));
  return c0 + s * d + rotation * (p0 - c0);
}

SphericalRobot::SphericalRobot(const RobotOptions& options, const SphericalScenario& scenario) : scenario_(scenario) {
  if (!(options.size > 0.0) || !std::isfinite(options.size)) {
    throw InvalidArgument("spherical: expected a finite size > 0, got " + std::to_string(options.size));
  }
  if (!options.mesh.empty()) {
    throw InvalidArgument("spherical: expected no --mesh (the 20 cells need the generator's regions), got '" +
                          options.mesh + "'");
  }
  const IcosahedralBodyParams params;
  TetMesh mesh = generate_mesh_scaled(params, options.size).mesh;
  const std::vector<Index> outer_nodes = rest_on_a_face(mesh, params);
  const double z_min = mesh.V.col(2).minCoeff();
  // The bottom face's centroid is under the origin: the robot rolls from its farthest vertex through it.
  const Index far_vertex = far_bottom_vertex(mesh, outer_nodes, z_min);
  direction_ = Vec3(-mesh.V(far_vertex, 0), -mesh.V(far_vertex, 1), 0.0).normalized();
  // The vertex lies at the face's circumradius, twice its inradius: the next face's centroid is that far.
  goal_distance_ = scenario.goal_distance > 0.0 ? scenario.goal_distance : mesh.V.row(far_vertex).head<2>().norm();

  auto body = std::make_unique<DeformableBody>(mesh, scenario.young, scenario.poisson,
                                               spherical_body_settings(scenario));
  rest_barycentre_ = mean_position(body->x);
  rolling_radius_ = rest_barycentre_.z() - z_min;

  const StiffnessLimits stiffness{scenario.young / scenario.young_ratio, scenario.young * scenario.young_ratio,
                                  scenario.max_relative_change};
  for (int region = 0; region < 20; ++region) scene_.actuators.emplace_back(StiffnessActuator(0, body->elastic(), region, stiffness));
  ActuatorLimits pressure;
  pressure.force_min = 0.0;
  pressure.force_max = scenario.max_pressure;
  scene_.actuators.emplace_back(PressureActuator(0, cavity_surface(mesh, params), body->x, pressure));

  scene_.plane_contacts.push_back(
      {0, spread_nodes(mesh.V, outer_nodes, scenario.candidate_count), PlaneObstacle{Vec3(0.0, 0.0, z_min), Vec3::UnitZ()}});
  scene_.proximity = {scenario.alarm_distance, kFloorContactDistance};
  scene_.contact_detection = ContactDetection::StepStart;

  // Controlled: the barycentre, a node of the top face (its front-most) and the front-most node.
  const Index top = extreme_node(mesh, outer_nodes, Vec3::UnitZ(), direction_);
  const Index front = extreme_node(mesh, outer_nodes, direction_, Vec3::UnitZ());
  scene_.effectors.push_back(PositionEffector::at_centre(0, mesh.num_nodes()));
  scene_.effectors.push_back(PositionEffector::at_node(0, top));
  scene_.effectors.push_back(PositionEffector::at_node(0, front));
  rest_points_ = {rest_barycentre_, Vec3(mesh.V.row(top)), Vec3(mesh.V.row(front))};
  for (std::size_t k = 0; k < scene_.effectors.size(); ++k) {
    scene_.effectors[k].set_max_target_shift(scenario.max_target_shift);
    scene_.effectors[k].set_target(rest_points_[k]);
  }
  scene_.deformables.push_back(std::move(body));
  scene_.control.energy_weight = scenario.energy_weight;
  scene_.control.scale_energy_weight = true;
  scene_.dt = 0.01;
  young_min_ = young_max_ = scenario.young;
}

void SphericalRobot::update_targets(int step, double /*time*/) {
  const double s = goal_distance_ * scenario_.progress_at(step);
  for (std::size_t k = 0; k < scene_.effectors.size(); ++k) {
    scene_.effectors[k].set_target(rolled_point(rest_points_[k], rest_barycentre_, direction_, Vec3::UnitZ(), rolling_radius_, s));
  }
}

void SphericalRobot::observe(const StepRecord& record) {
  ++steps_;
  for (const PlaneContactModel& c : scene_.plane_contacts) {
    plane_depth_max_ =
        std::max(plane_depth_max_,
                 depth_below_plane(scene_.deformables[static_cast<std::size_t>(c.body)]->x, c.plane));
  }
  const Vec3& p = record.effector_positions.front();
  advance_ = (p - rest_barycentre_).dot(direction_);
  max_advance_ = std::max(max_advance_, advance_);
  final_error_ = (p - goal()).norm();
  contacts_sum_ += record.contacts;
  contacts_max_ = std::max(contacts_max_, record.contacts);
  if (record.status != qpcc::Status::solved) ++unsolved_steps_;
  young_min_ = std::numeric_limits<double>::infinity();
  young_max_ = 0.0;
  for (const Actuator& a : scene_.actuators) {
    if (const auto* s = std::get_if<StiffnessActuator>(&a)) {
      young_min_ = std::min(young_min_, s->young());
      young_max_ = std::max(young_max_, s->young());
    }
  }
  if (record.actuation.size() > 0) pressure_ = record.actuation(record.actuation.size() - 1);
}

nlohmann::json SphericalRobot::measures() const {
  const double mean_contacts = steps_ > 0 ? static_cast<double>(contacts_sum_) / steps_ : 0.0;
  return {{"plane_depth_max", plane_depth_max_}, {"rolled_distance", advance_},
          {"max_advance", max_advance_},         {"final_error", final_error_},
          {"mean_contacts", mean_contacts},      {"mean_contact_variables", 3.0 * mean_contacts},
          {"max_contacts", contacts_max_},       {"unsolved_steps", unsolved_steps_},
          {"final_pressure", pressure_},         {"final_young_min", young_min_},
          {"final_young_max", young_max_}};
}

std::unique_ptr<Robot> make_spherical_robot(const RobotOptions& options) {
  return std::make_unique<SphericalRobot>(options);
}

}  // namespace softinv::robots
