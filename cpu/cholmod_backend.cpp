/// @file cholmod_backend.cpp
#include "cpu/cholmod_backend.hpp"

#include <omp.h>

#include <algorithm>
#include <cstdlib>
#include <mutex>
#include <vector>

#include <cholmod.h>


#include "core/blas_threads.hpp"
#include "core/errors.hpp"
#include "cpu/backend_checks.hpp"
#include "cpu/cholmod_settings.hpp"
#include "cpu/cholmod_view.hpp"
#include "cpu/multifrontal_factor.hpp"
#include "cpu/permuted_lower_triangle.hpp"
#include "cpu/serial_openmp_scope.hpp"
#include "cpu/stopwatch.hpp"
#include "cpu/supernodal_compliance.hpp"

namespace softinv::cpu {

namespace {

/// Entries of P Hᵀ (n · m) from which W is computed with all OpenMP threads (about 1 ms of one core's work;
/// the cup's 3,771 DoFs × 100 rows take 2.5 ms on one core, 1.6 ms on two).
constexpr Index kParallelWork = 200'000;

/// A cholmod_common that is started and finished with its owner.
class Common {
 public:
  explicit Common(CholmodOrdering ordering) {
    cholmod_start(&c_);
    configure_cpu_common(c_, ordering);
  }
  ~Common() { cholmod_finish(&c_); }
  Common(const Common&) = delete;
  Common& operator=(const Common&) = delete;
  cholmod_common* get() { return &c_; }

  /// Throws NumericalError if the last call failed (`call` names it).
  void check(const char* call) const {
    if (c_.status < CHOLMOD_OK)
      throw NumericalError(std::string("cpu (CHOLMOD): ") + call + " failed with status " +
                           std::to_string(c_.status) + (c_.status == CHOLMOD_OUT_OF_MEMORY ? " (out of memory)" : ""));
  }

 private:
  cholmod_common c_{};
};

/// A view of a column-major block as a cholmod_dense (no copy).
cholmod_dense dense_view(double* data, Index rows, Index cols, Index ld) {
  cholmod_dense d{};
  d.nrow = static_cast<size_t>(rows);
  d.ncol = static_cast<size_t>(cols);
  d.nzmax = static_cast<size_t>(ld * cols);
  d.d = static_cast<size_t>(ld);
  d.x = data;
  d.xtype = CHOLMOD_REAL;
  d.dtype = CHOLMOD_DOUBLE;
  return d;
}

/// Per-thread state of the blocked solve: its own cholmod_common and reusable workspaces.
struct SolveWorkspace {
  explicit SolveWorkspace(CholmodOrdering ordering) : common(ordering) {}
  ~SolveWorkspace() {
    for (cholmod_dense** d : {&X, &Y, &E}) cholmod_free_dense(d, common.get());
  }
  SolveWorkspace(const SolveWorkspace&) = delete;
  SolveWorkspace& operator=(const SolveWorkspace&) = delete;

  Common common;
  cholmod_dense* X = nullptr;
  cholmod_dense* Y = nullptr;
  cholmod_dense* E = nullptr;
};

class CholmodBackend final : public ComplianceBackend {
 public:
  explicit CholmodBackend(const CholmodOptions& options)
      : requested_threads_(options.num_threads),
        numeric_(options.numeric),
        common_(options.ordering),
        workspace_(options.ordering) {}
  ~CholmodBackend() override { cholmod_free_factor(&L_, common_.get()); }
  CholmodBackend(const CholmodBackend&) = delete;
  CholmodBackend& operator=(const CholmodBackend&) = delete;

  [[nodiscard]] std::string name() const override { return "cpu"; }
  void analyze(const SparseMatrix& A) override;
  void factorize(const SparseMatrix& A) override;
  void solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) override;
  void compliance(const SparseRowMatrix& H, Eigen::MatrixXd& W) override;
  void correct(const SparseRowMatrix& H, const Eigen::VectorXd& lambda, Eigen::VectorXd& dx) override;

 private:
  void require_factor(const char* call) const {
    if (!factorized_)
      throw InvalidArgument(std::string("cpu ") + call +
                            ": expected a factorised A (call analyze() and factorize() first), got none");
  }
  void check_pattern(const SparseMatrix& A) const;
  void solve_a(const Eigen::VectorXd& b, Eigen::VectorXd& x);

  /// Threads for W: the requested count, else all of them when the solve is big enough to pay for the
  /// fork and join (they cost far more than they gain on small problems when the cores are shared).
  [[nodiscard]] int compliance_threads(Index m) const {
    if (requested_threads_ > 0) return requested_threads_;
    return n_ * m >= kParallelWork ? omp_get_max_threads() : 1;
  }

