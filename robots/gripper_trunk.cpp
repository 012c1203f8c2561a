#include "robots/gripper_trunk.hpp"

#include <cmath>

namespace softinv::robots {

namespace {

/// (0, r, z) turned by k quarter turns about +z.
Vec3 at_azimuth(double r, double z, int k) {
  const Vec3 p[4] = {{0.0, r, z}, {-r, 0.0, z}, {0.0, -r, z}, {r, 0.0, z}};
  return p[k];
}

/// The route's heights, mm: 7 mm apart from 20 mm up to the first notch, then two per solid ring.
std::vector<double> route_heights(const TrunkParams& p) {
  std::vector<double> z;
  for (int k = 0; 20.0 + 7.0 * k < p.first_notch - 0.5 * p.notch_width - 1.0; ++k) z.push_back(20.0 + 7.0 * k);
  for (int j = 0; j < p.notch_count; ++j) {
    const double c = p.first_notch + j * p.notch_pitch;
    for (const double dz : {5.5, 12.0}) {
      if (c + dz < p.length - 1.0) z.push_back(c + dz);
    }
  }
  z.push_back(p.length - 2.0);
  return z;
}

}  // namespace

TrunkParams gripper_trunk_params() {
  TrunkParams p;
  p.length = 238.0;
  p.base_radius = 11.0;
  p.tip_radius = 11.0;
  p.first_notch = 50.0;
  p.notch_pitch = 17.5;
  p.notch_width = 6.0;
  p.notch_depth = 0.5;
  p.notch_count = 11;
  return p;
}

std::vector<CableActuator> gripper_cables(const TetMesh& mesh, const TrunkParams& params, int body) {
  const std::vector<double> heights = route_heights(params);
  const double mid = 0.5 * (params.first_notch + params.length);
  std::vector<CableActuator> cables;
  for (const bool is_long : {true, false}) {
    ActuatorLimits limits;
    limits.force_min = 0.0;
    limits.displacement_max = is_long ? 90.0 : 50.0;
    limits.max_displacement_change = 1.0;
    for (int k = 0; k < 4; ++k) {
      std::vector<Vec3> points;
      for (const double z : heights) {
        if (is_long || z <= mid) points.push_back(at_azimuth(gripper_cable_offset, z, k));
      }
      cables.push_back(make_cable(mesh, body, points, at_azimuth(gripper_cable_offset, 0.0, k), limits));
    }
  }
  return cables;
}

}  // namespace softinv::robots
