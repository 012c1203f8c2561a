#pragma once
/// @file backend_checks.hpp
/// Argument and value checks shared by the CPU backends; each throws with "expected X, got Y".

#include <string>

#include "core/types.hpp"

namespace softinv::cpu {

/// A is square and compressed-or-compressible; `who` names the backend and call in the message.
void check_square(const SparseMatrix& A, const std::string& who);

/// Every stored value of A is finite; otherwise NumericalError naming the entry.
void check_finite(const SparseMatrix& A, const std::string& who);

/// H has `n` columns and finite values.
void check_jacobian(const SparseRowMatrix& H, Index n, const std::string& who);

/// A vector has the expected size and finite values (`what` names it).
void check_vector(const Eigen::VectorXd& v, Index expected, const std::string& who, const std::string& what);

}  // namespace softinv::cpu
