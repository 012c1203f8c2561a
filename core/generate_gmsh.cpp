/// @file generate_gmsh.cpp
/// The gmsh-meshed shapes: ring, notched tapered trunk and open cup (OpenCASCADE kernel), icosahedral
/// body with 20 conforming cells (built-in kernel, planar faces shared between cells).
///
/// gmsh is not thread-safe: these functions must be called from one thread at a time.

#include <gmsh.h>
#include <omp.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <map>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "core/errors.hpp"
#include "core/mesh_generation.hpp"

namespace softinv {
namespace {

using DimTags = std::vector<std::pair<int, int>>;

/// Initialises gmsh once per process, quiet and without reading configuration files.
void ensure_gmsh_initialized() {
  static const bool initialized = [] {
    std::array<char*, 3> argv{const_cast<char*>("softinv"), const_cast<char*>("-v"), const_cast<char*>("0")};
    gmsh::initialize(static_cast<int>(argv.size()), argv.data(), /*readConfigFiles=*/false);
    gmsh::option::setNumber("General.Terminal", 0);
    std::atexit([] { gmsh::finalize(); });
    return true;
  }();
  (void)initialized;
}

/// Whether this gmsh build has the Netgen optimiser (Debian's 4.8 build has not; it then uses gmsh's own).
bool gmsh_has_netgen() {
  static const bool has = [] {
    std::string options;
    gmsh::option::getString("General.BuildOptions", options);
    return options.find("Netgen") != std::string::npos;
  }();
  return has;
}

/// A gmsh model that lives for one generator call: created with the meshing options for element length h,
/// removed on destruction (also when generation throws). gmsh applies General.NumThreads (1 here, for
/// deterministic meshes) with omp_set_num_threads, which would leave every later OpenMP region of the calling
/// thread serial: the destructor restores the caller's thread count.
class ScopedGmshModel {
 public:
  ScopedGmshModel(const std::string& name, double h) : saved_threads_(omp_get_max_threads()) {
    ensure_gmsh_initialized();
    gmsh::model::add(name);
    gmsh::option::setNumber("General.NumThreads", 1);  // deterministic meshes
    gmsh::option::setNumber("Mesh.MeshSizeMin", 0.0);
    gmsh::option::setNumber("Mesh.MeshSizeMax", h);
    gmsh::option::setNumber("Mesh.MeshSizeFromPoints", 0);
    gmsh::option::setNumber("Mesh.MeshSizeFromCurvature", 0);
    gmsh::option::setNumber("Mesh.Algorithm3D", 1);  // Delaunay
    gmsh::option::setNumber("Mesh.Optimize", 1);     // gmsh's own tet optimiser
    if (gmsh_has_netgen()) gmsh::option::setNumber("Mesh.OptimizeNetgen", 1);
  }
  ~ScopedGmshModel() {
    try {
      gmsh::model::remove();
    } catch (...) {  // NOLINT(bugprone-empty-catch): nothing to do if gmsh cannot remove the model
    }
    omp_set_num_threads(saved_threads_);
  }
  ScopedGmshModel(const ScopedGmshModel&) = delete;
  ScopedGmshModel& operator=(const ScopedGmshModel&) = delete;

 private:
  int saved_threads_;
};

void check_positive(const std::string& shape, double value, const char* name) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw InvalidArgument("generate_" + shape + ": expected " + name + " > 0 (finite), got " +
                          std::to_string(value));
  }
}

void check_less(const std::string& shape, double a, const char* a_name, double b, const char* b_name) {
  if (!(a < b)) {
    throw InvalidArgument("generate_" + shape + ": expected " + a_name + " < " + b_name + " (" +
                          std::to_string(b) + "), got " + std::to_string(a));
  }
}

