/// @file bench_robots.cpp
/// The paper's robots (robots/robot_catalog.hpp), per robot × backend × phase, at `size` times the paper's
/// DoFs (the benchmark's argument). Phases, each timed with manual time (ms per iteration):
///   factorization  numeric factorisation of every body's system matrix A (n_b × n_b)
///   W              W = h² Σ_b H_b A_b⁻¹ H_bᵀ (m × m, mm/mN) given the factors
///   qpcc           the pivoting QPCC solve of the step's problem, warm-started from the previous step's
///   step           one whole closed-loop time step (Simulation::step), the simulation going on
/// Each case builds the robot, creates its backends (list_backends / make_backend: a backend not usable
/// here is skipped with the reason) and steps the closed loop a few warm-up steps (until contacts exist),
/// keeping the last step's A_b, H_b and QPCC problem (counter warm_up_unsolved: warm-up steps whose QPCC
/// did not end `solved`, e.g. trunk-cup at 2x). Checks, inside the loop, reported with SkipWithError:
/// the first factorisation solves A x = r to a normwise backward error below 1e-10; the first W matches
/// the cpu-ref backend's on the same A_b, H_b (relative Frobenius error below 1e-9); every QPCC and every
/// step ends with status `solved`.
///
/// Counters: dofs, contact_variables (3 × contacts), constraint_rows (m), and per phase its ms.
/// Run:  bench_robots --benchmark_format=json [--robots=trunk-cup,fingers] [--backends=cpu,cpu-ref]
///                    [--sizes=1,2,4] [--benchmark_filter=...]
/// Defaults: every robot of the catalog, every backend of list_backends(), size 1.

#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/compliance_backend.hpp"
#include "core/errors.hpp"
#include "core/simulation.hpp"
#include "robots/robot_catalog.hpp"
#include "solvers/pivoting.hpp"

namespace softinv {
namespace {

constexpr int kMinWarmUpSteps = 3;   // the first steps allocate (factor storage, QP workspace)
constexpr int kMaxWarmUpSteps = 40;  // a robot without contacts by then is benchmarked without them
// A backward-stable Cholesky solve has a normwise backward error of a few ε (1e-16) times a modest
// growth factor; a wrong factor gives O(1). 1e-10 keeps six orders of margin on either side.
constexpr double kBackwardErrorTol = 1e-10;
// The bound on W against cpu-ref (as bench_compliance): the backends differ by ordering and
// blocking only, i.e. by rounding, which stays below 1e-12 relative on the paper's robots.
constexpr double kEquivalenceTol = 1e-9;
constexpr std::uint64_t kRhsSeed = 2019;

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

/// Forwards every call to the backend it wraps; while `*recording`, keeps copies of the last factorised A
/// and of the H given to compliance() after it (0 × n when the step had no rows on this body).
class RecordingBackend final : public ComplianceBackend {
 public:
  RecordingBackend(std::shared_ptr<ComplianceBackend> inner, const bool* recording)
      : inner_(std::move(inner)), recording_(recording) {}
  [[nodiscard]] std::string name() const override { return inner_->name(); }
  void analyze(const SparseMatrix& A) override {
    inner_->analyze(A);
    timings_ = inner_->timings();
  }
  void factorize(const SparseMatrix& A) override {
    inner_->factorize(A);
    timings_ = inner_->timings();
    if (*recording_) {
      A_ = A;
      H_ = SparseRowMatrix(0, A.cols());
    }
  }
  void solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) override {
    inner_->solve(b, x);
    timings_ = inner_->timings();
  }
  void compliance(const SparseRowMatrix& H, Eigen::MatrixXd& W) override {
    inner_->compliance(H, W);
    timings_ = inner_->timings();
    if (*recording_) H_ = H;
  }
  void correct(const SparseRowMatrix& H, const Eigen::VectorXd& lambda, Eigen::VectorXd& dx) override {
    inner_->correct(H, lambda, dx);
    timings_ = inner_->timings();
  }
  [[nodiscard]] const SparseMatrix& A() const { return A_; }
  [[nodiscard]] const SparseRowMatrix& H() const { return H_; }

 private:
  std::shared_ptr<ComplianceBackend> inner_;
  const bool* recording_;
  SparseMatrix A_;
  SparseRowMatrix H_;
};

/// One benchmark case: a robot at a size on a backend.
struct Case {
  robots::RobotKind robot;
  BackendKind backend;
  int size = 1;
  bool operator==(const Case& o) const { return robot == o.robot && backend == o.backend && size == o.size; }
};

/// A body as the last warm-up step left it: its backend (analysed), A (n × n) and H (m × n).
struct BodySnapshot {
  std::shared_ptr<ComplianceBackend> backend;
  SparseMatrix A;
  SparseRowMatrix H;
};

/// The robot, its simulation after the warm-up steps, and the snapshot of the last one.
class RobotFixture {
 public:
  explicit RobotFixture(const Case& c);
  RobotFixture(const RobotFixture&) = delete;
  RobotFixture& operator=(const RobotFixture&) = delete;

