/// @file bench_compliance.cpp
/// Factorisation, compliance W = H A⁻¹ Hᵀ and correction A⁻¹ Hᵀ λ for every backend (make_backend; those not
/// available here are skipped with the reason), on the reference meshes and on boxes of 1, 2, 4, 8 and 16
/// times the trunk's 2127 DoFs, with m = 20, 100 and 300 random rows of mixed types; plus the trunk-and-cup
/// case (two bodies, about 5,900 DoFs, 100 rows: factor + W of both). An untimed first step (allocations)
/// precedes the timed ones; its W is checked against cpu-ref (relative error below 1e-9), else the case is
/// reported as an error.
///
/// Time per iteration (manual time) = factorisation + W; counters factor_ms, W_ms, correct_ms per phase.
/// `cpu-cholmod-numeric` is the cpu backend with CHOLMOD's own numeric factorisation
/// (CholmodNumeric::Cholmod) instead of its multifrontal one: the two side by side in one run. `cpu-metis`
/// and `cpu-amd` fix its ordering (the cpu backend keeps the one of smaller fill). Measured 2026-12-22 on
/// the 2-core AMD EPYC, medians of 5-7: the shared trunk alone 0.95 ms with METIS against 1.24 (AMD's chain
/// of fronts leaves the second thread idle); the trunk and cup side by side 7.00-8.47 against 6.66-7.70 ms.
/// Run: bench_compliance --benchmark_format=json [--benchmark_filter=...]

#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/compliance_backend.hpp"
#include "core/errors.hpp"
#include "core/mesh_generation.hpp"
#include "core/mesh_io.hpp"
#include "core/random_rows.hpp"
#include "core/system_matrix.hpp"
#include "cpu/cholmod_backend.hpp"

