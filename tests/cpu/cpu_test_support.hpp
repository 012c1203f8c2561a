#pragma once
/// @file cpu_test_support.hpp
/// Bodies (mesh, fixed nodes, rest system matrix) and comparisons shared by the CPU backend tests.

#include <cstdlib>
#include <string>
#include <vector>

#include "core/compliance_backend.hpp"
#include "core/mesh.hpp"
#include "core/mesh_generation.hpp"
#include "core/system_matrix.hpp"

namespace softinv::test {

/// A body ready for a backend: its mesh, fixed nodes and system matrix A (3#V × 3#V).
struct TestBody {
  std::string name;
  TetMesh mesh;
  std::vector<Index> fixed;
  SparseMatrix A;
};

/// A structured box lx × ly × lz (mm) with element size h (mm), fixed on its face x = 0.
inline TestBody box_body(double lx, double ly, double lz, double h, const RestSystemParams& params = {}) {
  TestBody body;
  body.name = "box " + std::to_string(lx) + "x" + std::to_string(ly) + "x" + std::to_string(lz);
  body.mesh = generate_box(BoxParams{lx, ly, lz}, h);
  body.fixed = nodes_below_plane(body.mesh.V, Vec3::UnitX(), 0.0, 1e-9);
  body.A = rest_system_matrix(body.mesh, params, body.fixed);
  return body;
}

/// ‖X − Y‖_F / ‖Y‖_F (‖X‖_F when Y = 0).
template <typename Derived1, typename Derived2>
double relative_error(const Eigen::MatrixBase<Derived1>& X, const Eigen::MatrixBase<Derived2>& Y) {
  const double scale = Y.norm();
  return scale > 0.0 ? (X - Y).norm() / scale : X.norm();
}

/// What a backend computes for a body and rows: W, the free motion A⁻¹ b and the correction A⁻¹ Hᵀ λ.
struct BackendResult {
  Eigen::MatrixXd W;
  Eigen::VectorXd free_motion;
  Eigen::VectorXd correction;
};

/// Runs analyze, factorize, solve, compliance and correct with fixed, seeded b and λ.
inline BackendResult run_backend(ComplianceBackend& backend, const SparseMatrix& A, const SparseRowMatrix& H,
                                 unsigned seed = 7) {
  std::srand(seed);
  const Eigen::VectorXd b = Eigen::VectorXd::Random(A.rows());
  const Eigen::VectorXd lambda = Eigen::VectorXd::Random(H.rows());
  BackendResult r;
  backend.analyze(A);
  backend.factorize(A);
  backend.solve(b, r.free_motion);
  backend.compliance(H, r.W);
  backend.correct(H, lambda, r.correction);
  return r;
}

}  // namespace softinv::test
