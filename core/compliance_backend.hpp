#pragma once
/// @file compliance_backend.hpp
/// The compliance backend interface: every backend-dependent operation of a time step, declared once.
/// Implemented in cpu/ (cpu-ref, cpu) and gpu/ (gpu-sparse, gpu-dense, gpu-cudss, gpu-multifrontal). One
/// instance serves one body (one system matrix A); a scene with several bodies holds one instance per body
/// and sums their W.

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/types.hpp"

namespace softinv {

/// Per-phase timings of the last calls, ms (wall clock, device synchronised).
struct BackendTimings {
  double analyze_ms = 0.0;
  double factorize_ms = 0.0;
  double solve_ms = 0.0;
  double compliance_ms = 0.0;
  double correct_ms = 0.0;
};

/// Interface of a compliance backend for one body.
///
/// A is the body's system matrix (n × n, symmetric positive definite, both triangles stored, CSC).
/// Fixed DoFs are rows and columns of the identity in A; Jacobians are expected to be zero there.
class ComplianceBackend {
 public:
  virtual ~ComplianceBackend() = default;
  ComplianceBackend() = default;
  ComplianceBackend(const ComplianceBackend&) = delete;
  ComplianceBackend& operator=(const ComplianceBackend&) = delete;

  /// The backend's run-time name ("cpu-ref", "cpu", "gpu-sparse", "gpu-dense", "gpu-cudss",
  /// "gpu-multifrontal").
  [[nodiscard]] virtual std::string name() const = 0;

  /// Symbolic analysis (ordering, elimination tree, device buffers) of A's pattern; once per pattern.
  /// @param[in] A  (n × n) SPD matrix; only its pattern is used
  virtual void analyze(const SparseMatrix& A) = 0;

  /// Numeric factorisation of A, whose pattern must be the analysed one. Every time step.
  /// Throws NumericalError if A is not positive definite.
  virtual void factorize(const SparseMatrix& A) = 0;

  /// Solves A x = b with the current factor (the free motion).
  /// @param[in]  b  (n) right-hand side
  /// @param[out] x  (n) solution
  virtual void solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) = 0;

  /// Compliance W = H A⁻¹ Hᵀ, dense symmetric.
  /// @param[in]  H  (m × n) constraint Jacobian rows, CSR
  /// @param[out] W  (m × m) resized as needed; both triangles filled
  virtual void compliance(const SparseRowMatrix& H, Eigen::MatrixXd& W) = 0;

  /// Correction dx = A⁻¹ Hᵀ λ.
  /// @param[in]  H       (m × n) the Jacobian given to compliance()
  /// @param[in]  lambda  (m) constraint forces
  /// @param[out] dx      (n)
  virtual void correct(const SparseRowMatrix& H, const Eigen::VectorXd& lambda, Eigen::VectorXd& dx) = 0;

  /// Timings of the last call of each operation.
  [[nodiscard]] const BackendTimings& timings() const { return timings_; }

 protected:
  BackendTimings timings_;
};

/// The backends, chosen at run time by name.
enum class BackendKind { CpuRef, Cpu, GpuSparse, GpuDense, GpuCudss, GpuMultifrontal, Auto };

/// "cpu-ref", "cpu", "gpu-sparse", "gpu-dense", "gpu-cudss", "gpu-multifrontal", "auto"; throws
/// InvalidArgument listing the valid names.
BackendKind parse_backend_kind(std::string_view name);
std::string_view backend_kind_name(BackendKind kind);

/// Creates a backend (declared here, implemented in cpu/backend_factory.cpp).
/// `Auto` picks the fastest available for a body of `num_dofs` DoFs and falls back to `Cpu` without a GPU.
/// GPU kinds throw NotCompiledError (built without CUDA) or NoDeviceError (no device found).
std::unique_ptr<ComplianceBackend> make_backend(BackendKind kind, Index num_dofs = 0);

/// With a GPU, `Auto` picks gpu-multifrontal for bodies of at most this many DoFs, else gpu-cudss: 8,000
/// where gpu-cudss is compiled in, the largest Index where it is not (cpu/backend_factory.cpp gives the
/// measurements).
Index auto_multifrontal_max_dofs();

/// One line per backend: name, compiled in or not, usable here or why not.
struct BackendInfo {
  std::string name;
  bool compiled = false;
  bool usable = false;
  std::string note;
};
std::vector<BackendInfo> list_backends();

}  // namespace softinv
