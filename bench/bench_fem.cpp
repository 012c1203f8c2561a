/// @file bench_fem.cpp
/// FEM assembly per step (rotations, forces, stiffness, A = (1 + h α_m) M + h (h + α_k) K, right-hand side):
/// the shared trunk mesh (skipped where absent) and generated trunks at 1-32 × its DoFs; counters: DoFs,
/// tets, block colours and blocks. Run: build-bench/bench/bench_fem --benchmark_format=json

#include <benchmark/benchmark.h>

#include <filesystem>

#include "core/deformable_body.hpp"
#include "core/mesh_generation.hpp"
#include "core/mesh_io.hpp"

namespace {

using namespace softinv;

void run_assembly(benchmark::State& state, const TetMesh& mesh) {
  BodySettings s;
  s.total_mass = 0.042;
  s.rayleigh_mass = 0.1;
  s.rayleigh_stiffness = 0.1;
  s.gravity = Vec3(0, -9810, 0);
  DeformableBody body(mesh, 450.0, 0.45, s);
  body.fix_nodes(nodes_in_box(mesh.V, Vec3(-20, -20, -1e-6), Vec3(20, 20, 20)));
  body.x += 0.5 * Eigen::VectorXd::Random(body.num_dofs());  // deformed: rotations are not the identity
  body.assemble(0.01);
  if (!body.free_rhs().allFinite()) state.SkipWithError("non-finite right-hand side");
  for (auto _ : state) {
    body.assemble(0.01);
    benchmark::DoNotOptimize(body.system_matrix().valuePtr());
  }
  state.counters["dofs"] = static_cast<double>(body.num_dofs());
  state.counters["tets"] = static_cast<double>(mesh.num_tets());
  const BlockPattern& pattern = body.elastic().pattern();
  state.counters["colours"] = static_cast<double>(pattern.colours().size());
  std::size_t blocks = 0;
  for (const auto& colour : pattern.colours()) blocks += colour.size();
  state.counters["blocks"] = static_cast<double>(blocks);
}

void BM_AssemblyTrunkReference(benchmark::State& state) {
  const std::filesystem::path path = std::filesystem::path(SOFTINV_SHARED_DIR) / "meshes" / "trunk.vtk";
  if (!std::filesystem::exists(path)) {
    state.SkipWithError("shared trunk.vtk absent");
    return;
  }
  run_assembly(state, read_mesh(path));
}
BENCHMARK(BM_AssemblyTrunkReference)->Unit(benchmark::kMillisecond);

void BM_AssemblyTrunkGenerated(benchmark::State& state) {
  const SizedMesh m = generate_mesh_scaled(TrunkParams{}, static_cast<double>(state.range(0)));
  run_assembly(state, m.mesh);
}
BENCHMARK(BM_AssemblyTrunkGenerated)
    ->Arg(1)
    ->Arg(2)
    ->Arg(4)
    ->Arg(8)
    ->Arg(16)
    ->Arg(32)
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
