/// @file bench_gpu_compliance.cpp
/// Factor + W per step for every backend on the same scenes, so that GPU and CPU timings come from one run
/// on one machine:
///   - TrunkAndCup: the trunk (shared trunk.vtk, 2127 DoFs; a box of the same size without it) and a
///     cup-sized box (3675 DoFs), 50 random rows each: about 5,800 DoFs in two bodies, 100 rows;
///   - TrunkAndCupMerged: the same two bodies as one block-diagonal system (one factorisation, one W of the
///     100 rows), so that the backends' per-call latencies are paid once rather than per body;
///   - Box6k: one body of 6,000 DoFs, 100 rows (the size of the dense PyTorch measurements of the issue);
///   - Box20k: one body of 19,404 DoFs, 100 rows (where the dense path meets the sparse ones: `auto`'s
///     crossover);
///   - Box60k: one body of 60,858 DoFs, 100 rows (gpu-dense is left out: 30 GB dense, seconds per step).
/// Each iteration is one step: factorize + compliance for each body, one body after the other, or (the
/// `/threads` variants) each body on its own thread of an OpenMP team, as the simulation runs them, so that
/// the bodies' streams overlap on the GPU (before 2026-12-22's nineteenth session: a std::thread started
/// per body and iteration, whose start and CUDA set-up the step then paid).
/// Counters: the backends' own phase timings (ms, device synchronised, summed over bodies), averaged over
/// the iterations; with threads their sum exceeds the step's wall time.
/// The first iteration's W of every body is checked against the `cpu` backend's (itself tested against
/// cpu-ref to 1e-9): a relative error above 1e-8 stops the benchmark with an error instead of a time.
/// `Cudss/<scene>/<options>` benchmarks time gpu-cudss under each of a few CudssOptions (cuDSS's reordering,
/// factorisation and solve algorithms, superpanels, hybrid execution, the host-side gather of A's values),
/// the tuning experiment behind its defaults; they also report the analysis time. `Multifrontal/<scene>/
/// small_front_rows:N` time gpu-multifrontal with only the fronts of at most N rows in shared memory.
/// Run: bench_gpu_compliance --benchmark_format=json --benchmark_out=gpu.json

#include <benchmark/benchmark.h>

#include <algorithm>
#include <exception>
#include <functional>
#include <initializer_list>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/compliance_backend.hpp"
#include "core/errors.hpp"
#include "core/gpu_backends.hpp"
#include "tests/gpu/gpu_test_support.hpp"  // the bodies of the GPU tests (structured boxes, shared meshes)

