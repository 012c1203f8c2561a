/// @file cudss_backend_cuda.cpp
/// gpu-cudss: the whole factorisation on the device with NVIDIA's sparse direct solver cuDSS. The pattern
/// (the lower triangle of A in CSR) is reordered and analysed once; every step only A's values cross the
/// bus, are gathered into that CSR on the device and refactorised (CUDSS_PHASE_REFACTORIZATION). W is then
/// Z = L⁻¹ P Hᵀ for all rows of H in one multi-column forward cuDSS solve and W = Zᵀ Z by one cuBLAS SYRK.
/// cuDSS's algorithm choices come from CudssOptions (core/gpu_backends.hpp).
/// Only compiled into a real backend when CMake found cuDSS (SOFTINV_CUDSS); otherwise
/// make_cudss_backend() throws NotCompiledError naming that option.

#include <memory>
#include <string>

#include "core/compliance_backend.hpp"
#include "core/errors.hpp"
#include "core/gpu_backends.hpp"

namespace softinv::gpu {
namespace {
/// Throws InvalidArgument unless `value` is one of cuDSS's algorithm numbers (CUDSS_ALG_DEFAULT..ALG_5).
void check_alg(int value, const char* option) {
  if (value < 0 || value > 5)
    throw InvalidArgument(std::string("gpu-cudss: CudssOptions::") + option + ": expected 0..5, got " +
                          std::to_string(value));
}

void check_options(const CudssOptions& options) {
  check_alg(options.reordering_alg, "reordering_alg");
  check_alg(options.factorization_alg, "factorization_alg");
  check_alg(options.solve_alg, "solve_alg");
  if (options.nd_nlevels < 0)
    throw InvalidArgument("gpu-cudss: CudssOptions::nd_nlevels: expected 0 (cuDSS's default) or more, got " +
                          std::to_string(options.nd_nlevels));
}
}  // namespace
}  // namespace softinv::gpu

#if SOFTINV_HAVE_CUDSS

#include <cudss.h>

#if CUDSS_VERSION_MAJOR == 0 && CUDSS_VERSION_MINOR == 8
#error \
    "cuDSS 0.8 is not supported (its matrix functions take cudssDataType_t): use 1.0 (scripts/fetch-cudss.sh) or 0.7"
#endif

#include <chrono>
#include <cstdint>
#include <vector>

#include "gpu/backend_support.hpp"
#include "gpu/kernels.hpp"

namespace softinv::gpu {

namespace {

constexpr const char* kCudssName = "gpu-cudss";

const char* cudss_status_text(cudssStatus_t status) {
  switch (status) {
    case CUDSS_STATUS_SUCCESS: return "success";
    case CUDSS_STATUS_NOT_INITIALIZED: return "not initialized";
    case CUDSS_STATUS_ALLOC_FAILED: return "allocation failed";
    case CUDSS_STATUS_INVALID_VALUE: return "invalid value";
    case CUDSS_STATUS_NOT_SUPPORTED: return "not supported";
    case CUDSS_STATUS_EXECUTION_FAILED: return "execution failed";
    case CUDSS_STATUS_INTERNAL_ERROR: return "internal error";
    default: return "unknown cuDSS status";
  }
}

/// Turns a cuDSS status into a CudaError naming the call.
void check_cudss(cudssStatus_t status, const char* call) {
  if (status != CUDSS_STATUS_SUCCESS)
    throw CudaError("cuDSS", call, static_cast<int>(status), cudss_status_text(status));
}
#define SOFTINV_CUDSS_CHECK(call) check_cudss((call), #call)

/// The lower triangle of a symmetric CSC matrix read as CSR (column j of A is row j of A), and where each
/// kept entry comes from in A's value array.
struct LowerCsr {
  std::vector<std::int32_t> row_ptr;  // (n + 1)
  std::vector<std::int32_t> col;      // (nnz_lower)
  std::vector<std::int32_t> source;   // (nnz_lower) index into A.valuePtr()
};

LowerCsr lower_csr_of(const SparseMatrix& A) {
  LowerCsr L;
  const Index n = A.rows();
  L.row_ptr.assign(static_cast<std::size_t>(n) + 1, 0);
  for (Index j = 0; j < n; ++j) {
    for (Index k = A.outerIndexPtr()[j]; k < A.outerIndexPtr()[j + 1]; ++k) {
      if (A.innerIndexPtr()[k] > j) continue;
      L.col.push_back(static_cast<std::int32_t>(A.innerIndexPtr()[k]));
      L.source.push_back(static_cast<std::int32_t>(k));
    }
    L.row_ptr[static_cast<std::size_t>(j) + 1] = static_cast<std::int32_t>(L.col.size());
  }
  return L;
}

/// A dense column-major cuDSS matrix over a device buffer, re-created when its column count changes.
class DenseDescriptor {
 public:
  DenseDescriptor() = default;
  ~DenseDescriptor() { reset(); }
  DenseDescriptor(const DenseDescriptor&) = delete;
  DenseDescriptor& operator=(const DenseDescriptor&) = delete;
  void bind(double* values, Index rows, Index columns) {
    if (matrix_ != nullptr && values == values_ && rows == rows_ && columns == columns_) return;
    reset();
    SOFTINV_CUDSS_CHECK(cudssMatrixCreateDn(&matrix_, rows, columns, rows, values, CUDA_R_64F,
                                            CUDSS_LAYOUT_COL_MAJOR));
    values_ = values;
    rows_ = rows;
    columns_ = columns;
  }
  [[nodiscard]] cudssMatrix_t get() const { return matrix_; }
  void reset() noexcept {
    if (matrix_ != nullptr) cudssMatrixDestroy(matrix_);
    matrix_ = nullptr;
  }

