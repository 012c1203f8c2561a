#pragma once
/// @file pivoting.hpp
/// The pivoting method of section III-D: Gauss-Seidel initial modes with the actuation fixed, then one
/// QP per mode; after each QP the candidates are the contacts whose bound is active (inactive with
/// δn = 0 in the working set, sticking with λn = 0 in the working set), tried by decreasing dual; the
/// first that lowers f is pivoted (one contact at a time), modes already visited are skipped (no cycles),
/// and the iteration stops when no candidate improves. The result can be a local optimum.
///
/// With friction (Problem::friction_coefficient) a contact has four modes, and the candidates also
/// include a sticking contact on its pyramid's face λd = ∓μ λn (to sliding forward or back) and every
/// sliding one (to sticking); the Gauss-Seidel modes start as sliding the sticking contacts whose force
/// lies beyond those faces.

#include "solvers/qpcc_solver.hpp"

namespace softinv::qpcc {

class PivotingSolver final : public Solver {
 public:
  void solve(const Problem& problem, const Settings& settings, Workspace& workspace, Result& result) const override;
  [[nodiscard]] const char* name() const override { return "pivoting"; }
};

}  // namespace softinv::qpcc
