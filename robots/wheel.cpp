/// @file wheel.cpp
/// The `wheel` tutorial: the circular robot's ring and cables (robots/circular.hpp) without contacts, as
/// the SoftRobots.Inverse tutorial, for comparing per-step timings with SOFA's. The ring hangs from its
/// bottom: every node within kFixedBand mm of the lowest point of the rim (y ≤ y_min + kFixedBand; about
/// 10 nodes at size 1) is fixed. The effector is the top of the rim (the node nearest to (0, y_max, t/2)):
/// the cables, pull only, lower it and sway it sideways; its target goes down by kDrop mm, then swings
/// ±kSway mm across and back to the centre.

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/cable_actuator.hpp"
#include "core/mesh.hpp"
#include "robots/circular.hpp"
#include "robots/robot_catalog.hpp"

namespace softinv::robots {

namespace {

constexpr double kWheelYoung = 500.0;  // kPa, as the circular robot
constexpr double kWheelPoisson = 0.3;
constexpr double kWheelEnergyWeight =
    1e-3;  // QPInverseProblemSolver's default epsilon (the tutorial sets none)
constexpr double kWheelMaxTargetShift = 5.0;  // mm per step
constexpr double kFixedBand = 0.5;       // mm above the lowest node
constexpr double kDrop = 4.0;            // mm
constexpr double kSway = 3.0;            // mm
constexpr int kDropSteps = 50;
constexpr int kSwayPeriod = 200;  // steps of one full left–right swing
constexpr int kSteps = kDropSteps + kSwayPeriod + 50;

/// Node nearest to p, mm.
class WheelRobot final : public Robot {
 public:
  explicit WheelRobot(const RobotOptions& options) {
    const TetMesh mesh = ring_mesh(options);
    auto body = std::make_unique<DeformableBody>(mesh, kWheelYoung, kWheelPoisson, ring_body_settings());
    const double y_min = mesh.V.col(1).minCoeff();
    std::vector<Index> fixed;
    for (Index i = 0; i < mesh.num_nodes(); ++i) {
      if (mesh.V(i, 1) <= y_min + kFixedBand) fixed.push_back(i);
    }
    body->fix_nodes(fixed);
    const double z_mid = 0.5 * (mesh.V.col(2).minCoeff() + mesh.V.col(2).maxCoeff());
    const Index top = nearest_node(mesh.V, Vec3(0.0, mesh.V.col(1).maxCoeff(), z_mid));
    start_ = mesh.V.row(top).transpose();
    for (auto& cable : wheel_cables(mesh, 0)) scene_.actuators.emplace_back(std::move(cable));
    PositionEffector effector = PositionEffector::at_node(0, top);
    effector.set_axes({true, true, false});
    effector.set_max_target_shift(kWheelMaxTargetShift);
    effector.set_target(start_);
    scene_.effectors.push_back(std::move(effector));
    scene_.deformables.push_back(std::move(body));
    scene_.control.energy_weight = kWheelEnergyWeight;
    scene_.control.scale_energy_weight = true;
    scene_.dt = 0.01;
  }

  [[nodiscard]] std::string name() const override { return "wheel"; }
  [[nodiscard]] int default_steps() const override { return kSteps; }

  void update_targets(int step, double /*time*/) override {
    const double drop = kDrop * std::min(1.0, static_cast<double>(step) / kDropSteps);
    const int s = std::clamp(step - kDropSteps, 0, kSwayPeriod);
    const double sway = kSway * std::sin(2.0 * std::numbers::pi * s / kSwayPeriod);
    scene_.effectors.front().set_target(start_ + Vec3(sway, -drop, 0.0));
  }

  void observe(const StepRecord& record) override {
    const double e = (record.effector_positions.front() - record.effector_targets.front()).head<2>().norm();
    error_sum_ += e;
    error_max_ = std::max(error_max_, e);
    final_error_ = e;
    ++steps_;
  }

  [[nodiscard]] nlohmann::json measures() const override {
    return {{"mean_error", steps_ > 0 ? error_sum_ / steps_ : 0.0},
            {"max_error", error_max_},
            {"final_error", final_error_}};
  }
  [[nodiscard]] std::vector<std::string> body_names() const override { return {"ring"}; }

 private:
  Vec3 start_ = Vec3::Zero();
  double error_sum_ = 0.0, error_max_ = 0.0, final_error_ = 0.0;
  int steps_ = 0;
};

}  // namespace

std::unique_ptr<Robot> make_wheel_robot(const RobotOptions& options) {
  return std::make_unique<WheelRobot>(options);
}

}  // namespace softinv::robots