  int requested_threads_;
  CholmodNumeric numeric_;
  Common common_;
  SolveWorkspace workspace_;  // of the single-vector solves
  SupernodalCompliance compliance_;
  PermutedLowerTriangle lower_;  // tril(P A Pᵀ), refilled every step
  MultifrontalFactor multifrontal_;
  cholmod_factor* L_ = nullptr;
  Index n_ = 0;
  double factor_flops_ = 0.0;       // of the analysed factor (CHOLMOD's count)
  std::vector<int> outer_, inner_;  // the analysed pattern
  bool factorized_ = false;
};

void CholmodBackend::analyze(const SparseMatrix& A) {
  const Stopwatch clock;
  check_square(A, "cpu analyze");
  if (!A.isCompressed()) throw InvalidArgument("cpu analyze: expected a compressed A, got an uncompressed one");
  cholmod_free_factor(&L_, common_.get());
  factorized_ = false;
  cholmod_sparse view = symmetric_lower_view(A);
  {
    const SerialOpenMpScope serial;
    L_ = cholmod_analyze(&view, common_.get());
  }
  common_.check("cholmod_analyze");
  if (L_ == nullptr) throw NumericalError("cpu (CHOLMOD): cholmod_analyze returned no factor");
  n_ = A.rows();
  factor_flops_ = common_.get()->fl;
  outer_.assign(A.outerIndexPtr(), A.outerIndexPtr() + n_ + 1);
  inner_.assign(A.innerIndexPtr(), A.innerIndexPtr() + A.nonZeros());
  lower_.analyze(A, static_cast<const int*>(L_->Perm));
  if (numeric_ == CholmodNumeric::Multifrontal)
    multifrontal_.analyze(*L_, lower_.col_start(), lower_.row_index(), lower_.source());
  compliance_.analyze(*L_);
  timings_.analyze_ms = clock.ms();
}

void CholmodBackend::check_pattern(const SparseMatrix& A) const {
  if (L_ == nullptr) throw InvalidArgument("cpu factorize: expected analyze() first, got no analysed pattern");
  check_square(A, "cpu factorize");
  if (A.rows() != n_ || A.nonZeros() != static_cast<Index>(inner_.size()) || !A.isCompressed() ||
      !std::equal(outer_.begin(), outer_.end(), A.outerIndexPtr()) ||
      !std::equal(inner_.begin(), inner_.end(), A.innerIndexPtr()))
    throw InvalidArgument("cpu factorize: expected A with the analysed pattern (" + std::to_string(n_) + " x " +
                          std::to_string(n_) + ", " + std::to_string(inner_.size()) + " nonzeros), got " +
                          std::to_string(A.rows()) + " x " + std::to_string(A.cols()) + ", " +
                          std::to_string(A.nonZeros()) + " nonzeros" +
                          (A.rows() == n_ && A.nonZeros() == static_cast<Index>(inner_.size())
                               ? " in another pattern (call analyze() again)" : ""));
}

void CholmodBackend::factorize(const SparseMatrix& A) {
  const Stopwatch clock;
  factorized_ = false;
  check_pattern(A);
  check_finite(A, "cpu factorize");
  if (numeric_ == CholmodNumeric::Multifrontal) {
    multifrontal_.factorize(A.valuePtr(), *L_, *common_.get());
  } else {
    lower_.gather(A);
    double no_shift[2] = {0.0, 0.0};
    const SerialOpenMpScope serial;  // CHOLMOD's own 4-thread regions (see serial_openmp_scope.hpp)
    const BlasThreadsScope blas(
        blas_threads_for(factor_flops_, omp_get_max_threads(), omp_in_parallel() != 0));
    cholmod_super_numeric(lower_.get(), nullptr, no_shift, L_, common_.get());
    common_.check("cholmod_super_numeric");
  }
  if (static_cast<Index>(L_->minor) < n_) {
    const Index column = static_cast<const int*>(L_->Perm)[std::min<Index>(static_cast<Index>(L_->minor), n_ - 1)];
    throw NumericalError("cpu factorize: A is not positive definite (the factorisation stopped at column " +
                         std::to_string(column) + ")");
  }
  factorized_ = true;
  timings_.factorize_ms = clock.ms();
}

void CholmodBackend::solve_a(const Eigen::VectorXd& b, Eigen::VectorXd& x) {
  SolveWorkspace& ws = workspace_;
  cholmod_dense bv = dense_view(const_cast<double*>(b.data()), n_, 1, n_);
  const SerialOpenMpScope serial;
  cholmod_solve2(CHOLMOD_A, L_, &bv, nullptr, &ws.X, nullptr, &ws.Y, &ws.E, ws.common.get());
  ws.common.check("cholmod_solve2");
  x = Eigen::Map<const Eigen::VectorXd>(static_cast<const double*>(ws.X->x), n_);
}

void CholmodBackend::solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) {
  const Stopwatch clock;
  require_factor("solve");
  check_vector(b, n_, "cpu solve", "b");
  solve_a(b, x);
  timings_.solve_ms = clock.ms();
}

void CholmodBackend::correct(const SparseRowMatrix& H, const Eigen::VectorXd& lambda, Eigen::VectorXd& dx) {
  const Stopwatch clock;
  require_factor("correct");
  check_jacobian(H, n_, "cpu correct");
  check_vector(lambda, H.rows(), "cpu correct", "lambda");
  const Eigen::VectorXd rhs = H.transpose() * lambda;
  solve_a(rhs, dx);
  timings_.correct_ms = clock.ms();
}

void CholmodBackend::compliance(const SparseRowMatrix& H, Eigen::MatrixXd& W) {
  const Stopwatch clock;
  require_factor("compliance");
  check_jacobian(H, n_, "cpu compliance");
  const Index m = H.rows();
  if (m == 0) {
    W.resize(0, 0);
    return;
  }
  compliance_.compute(*L_, H, W, compliance_threads(m));
  timings_.compliance_ms = clock.ms();
}

}  // namespace

std::unique_ptr<ComplianceBackend> make_cholmod_backend(const CholmodOptions& options) {
  single_threaded_blas_unless_asked();  // BLAS threads only where they pay (core/blas_threads.hpp)
  return std::make_unique<CholmodBackend>(options);
}

}  // namespace softinv::cpu
