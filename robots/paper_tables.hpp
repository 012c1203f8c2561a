#pragma once
/// @file paper_tables.hpp
/// The paper's Table II (contact variables, DoFs, W and QP times per robot) and Table I (the cup's centre of
/// mass and orientation, target vs simulation), measured here on every backend and set beside the paper's.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/compliance_backend.hpp"
#include "robots/robot_catalog.hpp"

namespace softinv::robots {

/// One row of the paper's Table II.
struct PaperTable2Row {
  RobotKind robot;
  std::string label;  ///< as printed in the paper
  double contact_variables;
  std::string dofs;   ///< as printed ("2127, 3765")
  double w_ms;
  double qp_ms;
};

/// The paper's Table II, verbatim.
const std::vector<PaperTable2Row>& paper_table2();

struct PaperRunOptions {
  std::vector<BackendKind> backends;  ///< empty: every backend usable here
  int steps = 0;                      ///< 0: each robot's default scenario
  std::string meshes_dir;             ///< non-empty: use the shared reference meshes (wheel, trunk, bar)
  std::string out_dir;                ///< tables and per-run summaries
  bool progress = true;               ///< one line per run on stderr
};

/// Runs the four robots on every backend and returns {"table2": [...], "table1": [...], "machine": ...,
/// "failures": [...]}. A run that throws (a CUDA, cuDSS or cuSOLVER error, a mesh the backend refuses) does
/// not stop the others: it is left out of the tables and listed in "failures" as {robot, backend, error}.
nlohmann::json run_paper(const PaperRunOptions& options);

/// Markdown of Table II (ours beside the paper's, ratios) and Table I.
std::string table2_markdown(const nlohmann::json& table2);
std::string table1_markdown(const nlohmann::json& table1);

}  // namespace softinv::robots
