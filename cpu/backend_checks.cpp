/// @file backend_checks.cpp
#include "cpu/backend_checks.hpp"

#include <cmath>

#include "core/errors.hpp"

namespace softinv::cpu {

void check_square(const SparseMatrix& A, const std::string& who) {
  if (A.rows() != A.cols() || A.rows() == 0)
    throw InvalidArgument(who + ": expected a non-empty square A, got " + std::to_string(A.rows()) + " x " +
                          std::to_string(A.cols()));
}

void check_finite(const SparseMatrix& A, const std::string& who) {
  for (Index j = 0; j < A.outerSize(); ++j)
    for (SparseMatrix::InnerIterator it(A, j); it; ++it)
      if (!std::isfinite(it.value()))
        throw NumericalError(who + ": expected finite entries in A, got " + std::to_string(it.value()) + " at (" +
                             std::to_string(it.row()) + ", " + std::to_string(it.col()) + ")");
}

void check_jacobian(const SparseRowMatrix& H, Index n, const std::string& who) {
  if (H.cols() != n)
    throw InvalidArgument(who + ": expected H with " + std::to_string(n) + " columns (the DoFs of A), got " +
                          std::to_string(H.cols()));
  for (Index i = 0; i < H.outerSize(); ++i)
    for (SparseRowMatrix::InnerIterator it(H, i); it; ++it)
      if (!std::isfinite(it.value()))
        throw NumericalError(who + ": expected finite entries in H, got " + std::to_string(it.value()) +
                             " at (" + std::to_string(it.row()) + ", " + std::to_string(it.col()) + ")");
}

void check_vector(const Eigen::VectorXd& v, Index expected, const std::string& who, const std::string& what) {
  if (v.size() != expected)
    throw InvalidArgument(who + ": expected " + what + " of size " + std::to_string(expected) + ", got " +
                          std::to_string(v.size()));
  Index bad = 0;
  while (bad < v.size() && std::isfinite(v[bad])) ++bad;
  if (bad < v.size())
    throw NumericalError(who + ": expected finite entries in " + what + ", got " + std::to_string(v[bad]) +
                         " at " + std::to_string(bad));
}

}  // namespace softinv::cpu
