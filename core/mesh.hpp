#pragma once
/// @file mesh.hpp
/// Tetrahedral mesh: rest positions, tetrahedra, region ids, outward boundary surface, node selections.

#include <string>
#include <vector>

#include "core/types.hpp"

namespace softinv {

/// A tetrahedral volume mesh.
struct TetMesh {
  Eigen::MatrixX3d V;        ///< (#V × 3) rest positions, mm
  Eigen::MatrixX4i T;        ///< (#T × 4) node indices of each tetrahedron (positive volume expected)
  Eigen::VectorXi region;    ///< (#T) region id of each tetrahedron (0 when the file has none)
  Eigen::MatrixX3i surface;  ///< (#F × 3) boundary triangles, counter-clockwise seen from outside

  [[nodiscard]] Index num_nodes() const { return V.rows(); }
  [[nodiscard]] Index num_tets() const { return T.rows(); }
  [[nodiscard]] Index num_dofs() const { return 3 * V.rows(); }
};

/// A triangle surface (an STL collision model, a boundary surface).
struct TriangleMesh {
  Eigen::MatrixX3d V;  ///< (#V × 3) vertex positions, mm
  Eigen::MatrixX3i F;  ///< (#F × 3) vertex indices of each triangle, counter-clockwise seen from outside
};

/// A tetrahedron that cannot be simulated.
struct BadTet {
  Index index;    ///< row in T
  double volume;  ///< signed volume, mm³ (≤ 0 or tiny)
  std::string reason;
};

/// Signed volume of tetrahedron (a, b, c, d): det[b−a, c−a, d−a] / 6, mm³.
double signed_volume(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

/// Tetrahedra with non-positive or relatively negligible volume.
/// @param[in] V  (#V × 3) positions, mm
/// @param[in] T  (#T × 4) tetrahedra
/// @param[in] rel_tol  a tet is degenerate when |vol| < rel_tol · (mean edge length)³
std::vector<BadTet> find_bad_tets(const Eigen::MatrixX3d& V, const Eigen::MatrixX4i& T, double rel_tol = 1e-10);

/// Throws MeshError naming the first bad tetrahedra (index, volume) and how many there are in all;
/// also checks that every index is in range and every coordinate finite.
/// @param[in] what  a name for the mesh in the message (a file name, "trunk")
void validate_mesh(const TetMesh& mesh, const std::string& what);

/// Flips tetrahedra with negative volume (swaps two nodes); returns how many were flipped. When any is
/// flipped, mesh.surface is recomputed with boundary_surface.
Index orient_tets(TetMesh& mesh);

/// Boundary faces (faces that belong to exactly one tetrahedron), oriented outward.
/// @param[in] T  (#T × 4) positively oriented tetrahedra
/// @return (#F × 3) triangles
Eigen::MatrixX3i boundary_surface(const Eigen::MatrixX4i& T);

/// Indices of the nodes inside the closed box [lo, hi].
std::vector<Index> nodes_in_box(const Eigen::MatrixX3d& V, const Vec3& lo, const Vec3& hi);

/// Indices of the nodes on the negative side of the plane n·x = d, within tol (n·x ≤ d + tol).
std::vector<Index> nodes_below_plane(const Eigen::MatrixX3d& V, const Vec3& n, double d, double tol = 0.0);

/// Quality of a tetrahedron in [−1, 1]: 6√2 · signed volume / (rms edge length)³ (1 for a regular tet,
/// 0 for a flat one, negative for an inverted one; 0 when all four points coincide).
double tet_quality(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

/// Per-node lumped volume (a quarter of the absolute volume of each adjacent tet), mm³: times a uniform
/// density it gives the lumped node masses. @return (#V)
Eigen::VectorXd lumped_node_volumes(const TetMesh& mesh);

/// Outward unit normal of the rest-shape surface triangle mesh.surface.row(f) (zero-area: NaN).
Vec3 surface_triangle_normal(const TetMesh& mesh, Index f);

/// Index of the node of V nearest to p (the first of equals). @param[in] V  (#V × 3), #V ≥ 1, mm
Index nearest_node(const Eigen::MatrixX3d& V, const Vec3& p);

/// Mean of the points of a flattened position vector.
/// @param[in] x  (3N) positions (x0, y0, z0, x1, ...), mm; N ≥ 1
Vec3 mean_position(const Eigen::VectorXd& x);

}  // namespace softinv