namespace {

using softinv::BackendKind;
using softinv::Index;
using softinv::gpu_test::Body;

/// A scene: its bodies and each body's rows.
struct Scene {
  std::vector<Body> bodies;
  std::vector<softinv::SparseRowMatrix> rows;
  std::vector<Eigen::MatrixXd> expected_W;  // W of each body by the `cpu` backend
};

/// Bound on the relative error of W against `cpu`: two Cholesky factorisations agree to ~cond(A)·eps (tests
/// bound it by 4e6·eps ≈ 9e-10 on the test bodies); 1e-8 leaves room for the larger bodies here.
constexpr double kCheckTol = 1e-8;

/// The block-diagonal matrix diag(a, b), of either storage order: two bodies' A as one system, or their rows
/// over the merged DoFs (`a`'s rows on the first block of columns, then `b`'s on the second).
template <class Matrix>
Matrix block_diagonal(const Matrix& a, const Matrix& b) {
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(static_cast<std::size_t>(a.nonZeros() + b.nonZeros()));
  const auto add = [&t](const Matrix& m, Index row0, Index col0) {
    for (Index k = 0; k < m.outerSize(); ++k)
      for (typename Matrix::InnerIterator it(m, k); it; ++it)
        t.emplace_back(it.row() + row0, it.col() + col0, it.value());
  };
  add(a, 0, 0);
  add(b, a.rows(), a.cols());
  Matrix ab(a.rows() + b.rows(), a.cols() + b.cols());
  ab.setFromTriplets(t.begin(), t.end());
  return ab;
}

Scene make_scene(const std::string& name);

/// TrunkAndCup's two bodies as one block-diagonal system (one factorisation and one W of 100 rows): W is
/// then block-diagonal, the two bodies' W.
Scene merged_scene(const Scene& two) {
  Scene one;
  one.bodies.emplace_back();
  one.bodies[0].name = "trunk and cup, one block-diagonal system";
  one.bodies[0].A = block_diagonal(two.bodies[0].A, two.bodies[1].A);
  one.rows.push_back(block_diagonal(two.rows[0], two.rows[1]));
  const Index m0 = two.rows[0].rows();
  const Index m1 = two.rows[1].rows();
  one.expected_W.push_back(Eigen::MatrixXd::Zero(m0 + m1, m0 + m1));
  one.expected_W[0].topLeftCorner(m0, m0) = two.expected_W[0];
  one.expected_W[0].bottomRightCorner(m1, m1) = two.expected_W[1];
  return one;
}

Scene make_scene(const std::string& name) {
  if (name == "TrunkAndCupMerged") return merged_scene(make_scene("TrunkAndCup"));
  Scene scene;
  if (name == "TrunkAndCup") {
    auto trunk = softinv::gpu_test::shared_body("trunk");
    scene.bodies.push_back(trunk ? std::move(*trunk) : softinv::gpu_test::box_body(22, 4, 4, 8.0));
    scene.bodies.push_back(softinv::gpu_test::box_body(24, 6, 6, 2.0));
  } else if (name == "Box6k") {
    scene.bodies.push_back(softinv::gpu_test::box_body(19, 9, 9, 2.0));
  } else if (name == "Box20k") {
    scene.bodies.push_back(softinv::gpu_test::box_body(32, 13, 13, 2.0));
  } else {
    scene.bodies.push_back(softinv::gpu_test::box_body(45, 20, 20, 2.0));
  }
  const Index rows_per_body = 100 / static_cast<Index>(scene.bodies.size());
  std::uint64_t seed = 1;
  for (const Body& body : scene.bodies)
    scene.rows.push_back(softinv::random_rows(body.mesh, rows_per_body, seed++, body.fixed));
  for (std::size_t b = 0; b < scene.bodies.size(); ++b) {
    auto reference = softinv::make_backend(BackendKind::Cpu);
    reference->analyze(scene.bodies[b].A);
    reference->factorize(scene.bodies[b].A);
    scene.expected_W.emplace_back();
    reference->compliance(scene.rows[b], scene.expected_W.back());
  }
  return scene;
}

/// Scenes are built once (assembly of the 60k body takes seconds).
const Scene& scene(const std::string& name) {
  static std::map<std::string, Scene> cache;
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, make_scene(name)).first;
  return it->second;
}

/// Makes the backend of a body of `dofs` DoFs.
using BackendMaker = std::function<std::unique_ptr<softinv::ComplianceBackend>(Index dofs)>;

void bench_step_checked(benchmark::State& state, const std::string& scene_name, BackendKind kind,
                        const BackendMaker& make, bool threads);

/// One benchmark; a backend's error (CUDA, cuDSS, ...) ends this benchmark with its message, not the program,
/// so that the other backends still run.
void bench_step(benchmark::State& state, const std::string& scene_name, BackendKind kind,
                const BackendMaker& make, bool threads) {
  try {
    bench_step_checked(state, scene_name, kind, make, threads);
  } catch (const softinv::Error& e) {
    state.SkipWithError(e.what());
  }
}

