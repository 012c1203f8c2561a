/// @file test_qpcc_regression.cpp
/// QPCC instances dumped from the robots (`softinv run ROBOT --dump-qpcc STEP`) that a solver once got wrong.

#include <gtest/gtest.h>

#include <filesystem>

#include "solvers/pivoting.hpp"
#include "solvers/qpcc_json.hpp"

namespace qpcc_regression_test {
namespace {

using softinv::qpcc::Index;
using softinv::qpcc::Status;

const std::filesystem::path kData = SOFTINV_TEST_DATA_DIR;

// The spherical robot's step 245 (14 contacts, every one penetrating by 0.77 to 0.92 mm in the free
// motion; 21 actuators, 9 effector rows), from a run whose W came from the OpenBLAS compliance solve of
// a269747. Only 3 of the 2^14 contact modes have a feasible piece (all with contacts 2, 3, 7, 8 sticking
// and 0, 1, 4, 5, 6 inactive). The Gauss-Seidel modes' piece is infeasible; the single-flip repair wandered
// through 49 infeasible modes until a warm QP hit its safety cap, and the step ended numerical_failure
// (infeasible when warm-started in the run), which failed SphericalRobot.DefaultScenarioRollsOntoTheNextFace.
// The enumerate solver's optimum (7.8 s here): f = 1.2106792674400453, modes 00110001111111.
TEST(QpccRegression, SphericalStep245FindsTheFeasibleModes) {
  const auto file = softinv::qpcc::read_problem_file((kData / "qpcc_spherical_step245.json").string());
  const softinv::qpcc::Problem& p = file.problem;
  softinv::qpcc::Workspace ws;
  softinv::qpcc::Result r;
  softinv::qpcc::PivotingSolver().solve(p, {}, ws, r);
  ASSERT_EQ(r.status, Status::solved);
  EXPECT_TRUE(r.releases.empty());
  // The QP's 1e-9 relative tolerances on gaps of ~1 mm and forces up to ~1e2 mN, with room for W's
  // conditioning (its contact block's eigenvalues span 4e-6 to 4e-2 mm/mN).
  constexpr double kFeas = 1e-6;
  EXPECT_LT(r.primal_residual, kFeas);
  const Index na = p.n_actuators, c0 = p.n_effector_rows + na;
  for (Index i = 0; i < p.n_contacts; ++i) {
    if (r.sticking[static_cast<std::size_t>(i)]) {
      EXPECT_GT(r.lambda[na + 3 * i], -kFeas) << "contact " << i;
      EXPECT_LT(r.delta.segment<3>(c0 + 3 * i).lpNorm<Eigen::Infinity>(), kFeas) << "contact " << i;
    } else {
      EXPECT_EQ(r.lambda.segment<3>(na + 3 * i).lpNorm<Eigen::Infinity>(), 0.0) << "contact " << i;
      EXPECT_GT(r.delta[c0 + 3 * i], -kFeas) << "contact " << i;
    }
  }
  // Pivoting is a local method; here it reaches the global optimum (to the QP's tolerance).
  EXPECT_NEAR(r.objective, 1.2106792674400453, 1e-7);
}

}  // namespace
}  // namespace qpcc_regression_test
