/// @file cholmod_backend.cpp
#include "cpu/cholmod_backend.hpp"

#include <omp.h>

#include <algorithm>
#include <cstring>
#include <vector>

#include <cholmod.h>

#include "core/errors.hpp"
#include "cpu/backend_checks.hpp"
#include "cpu/stopwatch.hpp"

extern "C" void dsyrk_(const char* uplo, const char* trans, const int* n, const int* k, const double* alpha,
                       const double* a, const int* lda, const double* beta, double* c, const int* ldc);

namespace softinv::cpu {

namespace {

constexpr Index kMinBlockColumns = 8;  // fewer columns per thread are not worth a parallel block

/// A cholmod_common that is started and finished with its owner.
class Common {
 public:
  explicit Common(CholmodOrdering ordering) {
    cholmod_start(&c_);
    c_.print = 0;  // errors become exceptions, not stderr lines
    c_.supernodal = CHOLMOD_SUPERNODAL;
    c_.nmethods = 1;
    c_.method[0].ordering = ordering == CholmodOrdering::Metis ? CHOLMOD_METIS : CHOLMOD_AMD;
    c_.postorder = 1;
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

/// A view of A's lower triangle as a symmetric cholmod_sparse (no copy; the upper triangle is ignored).
cholmod_sparse sparse_view(const SparseMatrix& A) {
  cholmod_sparse s{};
  s.nrow = s.ncol = static_cast<size_t>(A.rows());
  s.nzmax = static_cast<size_t>(A.nonZeros());
  s.p = const_cast<int*>(A.outerIndexPtr());
  s.i = const_cast<int*>(A.innerIndexPtr());
  s.x = const_cast<double*>(A.valuePtr());
  s.stype = -1;
  s.itype = CHOLMOD_INT;
  s.xtype = CHOLMOD_REAL;
  s.dtype = CHOLMOD_DOUBLE;
  s.sorted = 1;
  s.packed = 1;
  return s;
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
  explicit CholmodBackend(const CholmodOptions& options) : options_(options), common_(options.ordering) {
    const int threads = options.num_threads > 0 ? options.num_threads : omp_get_max_threads();
    for (int t = 0; t < threads; ++t) workspaces_.push_back(std::make_unique<SolveWorkspace>(options.ordering));
  }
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
  void scatter_permuted_transpose(const SparseRowMatrix& H);
  void blocked_lower_solve(Index m);
  Index compact_nonzero_rows(Index m);

  CholmodOptions options_;
  Common common_;
  std::vector<std::unique_ptr<SolveWorkspace>> workspaces_;
  cholmod_factor* L_ = nullptr;
  Index n_ = 0;
  std::vector<int> outer_, inner_;  // the analysed pattern
  std::vector<int> iperm_;          // iperm_[original DoF] = pivot position
  bool factorized_ = false;
  Eigen::MatrixXd B_;   // (n × m) P Hᵀ, then Z = L⁻¹ P Hᵀ
  Eigen::MatrixXd Zc_;  // (r × m) the nonzero rows of Z
};

void CholmodBackend::analyze(const SparseMatrix& A) {
  const Stopwatch clock;
  check_square(A, "cpu analyze");
  if (!A.isCompressed()) throw InvalidArgument("cpu analyze: expected a compressed A, got an uncompressed one");
  cholmod_free_factor(&L_, common_.get());
  factorized_ = false;
  cholmod_sparse view = sparse_view(A);
  L_ = cholmod_analyze(&view, common_.get());
  common_.check("cholmod_analyze");
  if (L_ == nullptr) throw NumericalError("cpu (CHOLMOD): cholmod_analyze returned no factor");
  n_ = A.rows();
  outer_.assign(A.outerIndexPtr(), A.outerIndexPtr() + n_ + 1);
  inner_.assign(A.innerIndexPtr(), A.innerIndexPtr() + A.nonZeros());
  const int* perm = static_cast<const int*>(L_->Perm);
  iperm_.resize(static_cast<std::size_t>(n_));
  for (Index k = 0; k < n_; ++k) iperm_[static_cast<std::size_t>(perm[k])] = static_cast<int>(k);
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
  cholmod_sparse view = sparse_view(A);
  cholmod_factorize(&view, L_, common_.get());
  common_.check("cholmod_factorize");
  if (common_.get()->status == CHOLMOD_NOT_POSDEF) {
    const Index column = static_cast<const int*>(L_->Perm)[std::min<Index>(static_cast<Index>(L_->minor), n_ - 1)];
    throw NumericalError("cpu factorize: A is not positive definite (CHOLMOD stopped at column " +
                         std::to_string(column) + ")");
  }
  factorized_ = true;
  timings_.factorize_ms = clock.ms();
}

void CholmodBackend::solve_a(const Eigen::VectorXd& b, Eigen::VectorXd& x) {
  SolveWorkspace& ws = *workspaces_.front();
  cholmod_dense bv = dense_view(const_cast<double*>(b.data()), n_, 1, n_);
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

/// B = P Hᵀ (dense, n × m): row k of B is the column Perm[k] of H.
void CholmodBackend::scatter_permuted_transpose(const SparseRowMatrix& H) {
  const Index m = H.rows();
  if (B_.rows() != n_ || B_.cols() != m) B_.resize(n_, m);
  B_.setZero();
  for (Index i = 0; i < m; ++i)
    for (SparseRowMatrix::InnerIterator it(H, i); it; ++it)
      B_(iperm_[static_cast<std::size_t>(it.col())], i) += it.value();
}

/// B ← L⁻¹ B, blocks of columns in parallel, one CHOLMOD workspace per thread.
void CholmodBackend::blocked_lower_solve(Index m) {
  const Index max_blocks = static_cast<Index>(workspaces_.size());
  const Index blocks = std::clamp<Index>(m / kMinBlockColumns, 1, max_blocks);
  bool failed = false;
#pragma omp parallel for num_threads(static_cast<int>(blocks)) schedule(static) reduction(|| : failed)
  for (Index blk = 0; blk < blocks; ++blk) {
    const Index c0 = m * blk / blocks, c1 = m * (blk + 1) / blocks;
    SolveWorkspace& ws = *workspaces_[static_cast<std::size_t>(blk)];
    cholmod_dense bv = dense_view(B_.col(c0).data(), n_, c1 - c0, n_);
    cholmod_solve2(CHOLMOD_L, L_, &bv, nullptr, &ws.X, nullptr, &ws.Y, &ws.E, ws.common.get());
    if (ws.common.get()->status < CHOLMOD_OK) {
      failed = true;
      continue;
    }
    B_.middleCols(c0, c1 - c0) = Eigen::Map<const Eigen::MatrixXd>(static_cast<const double*>(ws.X->x), n_, c1 - c0);
  }
  if (failed)
    for (const auto& ws : workspaces_) ws->common.check("cholmod_solve2 (CHOLMOD_L)");
}

/// Copies the rows of Z = B that are not all zero into Zc_; returns their count.
Index CholmodBackend::compact_nonzero_rows(Index m) {
  std::vector<Index> rows;
  rows.reserve(static_cast<std::size_t>(n_));
  for (Index k = 0; k < n_; ++k)
    if ((B_.row(k).array() != 0.0).any()) rows.push_back(k);
  const auto r = static_cast<Index>(rows.size());
  if (Zc_.rows() != r || Zc_.cols() != m) Zc_.resize(r, m);
  for (Index j = 0; j < m; ++j)
    for (Index k = 0; k < r; ++k) Zc_(k, j) = B_(rows[static_cast<std::size_t>(k)], j);
  return r;
}

void CholmodBackend::compliance(const SparseRowMatrix& H, Eigen::MatrixXd& W) {
  const Stopwatch clock;
  require_factor("compliance");
  check_jacobian(H, n_, "cpu compliance");
  const Index m = H.rows();
  if (W.rows() != m || W.cols() != m) W.resize(m, m);
  if (m == 0) return;
  scatter_permuted_transpose(H);
  blocked_lower_solve(m);
  const Index r = compact_nonzero_rows(m);
  W.setZero();
  if (r > 0) {
    const int mi = static_cast<int>(m), ri = static_cast<int>(r);
    const double one = 1.0, zero = 0.0;
    dsyrk_("L", "T", &mi, &ri, &one, Zc_.data(), &ri, &zero, W.data(), &mi);
  }
  W.triangularView<Eigen::StrictlyUpper>() = W.transpose();
  timings_.compliance_ms = clock.ms();
}

}  // namespace

std::unique_ptr<ComplianceBackend> make_cholmod_backend(const CholmodOptions& options) {
  return std::make_unique<CholmodBackend>(options);
}

}  // namespace softinv::cpu