 private:
  cudssMatrix_t matrix_ = nullptr;
  double* values_ = nullptr;
  Index rows_ = 0;
  Index columns_ = 0;
};

class CudssBackend final : public ComplianceBackend {
 public:
  explicit CudssBackend(const CudssOptions& options);
  ~CudssBackend() override;
  CudssBackend(const CudssBackend&) = delete;
  CudssBackend& operator=(const CudssBackend&) = delete;
  [[nodiscard]] std::string name() const override { return kCudssName; }
  void analyze(const SparseMatrix& A) override;
  void factorize(const SparseMatrix& A) override;
  void solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) override;
  void compliance(const SparseRowMatrix& H, Eigen::MatrixXd& W) override;
  void correct(const SparseRowMatrix& H, const Eigen::VectorXd& lambda, Eigen::VectorXd& dx) override;

 private:
  void release_matrix() noexcept;
  void upload_values(const SparseMatrix& A);
  void execute(int phase, cudssMatrix_t x, cudssMatrix_t b, const char* what);
  void check_factorized(const char* call) const;
  void configure(const CudssOptions& options);

  bool host_gather_ = false;
  GpuContext ctx_;
  cudssHandle_t handle_ = nullptr;
  cudssConfig_t config_ = nullptr;
  cudssData_t data_ = nullptr;
  cudssMatrix_t A_ = nullptr;
  Index n_ = 0;
  Index nnz_A_ = 0;
  Index nnz_lower_ = 0;
  bool factorized_once_ = false;
  bool factorized_ = false;
  DeviceBuffer<std::int32_t> row_ptr_, col_, source_;
  std::vector<std::int32_t> source_host_;  // (nnz_lower) the same map, for host_gather
  PinnedBuffer<double> values_staging_;    // (nnz_lower) A's lower values gathered on the host
  DeviceBuffer<double> values_A_, values_lower_;
  DeviceBuffer<double> vec_b_, vec_x_;  // (n) one right-hand side and its solution
  DeviceBuffer<double> B_, X_;          // (n × m) Hᵀ and L⁻¹ P Hᵀ
  PinnedBuffer<double> vec_host_;
  DenseDescriptor vec_b_desc_, vec_x_desc_, B_desc_, X_desc_;
  DeviceCsr H_;
  DeviceBuffer<double> W_device_;
  PinnedBuffer<double> W_host_;
};

CudssBackend::CudssBackend(const CudssOptions& options) : host_gather_(options.host_gather) {
  SOFTINV_CUDSS_CHECK(cudssCreate(&handle_));
  SOFTINV_CUDSS_CHECK(cudssSetStream(handle_, ctx_.stream()));
  SOFTINV_CUDSS_CHECK(cudssConfigCreate(&config_));
  configure(options);
}

/// Sets the options that differ from cuDSS's defaults (before ANALYSIS: reordering and superpanels are used
/// there).
void CudssBackend::configure(const CudssOptions& options) {
  // The algorithm parameters are C enums (cudssAlgType_t in cuDSS 0.7, one enum per parameter in 1.0, with
  // the same numbers for the reorderings): an int's size and value.
  const auto set_alg = [this](cudssConfigParam_t param, int value, const char* what) {
    if (value != 0) check_cudss(cudssConfigSet(config_, param, &value, sizeof(value)), what);
  };
  const auto set_int = [this](cudssConfigParam_t param, int value, const char* what) {
    check_cudss(cudssConfigSet(config_, param, &value, sizeof(value)), what);
  };
  set_alg(CUDSS_CONFIG_REORDERING_ALG, options.reordering_alg, "cudssConfigSet(REORDERING_ALG)");
  set_alg(CUDSS_CONFIG_FACTORIZATION_ALG, options.factorization_alg, "cudssConfigSet(FACTORIZATION_ALG)");
  set_alg(CUDSS_CONFIG_SOLVE_ALG, options.solve_alg, "cudssConfigSet(SOLVE_ALG)");
  if (!options.superpanels) set_int(CUDSS_CONFIG_USE_SUPERPANELS, 0, "cudssConfigSet(USE_SUPERPANELS)");
  if (options.hybrid_execute)
    set_int(CUDSS_CONFIG_HYBRID_EXECUTE_MODE, 1, "cudssConfigSet(HYBRID_EXECUTE_MODE)");
  if (options.nd_nlevels > 0)
    set_int(CUDSS_CONFIG_ND_NLEVELS, options.nd_nlevels, "cudssConfigSet(ND_NLEVELS)");
}

CudssBackend::~CudssBackend() {
  vec_b_desc_.reset();
  vec_x_desc_.reset();
  B_desc_.reset();
  X_desc_.reset();
  release_matrix();
  if (config_ != nullptr) cudssConfigDestroy(config_);
  if (handle_ != nullptr) cudssDestroy(handle_);
}

void CudssBackend::release_matrix() noexcept {
  if (A_ != nullptr) cudssMatrixDestroy(A_);
  if (data_ != nullptr) cudssDataDestroy(handle_, data_);
  A_ = nullptr;
  data_ = nullptr;
}

void CudssBackend::execute(int phase, cudssMatrix_t x, cudssMatrix_t b, const char* what) {
  check_cudss(cudssExecute(handle_, phase, config_, data_, A_, x, b), what);
}

void CudssBackend::upload_values(const SparseMatrix& A) {
  if (host_gather_) {  // the staging buffer is reused next step only after factorize()'s synchronisation
    const double* in = A.valuePtr();
    double* out = values_staging_.data();
    for (Index k = 0; k < nnz_lower_; ++k) out[k] = in[source_host_[static_cast<std::size_t>(k)]];
    SOFTINV_GPU_CHECK(cudaMemcpyAsync(values_lower_.data(), out,
                                      sizeof(double) * static_cast<std::size_t>(nnz_lower_),
                                      cudaMemcpyHostToDevice, ctx_.stream()));
    return;
  }
  values_A_.upload(A.valuePtr(), static_cast<std::size_t>(nnz_A_), ctx_.stream());
  gather_values(values_A_.data(), source_.data(), nnz_lower_, values_lower_.data(), ctx_.stream());
}

void CudssBackend::analyze(const SparseMatrix& A) {
  const auto start = std::chrono::steady_clock::now();
  check_system_matrix(A, kCudssName);
  factorized_ = false;
  factorized_once_ = false;
  release_matrix();
  const LowerCsr L = lower_csr_of(A);
  const cudaStream_t s = ctx_.stream();
  n_ = A.rows();
  nnz_A_ = A.nonZeros();
  nnz_lower_ = static_cast<Index>(L.col.size());
  row_ptr_.upload(L.row_ptr, s);
  col_.upload(L.col, s);
  source_.upload(L.source, s);
  values_lower_.reserve(L.col.size());
  if (host_gather_) {
    source_host_ = L.source;
    values_staging_.reserve(L.col.size());
  }
  upload_values(A);
  vec_b_.reserve(static_cast<std::size_t>(n_));
  vec_x_.reserve(static_cast<std::size_t>(n_));
  vec_host_.reserve(static_cast<std::size_t>(n_));
  vec_b_desc_.bind(vec_b_.data(), n_, 1);
  vec_x_desc_.bind(vec_x_.data(), n_, 1);
  SOFTINV_CUDSS_CHECK(cudssDataCreate(handle_, &data_));
#if CUDSS_VERSION_MAJOR == 0 && CUDSS_VERSION_MINOR < 8  // cuDSS 0.7: one index type for offsets and columns
  SOFTINV_CUDSS_CHECK(cudssMatrixCreateCsr(&A_, n_, n_, nnz_lower_, row_ptr_.data(), nullptr, col_.data(),
                                           values_lower_.data(), CUDA_R_32I, CUDA_R_64F, CUDSS_MTYPE_SPD,
                                           CUDSS_MVIEW_LOWER, CUDSS_BASE_ZERO));
#else
  SOFTINV_CUDSS_CHECK(cudssMatrixCreateCsr(&A_, n_, n_, nnz_lower_, row_ptr_.data(), nullptr, col_.data(),
                                           values_lower_.data(), CUDA_R_32I, CUDA_R_32I, CUDA_R_64F,
                                           CUDSS_MTYPE_SPD, CUDSS_MVIEW_LOWER, CUDSS_BASE_ZERO));
#endif
  execute(CUDSS_PHASE_ANALYSIS, vec_x_desc_.get(), vec_b_desc_.get(), "cudssExecute(ANALYSIS)");
  ctx_.synchronize();  // the host pattern vectors must outlive their copies
  timings_.analyze_ms = elapsed_ms(start);
}

void CudssBackend::factorize(const SparseMatrix& A) {
  const auto start = std::chrono::steady_clock::now();
  check_same_pattern(A, n_, nnz_A_, kCudssName);
  check_finite(A.valuePtr(), A.nonZeros(), "the system matrix", kCudssName);  // before cuDSS sees it
  factorized_ = false;
  upload_values(A);
  if (factorized_once_)
    execute(CUDSS_PHASE_REFACTORIZATION, vec_x_desc_.get(), vec_b_desc_.get(), "cudssExecute(REFACTORIZATION)");
  else
    execute(CUDSS_PHASE_FACTORIZATION, vec_x_desc_.get(), vec_b_desc_.get(), "cudssExecute(FACTORIZATION)");
  int info = 0;
  std::size_t written = 0;
  SOFTINV_CUDSS_CHECK(cudssDataGet(handle_, data_, CUDSS_DATA_INFO, &info, sizeof(info), &written));
  ctx_.synchronize();
  if (info != 0)
    throw NumericalError(std::string(kCudssName) +
                         ": the system matrix is not positive definite (cuDSS factorisation info " +
                         std::to_string(info) + ")");
  factorized_once_ = true;
  factorized_ = true;
  timings_.factorize_ms = elapsed_ms(start);
}

void CudssBackend::check_factorized(const char* call) const {
  if (!factorized_)
    throw InvalidArgument(std::string(kCudssName) + ": expected factorize() before " + call + ", got none");
}

void CudssBackend::solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) {
  const auto start = std::chrono::steady_clock::now();
  check_factorized("solve()");
  check_size("a right-hand side", b.size(), n_, kCudssName);
  const auto bytes = sizeof(double) * static_cast<std::size_t>(n_);
  SOFTINV_GPU_CHECK(cudaMemcpyAsync(vec_b_.data(), b.data(), bytes, cudaMemcpyHostToDevice, ctx_.stream()));
  execute(CUDSS_PHASE_SOLVE, vec_x_desc_.get(), vec_b_desc_.get(), "cudssExecute(SOLVE)");
  SOFTINV_GPU_CHECK(
      cudaMemcpyAsync(vec_host_.data(), vec_x_.data(), bytes, cudaMemcpyDeviceToHost, ctx_.stream()));
  ctx_.synchronize();
  x = Eigen::Map<const Eigen::VectorXd>(vec_host_.data(), n_);
  timings_.solve_ms = elapsed_ms(start);
}