/// Generates the 3D mesh of the current model and collects the tetrahedra of each (volume tag, region).
/// Nodes used by a tet are renumbered densely in the order gmsh lists them; tets are oriented positively.
TetMesh extract_tet_mesh(const std::vector<std::pair<int, int>>& volume_regions) {
  gmsh::model::mesh::generate(3);
  std::vector<std::size_t> node_tags;
  std::vector<double> coords;
  std::vector<double> params;
  gmsh::model::mesh::getNodes(node_tags, coords, params, -1, -1, /*includeBoundary=*/true, false);
  std::unordered_map<std::size_t, int> row_of;
  std::vector<std::array<std::size_t, 4>> tets;
  std::vector<int> regions;
  for (const auto& [volume, region] : volume_regions) {
    std::vector<std::size_t> elem_tags;
    std::vector<std::size_t> elem_nodes;
    gmsh::model::mesh::getElementsByType(4, elem_tags, elem_nodes, volume);  // 4: 4-node tetrahedron
    for (std::size_t e = 0; e + 3 < elem_nodes.size(); e += 4) {
      tets.push_back({elem_nodes[e], elem_nodes[e + 1], elem_nodes[e + 2], elem_nodes[e + 3]});
      regions.push_back(region);
      for (std::size_t c = 0; c < 4; ++c) row_of.emplace(elem_nodes[e + c], -1);
    }
  }
  if (tets.empty()) throw MeshError("gmsh produced no tetrahedra");
  TetMesh mesh;
  mesh.V.resize(static_cast<Index>(row_of.size()), 3);
  int next = 0;
  for (std::size_t n = 0; n < node_tags.size(); ++n) {
    auto it = row_of.find(node_tags[n]);
    if (it == row_of.end() || it->second >= 0) continue;
    it->second = next;
    mesh.V.row(next++) << coords[3 * n], coords[3 * n + 1], coords[3 * n + 2];
  }
  if (next != mesh.V.rows()) throw MeshError("gmsh returned tetrahedra whose nodes it does not list");
  mesh.T.resize(static_cast<Index>(tets.size()), 4);
  mesh.region = Eigen::Map<const Eigen::VectorXi>(regions.data(), static_cast<Index>(regions.size()));
  for (Index t = 0; t < mesh.T.rows(); ++t) {
    for (Index c = 0; c < 4; ++c)
      mesh.T(t, c) = row_of.at(tets[static_cast<std::size_t>(t)][static_cast<std::size_t>(c)]);
  }
  orient_tets(mesh);
  mesh.surface = boundary_surface(mesh.T);
  return mesh;
}

/// Every volume of the current (synchronised) model, all in region 0.
std::vector<std::pair<int, int>> all_volumes_region0() {
  DimTags volumes;
  gmsh::model::getEntities(volumes, 3);
  std::vector<std::pair<int, int>> out;
  for (const auto& dt : volumes) out.emplace_back(dt.second, 0);
  return out;
}

/// Runs `build` (which creates and synchronises the geometry and returns its (volume, region) pairs) in a
/// fresh model and meshes it; gmsh errors become MeshError naming the shape.
template <class Build>
TetMesh mesh_with_gmsh(const std::string& shape, double h, Build&& build) {
  check_positive(shape, h, "h");
  try {
    ScopedGmshModel model("softinv_" + shape, h);
    return extract_tet_mesh(build());
  } catch (const std::string& message) {
    throw MeshError("generate_" + shape + ": gmsh failed: " + message);
  }
}

/// Cuts `tools` out of `object` (OpenCASCADE) and synchronises.
void occ_cut(int object, const DimTags& tools) {
  DimTags out;
  std::vector<DimTags> map;
  gmsh::model::occ::cut({{3, object}}, tools, out, map);
  gmsh::model::occ::synchronize();
}

}  // namespace

TetMesh generate_ring(const RingParams& p, double h) {
  check_positive("ring", p.inner_radius, "inner_radius");
  check_positive("ring", p.thickness, "thickness");
  check_less("ring", p.inner_radius, "inner_radius", p.outer_radius, "outer_radius");
  return mesh_with_gmsh("ring", h, [&] {
    const int outer = gmsh::model::occ::addCylinder(0, 0, 0, 0, 0, p.thickness, p.outer_radius);
    const int hole = gmsh::model::occ::addCylinder(0, 0, -1, 0, 0, p.thickness + 2, p.inner_radius);
    occ_cut(outer, {{3, hole}});
    return all_volumes_region0();
  });
}

TetMesh generate_cup(const CupParams& p, double h) {
  check_positive("cup", p.height, "height");
  check_positive("cup", p.wall, "wall");
  check_positive("cup", p.bottom, "bottom");
  check_less("cup", p.wall, "wall", p.outer_radius, "outer_radius");
  check_less("cup", p.bottom, "bottom", p.height, "height");
  return mesh_with_gmsh("cup", h, [&] {
    const int outer = gmsh::model::occ::addCylinder(0, 0, 0, 0, 0, p.height, p.outer_radius);
    const int inside = gmsh::model::occ::addCylinder(0, 0, p.bottom, 0, 0, p.height, p.outer_radius - p.wall);
    occ_cut(outer, {{3, inside}});
    return all_volumes_region0();
  });
}