namespace softinv {
namespace {

constexpr Index kTrunkNodes = 709;           // trunk.vtk: 2127 DoFs
constexpr double kEquivalenceTol = 1e-9;     // the bound on W against cpu-ref
constexpr std::uint64_t kRowSeed = 2019;

struct Body {
  TetMesh mesh;
  std::vector<Index> fixed;
  SparseMatrix A;
};

RestSystemParams material(double young, double poisson, double mass) {
  RestSystemParams p;
  p.young = young;
  p.poisson = poisson;
  p.total_mass = mass;
  return p;
}

std::filesystem::path shared_mesh(const std::string& file) {
  return std::filesystem::path(SOFTINV_SHARED_DIR) / "meshes" / file;
}

/// Builds a body by name: "trunk", "wheel", "bar" (reference meshes, or their generated stand-ins when
/// ../shared is absent), "boxK" (a 180 × 35 × 35 box of about K × 709 nodes fixed at x = 0), "cup".
Body build_body(const std::string& name) {
  Body b;
  if (name == "trunk" || name == "wheel" || name == "bar") {
    const ShapeParams shape = name == "trunk" ? ShapeParams{TrunkParams{}}
                              : name == "wheel" ? ShapeParams{RingParams{}} : ShapeParams{BoxParams{}};
    const auto path = shared_mesh(name + ".vtk");
    b.mesh = std::filesystem::exists(path) ? read_mesh(path) : generate_mesh(shape, default_size(shape));
    orient_tets(b.mesh);
    if (name == "trunk") b.fixed = nodes_in_box(b.mesh.V, Vec3(-20, -20, 0), Vec3(20, 20, 20));
    const RestSystemParams p = name == "trunk" ? material(450, 0.45, 0.042)
                               : name == "wheel" ? material(500, 0.3, 0.042) : material(600, 0.45, 0.1);
    b.A = rest_system_matrix(b.mesh, p, b.fixed);
  } else if (name == "cup") {
    b.mesh = generate_mesh(CupParams{}, CupParams::default_size);
    b.fixed = nodes_below_plane(b.mesh.V, Vec3::UnitZ(), 0.0, 1e-9);
    b.A = rest_system_matrix(b.mesh, material(500, 0.45, 0.05), b.fixed);
  } else {
    const Index scale = std::stol(name.substr(3));
    b.mesh = generate_mesh_for_node_count(BoxParams{}, scale * kTrunkNodes).mesh;
    b.fixed = nodes_below_plane(b.mesh.V, Vec3::UnitX(), 0.0, 1e-9);
    b.A = rest_system_matrix(b.mesh, material(600, 0.45, 0.1 * static_cast<double>(scale)), b.fixed);
  }
  return b;
}

/// Bodies, rows and reference compliances, built once (serially: generation uses gmsh) and kept.
const Body& body(const std::string& name) {
  static std::map<std::string, Body> cache;
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, build_body(name)).first;
  return it->second;
}

const SparseRowMatrix& rows(const std::string& name, Index m) {
  static std::map<std::pair<std::string, Index>, SparseRowMatrix> cache;
  auto it = cache.find({name, m});
  if (it == cache.end()) {
    const Body& b = body(name);
    it = cache.emplace(std::pair{name, m}, random_rows(b.mesh, m, kRowSeed, b.fixed)).first;
  }
  return it->second;
}

const Eigen::MatrixXd& reference_W(const std::string& name, Index m) {
  static std::map<std::pair<std::string, Index>, Eigen::MatrixXd> cache;
  auto it = cache.find({name, m});
  if (it == cache.end()) {
    auto ref = make_backend(BackendKind::CpuRef);
    Eigen::MatrixXd W;
    ref->analyze(body(name).A);
    ref->factorize(body(name).A);
    ref->compliance(rows(name, m), W);
    it = cache.emplace(std::pair{name, m}, std::move(W)).first;
  }
  return it->second;
}

/// A benchmarked backend: a make_backend kind, or the cpu backend with CHOLMOD's numeric factorisation.
struct Variant {
  std::string name;
  std::function<std::unique_ptr<ComplianceBackend>(Index n)> make;
  bool reference = false;  // cpu-ref: not checked against itself
};

std::vector<Variant> variants() {
  std::vector<Variant> v;
  for (BackendKind kind : {BackendKind::CpuRef, BackendKind::Cpu}) {
    v.push_back({std::string(backend_kind_name(kind)), [kind](Index n) { return make_backend(kind, n); },
                 kind == BackendKind::CpuRef});
  }
  v.push_back({"cpu-cholmod-numeric", [](Index) {
                 cpu::CholmodOptions options;
                 options.numeric = cpu::CholmodNumeric::Cholmod;
                 return cpu::make_cholmod_backend(options);
               }});
  for (const auto ordering : {cpu::CholmodOrdering::Metis, cpu::CholmodOrdering::Amd}) {
    v.push_back({ordering == cpu::CholmodOrdering::Metis ? "cpu-metis" : "cpu-amd", [ordering](Index) {
                   cpu::CholmodOptions options;
                   options.ordering = ordering;
                   return cpu::make_cholmod_backend(options);
                 }});
  }
  for (BackendKind kind : {BackendKind::GpuSparse, BackendKind::GpuDense})
    v.push_back({std::string(backend_kind_name(kind)), [kind](Index n) { return make_backend(kind, n); }});
  return v;
}

/// The variant's backend, or nullptr after SkipWithError naming why it is not available here.
std::unique_ptr<ComplianceBackend> try_make(benchmark::State& state, const Variant& variant, Index n) {
  try {
    return variant.make(n);
  } catch (const Error& e) {
    state.SkipWithError(e.what());
    return nullptr;
  }
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// True when W matches cpu-ref; otherwise reports the error on `state`.
bool check_against_reference(benchmark::State& state, const Eigen::MatrixXd& W, const Eigen::MatrixXd& W_ref) {
  const double err = (W - W_ref).norm() / W_ref.norm();
  if (err < kEquivalenceTol) return true;
  state.SkipWithError(("W differs from cpu-ref: relative error " + std::to_string(err)).c_str());
  return false;
}

/// Phase times of one body, accumulated over the iterations, ms.
struct PhaseTotals {
  double factor = 0.0, compliance = 0.0, correct = 0.0;
  void report(benchmark::State& state) const {
    const auto avg = benchmark::Counter::kAvgIterations;
    state.counters["factor_ms"] = benchmark::Counter(factor, avg);
    state.counters["W_ms"] = benchmark::Counter(compliance, avg);
    state.counters["correct_ms"] = benchmark::Counter(correct, avg);
  }
};

/// Factorises and computes W (timed), then the correction (counted apart); adds the phases to `totals`.
void step(ComplianceBackend& backend, const Body& b, const SparseRowMatrix& H, Eigen::MatrixXd& W,
          Eigen::VectorXd& dx, PhaseTotals& totals) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  backend.factorize(b.A);
  const double t_factor = seconds_since(t0);
  backend.compliance(H, W);
  const double t_both = seconds_since(t0);
  const auto t1 = Clock::now();
  backend.correct(H, Eigen::VectorXd::Ones(H.rows()), dx);
  totals.factor += 1e3 * t_factor;
  totals.compliance += 1e3 * (t_both - t_factor);
  totals.correct += 1e3 * seconds_since(t1);
}

void bm_body(benchmark::State& state, const Variant& variant, const std::string& name, Index m) {
  const Body& b = body(name);
  const SparseRowMatrix& H = rows(name, m);
  auto backend = try_make(state, variant, b.A.rows());
  if (!backend) return;
  const Eigen::MatrixXd* W_ref = variant.reference ? nullptr : &reference_W(name, m);
  Eigen::MatrixXd W;
  Eigen::VectorXd dx;
  PhaseTotals totals, warm_up;
  try {
    backend->analyze(b.A);
    step(*backend, b, H, W, dx, warm_up);  // first-call allocations (factor storage, BLAS buffers) untimed
    if (W_ref != nullptr && !check_against_reference(state, W, *W_ref)) return;
    for (auto _ : state) {
      const double before = totals.factor + totals.compliance;
      step(*backend, b, H, W, dx, totals);
      state.SetIterationTime(1e-3 * (totals.factor + totals.compliance - before));
    }
  } catch (const Error& e) {
    state.SkipWithError(e.what());
    return;
  }
  totals.report(state);
  state.counters["dofs"] = static_cast<double>(b.A.rows());
  state.counters["rows"] = static_cast<double>(m);
}

/// The trunk-and-cup size: two bodies (trunk 2127 DoFs, cup about 3,800), 100 rows each, W summed. With
/// `parallel_bodies` the bodies run in two OpenMP threads (one each; their inner parallel regions are then
/// serial), else one after the other with all threads each. The time is the wall time of both; the phase
/// counters sum the two bodies' times. OpenBLAS's own threads oversubscribe the cores when the bodies run in
/// parallel: run that variant with OPENBLAS_NUM_THREADS=1.
void bm_trunk_and_cup(benchmark::State& state, const Variant& variant, bool parallel_bodies) {
  constexpr Index m = 100;
  const std::string names[2] = {"trunk", "cup"};
  std::unique_ptr<ComplianceBackend> backends[2];
  for (int i = 0; i < 2; ++i)
    if (!(backends[i] = try_make(state, variant, body(names[i]).A.rows()))) return;
  const Eigen::MatrixXd W_ref = reference_W(names[0], m) + reference_W(names[1], m);
  for (int i = 0; i < 2; ++i) rows(names[i], m);  // build outside the parallel region
  Eigen::MatrixXd W, W_body[2];
  Eigen::VectorXd dx[2];
  PhaseTotals totals[2], warm_up;
  std::string errors[2];
  try {
    for (int i = 0; i < 2; ++i) {
      backends[i]->analyze(body(names[i]).A);
      step(*backends[i], body(names[i]), rows(names[i], m), W_body[i], dx[i], warm_up);  // untimed first call
    }
  } catch (const Error& e) {
    state.SkipWithError(e.what());
    return;
  }
  if (!variant.reference && !check_against_reference(state, W_body[0] + W_body[1], W_ref)) return;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
#pragma omp parallel for num_threads(2) if (parallel_bodies)
    for (int i = 0; i < 2; ++i) {
      try {
        step(*backends[i], body(names[i]), rows(names[i], m), W_body[i], dx[i], totals[i]);
      } catch (const Error& e) {
        errors[i] = e.what();
      }
    }
    W = W_body[0] + W_body[1];
    state.SetIterationTime(seconds_since(t0));
    if (!errors[0].empty() || !errors[1].empty()) {
      state.SkipWithError((errors[0] + " " + errors[1]).c_str());
      break;
    }
  }
  PhaseTotals sum;
  for (const PhaseTotals& t : totals) {
    sum.factor += t.factor;
    sum.compliance += t.compliance;
    sum.correct += t.correct;
  }
  sum.report(state);
  state.counters["dofs"] = static_cast<double>(body(names[0]).A.rows() + body(names[1]).A.rows());
  state.counters["rows"] = static_cast<double>(m);
}

void register_all() {
  const std::vector<Variant> all = variants();
  for (bool parallel : {false, true})
    for (const Variant& v : all)
      benchmark::RegisterBenchmark(
          ("trunk_and_cup/" + v.name + (parallel ? "/parallel_bodies" : "/serial_bodies")).c_str(),
          [v, parallel](benchmark::State& s) { bm_trunk_and_cup(s, v, parallel); })
          ->UseManualTime()
          ->Unit(benchmark::kMillisecond)
          ->MinTime(0.2);
  for (const char* name : {"trunk", "wheel", "bar", "box1", "box2", "box4", "box8", "box16"})
    for (Index m : {20, 100, 300})
      for (const Variant& v : all) {
        const std::string label = "compliance/" + v.name + "/" + name + "/m:" + std::to_string(m);
        benchmark::RegisterBenchmark(
            label.c_str(), [v, n = std::string(name), m](benchmark::State& s) { bm_body(s, v, n, m); })
            ->UseManualTime()
            ->Unit(benchmark::kMillisecond)
            ->MinTime(0.2);
      }
}

}  // namespace
}  // namespace softinv

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  softinv::register_all();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
