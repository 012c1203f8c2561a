#pragma once
/// @file scene.hpp
/// A scene: the bodies, effectors, actuators, collision models and control settings of one robot and its
/// surroundings. Robots (robots/) build it; the simulation loop (core/simulation.hpp) steps it.
/// Body indices: the deformable bodies first (0 .. D−1), then the rigid points (D ..).

#include <memory>
#include <optional>
#include <variant>
#include <vector>

#include "core/cable_actuator.hpp"
#include "core/collision_plane.hpp"
#include "core/collision_proximity.hpp"
#include "core/collision_sphere.hpp"
#include "core/deformable_body.hpp"
#include "core/position_effector.hpp"
#include "core/pressure_actuator.hpp"
#include "core/rigid_force_actuator.hpp"
#include "core/rigid_point_body.hpp"
#include "core/stiffness_actuator.hpp"

namespace softinv {

/// Any actuator of the paper's robots.
using Actuator = std::variant<CableActuator, PressureActuator, StiffnessActuator, RigidForceActuator>;

/// Nodes of a deformable body against a rigid plane.
struct PlaneContactModel {
  int body = 0;
  std::vector<Index> nodes;  ///< candidate nodes (e.g. the surface nodes)
  PlaneObstacle plane;
};

/// A sphere (fixed, or carried by a rigid point body) against a deformable body's surface.
struct SphereContactModel {
  int surface_body = 0;
  SphereObstacle sphere;
};

/// Surface nodes of body a against the surface triangles of body b (deformable against deformable).
struct MeshContactModel {
  int body_a = 0;
  std::vector<Index> nodes_a;
  int body_b = 1;
};

/// The QPCC's well-posedness settings (paper, section III-E).
struct ControlSettings {
  double energy_weight = 0.0;            ///< ε of the mechanical-work term
  bool scale_energy_weight = true;       ///< ε ← ε ‖Q‖∞ / ‖Waa‖∞, as the reference implementation
  double contact_energy_weight = 0.0;    ///< ε_c of the contact-work variant (qpcc::Problem); 0: the paper's
  std::optional<double> min_total_normal_force;  ///< Σ λn ≥ this, mN
  /// Coulomb friction μ of every contact (the QPCC's friction variant, qpcc::Problem): sticking within the
  /// friction pyramid or sliding along its reference slip. None: the paper's sticking-or-inactive contacts.
  std::optional<double> friction_coefficient;
  bool friction_sliding = true;  ///< with friction: false keeps every closed contact sticking (qpcc::Problem)
};

/// At which positions the collision models look for contacts. The contact rows (gaps, δ_free) are always
/// evaluated at the free-motion positions.
enum class ContactDetection {
  FreePositions,  ///< at the free-motion positions x_free
  StepStart,      ///< at the positions x(t) of the start of the step, as SOFA's FreeMotionAnimationLoop (whose
                  ///< detection may run alongside the free motion): a feature becomes a contact when it is
                  ///< within the alarm distance at x(t), not when the free motion (gravity's h² g) brings it there
};

struct Scene {
  std::vector<std::unique_ptr<DeformableBody>> deformables;
  std::vector<RigidPointBody> rigid_points;
  std::vector<PositionEffector> effectors;
  std::vector<Actuator> actuators;
  std::vector<PlaneContactModel> plane_contacts;
  std::vector<SphereContactModel> sphere_contacts;
  std::vector<MeshContactModel> mesh_contacts;
  ProximityParams proximity;
  ControlSettings control;
  double dt = 0.01;  ///< s
  ContactDetection contact_detection = ContactDetection::FreePositions;

  [[nodiscard]] int num_bodies() const { return static_cast<int>(deformables.size() + rigid_points.size()); }
  [[nodiscard]] bool is_rigid(int body) const { return body >= static_cast<int>(deformables.size()); }
  /// Positions of every body, in body order.
  [[nodiscard]] std::vector<Eigen::VectorXd> positions() const;
  /// Total DoFs over all bodies.
  [[nodiscard]] Index num_dofs() const;
};

}  // namespace softinv
