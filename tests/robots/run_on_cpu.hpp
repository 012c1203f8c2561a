#pragma once
/// @file run_on_cpu.hpp
/// The robot tests' driver: a robot's first `steps` steps on the cpu backend with the pivoting QPCC.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/compliance_backend.hpp"
#include "robots/robot.hpp"
#include "solvers/pivoting.hpp"

namespace softinv::robots::testing {

/// Runs `steps` steps (Simulation::step throws NumericalError on a NaN; the final positions of every body
/// are checked finite again here) and returns the robot's measures.
inline nlohmann::json run_on_cpu(Robot& robot, int steps) {
  Scene& s = robot.scene();
  qpcc::PivotingSolver solver;
  Simulation sim(s, [](Index n) { return make_backend(BackendKind::Cpu, n); }, solver);
  for (int k = 1; k <= steps; ++k) {
    robot.update_targets(k, k * s.dt);
    robot.observe(sim.step());
  }
  for (const auto& body : s.deformables) EXPECT_TRUE(body->x.allFinite());
  return robot.measures();
}

}  // namespace softinv::robots::testing
