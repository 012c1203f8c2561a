/// @file multifrontal_backend_cuda.cpp
/// gpu-multifrontal: a sparse Cholesky factorisation of our own on the device, without cuDSS. The symbolic
/// analysis is CHOLMOD's, on the host, once per pattern (multifrontal_plan.hpp). Each step the fronts are
/// factorised level by level, leaves first: the small ones of a level in one launch, one block each in shared
/// memory (multifrontal_kernels.hpp); the large ones by one assembly launch and cuSOLVER potrf, cuBLAS trsm
/// and syrk each. Z = L⁻¹ P Hᵀ by the same levels (the small fronts' blocks; the large ones' diagonal blocks
/// by one batched launch a level, or cuBLAS trsm for the widest, and their rows below by another), W = Zᵀ Z
/// by one SYRK. The large fronts of a level run on side streams (stream_branches.hpp), a few at a time.
/// Only A's values, H, W and the vectors cross the bus.

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/compliance_backend.hpp"
#include "core/errors.hpp"
#include "core/gpu_backends.hpp"
#include "gpu/backend_support.hpp"
#include "gpu/kernels.hpp"
#include "gpu/launch_graph.hpp"
#include "gpu/multifrontal_kernels.hpp"
#include "gpu/multifrontal_plan.hpp"
#include "gpu/stream_branches.hpp"

namespace softinv::gpu {

namespace {

constexpr const char* kName = "gpu-multifrontal";
/// Columns of Z are reserved in multiples of this, so that its device pointer, which the captured graphs
/// hold, changes only when W's row count crosses a multiple.
constexpr Index kColumnReserve = 64;
/// At most this many forward-solve graphs (one per row count rounded up to kForwardChunk) are kept; past it
/// they are all dropped.
constexpr std::size_t kMaxForwardGraphs = 32;
/// At most this many side streams run the large fronts of one level side by side.
constexpr int kMaxBranches = 8;

/// One level of the plan: its fronts in `level_fronts_` from `begin`, the small ones first, then the large
/// ones whose diagonal block the forward solve's batched kernel takes ("fused"), then the others; its tiles
/// of rows below the large fronts in `tile_front_` and `tile_row_` from `tile_begin`.
struct Level {
  int begin = 0;
  int small_count = 0;
  int fused_count = 0;
  int count = 0;
  int max_small_rows = 0;
  int max_fused_cols = 0;
  int max_cols = 0;
  int tile_begin = 0;
  int tile_count = 0;
  std::vector<std::int32_t> large;  ///< the large fronts, the fused ones first
};

class MultifrontalBackend final : public ComplianceBackend {
 public:
  explicit MultifrontalBackend(const MultifrontalOptions& options) : options_(options) {
    const MultifrontalLimits limits = prepare_multifrontal_kernels();
    check_option("small_front_rows", options.small_front_rows, limits.small_front_rows, "on this device");
    check_option("fused_solve_cols", options.fused_solve_cols, limits.fused_solve_cols, "on this device");
    check_option("panel_cols", options.panel_cols, kMaxPanelCols, "(the panel kernels' compile-time width)");
    if (options_.small_front_rows == 0) options_.small_front_rows = limits.small_front_rows;
  }

  [[nodiscard]] std::string name() const override { return kName; }
  void analyze(const SparseMatrix& A) override;
  void factorize(const SparseMatrix& A) override;
  void solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) override;
  void compliance(const SparseRowMatrix& H, Eigen::MatrixXd& W) override;
  void correct(const SparseRowMatrix& H, const Eigen::VectorXd& lambda, Eigen::VectorXd& dx) override {
    timings_.correct_ms = correct_by_solve(*this, n_, H, lambda, dx, kName);
  }

