#pragma once
/// @file robot.hpp
/// A robot of the paper: a small, readable definition that builds a Scene (geometry, material, fixed parts,
/// actuators and limits, effectors and their target trajectory, contacts), moves its targets each step and
/// keeps its own measures. The loop itself is core/simulation.hpp; robots/robot_runner.hpp drives it.

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/scene.hpp"
#include "core/simulation.hpp"

namespace softinv::robots {

/// What a user may change from the command line.
struct RobotOptions {
  double size = 1.0;        ///< DoF scale: 1 = the paper's size, 10 = about ten times its DoFs
  std::string mesh;         ///< a mesh file replacing the generated main body (e.g. ../shared/meshes/wheel.vtk)
  double slope_deg = 10.0;  ///< the circular robot's slope
  /// trunk-cup: minimum spacing of the cup's contact candidate nodes, mm (subsample_nodes); 0: every surface
  /// node; < 0 (default): the paper's contact resolution, i.e. every node at size ≤ 1 and a 3 mm sample on a
  /// refined cup (size > 1), so that the contacts do not multiply with the DoFs (robots/trunk_cup.cpp)
  double contact_spacing = -1.0;
};

/// One robot scenario. Derived classes fill scene_ in their constructor.
class Robot {
 public:
  virtual ~Robot() = default;
  Robot(const Robot&) = delete;
  Robot& operator=(const Robot&) = delete;

  [[nodiscard]] virtual std::string name() const = 0;
  /// Steps of the default scenario.
  [[nodiscard]] virtual int default_steps() const = 0;
  /// Time step of the default scenario, s.
  [[nodiscard]] double dt() const { return scene_.dt; }
  /// Sets the effector targets of the coming step (called before each Simulation::step).
  virtual void update_targets(int step, double time) = 0;
  /// Accumulates the robot's own measures after a step.
  virtual void observe(const StepRecord& record) = 0;
  /// The robot's own measures for summary.json (e.g. "rolled_distance").
  [[nodiscard]] virtual nlohmann::json measures() const = 0;
  /// Names of the deformable bodies, for output files (e.g. {"trunk", "cup"}).
  [[nodiscard]] virtual std::vector<std::string> body_names() const = 0;

  [[nodiscard]] Scene& scene() { return scene_; }
  [[nodiscard]] const Scene& scene() const { return scene_; }

 protected:
  Robot() = default;
  Scene scene_;
};

}  // namespace softinv::robots
