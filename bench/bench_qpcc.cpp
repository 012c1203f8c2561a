/// @file bench_qpcc.cpp
/// The QPCC solve on seeded random problems W = J K⁻¹ Jᵀ the size of the paper's examples (Table II:
/// circular 9 contact variables / 4 actuators, spherical 39 / 21, trunk 81 / 8, fingers 12 / 9) and on
/// 300 contact variables; cold (no warm start) and warm (a sequence of nearby problems, as between time
/// steps). Also the bare QP piece (13, 60, 89, 321 variables), cold and hot-started, to compare with the
/// qpOASES figures of the issue. One thread. Counters: pivots, QP iterations, solved fraction per solve.
/// BM_QpccCold's second argument 1 solves the friction variant (μ = 0.5, solvers/README.md) of the same
/// problems.

#include <benchmark/benchmark.h>

#include <cmath>
#include <string>
#include <vector>

#include "solvers/gauss_seidel.hpp"
#include "solvers/pivoting.hpp"
#include "solvers/qpcc_piece.hpp"
#include "solvers/random_qpcc.hpp"

namespace {

using softinv::qpcc::Index;
using softinv::qpcc::Problem;

using softinv::qpcc::RandomProblemShape;

/// Table II sizes, then 300 contact variables (softinv::qpcc::paper_shape).
Problem make_problem(const RandomProblemShape& e, std::uint64_t seed) { return softinv::qpcc::random_problem(e, seed); }

std::string label(const RandomProblemShape& e) {
  return std::to_string(3 * e.n_contacts) + " contact vars, " + std::to_string(e.n_actuators) + " actuators";
}

/// The k-th step of a smooth sequence of nearby problems: δ_free drifts by ~1 % per step.
void drift(const Problem& base, Problem& p, int k) {
  for (Index i = 0; i < p.delta_free.size(); ++i) {
    p.delta_free[i] = base.delta_free[i] * (1.0 + 0.01 * std::sin(0.1 * k + static_cast<double>(i)));
  }
}

void set_counters(benchmark::State& state, double pivots, double qp_it, double solved, double n) {
  state.counters["pivots"] = pivots / n;
  state.counters["qp_iterations"] = qp_it / n;
  state.counters["solved_fraction"] = solved / n;
}

void BM_QpccCold(benchmark::State& state) {
  const RandomProblemShape e = softinv::qpcc::paper_shape(static_cast<int>(state.range(0)));
  std::vector<Problem> problems;
  for (std::uint64_t seed = 0; seed < 16; ++seed) {
    problems.push_back(make_problem(e, 9000 + seed));
    if (state.range(1) != 0) problems.back().friction_coefficient = 0.5;
  }
  const softinv::qpcc::PivotingSolver solver;
  softinv::qpcc::Settings settings;
  settings.warm_start = false;
  softinv::qpcc::Workspace ws;
  softinv::qpcc::Result r;
  double pivots = 0, qp_it = 0, solved = 0, n = 0;
  std::size_t k = 0;
  for (auto _ : state) {
    solver.solve(problems[k++ % problems.size()], settings, ws, r);
    pivots += r.pivots, qp_it += r.qp_iterations, n += 1;
    solved += r.status == softinv::qpcc::Status::solved ? 1 : 0;
  }
  set_counters(state, pivots, qp_it, solved, n);
  state.SetLabel(label(e) + (state.range(1) != 0 ? ", friction 0.5" : ""));
}

void BM_QpccWarm(benchmark::State& state) {
  const RandomProblemShape e = softinv::qpcc::paper_shape(static_cast<int>(state.range(0)));
  const Problem base = make_problem(e, 9000);
  Problem p = base;
  const softinv::qpcc::PivotingSolver solver;
  softinv::qpcc::Workspace ws;
  softinv::qpcc::Result r;
  solver.solve(p, {}, ws, r);
  double pivots = 0, qp_it = 0, solved = 0, n = 0;
  int k = 0;
  for (auto _ : state) {
    state.PauseTiming();
    drift(base, p, ++k);
    state.ResumeTiming();
    solver.solve(p, {}, ws, r);
    pivots += r.pivots, qp_it += r.qp_iterations, n += 1;
    solved += r.status == softinv::qpcc::Status::solved ? 1 : 0;
  }
  set_counters(state, pivots, qp_it, solved, n);
  state.SetLabel(label(e));
}

/// The first QP piece of a problem (Gauss-Seidel modes), as the reference implementation hands to qpOASES.
void first_piece(const Problem& p, softinv::qpcc::Workspace& ws) {
  softinv::qpcc::prepare_pieces(p, ws);
  Eigen::VectorXd lc = Eigen::VectorXd::Zero(3 * p.n_contacts);
  std::vector<std::uint8_t> modes;
  softinv::qpcc::gauss_seidel_contacts(p, Eigen::VectorXd::Zero(p.n_actuators), lc, modes, 100, 1e-10,
                                       ws.contact_inverse);
  softinv::qpcc::set_contact_modes(p, modes, ws);
}

void BM_QpPiece(benchmark::State& state) {
  const RandomProblemShape e = softinv::qpcc::paper_shape(static_cast<int>(state.range(0)));
  const bool hot = state.range(1) != 0;
  const Problem p = make_problem(e, 9000);
  softinv::qpcc::Workspace ws;
  first_piece(p, ws);
  const Eigen::VectorXd g0 = ws.qp.g;
  softinv::qp::Workspace qws;
  softinv::qp::Result r;
  softinv::qp::solve(ws.qp, {}, qws, r);
  double it = 0, solved = 0, n = 0;
  int k = 0;
  for (auto _ : state) {
    state.PauseTiming();
    ++k;
    for (Index i = 0; i < g0.size(); ++i) ws.qp.g[i] = g0[i] * (1.0 + 0.01 * std::sin(0.1 * k + static_cast<double>(i)));
    state.ResumeTiming();
    softinv::qp::solve(ws.qp, {}, qws, r, hot);
    it += r.iterations, n += 1;
    solved += r.status == softinv::qp::Status::solved ? 1 : 0;
  }
  state.counters["qp_iterations"] = it / n;
  state.counters["solved_fraction"] = solved / n;
  state.SetLabel(std::to_string(ws.qp.H.rows()) + " variables, " + std::to_string(ws.qp.C.rows()) + " rows");
}

}  // namespace

BENCHMARK(BM_QpccCold)
    ->ArgsProduct({benchmark::CreateDenseRange(0, softinv::qpcc::kPaperShapeCount - 1, 1), {0, 1}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_QpccWarm)->DenseRange(0, softinv::qpcc::kPaperShapeCount - 1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_QpPiece)->ArgsProduct({{0, 1, 2, 4}, {0, 1}})->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