  /// One closed-loop step: the robot's targets, Simulation::step, the robot's measures.
  StepRecord advance();
  /// h² Σ_b H_b A_b⁻¹ H_bᵀ with cpu-ref on the snapshot (m × m), computed on first use.
  const Eigen::MatrixXd& reference_W();

  std::vector<BodySnapshot> bodies;
  qpcc::Problem problem, previous_problem;  ///< the last warm-up step's QPCC and the one before
  qpcc::PivotingSolver solver;
  double h2 = 0.0;  ///< dt², s²
  int warm_up_steps = 0;  ///< steps before the snapshot
  int steps_done = 0;     ///< steps so far (the step phase goes on after the warm-up)
  int warm_up_unsolved = 0;  ///< warm-up steps whose QPCC status was not `solved`
  Index dofs = 0;

 private:
  bool recording_ = true;
  std::unique_ptr<robots::Robot> robot_;
  std::vector<RecordingBackend*> recorders_;  // owned by sim_
  std::unique_ptr<Simulation> sim_;
  Eigen::MatrixXd reference_W_;
};

RobotFixture::RobotFixture(const Case& c) {
  robots::RobotOptions options;
  options.size = c.size;
  robot_ = robots::make_robot(c.robot, options);
  h2 = robot_->dt() * robot_->dt();
  dofs = robot_->scene().num_dofs();
  const BackendFactory factory = [this, kind = c.backend](Index n) -> std::unique_ptr<ComplianceBackend> {
    bodies.push_back({std::shared_ptr<ComplianceBackend>(make_backend(kind, n)), {}, {}});
    auto recorder = std::make_unique<RecordingBackend>(bodies.back().backend, &recording_);
    recorders_.push_back(recorder.get());
    return recorder;
  };
  sim_ = std::make_unique<Simulation>(robot_->scene(), factory, solver);
  while (steps_done < kMinWarmUpSteps || (problem.n_contacts == 0 && steps_done < kMaxWarmUpSteps)) {
    previous_problem = problem;
    if (advance().status != qpcc::Status::solved) ++warm_up_unsolved;  // the qpcc and step phases check it
    problem = sim_->last_problem();
  }
  recording_ = false;
  warm_up_steps = steps_done;
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    bodies[b].A = recorders_[b]->A();
    bodies[b].H = recorders_[b]->H();
  }
}

StepRecord RobotFixture::advance() {
  const int k = ++steps_done;
  robot_->update_targets(k, k * robot_->dt());
  StepRecord r = sim_->step();
  robot_->observe(r);
  return r;
}

const Eigen::MatrixXd& RobotFixture::reference_W() {
  if (reference_W_.size() > 0 || problem.W.rows() == 0) return reference_W_;
  const Index m = problem.W.rows();
  reference_W_.setZero(m, m);
  Eigen::MatrixXd Wb;
  for (const BodySnapshot& b : bodies) {
    if (b.H.nonZeros() == 0) continue;
    auto ref = make_backend(BackendKind::CpuRef);
    ref->analyze(b.A);
    ref->factorize(b.A);
    ref->compliance(b.H, Wb);
    reference_W_.noalias() += h2 * Wb;
  }
  return reference_W_;
}

/// The fixture of `c`, built on first use and kept until a case for another robot, size or backend comes
/// (one at a time: the 16× robots take gigabytes); nullptr after SkipWithError when it cannot be built.
RobotFixture* fixture(benchmark::State& state, const Case& c) {
  static std::unique_ptr<RobotFixture> cached;
  static Case cached_case{};
  static std::string cached_error;
  if (!(cached_case == c) || (!cached && cached_error.empty())) {
    cached.reset();
    cached_error.clear();
    cached_case = c;
    try {
      cached = std::make_unique<RobotFixture>(c);
    } catch (const NoDeviceError& e) {
      cached_error = std::string("skipped, no GPU: ") + e.what();
    } catch (const NotCompiledError& e) {
      cached_error = std::string("skipped, not compiled: ") + e.what();
    } catch (const Error& e) {
      cached_error = std::string("setup failed: ") + e.what();
    }
  }
  if (!cached) state.SkipWithError(cached_error.c_str());
  return cached.get();
}

void set_case_counters(benchmark::State& state, const RobotFixture& f) {
  state.counters["dofs"] = static_cast<double>(f.dofs);
  state.counters["contact_variables"] = static_cast<double>(3 * f.problem.n_contacts);
  state.counters["constraint_rows"] = static_cast<double>(f.problem.W.rows());
  state.counters["warm_up_steps"] = f.warm_up_steps;
  state.counters["warm_up_unsolved"] = f.warm_up_unsolved;
}