 private:
  void build_levels();
  void record_factor();  // the factorisation's launches, as one graph
  void factor_large_front(std::int32_t s, int info_index, int lane);
  /// The front's columns by panels of options_.panel_cols (factor_front_panel, then a cuBLAS gemm of the
  /// later columns), on ctx's stream.
  void factor_front_by_panels(const MultifrontalFront& f, double* Lf, const GpuContext& ctx);
  void forward_wide_front(std::int32_t s, double* Z, int m, int lane);  // its diagonal block by cuBLAS
  /// Where the large fronts run: side stream `lane` where there are side streams, else the main stream.
  [[nodiscard]] const GpuContext& lane_context(int lane) const {
    return branches_ == nullptr ? ctx_ : branches_->at(lane);
  }
  [[nodiscard]] int lanes() const { return branches_ == nullptr ? 1 : branches_->size(); }
  void check_pivots();
  void reserve_columns(Index m);   // Z_ for m columns; drops the forward graphs if it moves
  void forward(double* Z, int m);  // Z ← L⁻¹ Z, Z n × m on the device
  void backward(double* x);        // x ← L⁻ᵀ x
  void reset_graphs() {
    factor_graph_.reset();
    solve_graph_.reset();
    forward_graphs_.clear();
  }
  [[nodiscard]] MultifrontalTables tables() const {
    return {fronts_.data(),       row_index_.data(), entry_source_.data(),
            entry_target_.data(), children_.data(),  parent_rows_.data()};
  }
  void require_factor(const char* call) const {
    if (!factorized_)
      throw InvalidArgument(std::string(kName) + ": expected factorize() before " + call + "(), got none");
  }

  static void check_option(const char* name, int value, int limit, const char* why) {
    if (value < 0 || value > limit)
      throw InvalidArgument(std::string(kName) + ": MultifrontalOptions::" + name + ": expected 0.." +
                            std::to_string(limit) + " " + why + ", got " + std::to_string(value));
  }

