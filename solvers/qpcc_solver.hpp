#pragma once
/// @file qpcc_solver.hpp
/// The interface of the QPCC solver variants: a new variant is one class in one new file.

#include "solvers/qpcc_problem.hpp"
#include "solvers/qpcc_result.hpp"
#include "solvers/qpcc_settings.hpp"
#include "solvers/qpcc_workspace.hpp"

namespace softinv::qpcc {

/// A QPCC solver variant. Stateless: everything reused between solves lives in the Workspace.
class Solver {
 public:
  virtual ~Solver() = default;
  /// Solves the problem. Bad input (sizes, NaN) throws InvalidArgument; every solver outcome is a status.
  /// @param[in]     problem    the QPCC
  /// @param[in]     settings   limits and tolerances
  /// @param[in,out] workspace  buffers and the previous solution (warm start)
  /// @param[out]    result     the solution and its statistics
  virtual void solve(const Problem& problem, const Settings& settings, Workspace& workspace,
                     Result& result) const = 0;
  /// The variant's name as the command line spells it ("pivoting", "enumerate").
  [[nodiscard]] virtual const char* name() const = 0;

 protected:
  Solver() = default;
  Solver(const Solver&) = default;
  Solver& operator=(const Solver&) = default;
};

}  // namespace softinv::qpcc
