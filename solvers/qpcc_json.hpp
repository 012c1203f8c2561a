#pragma once
/// @file qpcc_json.hpp
/// Problem dumps and results in the `softinv-qpcc-1` JSON format (documented in solvers/README.md).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "solvers/qpcc_problem.hpp"
#include "solvers/qpcc_result.hpp"
#include "solvers/qpcc_workspace.hpp"

namespace softinv::qpcc {

/// The optional "warm_start" of a dump: a previous solution.
struct WarmStart {
  Eigen::VectorXd lambda;              ///< (na + 3 nc)
  /// (nc) modes, kInactive … kSlidingBack (in the file: "sticking" booleans, "sliding" 1, −1 or 0)
  std::vector<std::uint8_t> sticking;
};

/// A problem file: the problem and its optional warm start.
struct ProblemFile {
  Problem problem;
  std::optional<WarmStart> warm_start;
};

/// Parses a `softinv-qpcc-1` object. Throws ParseError naming `source` and the field at fault.
ProblemFile problem_from_json(const nlohmann::json& j, const std::string& source);
/// Reads and parses a file. Throws ParseError (unreadable file, malformed JSON with its byte offset, bad field).
ProblemFile read_problem_file(const std::string& path);

/// The `softinv-qpcc-1` object of a problem. energy_weight is ε as used (the effective ε of a problem
/// that scales it), so that the file, read back with scaling off, is the same QPCC.
nlohmann::json problem_to_json(const Problem& problem, const std::optional<WarmStart>& warm_start = std::nullopt);
/// Writes the problem; throws Error if the file cannot be written.
void write_problem_file(const std::string& path, const Problem& problem,
                        const std::optional<WarmStart>& warm_start = std::nullopt);

/// The result object: status, lambda, sticking, sliding, objective, pivots, qp_iterations, time_ms and the
/// extras (qp_solves, residuals, effective_energy_weight, releases).
nlohmann::json result_to_json(const Result& result);
/// Writes the result; throws Error if the file cannot be written.
void write_result_file(const std::string& path, const Result& result);

/// Makes the warm start the workspace's previous solution (checked against the problem's sizes).
void apply_warm_start(const Problem& problem, const WarmStart& warm_start, Workspace& workspace);

}  // namespace softinv::qpcc
