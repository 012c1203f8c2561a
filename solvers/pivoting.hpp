#pragma once
/// @file pivoting.hpp
/// The pivoting method of section III-D: Gauss-Seidel initial modes with the actuation fixed, then one
/// QP per mode; after each QP the candidates are the contacts whose bound is active (inactive with
/// δn = 0 in the working set, sticking with λn = 0 in the working set), tried by decreasing dual; the
/// first that lowers f is pivoted (one contact at a time), modes already visited are skipped (no cycles),
/// and the iteration stops when no candidate improves. The result can be a local optimum.

#include "solvers/qpcc_solver.hpp"

namespace softinv::qpcc {

class PivotingSolver final : public Solver {
 public:
  void solve(const Problem& problem, const Settings& settings, Workspace& workspace, Result& result) const override;
  [[nodiscard]] const char* name() const override { return "pivoting"; }
};

}  // namespace softinv::qpcc
