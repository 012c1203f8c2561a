/// @file mesh_generation.cpp
/// Shape-independent parts of mesh generation: dispatch, the search of h for a node count, the cavity
/// surface of the icosahedral body and a legacy VTK ASCII writer.

#include "core/mesh_generation.hpp"

#include <cmath>
#include <fstream>
#include <string>

#include "core/errors.hpp"

namespace softinv {

TetMesh generate_mesh(const ShapeParams& params, double h) {
  struct Visitor {
    double h;
    TetMesh operator()(const BoxParams& p) const { return generate_box(p, h); }
    TetMesh operator()(const RingParams& p) const { return generate_ring(p, h); }
    TetMesh operator()(const TrunkParams& p) const { return generate_trunk(p, h); }
    TetMesh operator()(const IcosahedralBodyParams& p) const { return generate_icosahedral_body(p, h); }
    TetMesh operator()(const CupParams& p) const { return generate_cup(p, h); }
  };
  return std::visit(Visitor{h}, params);
}

double default_size(const ShapeParams& params) {
  return std::visit([](const auto& p) { return std::decay_t<decltype(p)>::default_size; }, params);
}

Index reference_node_count(const ShapeParams& params) {
  return std::visit([](const auto& p) { return std::decay_t<decltype(p)>::reference_nodes; }, params);
}

SizedMesh generate_mesh_for_node_count(const ShapeParams& params, Index target_nodes, double rel_tol,
                                       int max_runs) {
  if (target_nodes < 8) {
    throw InvalidArgument("generate_mesh_for_node_count: expected target_nodes >= 8, got " +
                          std::to_string(target_nodes));
  }
  if (max_runs < 1 || !(rel_tol > 0.0)) {
    throw InvalidArgument("generate_mesh_for_node_count: expected max_runs >= 1 and rel_tol > 0, got " +
                          std::to_string(max_runs) + " and " + std::to_string(rel_tol));
  }
  const double target = static_cast<double>(target_nodes);
  const auto error = [&](const TetMesh& m) {
    return std::abs(static_cast<double>(m.num_nodes()) / target - 1.0);
  };
  // n ≈ C h^-3 for the default size gives the first guess: h = h0 (n0 / target)^(1/3) with n0 the
  // reference count; afterwards the exponent is re-estimated from the last two runs (secant in log-log).
  double h = default_size(params) * std::cbrt(static_cast<double>(reference_node_count(params)) / target);
  SizedMesh best{generate_mesh(params, h), h, 1};
  double prev_h = h;
  double prev_n = static_cast<double>(best.mesh.num_nodes());
  double slope = -3.0;
  for (int run = 1; run < max_runs && error(best.mesh) > rel_tol; ++run) {
    h = prev_h * std::exp(std::log(target / prev_n) / slope);
    TetMesh mesh = generate_mesh(params, h);
    const double n = static_cast<double>(mesh.num_nodes());
    if (std::abs(std::log(h / prev_h)) > 1e-6 && n != prev_n) {
      slope = std::clamp(std::log(n / prev_n) / std::log(h / prev_h), -6.0, -1.5);
    }
    prev_h = h;
    prev_n = n;
    best.runs = run + 1;
    if (error(mesh) < error(best.mesh)) {
      best.mesh = std::move(mesh);
      best.size = h;
    }
  }
  return best;
}

SizedMesh generate_mesh_scaled(const ShapeParams& params, double scale) {
  if (!(scale > 0.0) || !std::isfinite(scale)) {
    throw InvalidArgument("generate_mesh_scaled: expected scale > 0 (finite), got " + std::to_string(scale));
  }
  const double target = std::round(scale * static_cast<double>(reference_node_count(params)));
  return generate_mesh_for_node_count(params, std::max<Index>(8, static_cast<Index>(target)));
}

Eigen::MatrixX3i cavity_surface(const TetMesh& mesh, const IcosahedralBodyParams& params) {
  // Inradius / circumradius of the icosahedron: φ² / √(3 (φ² + 1)) ≈ 0.7947.
  const double phi = 0.5 * (1.0 + std::sqrt(5.0));
  const double inradius = params.radius * phi * phi / std::sqrt(3.0 * (phi * phi + 1.0));
  if (!(params.cavity_radius > 0.0) || !(params.cavity_radius < inradius)) {
    throw InvalidArgument("cavity_surface: expected 0 < cavity_radius < outer inradius (" +
                          std::to_string(inradius) + "), got " + std::to_string(params.cavity_radius));
  }
  const double threshold = 0.5 * (params.cavity_radius + inradius);
  std::vector<Index> rows;
  for (Index f = 0; f < mesh.surface.rows(); ++f) {
    const Vec3 centroid =
        (mesh.V.row(mesh.surface(f, 0)) + mesh.V.row(mesh.surface(f, 1)) + mesh.V.row(mesh.surface(f, 2))) /
        3.0;
    if (centroid.norm() < threshold) rows.push_back(f);
  }
  Eigen::MatrixX3i cavity(static_cast<Index>(rows.size()), 3);
  for (Index i = 0; i < cavity.rows(); ++i)
    cavity.row(i) = mesh.surface.row(rows[static_cast<std::size_t>(i)]);
  return cavity;
}

void write_vtk_ascii(const TetMesh& mesh, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw Error("write_vtk_ascii: cannot open '" + path + "' for writing");
  out.precision(17);
  out << "# vtk DataFile Version 2.0\nsoftinv generated mesh (mm)\nASCII\nDATASET UNSTRUCTURED_GRID\n";
  out << "POINTS " << mesh.V.rows() << " double\n";
  for (Index v = 0; v < mesh.V.rows(); ++v)
    out << mesh.V(v, 0) << ' ' << mesh.V(v, 1) << ' ' << mesh.V(v, 2) << '\n';
  out << "CELLS " << mesh.T.rows() << ' ' << 5 * mesh.T.rows() << '\n';
  for (Index t = 0; t < mesh.T.rows(); ++t) {
    out << "4 " << mesh.T(t, 0) << ' ' << mesh.T(t, 1) << ' ' << mesh.T(t, 2) << ' ' << mesh.T(t, 3) << '\n';
  }
  out << "CELL_TYPES " << mesh.T.rows() << '\n';
  for (Index t = 0; t < mesh.T.rows(); ++t) out << "10\n";
  out << "CELL_DATA " << mesh.T.rows() << "\nSCALARS region int 1\nLOOKUP_TABLE default\n";
  for (Index t = 0; t < mesh.T.rows(); ++t)
    out << (mesh.region.size() == mesh.T.rows() ? mesh.region(t) : 0) << '\n';
  out.close();
  if (!out) throw Error("write_vtk_ascii: failed writing '" + path + "'");
}

}  // namespace softinv
