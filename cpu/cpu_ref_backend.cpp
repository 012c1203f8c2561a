/// @file cpu_ref_backend.cpp
#include "cpu/cpu_ref_backend.hpp"

#include <Eigen/SparseCholesky>

#include "core/errors.hpp"
#include "cpu/backend_checks.hpp"
#include "cpu/stopwatch.hpp"

namespace softinv::cpu {

namespace {

class CpuRefBackend final : public ComplianceBackend {
 public:
  [[nodiscard]] std::string name() const override { return "cpu-ref"; }

  void analyze(const SparseMatrix& A) override {
    const Stopwatch clock;
    check_square(A, "cpu-ref analyze");
    ldlt_.analyzePattern(A);
    n_ = A.rows();
    analyzed_ = true;
    factorized_ = false;
    timings_.analyze_ms = clock.ms();
  }

  void factorize(const SparseMatrix& A) override;

  void solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) override {
    const Stopwatch clock;
    require_factor("solve");
    check_vector(b, n_, "cpu-ref solve", "b");
    x = ldlt_.solve(b);
    timings_.solve_ms = clock.ms();
  }

  void compliance(const SparseRowMatrix& H, Eigen::MatrixXd& W) override;

  void correct(const SparseRowMatrix& H, const Eigen::VectorXd& lambda, Eigen::VectorXd& dx) override {
    const Stopwatch clock;
    require_factor("correct");
    check_jacobian(H, n_, "cpu-ref correct");
    check_vector(lambda, H.rows(), "cpu-ref correct", "lambda");
    const Eigen::VectorXd rhs = H.transpose() * lambda;
    dx = ldlt_.solve(rhs);
    timings_.correct_ms = clock.ms();
  }

 private:
  void require_factor(const char* call) const {
    if (!factorized_)
      throw InvalidArgument(std::string("cpu-ref ") + call + ": expected a factorised A (call analyze() and " +
                            "factorize() first), got none");
  }

  Eigen::SimplicialLDLT<SparseMatrix, Eigen::Lower> ldlt_;
  Index n_ = 0;
  bool analyzed_ = false;
  bool factorized_ = false;
};

void CpuRefBackend::factorize(const SparseMatrix& A) {
  const Stopwatch clock;
  factorized_ = false;
  if (!analyzed_) throw InvalidArgument("cpu-ref factorize: expected analyze() first, got no analysed pattern");
  check_square(A, "cpu-ref factorize");
  if (A.rows() != n_)
    throw InvalidArgument("cpu-ref factorize: expected A of size " + std::to_string(n_) + " (the analysed one), got " +
                          std::to_string(A.rows()));
  check_finite(A, "cpu-ref factorize");
  ldlt_.factorize(A);
  if (ldlt_.info() != Eigen::Success)
    throw NumericalError("cpu-ref factorize: A is singular (SimplicialLDLT failed)");
  const Eigen::VectorXd& d = ldlt_.vectorD();
  Index k = 0;
  if (d.minCoeff(&k) <= 0.0 || !d.allFinite()) {
    const Index column = ldlt_.permutationPinv().indices()[k];
    throw NumericalError("cpu-ref factorize: A is not positive definite (pivot " + std::to_string(d[k]) +
                         " at column " + std::to_string(column) + ")");
  }
  factorized_ = true;
  timings_.factorize_ms = clock.ms();
}

void CpuRefBackend::compliance(const SparseRowMatrix& H, Eigen::MatrixXd& W) {
  const Stopwatch clock;
  require_factor("compliance");
  check_jacobian(H, n_, "cpu-ref compliance");
  const Index m = H.rows();
  W.resize(m, m);
  Eigen::VectorXd rhs(n_);
  for (Index i = 0; i < m; ++i) {
    rhs = H.row(i).transpose();
    const Eigen::VectorXd x = ldlt_.solve(rhs);
    W.col(i) = H * x;
  }
  W = 0.5 * (W + W.transpose()).eval();
  timings_.compliance_ms = clock.ms();
}

}  // namespace

std::unique_ptr<ComplianceBackend> make_reference_backend() { return std::make_unique<CpuRefBackend>(); }

}  // namespace softinv::cpu
