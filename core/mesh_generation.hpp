#pragma once
/// @file mesh_generation.hpp
/// Parametric tetrahedral meshes of the paper's robots: box / beam (structured), ring, notched tapered
/// trunk, icosahedral body with a cavity and 20 cells, open cup (the last four meshed by gmsh).
///
/// Every generator takes its shape parameters (mm) and a characteristic element length h (mm) and returns a
/// TetMesh with positively oriented tetrahedra, a region id per tet and the outward boundary surface.
/// Each shape's `default_size` reproduces the node count of the paper's mesh (`reference_nodes`) within
/// 15 %; `generate_mesh_scaled(params, s)` targets s times that count, so one number goes from the paper's
/// size to 10× its DoFs.
///
/// Thread safety: gmsh is not thread-safe. Generation is serial: call these functions from one thread at a
/// time (gmsh is initialised once, quietly, on first use; each call builds and removes its own model).

#include <string>
#include <variant>

#include "core/mesh.hpp"

namespace softinv {

/// Box / beam [0, lx] × [0, ly] × [0, lz], mm; region 0. Defaults: the bar of the fingers example
/// (180 long, 35 × 35 section; the reference bar.vtk has 445 nodes).
struct BoxParams {
  double lx = 180.0;                            ///< length along x, mm
  double ly = 35.0;                             ///< width along y, mm
  double lz = 35.0;                             ///< height along z, mm
  static constexpr double default_size = 10.0;  ///< h giving ~reference_nodes, mm
  static constexpr Index reference_nodes = 445;
};

/// Extruded annulus (the circular robot), axis +z, base at z = 0; region 0.
struct RingParams {
  double outer_radius = 20.0;  ///< R, mm
  double inner_radius = 15.0;  ///< r < R, mm
  double thickness = 10.0;     ///< t along z, mm
  static constexpr double default_size = 2.55;
  static constexpr Index reference_nodes = 746;  ///< wheel.vtk
};

/// Tapered cylinder along +z, base at z = 0, with periodic annular notches (the "low-cut joints") and an
/// optional hollow centre; region 0. Notch j is centred at z = first_notch + j · notch_pitch, has axial
/// width notch_width and cuts the radius r(z) down to (1 − notch_depth) · r(z). The hollow centre is a
/// through hole of radius hollow · r(z) (0: solid).
struct TrunkParams {
  double length = 195.0;      ///< along +z, mm
  double base_radius = 17.5;  ///< radius at z = 0, mm
  double tip_radius = 7.0;    ///< radius at z = length, mm
  int notch_count = 10;       ///< number of notches (0: none)
  double first_notch = 15.0;  ///< z of the first notch's centre, mm
  double notch_pitch = 17.5;  ///< axial distance between notch centres, mm
  double notch_width = 6.0;   ///< axial width of a notch, mm
  double notch_depth = 0.35;  ///< fraction of the local radius removed by a notch, in (0, 1)
  double hollow = 0.0;        ///< hollow radius as a fraction of the local radius, in [0, 1 − notch_depth)
  static constexpr double default_size = 7.6;
  static constexpr Index reference_nodes = 709;  ///< trunk.vtk
};

/// Icosahedral body (the spherical robot): an icosahedron of circumradius `radius` centred at the origin
/// with a concentric icosahedral cavity of circumradius `cavity_radius`; the 20 cells between each outer
/// face and the matching cavity face are meshed conformingly, region id = face index 0..19.
struct IcosahedralBodyParams {
  double radius = 40.0;         ///< circumradius of the outer icosahedron, mm
  double cavity_radius = 20.0;  ///< circumradius of the cavity, 0 < cavity_radius < radius, mm
  static constexpr double default_size = 6.75;
  static constexpr Index reference_nodes = 1001;  ///< paper, Table II: 3003 DoFs
};

/// Open cup: a hollow cylinder along +z with a bottom at z ∈ [0, bottom]; region 0.
struct CupParams {
  double outer_radius = 25.0;  ///< mm
  double height = 50.0;        ///< mm
  double wall = 3.0;           ///< side wall thickness, mm
  double bottom = 3.0;         ///< bottom thickness, mm
  static constexpr double default_size = 4.3;
  static constexpr Index reference_nodes = 1255;  ///< paper, Table II: 3765 DoFs
};

using ShapeParams = std::variant<BoxParams, RingParams, TrunkParams, IcosahedralBodyParams, CupParams>;

/// Structured box: n_i = max(1, round(l_i / h)) cells per axis, each hex cut into the 6 tets of its Kuhn
/// subdivision (all sharing the cell's main diagonal, so neighbouring cells conform); region 0.
/// @param[in] params  box sides, mm (each > 0)
/// @param[in] h       characteristic length, mm (> 0; at most 1e4 cells per axis)
/// @throws InvalidArgument on a non-positive or non-finite side or h
TetMesh generate_box(const BoxParams& params, double h);

/// The gmsh generators below share this contract.
/// @param[in] params  shape dimensions, mm (checked: "expected X, got Y" InvalidArgument otherwise)
/// @param[in] h       characteristic length, mm (> 0): gmsh's Mesh.MeshSizeMax; tets come out ~h wide
/// @return  V (#V × 3) mm, T (#T × 4) positively oriented, region (#T), surface (#F × 3) outward
/// @throws MeshError when gmsh fails (the message carries gmsh's)
TetMesh generate_ring(const RingParams& params, double h);
/// Notched tapered trunk, region 0; see TrunkParams. Same contract as generate_ring.
TetMesh generate_trunk(const TrunkParams& params, double h);
/// Icosahedral body, region = outer face index 0..19 (faces in lexicographic order of their vertex
/// indices); cavity triangles: cavity_surface(). Same contract as generate_ring.
TetMesh generate_icosahedral_body(const IcosahedralBodyParams& params, double h);
/// Open cup, region 0. Same contract as generate_ring.
TetMesh generate_cup(const CupParams& params, double h);

/// Dispatches to the generator of the shape held by `params`. @param[in] h  characteristic length, mm
TetMesh generate_mesh(const ShapeParams& params, double h);
/// The shape's default characteristic length, mm.
double default_size(const ShapeParams& params);
/// The node count of the paper's mesh of this shape.
Index reference_node_count(const ShapeParams& params);

/// A mesh generated for a target node count, with the h that produced it.
struct SizedMesh {
  TetMesh mesh;
  double size = 0.0;  ///< characteristic length used, mm
  int runs = 0;       ///< generator runs spent in the search
};

/// Searches h so that the mesh has ~target_nodes nodes: secant steps on log n = log C − 3 log h, starting
/// at the default size, until |n / target − 1| ≤ rel_tol or max_runs generator runs (the closest is kept).
/// @param[in] target_nodes  ≥ 8
/// @param[in] rel_tol       accepted relative node-count error (> 0)
/// @param[in] max_runs      most generator runs (≥ 1)
SizedMesh generate_mesh_for_node_count(const ShapeParams& params, Index target_nodes, double rel_tol = 0.05,
                                       int max_runs = 6);
/// generate_mesh_for_node_count with target = scale · reference_node_count (scale > 0; 1 = the paper's).
SizedMesh generate_mesh_scaled(const ShapeParams& params, double scale);

/// The boundary triangles of an icosahedral body that bound its cavity (centroid closer to the origin than
/// halfway between the cavity's circumradius and the outer inradius).
/// @param[in] mesh    a mesh from generate_icosahedral_body(params, h)
/// @param[in] params  its parameters; needs cavity_radius < 0.79 radius (the outer inradius)
/// @return (#C × 3) rows of mesh.surface, oriented out of the body (into the cavity)
Eigen::MatrixX3i cavity_surface(const TetMesh& mesh, const IcosahedralBodyParams& params);

/// Writes the mesh as legacy VTK 2.0 ASCII (unstructured grid of tetrahedra, cell type 10) with the region
/// id as an integer CELL_DATA scalar "region". Throws Error when the file cannot be written.
void write_vtk_ascii(const TetMesh& mesh, const std::string& path);

}  // namespace softinv