void CudssBackend::compliance(const SparseRowMatrix& H, Eigen::MatrixXd& W) {
  const auto start = std::chrono::steady_clock::now();
  check_factorized("compliance()");
  check_size("a Jacobian with a number of columns", H.cols(), n_, kCudssName);
  const Index m = H.rows();
  W.resize(m, m);
  if (m == 0) return;
  const auto count = static_cast<std::size_t>(n_) * static_cast<std::size_t>(m);
  const auto mm = static_cast<std::size_t>(m) * static_cast<std::size_t>(m);
  B_.reserve(count);
  X_.reserve(count);
  W_device_.reserve(mm);
  W_host_.reserve(mm);
  B_desc_.bind(B_.data(), n_, m);
  X_desc_.bind(X_.data(), n_, m);
  H_.upload(H, ctx_.stream());
  SOFTINV_GPU_CHECK(cudaMemsetAsync(B_.data(), 0, sizeof(double) * count, ctx_.stream()));
  scatter_transposed_rows(H_.rows(), H_.row_ptr(), H_.col_index(), H_.values(), nullptr, B_.data(), n_,
                          ctx_.stream());                                             // B = Hᵀ
  // Z = L⁻¹ P Hᵀ, the forward half of the solve (A = Pᵀ L Lᵀ P, the Cholesky factor of an SPD matrix: no
  // diagonal phase), then W = Zᵀ Z by one SYRK: half the triangular solves of X = A⁻¹ Hᵀ, and W symmetric
  // by construction (the lower triangle is computed, the upper mirrored on the host).
  execute(CUDSS_PHASE_SOLVE_FWD_PERM | CUDSS_PHASE_SOLVE_FWD, X_desc_.get(), B_desc_.get(),
          "cudssExecute(SOLVE_FWD_PERM | SOLVE_FWD, Hᵀ)");
  const double one = 1.0;
  const double zero = 0.0;
  const auto mi = static_cast<int>(m);
  const auto ni = static_cast<int>(n_);
  SOFTINV_GPU_CHECK(cublasDsyrk(ctx_.cublas(), CUBLAS_FILL_MODE_LOWER, CUBLAS_OP_T, mi, ni, &one, X_.data(),
                                ni, &zero, W_device_.data(), mi));  // W = Zᵀ Z = H A⁻¹ Hᵀ
  SOFTINV_GPU_CHECK(cudaMemcpyAsync(W_host_.data(), W_device_.data(), mm * sizeof(double),
                                    cudaMemcpyDeviceToHost, ctx_.stream()));
  ctx_.synchronize();
  const Eigen::Map<const Eigen::MatrixXd> G(W_host_.data(), m, m);
  W = G.selfadjointView<Eigen::Lower>();
  timings_.compliance_ms = elapsed_ms(start);
}

void CudssBackend::correct(const SparseRowMatrix& H, const Eigen::VectorXd& lambda, Eigen::VectorXd& dx) {
  timings_.correct_ms = correct_by_solve(*this, n_, H, lambda, dx, kCudssName);
}

}  // namespace

bool cudss_compiled() { return true; }

std::unique_ptr<ComplianceBackend> make_cudss_backend(const CudssOptions& options) {
  check_options(options);
  return std::make_unique<CudssBackend>(options);
}

}  // namespace softinv::gpu

#else  // built with CUDA but without cuDSS

namespace softinv::gpu {

bool cudss_compiled() { return false; }

std::unique_ptr<ComplianceBackend> make_cudss_backend(const CudssOptions& options) {
  check_options(options);
  throw NotCompiledError(
      "the gpu-cudss backend was not compiled: cuDSS was not found; run scripts/fetch-cudss.sh and "
      "configure with -DSOFTINV_CUDSS=ON (or -DCUDSS_ROOT=DIR)");
}

}  // namespace softinv::gpu

#endif