  GpuContext ctx_;
  /// As given, but small_front_rows resolved (0: the largest this device's shared memory holds).
  MultifrontalOptions options_;
  MultifrontalPlan plan_;
  std::vector<Level> levels_;
  int large_count_ = 0;
  Index n_ = 0;
  Index nnz_A_ = 0;
  bool factorized_ = false;
  DeviceBuffer<MultifrontalFront> fronts_;
  DeviceBuffer<std::int32_t> row_index_, entry_source_, entry_target_, children_, parent_rows_, level_fronts_;
  DeviceBuffer<std::int32_t> tile_front_, tile_row_;
  DeviceBuffer<std::int32_t> perm_inv_;
  DeviceBuffer<double> A_, L_, U_, Z_, vec_, W_device_;
  std::unique_ptr<StreamBranches> branches_;    // none where no level has two large fronts
  std::vector<DeviceBuffer<double>> work_;      // a lane's potrf workspace
  // [0]: the first failed column of the small fronts; [1 + k]: large front k's potrf info
  DeviceBuffer<int> info_;
  PinnedBuffer<int> info_host_;
  PinnedBuffer<double> vec_host_, W_host_;
  DeviceCsr H_;
  LaunchGraph factor_graph_, solve_graph_;
  std::map<int, std::unique_ptr<LaunchGraph>> forward_graphs_;  // by padded row count
  Index reserved_columns_ = 0;
};

void MultifrontalBackend::build_levels() {
  levels_.clear();
  large_count_ = 0;
  std::vector<std::int32_t> all;
  std::vector<std::int32_t> tile_front;
  std::vector<std::int32_t> tile_row;
  for (const std::vector<std::int32_t>& fronts : plan_.levels) {
    Level level;
    level.begin = static_cast<int>(all.size());
    level.tile_begin = static_cast<int>(tile_front.size());
    std::vector<std::int32_t> wide;
    for (const std::int32_t s : fronts) {
      const MultifrontalFront& f = plan_.fronts[static_cast<std::size_t>(s)];
      level.max_cols = std::max(level.max_cols, f.cols);
      if (f.rows <= options_.small_front_rows) {
        all.push_back(s);
        level.max_small_rows = std::max(level.max_small_rows, f.rows);
        continue;
      }
      for (int row = 0; row < f.rows - f.cols; row += kBelowTileRows) {
        tile_front.push_back(s);
        tile_row.push_back(row);
      }
      if (f.cols > options_.fused_solve_cols) {
        wide.push_back(s);
        continue;
      }
      level.large.push_back(s);
      level.max_fused_cols = std::max(level.max_fused_cols, f.cols);
    }
    level.small_count = static_cast<int>(all.size()) - level.begin;
    level.fused_count = static_cast<int>(level.large.size());
    level.large.insert(level.large.end(), wide.begin(), wide.end());
    all.insert(all.end(), level.large.begin(), level.large.end());
    level.count = static_cast<int>(all.size()) - level.begin;
    level.tile_count = static_cast<int>(tile_front.size()) - level.tile_begin;
    large_count_ += static_cast<int>(level.large.size());
    levels_.push_back(std::move(level));
  }
  level_fronts_.upload(all, ctx_.stream());
  tile_front_.upload(tile_front, ctx_.stream());
  tile_row_.upload(tile_row, ctx_.stream());
  ctx_.synchronize();  // the host vectors must outlive their copies
}

void MultifrontalBackend::analyze(const SparseMatrix& A) {
  const auto start = std::chrono::steady_clock::now();
  check_system_matrix(A, kName);
  n_ = 0;
  nnz_A_ = 0;  // until the analysis is complete, factorize() refuses every matrix
  factorized_ = false;
  reset_graphs();
  reserved_columns_ = 0;
  plan_ = make_multifrontal_plan(A, options_.ordering);
  const cudaStream_t s = ctx_.stream();
  fronts_.upload(plan_.fronts, s);
  row_index_.upload(plan_.row_index, s);
  entry_source_.upload(plan_.entry_source, s);
  entry_target_.upload(plan_.entry_target, s);
  children_.upload(plan_.children, s);
  parent_rows_.upload(plan_.parent_rows, s);
  perm_inv_.upload(plan_.perm_inv, s);
  build_levels();
  L_.reserve(static_cast<std::size_t>(plan_.factor_size));
  U_.reserve(static_cast<std::size_t>(std::max<std::int64_t>(plan_.update_size, 1)));
  A_.reserve(static_cast<std::size_t>(A.nonZeros()));
  info_.reserve(static_cast<std::size_t>(1 + large_count_));
  info_host_.reserve(static_cast<std::size_t>(1 + large_count_));
  vec_.reserve(static_cast<std::size_t>(A.rows()));
  vec_host_.reserve(static_cast<std::size_t>(A.rows()));
  std::size_t widest = 0;  // the most large fronts on one level
  for (const Level& level : levels_) widest = std::max(widest, level.large.size());
  const int branches = static_cast<int>(std::min<std::size_t>(kMaxBranches, widest));
  if (branches < 2)
    branches_.reset();
  else if (branches_ == nullptr || branches_->size() != branches)
    branches_ = std::make_unique<StreamBranches>(branches);
  work_.resize(static_cast<std::size_t>(lanes()));
  reserve_columns(1);
  int lwork = 1;
  for (const Level& level : levels_)
    for (const std::int32_t k : level.large) {
      const MultifrontalFront& f = plan_.fronts[static_cast<std::size_t>(k)];
      int w = 0;
      SOFTINV_GPU_CHECK(cusolverDnDpotrf_bufferSize(ctx_.cusolver(), CUBLAS_FILL_MODE_LOWER, f.cols,
                                                    L_.data(), f.rows, &w));
      lwork = std::max(lwork, w);
    }
  for (DeviceBuffer<double>& w : work_) w.reserve(static_cast<std::size_t>(lwork));
  ctx_.synchronize();  // the host vectors must outlive their copies
  n_ = A.rows();
  nnz_A_ = A.nonZeros();
  timings_.analyze_ms = elapsed_ms(start);
}

void MultifrontalBackend::factor_large_front(std::int32_t s, int info_index, int lane) {
  const MultifrontalFront& f = plan_.fronts[static_cast<std::size_t>(s)];
  const GpuContext& ctx = lane_context(lane);
  const DeviceBuffer<double>& work = work_[static_cast<std::size_t>(lane)];
  const cudaStream_t stream = ctx.stream();
  const int R = f.rows;
  const int C = f.cols;
  const int B = R - C;
  double* Lf = L_.data() + f.x_offset;
  double* Uf = U_.data() + f.u_offset;
  SOFTINV_GPU_CHECK(cudaMemsetAsync(Lf, 0, sizeof(double) * static_cast<std::size_t>(R) * C, stream));
  if (B > 0)
    SOFTINV_GPU_CHECK(cudaMemsetAsync(Uf, 0, sizeof(double) * static_cast<std::size_t>(B) * B, stream));
  assemble_front(tables(), s, f, A_.data(), L_.data(), U_.data(), stream);
  const double one = 1.0;
  const double minus_one = -1.0;
  if (options_.panel_cols > 0 && C <= options_.panel_max_front_cols) {
    factor_front_by_panels(f, Lf, ctx);
    SOFTINV_GPU_CHECK(
        cudaMemsetAsync(info_.data() + info_index, 0, sizeof(int), stream));  // pivots: info_[0]
  } else {
    SOFTINV_GPU_CHECK(cusolverDnDpotrf(ctx.cusolver(), CUBLAS_FILL_MODE_LOWER, C, Lf, R, work.data(),
                                       static_cast<int>(work.capacity()), info_.data() + info_index));
    if (B > 0)
      SOFTINV_GPU_CHECK(cublasDtrsm(ctx.cublas(), CUBLAS_SIDE_RIGHT, CUBLAS_FILL_MODE_LOWER, CUBLAS_OP_T,
                                    CUBLAS_DIAG_NON_UNIT, B, C, &one, Lf, R, Lf + C, R));
  }
  if (B == 0) return;
  SOFTINV_GPU_CHECK(cublasDsyrk(ctx.cublas(), CUBLAS_FILL_MODE_LOWER, CUBLAS_OP_N, B, C, &minus_one, Lf + C,
                                R, &one, Uf, B));
}

void MultifrontalBackend::factor_front_by_panels(const MultifrontalFront& f, double* Lf,
                                                 const GpuContext& ctx) {
  const int R = f.rows;
  const int C = f.cols;
  const double one = 1.0;
  const double minus_one = -1.0;
  for (int j = 0; j < C; j += options_.panel_cols) {
    const int nb = std::min(options_.panel_cols, C - j);
    factor_front_panel(Lf, R, j, nb, f.first_col, info_.data(), ctx.stream());
    const int later = C - j - nb;  // the front's later columns, updated for all their rows (the rows
    if (later == 0) continue;      // above their diagonal too: that upper part is never read)
    double* panel = Lf + j + nb + static_cast<std::ptrdiff_t>(j) * R;
    SOFTINV_GPU_CHECK(cublasDgemm(ctx.cublas(), CUBLAS_OP_N, CUBLAS_OP_T, R - j - nb, later, nb, &minus_one,
                                  panel, R, panel, R, &one, panel + static_cast<std::ptrdiff_t>(nb) * R, R));
  }
}

void MultifrontalBackend::factorize(const SparseMatrix& A) {
  const auto start = std::chrono::steady_clock::now();
  check_same_pattern(A, n_, nnz_A_, kName);
  factorized_ = false;
  const cudaStream_t s = ctx_.stream();
  A_.upload(A.valuePtr(), static_cast<std::size_t>(A.nonZeros()), s);
  info_host_.data()[0] = static_cast<int>(n_);
  SOFTINV_GPU_CHECK(cudaMemcpyAsync(info_.data(), info_host_.data(), sizeof(int), cudaMemcpyHostToDevice, s));
  factor_graph_.run(s, [this] { record_factor(); });
  // While the device factorises: a non-finite entry is then named here (the factor of such a matrix is
  // discarded) rather than reported as a bad pivot.
  check_finite(A.valuePtr(), A.nonZeros(), "the system matrix", kName);
  check_pivots();
  factorized_ = true;
  timings_.factorize_ms = elapsed_ms(start);
}

void MultifrontalBackend::record_factor() {
  int info_index = 1;
  for (const Level& level : levels_) {
    // A level's fronts are independent: its large ones run on the side streams beside its small ones.
    const bool branch = branches_ != nullptr && !level.large.empty();
    if (branch) branches_->fork(ctx_.stream());
    factor_small_fronts(tables(), level_fronts_.data() + level.begin, level.small_count, level.max_small_rows,
                        A_.data(), L_.data(), U_.data(), info_.data(), ctx_.stream());
    for (std::size_t k = 0; k < level.large.size(); ++k)
      factor_large_front(level.large[k], info_index++, static_cast<int>(k) % lanes());
    if (branch) branches_->join(ctx_.stream());
  }
}

void MultifrontalBackend::check_pivots() {
  const auto count = static_cast<std::size_t>(1 + large_count_);
  SOFTINV_GPU_CHECK(cudaMemcpyAsync(info_host_.data(), info_.data(), sizeof(int) * count,
                                    cudaMemcpyDeviceToHost, ctx_.stream()));
  ctx_.synchronize();
  Index failed = info_host_.data()[0];
  int k = 1;
  for (const Level& level : levels_)
    for (const std::int32_t s : level.large) {
      const int info = info_host_.data()[k++];
      if (info < 0)
        throw NumericalError(std::string(kName) + ": cuSOLVER potrf rejected argument " +
                             std::to_string(-info));
      if (info > 0)
        failed = std::min<Index>(failed, plan_.fronts[static_cast<std::size_t>(s)].first_col + info - 1);
    }
  if (failed < n_)
    throw NumericalError(std::string(kName) + ": the system matrix is not positive definite (pivot of DoF " +
                         std::to_string(plan_.perm[static_cast<std::size_t>(failed)]) + ")");
}

void MultifrontalBackend::reserve_columns(Index m) {
  if (m <= reserved_columns_) return;
  const Index columns = (m + kColumnReserve - 1) / kColumnReserve * kColumnReserve;
  Z_.reserve(static_cast<std::size_t>(plan_.n * columns));
  reserved_columns_ = columns;
  forward_graphs_.clear();  // they hold the old pointers
  solve_graph_.reset();
}

void MultifrontalBackend::forward(double* Z, int m) {
  const cudaStream_t s = ctx_.stream();
  const auto ld = static_cast<std::int64_t>(n_);
  for (const Level& level : levels_) {
    // The wide fronts' diagonal blocks on the side streams, beside the small fronts and the fused ones.
    const int wide = static_cast<int>(level.large.size()) - level.fused_count;
    const bool branch = branches_ != nullptr && wide > 0;
    if (branch) branches_->fork(s);
    forward_small_fronts(tables(), level_fronts_.data() + level.begin, level.small_count,
                         level.max_small_rows, L_.data(), Z, ld, m, options_.spread_below_blocks, s);
    forward_large_diag(tables(), level_fronts_.data() + level.begin + level.small_count, level.fused_count,
                       level.max_fused_cols, L_.data(), Z, ld, m, options_.spread_below_blocks, s);
    for (int k = 0; k < wide; ++k)
      forward_wide_front(level.large[static_cast<std::size_t>(level.fused_count + k)], Z, m, k % lanes());
    if (branch) branches_->join(s);
    forward_below(tables(), tile_front_.data() + level.tile_begin, tile_row_.data() + level.tile_begin,
                  level.tile_count, L_.data(), Z, ld, m, s);
  }
}

void MultifrontalBackend::forward_wide_front(std::int32_t s, double* Z, int m, int lane) {
  const MultifrontalFront& f = plan_.fronts[static_cast<std::size_t>(s)];
  const double one = 1.0;
  SOFTINV_GPU_CHECK(cublasDtrsm(lane_context(lane).cublas(), CUBLAS_SIDE_LEFT, CUBLAS_FILL_MODE_LOWER,
                                CUBLAS_OP_N, CUBLAS_DIAG_NON_UNIT, f.cols, m, &one, L_.data() + f.x_offset,
                                f.rows, Z + f.first_col, static_cast<int>(n_)));
}

void MultifrontalBackend::backward(double* x) {
  for (auto it = levels_.rbegin(); it != levels_.rend(); ++it)
    backward_fronts(tables(), level_fronts_.data() + it->begin, it->count, it->max_cols, L_.data(), x,
                    ctx_.stream());
}

void MultifrontalBackend::solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) {
  const auto start = std::chrono::steady_clock::now();
  require_factor("solve");
  check_size("a right-hand side", b.size(), n_, kName);
  double* staged = vec_host_.data();
  for (Index i = 0; i < n_; ++i) staged[i] = b[plan_.perm[static_cast<std::size_t>(i)]];  // P b
  const auto bytes = sizeof(double) * static_cast<std::size_t>(n_);
  SOFTINV_GPU_CHECK(cudaMemcpyAsync(vec_.data(), staged, bytes, cudaMemcpyHostToDevice, ctx_.stream()));
  solve_graph_.run(ctx_.stream(), [this] {
    forward(vec_.data(), 1);
    backward(vec_.data());
  });
  SOFTINV_GPU_CHECK(cudaMemcpyAsync(staged, vec_.data(), bytes, cudaMemcpyDeviceToHost, ctx_.stream()));
  ctx_.synchronize();
  x.resize(n_);
  for (Index i = 0; i < n_; ++i) x[plan_.perm[static_cast<std::size_t>(i)]] = staged[i];  // Pᵀ
  timings_.solve_ms = elapsed_ms(start);
}

