#pragma once
/// @file gripper_trunk.hpp
/// The gripper trunk of the wrap grasp (robots/trunk_cup.hpp, `trunk-cup-wrap`). The paper grasps its cup
/// with "a bit longer" trunk with "higher low-cut joints" than the SoftRobots tutorial's, and does not give
/// its geometry; this is our design of one. The tutorial's trunk tapers (radius 17.5 → 7 mm) and its cables
/// converge toward the axis (offset 10 → 2 mm), so a pulled cable's moment over the bending stiffness grows
/// about 8-fold toward the tip: it curls tightest at its thin tip and meets a cylinder at 2 points
/// (robots/experiments/README.md). Here the radius is uniform and the cables run parallel to the axis, so
/// that a cable at tension T bends the notched part to a circle of radius ≈ E I / (T · offset), which can
/// follow the cup's wall. The first 50 mm are left solid (16 times stiffer in bending than a notch), so that
/// the curl starts clear of the fixed base.

#include <vector>

#include "core/cable_actuator.hpp"
#include "core/mesh_generation.hpp"

namespace softinv::robots {

/// The gripper's shape: length 238 mm (the tutorial's 195), uniform radius 11 mm, 11 notches cut to half the
/// radius (the tutorial's: 35 %), 6 mm wide every 17.5 mm from z = 50 mm. Built at TrunkParams::default_size
/// it has about 690 nodes (the tutorial trunk: 709).
TrunkParams gripper_trunk_params();

/// Offset of the gripper's cables from its axis, mm.
inline constexpr double gripper_cable_offset = 7.0;

/// The gripper's 8 cables, long ones first as trunk_cables: cable k ∈ 0..3 runs at azimuth k·90° from +y
/// about +z (0: +y, 1: −x, 2: −y, 3: +x), parallel to the axis at gripper_cable_offset; its pull point is
/// on the fixed base (z = 0), and its route points lie in the solid rings between notches (5.5 and 12 mm
/// past each notch's centre, and 7 mm apart before the first), every point inside the mesh. A long cable
/// reaches 2 mm short of the tip (displacement_max 90 mm); a short one ends at mid-length (displacement_max
/// 50 mm). All: pull only, at most 1 mm of change a step.
/// @param[in] mesh    the gripper at rest, generated from `params`
/// @param[in] params  its shape (gripper_trunk_params())
/// @throws InvalidArgument when a route point lies outside `mesh`
std::vector<CableActuator> gripper_cables(const TetMesh& mesh, const TrunkParams& params, int body = 0);

}  // namespace softinv::robots