void bench_step_checked(benchmark::State& state, const std::string& scene_name, BackendKind kind,
                        const BackendMaker& make, bool threads) {
  std::string why;
  const bool gpu = kind != BackendKind::CpuRef && kind != BackendKind::Cpu;
  if (gpu && !softinv::gpu::device_available(&why)) {
    state.SkipWithError(("no device: " + why).c_str());
    return;
  }
  if (kind == BackendKind::GpuCudss && !softinv::gpu::cudss_compiled()) {
    state.SkipWithError("built without cuDSS (SOFTINV_CUDSS)");
    return;
  }
  const Scene& s = scene(scene_name);
  std::vector<std::unique_ptr<softinv::ComplianceBackend>> backends;
  Index dofs = 0;
  double analyze_ms = 0.0;
  for (const Body& body : s.bodies) {
    backends.push_back(make(body.A.rows()));
    backends.back()->analyze(body.A);
    analyze_ms += backends.back()->timings().analyze_ms;
    backends.back()->factorize(body.A);  // warm-up: first-call set-up (SpSM analysis, handles) stays out
    dofs += body.A.rows();
  }
  double factorize_ms = 0.0;
  double compliance_ms = 0.0;
  std::vector<Eigen::MatrixXd> Ws(backends.size());
  const auto step = [&](std::size_t b) {
    backends[b]->factorize(s.bodies[b].A);
    backends[b]->compliance(s.rows[b], Ws[b]);
  };
  bool checked = false;
  for (auto _ : state) {
    if (threads) {
      // An OpenMP team, as the simulation's for_each_body (core/simulation.cpp): its threads outlive the
      // region, so each iteration pays no thread start and no CUDA runtime set-up for a new thread.
      const int nb = static_cast<int>(backends.size());
      std::vector<std::exception_ptr> errors(backends.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(nb)
      for (int b = 0; b < nb; ++b) {
        try {
          step(static_cast<std::size_t>(b));
        } catch (...) {
          errors[static_cast<std::size_t>(b)] = std::current_exception();  // rethrown outside the region
        }
      }
      for (const auto& e : errors)
        if (e) std::rethrow_exception(e);
    } else {
      for (std::size_t b = 0; b < backends.size(); ++b) step(b);
    }
    if (!checked) {
      checked = true;
      double worst = 0.0;
      for (std::size_t b = 0; b < backends.size(); ++b)
        worst = std::max(worst, (Ws[b] - s.expected_W[b]).norm() / s.expected_W[b].norm());
      if (!(worst < kCheckTol)) {  // also catches NaN
        state.SkipWithError(("W differs from the cpu backend's: relative error " + std::to_string(worst)).c_str());
        break;
      }
    }
    for (std::size_t b = 0; b < backends.size(); ++b) {
      benchmark::DoNotOptimize(Ws[b].data());
      factorize_ms += backends[b]->timings().factorize_ms;
      compliance_ms += backends[b]->timings().compliance_ms;
    }
  }
  const auto iterations = static_cast<double>(state.iterations());
  state.counters["dofs"] = static_cast<double>(dofs);
  state.counters["bodies"] = static_cast<double>(s.bodies.size());
  state.counters["factorize_ms"] = factorize_ms / iterations;
  state.counters["compliance_ms"] = compliance_ms / iterations;
  state.counters["analyze_ms"] = analyze_ms;
  state.SetLabel(softinv::gpu::device_description());
}

void register_all() {
  const BackendKind all[] = {BackendKind::CpuRef,   BackendKind::Cpu,      BackendKind::GpuSparse,
                             BackendKind::GpuDense, BackendKind::GpuCudss, BackendKind::GpuMultifrontal};
  for (const char* scene_name : {"TrunkAndCup", "TrunkAndCupMerged", "Box6k", "Box20k", "Box60k"}) {
    const bool large = std::string(scene_name) == "Box60k";
    const bool medium = std::string(scene_name) == "Box20k";
    const bool two_bodies = std::string(scene_name) == "TrunkAndCup";
    for (const BackendKind kind : all)
      for (const bool threads : {false, true}) {
        if (large && kind == BackendKind::GpuDense) continue;
        if (threads && !two_bodies) continue;
        const std::string name = std::string("Step/") + scene_name + "/" +
                                 std::string(softinv::backend_kind_name(kind)) + (threads ? "/threads" : "");
        const BackendMaker make = [kind](Index dofs) { return softinv::make_backend(kind, dofs); };
        auto* b = benchmark::RegisterBenchmark(name.c_str(),
                                               [scene_name, kind, make, threads](benchmark::State& state) {
                                                 bench_step(state, scene_name, kind, make, threads);
                                               });
        b->Unit(benchmark::kMillisecond)->UseRealTime();
        if (large || medium) {
          b->Iterations(kind == BackendKind::CpuRef ? 1 : 5);
        } else {
          b->MinTime(kind == BackendKind::CpuRef ? 0.2 : 0.5);
        }
      }
  }
}

/// The CudssOptions the tuning experiment compares, each against the defaults.
std::vector<std::pair<std::string, softinv::gpu::CudssOptions>> cudss_variants() {
  using softinv::gpu::CudssOptions;
  std::vector<std::pair<std::string, CudssOptions>> v;
  const auto add = [&v](const char* name, const std::function<void(CudssOptions&)>& change) {
    CudssOptions o;
    change(o);
    v.emplace_back(name, o);
  };
  add("default", [](CudssOptions&) {});
  add("host_gather", [](CudssOptions& o) { o.host_gather = true; });
  add("reorder_amd", [](CudssOptions& o) { o.reordering_alg = 3; });
  add("reorder_nd", [](CudssOptions& o) { o.reordering_alg = 4; });
  for (int alg = 1; alg <= 3; ++alg) {
    add(("factor_alg" + std::to_string(alg)).c_str(), [alg](CudssOptions& o) { o.factorization_alg = alg; });
    add(("solve_alg" + std::to_string(alg)).c_str(), [alg](CudssOptions& o) { o.solve_alg = alg; });
  }
  add("no_superpanels", [](CudssOptions& o) { o.superpanels = false; });
  add("hybrid_execute", [](CudssOptions& o) { o.hybrid_execute = true; });
  return v;
}

/// Registers `<prefix>/<scene>/<variant>` for every scene and variant (and `…/threads`, a host thread per
/// body, on TrunkAndCup): the 60k and 20k boxes 10 iterations, the others for 0.3 s.
void register_variants(const std::string& prefix, BackendKind kind,
                       const std::vector<std::pair<std::string, BackendMaker>>& variants) {
  for (const char* scene_name : {"TrunkAndCup", "TrunkAndCupMerged", "Box6k", "Box20k", "Box60k"}) {
    const bool large = std::string(scene_name) == "Box60k" || std::string(scene_name) == "Box20k";
    const bool two_bodies = std::string(scene_name) == "TrunkAndCup";
    for (const auto& [variant, make] : variants)
      for (const bool threads : {false, true}) {
        if (threads && !two_bodies) continue;
        const std::string name = prefix + "/" + scene_name + "/" + variant + (threads ? "/threads" : "");
        auto* b = benchmark::RegisterBenchmark(
            name.c_str(), [scene_name, kind, make = make, threads](benchmark::State& state) {
              bench_step(state, scene_name, kind, make, threads);
            });
        b->Unit(benchmark::kMillisecond)->UseRealTime();
        if (large) {
          b->Iterations(10);
        } else {
          b->MinTime(0.3);
        }
      }
  }
}

void register_cudss_variants() {
  std::vector<std::pair<std::string, BackendMaker>> variants;
  for (const auto& [variant, options] : cudss_variants())
    variants.emplace_back(
        variant, [options = options](Index /*dofs*/) { return softinv::gpu::make_cudss_backend(options); });
  register_variants("Cudss", BackendKind::GpuCudss, variants);
}

/// Adds `<name>:<v>` for each v of `values`: gpu-multifrontal with the option `field` set to v.
void add_multifrontal_variants(std::vector<std::pair<std::string, BackendMaker>>& variants,
                               const std::string& name, int softinv::gpu::MultifrontalOptions::*field,
                               std::initializer_list<int> values) {
  for (const int v : values) {
    softinv::gpu::MultifrontalOptions options;
    options.*field = v;
    variants.emplace_back(name + ":" + std::to_string(v), [options](Index /*dofs*/) {
      return softinv::gpu::make_multifrontal_backend(options);
    });
  }
}

/// gpu-multifrontal with fewer fronts in shared memory (the rest through cuSOLVER and cuBLAS), with
/// narrower or wider diagonal blocks in the forward solves' batched kernel (the rest by cuBLAS trsm): where
/// the splits between the paths pay; with the least-fill ordering instead of the shortest critical path;
/// with the forward solve's right-hand sides spread over more blocks never (0) or on larger levels; and
/// with the large fronts factorised by cuSOLVER potrf + cuBLAS trsm (panel_cols:0) or by narrower panels.
void register_multifrontal_variants() {
  using Options = softinv::gpu::MultifrontalOptions;
  std::vector<std::pair<std::string, BackendMaker>> variants;
  add_multifrontal_variants(variants, "small_front_rows", &Options::small_front_rows, {32, 128});
  add_multifrontal_variants(variants, "fused_solve_cols", &Options::fused_solve_cols, {0, 512, 1600});
  Options least_fill;
  least_fill.ordering = softinv::gpu::MultifrontalOrdering::LeastFill;
  variants.emplace_back("ordering:least_fill", [least_fill](Index /*dofs*/) {
    return softinv::gpu::make_multifrontal_backend(least_fill);
  });
  add_multifrontal_variants(variants, "panel_cols", &Options::panel_cols, {0, 16});
  add_multifrontal_variants(variants, "panel_max_front_cols", &Options::panel_max_front_cols, {256, 1 << 30});
  add_multifrontal_variants(variants, "spread_below_blocks", &Options::spread_below_blocks, {0, 264});
  register_variants("Multifrontal", BackendKind::GpuMultifrontal, variants);
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  register_all();
  register_cudss_variants();
  register_multifrontal_variants();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