namespace {

void check_trunk(const TrunkParams& p) {
  check_positive("trunk", p.length, "length");
  check_positive("trunk", p.base_radius, "base_radius");
  check_positive("trunk", p.tip_radius, "tip_radius");
  if (p.notch_count < 0) {
    throw InvalidArgument("generate_trunk: expected notch_count >= 0, got " + std::to_string(p.notch_count));
  }
  if (!(p.hollow >= 0.0) || !(p.hollow < 1.0)) {
    throw InvalidArgument("generate_trunk: expected hollow in [0, 1), got " + std::to_string(p.hollow));
  }
  if (p.notch_count == 0) return;
  check_positive("trunk", p.notch_width, "notch_width");
  check_positive("trunk", p.notch_depth, "notch_depth");
  check_less("trunk", p.notch_depth, "notch_depth", 1.0, "1");
  check_less("trunk", p.hollow, "hollow", 1.0 - p.notch_depth, "1 - notch_depth");
  check_positive("trunk", p.notch_pitch, "notch_pitch");
  check_less("trunk", p.notch_width, "notch_width", p.notch_pitch, "notch_pitch");
  const double first = p.first_notch - 0.5 * p.notch_width;
  const double last = p.first_notch + (p.notch_count - 1) * p.notch_pitch + 0.5 * p.notch_width;
  if (!(first > 0.0) || !(last < p.length)) {
    throw InvalidArgument(
        "generate_trunk: expected the notches inside (0, length = " + std::to_string(p.length) + "), got [" +
        std::to_string(first) + ", " + std::to_string(last) + "]");
  }
}

/// A frustum along +z from z0, of height h and end radii r0, r1 (mm): OpenCASCADE's cone refuses equal
/// radii, so a uniform trunk is a cylinder.
int add_frustum(double z0, double h, double r0, double r1) {
  namespace occ = gmsh::model::occ;
  if (std::abs(r0 - r1) <= 1e-9 * std::max(r0, r1)) return occ::addCylinder(0, 0, z0, 0, 0, h, r0);
  return occ::addCone(0, 0, z0, 0, 0, h, r0, r1);
}

}  // namespace

TetMesh generate_trunk(const TrunkParams& p, double h) {
  check_trunk(p);
  const auto radius = [&](double z) { return p.base_radius + (p.tip_radius - p.base_radius) * z / p.length; };
  return mesh_with_gmsh("trunk", h, [&] {
    namespace occ = gmsh::model::occ;
    const int body = add_frustum(0.0, p.length, p.base_radius, p.tip_radius);
    DimTags tools;
    const double keep = 1.0 - p.notch_depth;
    for (int j = 0; j < p.notch_count; ++j) {
      const double z0 = p.first_notch + j * p.notch_pitch - 0.5 * p.notch_width;
      const double z1 = z0 + p.notch_width;
      const int band = occ::addCylinder(0, 0, z0, 0, 0, p.notch_width, 2.0 * p.base_radius);
      const int core = add_frustum(z0, p.notch_width, keep * radius(z0), keep * radius(z1));
      DimTags groove;
      std::vector<DimTags> map;
      occ::cut({{3, band}}, {{3, core}}, groove, map);
      tools.insert(tools.end(), groove.begin(), groove.end());
    }
    if (p.hollow > 0.0) {
      tools.emplace_back(
          3, add_frustum(-1.0, p.length + 2, p.hollow * radius(-1), p.hollow * radius(p.length + 1)));
    }
    if (tools.empty()) {
      occ::synchronize();
    } else {
      occ_cut(body, tools);
    }
    return all_volumes_region0();
  });
}