void MultifrontalBackend::compliance(const SparseRowMatrix& H, Eigen::MatrixXd& W) {
  const auto start = std::chrono::steady_clock::now();
  require_factor("compliance");
  check_size("a Jacobian with a number of columns", H.cols(), n_, kName);
  const Index m = H.rows();
  if (m == 0) {
    W.resize(0, 0);
    return;
  }
  // The forward solve runs on m rounded up to whole chunks of kForwardChunk columns (the extra ones zero, so
  // their solution is zero and SYRK leaves them out): one graph serves every row count of a chunk, which
  // matters in the simulation, where the number of contact rows changes from step to step.
  const Index padded = (m + kForwardChunk - 1) / kForwardChunk * kForwardChunk;
  const auto count = static_cast<std::size_t>(n_) * static_cast<std::size_t>(padded);
  reserve_columns(padded);
  H_.upload(H, ctx_.stream());
  SOFTINV_GPU_CHECK(cudaMemsetAsync(Z_.data(), 0, sizeof(double) * count, ctx_.stream()));
  // Z = P Hᵀ
  scatter_transposed_rows(H_.rows(), H_.row_ptr(), H_.col_index(), H_.values(), perm_inv_.data(), Z_.data(),
                          n_, ctx_.stream());
  if (forward_graphs_.size() >= kMaxForwardGraphs) forward_graphs_.clear();
  std::unique_ptr<LaunchGraph>& graph = forward_graphs_[static_cast<int>(padded)];
  if (graph == nullptr) graph = std::make_unique<LaunchGraph>();
  graph->run(ctx_.stream(),
             [this, padded] { forward(Z_.data(), static_cast<int>(padded)); });  // Z = L⁻¹ P Hᵀ
  syrk_to_host(ctx_, Z_.data(), n_, m, n_, W_device_, W_host_, W);
  timings_.compliance_ms = elapsed_ms(start);
}

}  // namespace

std::unique_ptr<ComplianceBackend> make_multifrontal_backend(const MultifrontalOptions& options) {
  for (const auto& [name, value] : {std::pair{"small_front_rows", options.small_front_rows},
                                    std::pair{"fused_solve_cols", options.fused_solve_cols},
                                    std::pair{"spread_below_blocks", options.spread_below_blocks},
                                    std::pair{"panel_cols", options.panel_cols},
                                    std::pair{"panel_max_front_cols", options.panel_max_front_cols}})
    if (value < 0)  // before any device call
      throw InvalidArgument(std::string(kName) + ": MultifrontalOptions::" + name +
                            ": expected 0 or more, got " + std::to_string(value));
  return std::make_unique<MultifrontalBackend>(options);
}

}  // namespace softinv::gpu