/// Normwise backward error of the current factors of every body on A x = A x₀ (x₀ seeded uniform in
/// [-1, 1]); true below kBackwardErrorTol, else SkipWithError naming the body.
bool check_factors(benchmark::State& state, const RobotFixture& f) {
  std::mt19937_64 rng(kRhsSeed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (std::size_t b = 0; b < f.bodies.size(); ++b) {
    const BodySnapshot& body = f.bodies[b];
    Eigen::VectorXd x0(body.A.rows()), x;
    for (Index i = 0; i < x0.size(); ++i) x0[i] = uniform(rng);
    const Eigen::VectorXd r = body.A * x0;
    body.backend->solve(r, x);
    const double eta = (body.A * x - r).norm() / (body.A.norm() * x.norm() + r.norm());
    if (!(eta < kBackwardErrorTol)) {
      state.SkipWithError(("body " + std::to_string(b) + ": solve backward error " + std::to_string(eta)).c_str());
      return false;
    }
  }
  return true;
}

void bm_factorization(benchmark::State& state, const Case& c) {
  RobotFixture* f = fixture(state, c);
  if (f == nullptr) return;
  double total_ms = 0.0;
  bool first = true;
  try {
    for (auto _ : state) {
      const auto t0 = Clock::now();
      for (BodySnapshot& b : f->bodies) b.backend->factorize(b.A);
      const double ms = ms_since(t0);
      state.SetIterationTime(1e-3 * ms);
      total_ms += ms;
      if (first && !check_factors(state, *f)) break;
      first = false;
    }
  } catch (const Error& e) {
    state.SkipWithError(e.what());
    return;
  }
  set_case_counters(state, *f);
  state.counters["factorization_ms"] = benchmark::Counter(total_ms, benchmark::Counter::kAvgIterations);
}

/// True when W matches cpu-ref's on the same snapshot; otherwise SkipWithError with the error.
bool check_W(benchmark::State& state, const Eigen::MatrixXd& W, const Eigen::MatrixXd& W_ref) {
  const double scale = W_ref.norm();
  const double err = scale > 0.0 ? (W - W_ref).norm() / scale : W.norm();
  if (err < kEquivalenceTol) return true;
  state.SkipWithError(("W differs from cpu-ref: relative error " + std::to_string(err)).c_str());
  return false;
}

void bm_compliance(benchmark::State& state, const Case& c) {
  RobotFixture* f = fixture(state, c);
  if (f == nullptr) return;
  const Index m = f->problem.W.rows();
  Eigen::MatrixXd W, Wb;
  double total_ms = 0.0;
  bool first = true;
  try {
    const Eigen::MatrixXd& W_ref = f->reference_W();
    for (BodySnapshot& b : f->bodies) b.backend->factorize(b.A);  // the step's factors, untimed
    for (auto _ : state) {
      const auto t0 = Clock::now();
      W.setZero(m, m);
      for (BodySnapshot& b : f->bodies) {
        if (b.H.nonZeros() == 0) continue;
        b.backend->compliance(b.H, Wb);
        W.noalias() += f->h2 * Wb;
      }
      const double ms = ms_since(t0);
      state.SetIterationTime(1e-3 * ms);
      total_ms += ms;
      if (first && !check_W(state, W, W_ref)) break;
      first = false;
    }
  } catch (const Error& e) {
    state.SkipWithError(e.what());
    return;
  }
  set_case_counters(state, *f);
  state.counters["W_ms"] = benchmark::Counter(total_ms, benchmark::Counter::kAvgIterations);
}

void bm_qpcc(benchmark::State& state, const Case& c) {
  RobotFixture* f = fixture(state, c);
  if (f == nullptr) return;
  const qpcc::Settings settings;  // the simulation's
  qpcc::Workspace warm;
  qpcc::Result result;
  if (f->previous_problem.W.rows() > 0) f->solver.solve(f->previous_problem, settings, warm, result);
  double total_ms = 0.0, pivots = 0.0;
  for (auto _ : state) {
    qpcc::Workspace ws = warm;  // the previous step's solution, as in the simulation (untimed copy)
    const auto t0 = Clock::now();
    f->solver.solve(f->problem, settings, ws, result);
    const double ms = ms_since(t0);
    state.SetIterationTime(1e-3 * ms);
    total_ms += ms;
    pivots += result.pivots;
    if (result.status != qpcc::Status::solved) {
      state.SkipWithError((std::string("QPCC status ") + qpcc::to_string(result.status)).c_str());
      break;
    }
  }
  set_case_counters(state, *f);
  const auto avg = benchmark::Counter::kAvgIterations;
  state.counters["qpcc_ms"] = benchmark::Counter(total_ms, avg);
  state.counters["pivots"] = benchmark::Counter(pivots, avg);
}

/// Per-phase sums over the timed steps, ms.
struct StepTotals {
  double assembly = 0, factorization = 0, collision = 0, compliance = 0, qpcc = 0, step = 0, contacts = 0;
  void add(const StepRecord& r) {
    assembly += r.ms.assembly, factorization += r.ms.factorization, collision += r.ms.collision + r.ms.rows;
    compliance += r.ms.compliance, qpcc += r.ms.qpcc, step += r.ms.step;
    contacts += static_cast<double>(r.contacts);
  }
  void report(benchmark::State& state) const {
    const auto avg = benchmark::Counter::kAvgIterations;
    for (const auto& [key, value] : {std::pair{"assembly_ms", assembly}, {"factorization_ms", factorization},
                                     {"collision_ms", collision}, {"W_ms", compliance}, {"qpcc_ms", qpcc},
                                     {"step_ms", step}, {"contacts", contacts}}) {
      state.counters[key] = benchmark::Counter(value, avg);
    }
  }
};

void bm_step(benchmark::State& state, const Case& c) {
  RobotFixture* f = fixture(state, c);
  if (f == nullptr) return;
  StepTotals totals;
  try {
    for (auto _ : state) {
      const StepRecord r = f->advance();
      state.SetIterationTime(1e-3 * r.ms.step);
      totals.add(r);
      if (r.status != qpcc::Status::solved) {
        state.SkipWithError(("step " + std::to_string(r.step) + ": QPCC status " + qpcc::to_string(r.status)).c_str());
        break;
      }
    }
  } catch (const Error& e) {
    state.SkipWithError(e.what());
    return;
  }
  set_case_counters(state, *f);
  totals.report(state);
}

/// The suite's own flags, removed from argv before Google Benchmark reads it.
struct SuiteOptions {
  std::vector<std::string> robots;    ///< names; empty: every robot of the catalog
  std::vector<std::string> backends;  ///< names; empty: every backend of list_backends() but auto
  std::vector<int> sizes = {1};
};

std::vector<std::string> split(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream in(list);
  for (std::string item; std::getline(in, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

SuiteOptions parse_suite_options(int& argc, char** argv) {
  SuiteOptions o;
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.rfind("--robots=", 0) == 0) {
      o.robots = split(arg.substr(9));
    } else if (arg.rfind("--backends=", 0) == 0) {
      o.backends = split(arg.substr(11));
    } else if (arg.rfind("--sizes=", 0) == 0) {
      o.sizes.clear();
      for (const std::string& s : split(arg.substr(8))) o.sizes.push_back(std::stoi(s));
    } else {
      argv[kept++] = argv[i];
    }
  }
  argc = kept;
  if (o.robots.empty())
    for (const auto& d : robots::robot_catalog()) o.robots.push_back(d.name);
  if (o.backends.empty())
    for (const BackendInfo& info : list_backends())
      if (info.name != "auto") o.backends.push_back(info.name);
  return o;
}

/// Why a backend cannot run here ("" when it can), from list_backends().
std::string unusable_reason(const std::string& backend) {
  for (const BackendInfo& info : list_backends())
    if (info.name == backend && !info.usable) return "skipped, " + info.name + " not usable here: " + info.note;
  return {};
}

/// One benchmark per robot × backend × size × phase, in that order: the four phases of a case run one after
/// the other on its fixture (the step phase last, as it moves the simulation on).
void register_all(const SuiteOptions& o) {
  using Phase = void (*)(benchmark::State&, const Case&);
  const std::pair<const char*, Phase> phases[] = {
      {"factorization", bm_factorization}, {"W", bm_compliance}, {"qpcc", bm_qpcc}, {"step", bm_step}};
  for (const std::string& robot : o.robots) {
    const robots::RobotKind robot_kind = robots::parse_robot_kind(robot);
    for (const std::string& backend : o.backends) {
      const BackendKind kind = parse_backend_kind(backend);
      const std::string why_not = unusable_reason(backend);
      for (int size : o.sizes) {
        for (const auto& [phase, fn] : phases) {
          std::string name = robot;
          name.append("/").append(backend).append("/").append(phase);
          const Case c{robot_kind, kind, size};
          benchmark::RegisterBenchmark(name.c_str(), [c, why_not, fn = fn](benchmark::State& state) {
            if (!why_not.empty()) return state.SkipWithError(why_not.c_str());
            fn(state, c);
          })->ArgName("size")->Arg(size)->UseManualTime()->Unit(benchmark::kMillisecond);
        }
      }
    }
  }
}

}  // namespace
}  // namespace softinv

int main(int argc, char** argv) {
  try {
    softinv::register_all(softinv::parse_suite_options(argc, argv));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_robots: %s\n", e.what());
    return 2;
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