namespace {

/// The 12 vertices (unit circumradius) and 20 outward faces of the icosahedron, faces in lexicographic order.
struct Icosahedron {
  std::array<Vec3, 12> vertices;
  std::vector<std::array<int, 3>> faces;
};

Icosahedron make_icosahedron() {
  const double phi = 0.5 * (1.0 + std::sqrt(5.0));
  Icosahedron ico;
  int v = 0;
  for (const double a : {-1.0, 1.0}) {
    for (const double b : {-phi, phi}) {
      ico.vertices[static_cast<std::size_t>(v++)] = Vec3(0, a, b).normalized();
      ico.vertices[static_cast<std::size_t>(v++)] = Vec3(a, b, 0).normalized();
      ico.vertices[static_cast<std::size_t>(v++)] = Vec3(b, 0, a).normalized();
    }
  }
  const double edge_length = 2.0 / std::sqrt(1.0 + phi * phi);  // edge of the unit-circumradius icosahedron
  const auto adjacent = [&](int i, int j) {
    return std::abs((ico.vertices[static_cast<std::size_t>(i)] - ico.vertices[static_cast<std::size_t>(j)])
                        .norm() -
                    edge_length) < 1e-9;
  };
  for (int i = 0; i < 12; ++i) {
    for (int j = i + 1; j < 12; ++j) {
      for (int k = j + 1; k < 12; ++k) {
        if (!adjacent(i, j) || !adjacent(j, k) || !adjacent(i, k)) continue;
        const Vec3& a = ico.vertices[static_cast<std::size_t>(i)];
        const Vec3& b = ico.vertices[static_cast<std::size_t>(j)];
        const Vec3& c = ico.vertices[static_cast<std::size_t>(k)];
        const bool outward = (b - a).cross(c - a).dot(a + b + c) > 0.0;
        ico.faces.push_back(outward ? std::array<int, 3>{i, j, k} : std::array<int, 3>{i, k, j});
      }
    }
  }
  return ico;
}

/// Built-in-kernel geometry of the 20 cells: outer and cavity vertices, the edges of both icosahedra, one
/// radial line per vertex, and per cell its outer face, cavity face and three radial quads (shared with
/// the neighbouring cells, so the mesh conforms to the cell boundaries). Returns (volume tag, face index).
std::vector<std::pair<int, int>> build_icosahedral_cells(const IcosahedralBodyParams& p, double h) {
  namespace geo = gmsh::model::geo;
  const Icosahedron ico = make_icosahedron();
  std::array<int, 12> outer_point{};
  std::array<int, 12> inner_point{};
  std::array<int, 12> radial{};
  for (std::size_t v = 0; v < 12; ++v) {
    const Vec3 a = p.radius * ico.vertices[v];
    const Vec3 b = p.cavity_radius * ico.vertices[v];
    outer_point[v] = geo::addPoint(a.x(), a.y(), a.z(), h);
    inner_point[v] = geo::addPoint(b.x(), b.y(), b.z(), h);
    radial[v] = geo::addLine(outer_point[v], inner_point[v]);
  }
  std::map<std::pair<int, int>, std::array<int, 3>> edges;  // (a < b) → outer line, inner line, radial quad
  const auto edge = [&](int a, int b) -> std::array<int, 3>& {
    auto [it, inserted] = edges.try_emplace({std::min(a, b), std::max(a, b)});
    if (inserted) {
      const auto lo = static_cast<std::size_t>(std::min(a, b));
      const auto hi = static_cast<std::size_t>(std::max(a, b));
      const int outer = geo::addLine(outer_point[lo], outer_point[hi]);
      const int inner = geo::addLine(inner_point[lo], inner_point[hi]);
      const int loop = geo::addCurveLoop({outer, radial[hi], -inner, -radial[lo]});
      it->second = {outer, inner, geo::addPlaneSurface({loop})};
    }
    return it->second;
  };
  const auto directed = [&](int a, int b, int which) {
    return a < b ? edge(a, b)[which] : -edge(a, b)[which];
  };
  std::vector<std::pair<int, int>> cells;
  for (std::size_t f = 0; f < ico.faces.size(); ++f) {
    const auto [a, b, c] = ico.faces[f];
    const int outer =
        geo::addPlaneSurface({geo::addCurveLoop({directed(a, b, 0), directed(b, c, 0), directed(c, a, 0)})});
    const int inner =
        geo::addPlaneSurface({geo::addCurveLoop({directed(a, b, 1), directed(b, c, 1), directed(c, a, 1)})});
    const int shell = geo::addSurfaceLoop({outer, inner, edge(a, b)[2], edge(b, c)[2], edge(c, a)[2]});
    cells.emplace_back(geo::addVolume({shell}), static_cast<int>(f));
  }
  geo::synchronize();
  return cells;
}

}  // namespace

TetMesh generate_icosahedral_body(const IcosahedralBodyParams& p, double h) {
  check_positive("icosahedral_body", p.cavity_radius, "cavity_radius");
  check_less("icosahedral_body", p.cavity_radius, "cavity_radius", p.radius, "radius");
  return mesh_with_gmsh("icosahedral_body", h, [&] { return build_icosahedral_cells(p, h); });
}

}  // namespace softinv
