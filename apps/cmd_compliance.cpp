/// @file cmd_compliance.cpp
/// `softinv compliance`: assembles A for a mesh, builds random constraint rows, computes W = H A⁻¹ Hᵀ with
/// a chosen backend and prints the median time of each phase; optionally dumps A, H and W (Matrix Market).

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "apps/body_options.hpp"
#include "apps/commands.hpp"
#include "core/compliance_backend.hpp"
#include "core/errors.hpp"
#include "core/random_rows.hpp"

namespace softinv::app {

namespace {

struct ComplianceOptions {
  BodyOptions body;
  std::string rows = "random:100";
  std::string backend = "cpu";
  int repeat = 5;
  double dt = 0.01;
  std::string dump;
};

struct RowSpec {
  Index count = 0;
  std::uint64_t seed = 1;
};

/// "random:M[:SEED]".
RowSpec parse_rows(const std::string& text) {
  const std::string prefix = "random:";
  RowSpec spec;
  try {
    if (text.rfind(prefix, 0) != 0) throw std::invalid_argument("prefix");
    const std::string rest = text.substr(prefix.size());
    const auto colon = rest.find(':');
    std::size_t used = 0;
    spec.count = std::stol(rest.substr(0, colon), &used);
    if (used != rest.substr(0, colon).size() || spec.count < 0) throw std::invalid_argument("count");
    if (colon != std::string::npos) {
      spec.seed = std::stoull(rest.substr(colon + 1), &used);
      if (used != rest.size() - colon - 1) throw std::invalid_argument("seed");
    }
  } catch (const std::logic_error&) {
    throw InvalidArgument("--rows: expected random:M[:SEED] with integers M >= 0 and SEED, got '" + text + "'");
  }
  return spec;
}

std::ofstream open_for_writing(const std::filesystem::path& path) {
  std::ofstream f(path);
  if (!f) throw Error("cannot write " + path.string());
  f.precision(17);
  return f;
}

/// Sparse matrix as Matrix Market coordinate real general (every stored entry, 1-based).
template <typename Sparse>
void write_matrix_market(const Sparse& S, const std::filesystem::path& path) {
  std::ofstream f = open_for_writing(path);
  f << "%%MatrixMarket matrix coordinate real general\n" << S.rows() << ' ' << S.cols() << ' ' << S.nonZeros() << '\n';
  for (Index o = 0; o < S.outerSize(); ++o)
    for (typename Sparse::InnerIterator it(S, o); it; ++it) f << it.row() + 1 << ' ' << it.col() + 1 << ' ' << it.value() << '\n';
}

/// Dense matrix as Matrix Market array real general (column-major).
void write_matrix_market(const Eigen::MatrixXd& M, const std::filesystem::path& path) {
  std::ofstream f = open_for_writing(path);
  f << "%%MatrixMarket matrix array real general\n" << M.rows() << ' ' << M.cols() << '\n';
  for (Index j = 0; j < M.cols(); ++j)
    for (Index i = 0; i < M.rows(); ++i) f << M(i, j) << '\n';
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

/// Phase times of every repeat, ms.
struct PhaseSamples {
  std::vector<double> factorize, solve, compliance, correct, factor_plus_w;
};

PhaseSamples time_phases(ComplianceBackend& backend, const SparseMatrix& A, const SparseRowMatrix& H,
                         const Eigen::VectorXd& b, int repeat, Eigen::MatrixXd& W) {
  PhaseSamples s;
  Eigen::VectorXd x, dx;
  const Eigen::VectorXd lambda = Eigen::VectorXd::Ones(H.rows());
  for (int r = 0; r < repeat; ++r) {
    backend.factorize(A);
    backend.solve(b, x);
    backend.compliance(H, W);
    backend.correct(H, lambda, dx);
    const BackendTimings& t = backend.timings();
    s.factorize.push_back(t.factorize_ms);
    s.solve.push_back(t.solve_ms);
    s.compliance.push_back(t.compliance_ms);
    s.correct.push_back(t.correct_ms);
    s.factor_plus_w.push_back(t.factorize_ms + t.compliance_ms);
  }
  return s;
}

void run_compliance(const ComplianceOptions& o) {
  if (o.repeat < 1) throw InvalidArgument("--repeat: expected N >= 1, got " + std::to_string(o.repeat));
  const RowSpec spec = parse_rows(o.rows);
  const BackendKind kind = parse_backend_kind(o.backend);
  std::vector<Index> loaded;
  auto body = make_body(o.body, loaded);
  body->assemble(o.dt);
  const SparseMatrix& A = body->system_matrix();
  std::vector<Index> fixed;
  for (Index i = 0; i < body->mesh().num_nodes(); ++i)
    if (body->fixed_dofs()[static_cast<std::size_t>(3 * i)]) fixed.push_back(i);
  const SparseRowMatrix H = random_rows(body->mesh(), spec.count, spec.seed, fixed);
  auto backend = make_backend(kind, A.rows());
  backend->analyze(A);
  Eigen::MatrixXd W;
  const PhaseSamples s = time_phases(*backend, A, H, body->free_rhs(), o.repeat, W);
  std::printf("compliance: %s, %ld nodes, %ld DoFs (%zu nodes fixed), A %ld nonzeros; %ld random rows (seed %llu), "
              "H %ld nonzeros\n", o.body.mesh.c_str(), static_cast<long>(body->mesh().num_nodes()),
              static_cast<long>(A.rows()), fixed.size(), static_cast<long>(A.nonZeros()),
              static_cast<long>(H.rows()), static_cast<unsigned long long>(spec.seed),
              static_cast<long>(H.nonZeros()));
  std::printf("backend %s, median of %d repeats, ms:\n", backend->name().c_str(), o.repeat);
  std::printf("  analyze     %10.3f (once)\n", backend->timings().analyze_ms);
  std::printf("  factorize   %10.3f\n  solve       %10.3f\n  compliance  %10.3f\n  correct     %10.3f\n",
              median(s.factorize), median(s.solve), median(s.compliance), median(s.correct));
  std::printf("  factor + W  %10.3f\n", median(s.factor_plus_w));
  if (!o.dump.empty()) {
    std::filesystem::create_directories(o.dump);
    write_matrix_market(A, std::filesystem::path(o.dump) / "A.mtx");
    write_matrix_market(H, std::filesystem::path(o.dump) / "H.mtx");
    write_matrix_market(W, std::filesystem::path(o.dump) / "W.mtx");
    std::printf("wrote %s/{A,H,W}.mtx\n", o.dump.c_str());
  }
}

}  // namespace

void add_compliance_command(CLI::App& app) {
  auto options = std::make_shared<ComplianceOptions>();
  CLI::App* cmd = app.add_subcommand("compliance", "time the compliance W = H A^-1 H^T of random rows on a mesh");
  add_body_options(*cmd, options->body, true);
  cmd->add_option("--rows", options->rows, "random:M[:SEED] rows of mixed types")->capture_default_str();
  cmd->add_option("--backend", options->backend,
                  "cpu-ref | cpu | gpu-sparse | gpu-dense | gpu-cudss | gpu-multifrontal | auto")
      ->capture_default_str();
  cmd->add_option("--repeat", options->repeat, "repeats; the median time of each phase is printed")
      ->capture_default_str();
  cmd->add_option("--dt", options->dt, "time step h of A = (1 + h a_m) M + h (h + a_k) K, s")->capture_default_str();
  cmd->add_option("--dump", options->dump,
                  "directory for A.mtx (full symmetric, fixed DoFs as identity rows and columns), H.mtx, W.mtx");
  cmd->callback([options] { run_compliance(*options); });
}

}  // namespace softinv::app
