/// @file cmd_qpcc.cpp
/// `softinv qpcc PROBLEM.json [--solver pivoting|enumerate|branch-and-bound] [--out RESULT.json]`: solves one
/// softinv-qpcc-1 problem dump and prints (or writes) the result.

#include <iostream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "apps/commands.hpp"
#include "solvers/branch_and_bound.hpp"
#include "solvers/enumerate.hpp"
#include "solvers/pivoting.hpp"
#include "solvers/qpcc_json.hpp"

namespace softinv::app {
namespace {

struct QpccOptions {
  std::string problem;
  std::string solver = "pivoting";
  std::string out;
  int max_pivots = qpcc::Settings{}.max_pivots;
  int max_nodes = qpcc::Settings{}.branch_and_bound_max_nodes;
  double max_time_ms = qpcc::Settings{}.max_time_ms;
  bool no_relaxation_check = false;
  double friction = -1.0;  ///< < 0: the file's; 0: none; > 0: this μ
};

void run_qpcc(const QpccOptions& o) {
  qpcc::ProblemFile file = qpcc::read_problem_file(o.problem);
  if (o.friction == 0.0)
    file.problem.friction_coefficient.reset();
  else if (o.friction > 0.0)
    file.problem.friction_coefficient = o.friction;
  qpcc::Settings settings;
  settings.max_pivots = o.max_pivots;
  settings.branch_and_bound_max_nodes = o.max_nodes;
  settings.max_time_ms = o.max_time_ms;
  settings.relaxation_check = !o.no_relaxation_check;
  qpcc::Workspace workspace;
  if (file.warm_start) qpcc::apply_warm_start(file.problem, *file.warm_start, workspace);
  std::unique_ptr<qpcc::Solver> solver;
  if (o.solver == "enumerate") solver = std::make_unique<qpcc::EnumerateSolver>();
  else if (o.solver == "branch-and-bound")
    solver = std::make_unique<qpcc::BranchAndBoundSolver>();
  else solver = std::make_unique<qpcc::PivotingSolver>();
  qpcc::Result result;
  solver->solve(file.problem, settings, workspace, result);
  if (!o.out.empty()) qpcc::write_result_file(o.out, result);
  else std::cout << qpcc::result_to_json(result).dump(1) << "\n";
  std::cerr << "qpcc (" << solver->name() << "): " << qpcc::to_string(result.status) << ", f = " << result.objective
            << ", " << result.pivots << " pivots, " << result.qp_iterations << " QP iterations, " << result.time_ms
            << " ms\n";
}

}  // namespace

void add_qpcc_command(CLI::App& app) {
  auto options = std::make_shared<QpccOptions>();
  CLI::App* cmd = app.add_subcommand("qpcc", "Solve one softinv-qpcc-1 problem dump (see solvers/README.md)");
  cmd->add_option("problem", options->problem, "Problem file (softinv-qpcc-1 JSON)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--solver", options->solver, "Solver variant")
      ->check(CLI::IsMember({"pivoting", "enumerate", "branch-and-bound"}));
  cmd->add_option("--out", options->out, "Result file (JSON); printed to stdout when absent");
  cmd->add_option("--max-pivots", options->max_pivots, "Pivot limit of the pivoting solver")->check(CLI::NonNegativeNumber);
  cmd->add_option("--max-nodes", options->max_nodes, "Node limit of the branch-and-bound solver")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--max-time-ms", options->max_time_ms, "Time budget of the pivoting solver, ms (0: none)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option(
         "--friction", options->friction,
         "Replace the file's friction coefficient μ (0: none, the paper's contacts; default: the file's)")
      ->check(CLI::Range(0.0, 1e3));
  cmd->add_flag("--no-relaxation-check", options->no_relaxation_check,
                "Search the contact modes of an infeasible first piece even where the convex relaxation "
                "proves none feasible");
  cmd->callback([options] { run_qpcc(*options); });
}

}  // namespace softinv::app
