#include "robots/robot_catalog.hpp"

#include "core/errors.hpp"

namespace softinv::robots {

const std::vector<RobotDescription>& robot_catalog() {
  static const std::vector<RobotDescription> catalog = {
      {RobotKind::Circular, "circular", "ring with 4 cables rolling on a slope (paper Fig. 5-6; 746 nodes)"},
      {RobotKind::Spherical, "spherical",
       "icosahedral body, 20 stiffness cells + a pressure cavity, rolling (Fig. 4, 7)"},
      {RobotKind::TrunkCup, "trunk-cup", "cable trunk holding a deformable cup against gravity (Fig. 8, 10)"},
      {RobotKind::TrunkCupWrap, "trunk-cup-wrap",
       "gripper trunk curled around a deformable cup lying across it (the cup overlaps the trunk: a "
       "benchmark, not a valid grasp; paper/README.md)"},
      {RobotKind::Fingers, "fingers", "soft bar held and shaped by three rigid 3-DoF fingertips (Fig. 11)"},
      {RobotKind::Trunk, "trunk", "SoftRobots tutorial: the cable trunk, tip effector, no contact"},
      {RobotKind::Wheel, "wheel", "SoftRobots tutorial: the 4-cable ring alone, no contact"},
  };
  return catalog;
}

RobotKind parse_robot_kind(std::string_view name) {
  std::string names;
  for (const auto& d : robot_catalog()) {
    if (d.name == name) return d.kind;
    names += (names.empty() ? "" : ", ") + d.name;
  }
  throw InvalidArgument("expected a robot among " + names + ", got '" + std::string(name) + "'");
}

std::unique_ptr<Robot> make_robot(RobotKind kind, const RobotOptions& options) {
  switch (kind) {
    case RobotKind::Circular: return make_circular_robot(options);
    case RobotKind::Spherical: return make_spherical_robot(options);
    case RobotKind::TrunkCup: return make_trunk_cup_robot(options);
    case RobotKind::TrunkCupWrap:
      return make_trunk_cup_wrap_robot(options);
    case RobotKind::Fingers: return make_fingers_robot(options);
    case RobotKind::Trunk: return make_trunk_robot(options);
    case RobotKind::Wheel: return make_wheel_robot(options);
  }
  throw InvalidArgument("make_robot: unknown robot kind");
}

}  // namespace softinv::robots
