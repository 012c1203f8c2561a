/// @file test_shared_meshes.cpp
/// The `cpu` backend against `cpu-ref` on the system matrices of the three reference meshes
/// (../shared/meshes, read through SOFTINV_SHARED_DIR; skipped where absent) with random rows of every type.

#include <gtest/gtest.h>

#include <filesystem>

#include "core/mesh_io.hpp"
#include "core/random_rows.hpp"
#include "cpu/cholmod_backend.hpp"
#include "cpu/cpu_ref_backend.hpp"
#include "tests/cpu/cpu_test_support.hpp"

namespace softinv {
namespace shared_meshes_test {
namespace {

// As in test_cholmod_backend.cpp: cond(A)·eps with cond(A) ≲ 1e5 for these mass-dominated rest matrices.
constexpr double kEquivalenceTol = 1e-9;

struct SharedMeshCase {
  const char* file;
  RestSystemParams params;  // the published scene's material (shared/meshes/README.md)
  bool fix_trunk_base;
};

test::TestBody load(const SharedMeshCase& c) {
  test::TestBody body;
  body.name = c.file;
  orient_tets(body.mesh = read_mesh(std::filesystem::path(SOFTINV_SHARED_DIR) / "meshes" / c.file));
  if (c.fix_trunk_base) body.fixed = nodes_in_box(body.mesh.V, Vec3(-20, -20, 0), Vec3(20, 20, 20));
  body.A = rest_system_matrix(body.mesh, c.params, body.fixed);
  return body;
}

class SharedMesh : public ::testing::TestWithParam<SharedMeshCase> {};

TEST_P(SharedMesh, CpuMatchesReference) {
  const std::filesystem::path dir = std::filesystem::path(SOFTINV_SHARED_DIR) / "meshes";
  if (!std::filesystem::exists(dir / GetParam().file))
    GTEST_SKIP() << "reference mesh " << (dir / GetParam().file) << " not found (SOFTINV_SHARED_DIR)";
  const auto body = load(GetParam());
  if (GetParam().fix_trunk_base) {
    ASSERT_GT(body.fixed.size(), 10u);
  }
  const SparseRowMatrix H = random_rows(body.mesh, 100, 2019, body.fixed);
  auto ref = cpu::make_reference_backend();
  auto cpu = cpu::make_cholmod_backend();
  const auto expected = test::run_backend(*ref, body.A, H);
  const auto got = test::run_backend(*cpu, body.A, H);
  EXPECT_LT(test::relative_error(got.W, expected.W), kEquivalenceTol);
  EXPECT_LT(test::relative_error(got.free_motion, expected.free_motion), kEquivalenceTol);
  EXPECT_LT(test::relative_error(got.correction, expected.correction), kEquivalenceTol);
}

RestSystemParams material(double young, double poisson, double mass, double rayleigh) {
  RestSystemParams p;
  p.young = young;
  p.poisson = poisson;
  p.total_mass = mass;
  p.rayleigh_mass = p.rayleigh_stiffness = rayleigh;
  return p;
}

INSTANTIATE_TEST_SUITE_P(ReferenceMeshes, SharedMesh,
                         ::testing::Values(SharedMeshCase{"trunk.vtk", material(450, 0.45, 0.042, 0.1), true},
                                           SharedMeshCase{"wheel.vtk", material(500, 0.3, 0.042, 0.015), false},
                                           SharedMeshCase{"bar.vtk", material(600, 0.45, 0.1, 0.1), false}),
                         [](const auto& param_info) {
                           return std::string(param_info.param.file).substr(0, std::string(param_info.param.file).find('.'));
                         });

}  // namespace
}  // namespace shared_meshes_test
}  // namespace softinv
