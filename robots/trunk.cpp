/// @file trunk.cpp
/// The `trunk` tutorial of SoftRobots.Inverse, without contacts: the trunk (robots/trunk_cup.hpp: the published
/// material, base and 8 cables) with its tip (0, 0, z_tip) as controlled point, for comparing per-step timings
/// and behaviour with SOFA's. The tip's target, in the x–y plane (z is left free: a bent trunk's tip comes
/// back toward the base), goes from the rest tip to (kRadius, 0) over kReachSteps, runs once round the circle
/// of radius kRadius about the trunk's axis over kCircleSteps, and is held there for kHoldSteps.

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/cable_actuator.hpp"
#include "core/point_embedding.hpp"
#include "robots/robot_catalog.hpp"
#include "robots/trunk_cup.hpp"

namespace softinv::robots {

namespace {

constexpr double kTrunkEnergyWeight = 0.1;    // published for the trunk
constexpr double kTrunkMaxTargetShift = 5.0;  // mm per step
constexpr double kTipEmbedding = 1.0;     // mm: the tip point may lie this far outside the coarse mesh
constexpr double kRadius = 20.0;          // mm: circle of the tip's target about the trunk's axis
constexpr int kReachSteps = 60;
constexpr int kCircleSteps = 200;
constexpr int kHoldSteps = 60;

class TrunkRobot final : public Robot {
 public:
  explicit TrunkRobot(const RobotOptions& options) {
    const TetMesh mesh = trunk_mesh(options);
    auto body = std::make_unique<DeformableBody>(mesh, trunk_young, trunk_poisson, trunk_body_settings());
    body->fix_nodes(trunk_base_nodes(mesh));
    for (auto& cable : trunk_cables(mesh, 0)) scene_.actuators.emplace_back(std::move(cable));
    start_ = Vec3(0.0, 0.0, mesh.V.col(2).maxCoeff());
    PositionEffector effector = PositionEffector::at_point(embed_point(mesh, start_, 0, "trunk tip", kTipEmbedding));
    effector.set_axes({true, true, false});
    effector.set_max_target_shift(kTrunkMaxTargetShift);
    effector.set_target(start_);
    scene_.effectors.push_back(std::move(effector));
    scene_.deformables.push_back(std::move(body));
    scene_.control.energy_weight = kTrunkEnergyWeight;
    scene_.control.scale_energy_weight = true;
    scene_.dt = 0.01;
  }

  [[nodiscard]] std::string name() const override { return "trunk"; }
  [[nodiscard]] int default_steps() const override { return kReachSteps + kCircleSteps + kHoldSteps; }

  void update_targets(int step, double /*time*/) override {
    const double reach = std::min(1.0, static_cast<double>(step) / kReachSteps);
    const double angle = 2.0 * std::numbers::pi * std::clamp(step - kReachSteps, 0, kCircleSteps) / kCircleSteps;
    const Vec3 on_circle(kRadius * std::cos(angle), kRadius * std::sin(angle), 0.0);
    scene_.effectors.front().set_target(start_ + reach * on_circle);
  }

  void observe(const StepRecord& record) override {
    const double e = (record.effector_positions.front() - record.effector_targets.front()).head<2>().norm();
    if (++steps_ > kReachSteps) {
      error_sum_ += e;
      error_max_ = std::max(error_max_, e);
    }
    final_error_ = e;
  }

  [[nodiscard]] nlohmann::json measures() const override {
    const int n = std::max(steps_ - kReachSteps, 1);
    return {{"circle_mean_error", error_sum_ / n}, {"circle_max_error", error_max_}, {"final_error", final_error_}};
  }
  [[nodiscard]] std::vector<std::string> body_names() const override { return {"trunk"}; }

 private:
  Vec3 start_ = Vec3::Zero();
  double error_sum_ = 0.0, error_max_ = 0.0, final_error_ = 0.0;
  int steps_ = 0;
};

}  // namespace

std::unique_ptr<Robot> make_trunk_robot(const RobotOptions& options) { return std::make_unique<TrunkRobot>(options); }

}  // namespace softinv::robots
