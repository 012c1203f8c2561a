#pragma once
/// @file robot_catalog.hpp
/// The robots by name: `circular`, `spherical`, `trunk-cup`, `fingers`, and the SoftRobots tutorials
/// `trunk` and `wheel`. Each is defined in its own file robots/<name>.cpp.

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "robots/robot.hpp"

namespace softinv::robots {

enum class RobotKind { Circular, Spherical, TrunkCup, TrunkCupWrap, Fingers, Trunk, Wheel };

struct RobotDescription {
  RobotKind kind;
  std::string name;         ///< as on the command line
  std::string description;  ///< one line
};

/// Every robot, in the paper's order.
const std::vector<RobotDescription>& robot_catalog();

/// Throws InvalidArgument listing the valid names.
RobotKind parse_robot_kind(std::string_view name);

std::unique_ptr<Robot> make_robot(RobotKind kind, const RobotOptions& options);

// One per robot file.
std::unique_ptr<Robot> make_circular_robot(const RobotOptions& options);
std::unique_ptr<Robot> make_spherical_robot(const RobotOptions& options);
std::unique_ptr<Robot> make_trunk_cup_robot(const RobotOptions& options);
std::unique_ptr<Robot> make_trunk_cup_wrap_robot(const RobotOptions& options);
std::unique_ptr<Robot> make_fingers_robot(const RobotOptions& options);
std::unique_ptr<Robot> make_trunk_robot(const RobotOptions& options);
std::unique_ptr<Robot> make_wheel_robot(const RobotOptions& options);

}  // namespace softinv::robots
