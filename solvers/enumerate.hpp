#pragma once
/// @file enumerate.hpp
/// The global optimum by enumeration: one QP per contact-mode combination (2^nc, visited in Gray-code
/// order so that each piece is warm-started from its neighbour), the best solved one kept. For small nc
/// (Settings::enumerate_max_contacts, 16 by default; about 12 is practical): the reference of the tests
/// and of studies. Displacement bounds are never released: it solves the problem as stated.

#include "solvers/qpcc_solver.hpp"

namespace softinv::qpcc {

class EnumerateSolver final : public Solver {
 public:
  void solve(const Problem& problem, const Settings& settings, Workspace& workspace, Result& result) const override;
  [[nodiscard]] const char* name() const override { return "enumerate"; }
};

}  // namespace softinv::qpcc
