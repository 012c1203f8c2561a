#pragma once
/// @file node_selector.hpp
/// Node selections written as text on the command line: "x<0.0001" (every node whose x is below 0.0001),
/// "z>194.5"; and loads "x>0.0999:0,0,-0.01" (a selection and a total force).

#include <string>
#include <vector>

#include "core/types.hpp"

namespace softinv {

/// A half-space selection of nodes by one coordinate.
struct NodeSelector {
  int axis = 0;         ///< 0, 1, 2 for x, y, z
  bool below = true;    ///< true for '<', false for '>'
  double value = 0.0;   ///< threshold, in the mesh's length unit
};

/// Parses "x<0.5", "y>-3", "z<1e-4"; throws InvalidArgument "expected AXIS<VALUE or AXIS>VALUE, got ...".
NodeSelector parse_node_selector(const std::string& text);

/// Parses "x>0.0999:0,0,-0.01" into a selector and a total force.
std::pair<NodeSelector, Vec3> parse_selected_load(const std::string& text);

/// Parses "GX,GY,GZ" (three finite numbers).
Vec3 parse_vec3(const std::string& text);

/// Indices of the nodes of V (#V × 3) that the selector keeps (strict inequality).
std::vector<Index> select_nodes(const Eigen::MatrixX3d& V, const NodeSelector& selector);

}  // namespace softinv
