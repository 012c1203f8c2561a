#pragma once
/// @file gpu_test_support.hpp
/// Bodies for the GPU backend tests: the three shared reference meshes and structured boxes, each with its
/// rest system matrix, and a run of all backend operations.

#include <filesystem>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "core/compliance_backend.hpp"
#include "core/mesh.hpp"
#include "core/mesh_io.hpp"
#include "core/random_rows.hpp"
#include "core/system_matrix.hpp"

namespace softinv::gpu_test {

/// A body ready for a backend: its mesh, fixed nodes and system matrix A (3#V × 3#V).
struct Body {
  std::string name;
  TetMesh mesh;
  std::vector<Index> fixed;
  SparseMatrix A;
};

/// A structured box of nx × ny × nz cubes of edge h (mm), each cut into 6 tetrahedra (Kuhn), fixed on x = 0.
inline Body box_body(int nx, int ny, int nz, double h) {
  Body body;
  body.name = "box " + std::to_string(nx) + "x" + std::to_string(ny) + "x" + std::to_string(nz);
  const auto node = [&](int i, int j, int k) { return i + (nx + 1) * (j + (ny + 1) * k); };
  body.mesh.V.resize((nx + 1) * (ny + 1) * (nz + 1), 3);
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) body.mesh.V.row(node(i, j, k)) = h * Vec3(i, j, k);
  // The 6 tets of the Kuhn subdivision of a cube: paths from corner 0 to corner 7 flipping one axis at a
  // time.
  const int paths[6][3] = {{1, 2, 4}, {1, 4, 2}, {2, 1, 4}, {2, 4, 1}, {4, 1, 2}, {4, 2, 1}};
  body.mesh.T.resize(6 * nx * ny * nz, 4);
  Index t = 0;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        for (const auto& path : paths) {
          int corner = 0;
          body.mesh.T(t, 0) = node(i, j, k);
          for (int s = 0; s < 3; ++s) {
            corner |= path[s];
            body.mesh.T(t, s + 1) = node(i + (corner & 1), j + ((corner >> 1) & 1), k + ((corner >> 2) & 1));
          }
          ++t;
        }
  orient_tets(body.mesh);
  body.mesh.region = Eigen::VectorXi::Zero(body.mesh.T.rows());
  body.mesh.surface = boundary_surface(body.mesh.T);
  body.fixed = nodes_below_plane(body.mesh.V, Vec3::UnitX(), 0.0, 1e-9);
  body.A = rest_system_matrix(body.mesh, RestSystemParams{}, body.fixed);
  return body;
}

/// One of the shared reference meshes (trunk, wheel, bar) with its scene's fixed nodes, or nothing when
/// SOFTINV_SHARED_DIR does not hold it.
inline std::optional<Body> shared_body(const std::string& name) {
  const std::filesystem::path path = std::filesystem::path(SOFTINV_SHARED_DIR) / "meshes" / (name + ".vtk");
  if (!std::filesystem::exists(path)) return std::nullopt;
  Body body;
  body.name = name;
  body.mesh = read_mesh(path);
  if (name == "trunk") body.fixed = nodes_in_box(body.mesh.V, Vec3(-20, -20, 0), Vec3(20, 20, 20));
  body.A = rest_system_matrix(body.mesh, RestSystemParams{}, body.fixed);
  return body;
}

/// What a backend computes: W, the free motion A⁻¹ b and the correction A⁻¹ Hᵀ λ.
struct Result {
  Eigen::MatrixXd W;
  Eigen::VectorXd free_motion;
  Eigen::VectorXd correction;
};

/// Seeded right-hand side b (n) and forces λ (m), uniform in [-1, 1].
inline std::pair<Eigen::VectorXd, Eigen::VectorXd> random_vectors(Index n, Index m, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd b(n);
  Eigen::VectorXd lambda(m);
  for (Index i = 0; i < n; ++i) b[i] = u(rng);
  for (Index i = 0; i < m; ++i) lambda[i] = u(rng);
  return {b, lambda};
}

/// factorize (A analysed already), solve, compliance, correct.
inline Result run_step(ComplianceBackend& backend, const SparseMatrix& A, const SparseRowMatrix& H,
                       unsigned seed) {
  const auto [b, lambda] = random_vectors(A.rows(), H.rows(), seed);
  Result r;
  backend.factorize(A);
  backend.solve(b, r.free_motion);
  backend.compliance(H, r.W);
  backend.correct(H, lambda, r.correction);
  return r;
}

/// ‖X − Y‖_F / ‖Y‖_F.
inline double relative_error(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y) {
  return (X - Y).norm() / Y.norm();
}

}  // namespace softinv::gpu_test
