#pragma once
/// @file body_options.hpp
/// The options shared by `softinv static`, `simulate` and `compliance`: mesh, material, gravity, fixed nodes,
/// loads; and the body they describe.

#include <CLI/CLI.hpp>
#include <memory>
#include <string>
#include <vector>

#include "core/deformable_body.hpp"

namespace softinv::app {

struct BodyOptions {
  std::string mesh;                  ///< mesh file (VTK, MSH)
  double young = 450.0;              ///< kPa in mm-kg-s units (Pa for an SI mesh)
  double poisson = 0.45;
  double density = 1e-6;             ///< kg/mm³ (kg/m³ for an SI mesh)
  std::string gravity = "0,0,0";     ///< GX,GY,GZ
  std::vector<std::string> fix;      ///< AXIS<VALUE or AXIS>VALUE
  std::vector<std::string> tip_load; ///< AXIS>VALUE:FX,FY,FZ
  std::string model = "corotational";
  double rayleigh_mass = 0.0;
  double rayleigh_stiffness = 0.0;
};

/// Adds --mesh --young --poisson --density --gravity --fix --tip-load --model [--rayleigh-*] to `cmd`.
void add_body_options(CLI::App& cmd, BodyOptions& options, bool with_damping);

/// The body, with its fixed nodes and loads; `loaded` receives the nodes of the loads (or, when there is
/// none, the nodes farthest from the fixed ones along the first --fix axis: the free end).
std::unique_ptr<DeformableBody> make_body(const BodyOptions& options, std::vector<Index>& loaded);

}  // namespace softinv::app
