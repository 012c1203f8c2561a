#include "robots/robot_runner.hpp"

#include <filesystem>
#include <fstream>
#include <map>
#include <memory>

#include "core/errors.hpp"
#include "core/vtu_writer.hpp"
#include "solvers/branch_and_bound.hpp"
#include "solvers/enumerate.hpp"
#include "solvers/pivoting.hpp"

namespace softinv::robots {

namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kPhases = {"assembly",   "factorization", "free_motion", "collision",
                                          "compliance", "qpcc",          "correction",  "step"};

std::vector<double> phase_values(const PhaseTimes& t) {
  return {t.assembly, t.factorization, t.free_motion, t.collision + t.rows, t.compliance, t.qpcc, t.correction, t.step};
}

/// The frames of every deformable body, one PVD per body.
class FrameWriter {
 public:
  FrameWriter(const Robot& robot, const std::string& dir) {
    if (dir.empty()) return;
    const auto names = robot.body_names();
    for (std::size_t b = 0; b < robot.scene().deformables.size(); ++b) {
      const std::string name = b < names.size() ? names[b] : "body" + std::to_string(b);
      writers_.emplace_back(fs::path(dir) / (name + ".pvd"));
    }
  }
  void write(const Robot& robot, double time) {
    for (std::size_t b = 0; b < writers_.size(); ++b) {
      const DeformableBody& body = *robot.scene().deformables[b];
      const Index n = body.mesh().num_nodes();
      Eigen::MatrixX3d X(n, 3);
      Eigen::MatrixXd u(n, 3), v(n, 3);
      for (Index i = 0; i < n; ++i) {
        X.row(i) = body.x.segment<3>(3 * i).transpose();
        u.row(i) = (body.x.segment<3>(3 * i) - body.rest_positions().segment<3>(3 * i)).transpose();
        v.row(i) = body.v.segment<3>(3 * i).transpose();
      }
      VtuFields f;
      f.point_data = {{"displacement", u}, {"velocity", v}};
      f.cell_data = {{"region", body.mesh().region.cast<double>(), VtuArray::Type::int32},
                     {"young", body.elastic().young()},
                     {"von_mises", body.elastic().von_mises_stress(body.x)}};
      writers_[b].write_step(time, X, body.mesh().T, f);
    }
  }

 private:
  std::vector<PvdWriter> writers_;
};

/// trajectory.csv: one row per step.
class TrajectoryWriter {
 public:
  TrajectoryWriter(const Robot& robot, const std::string& dir) {
    if (dir.empty()) return;
    out_.open(fs::path(dir) / "trajectory.csv");
    if (!out_) throw Error("cannot write " + (fs::path(dir) / "trajectory.csv").string());
    out_ << "step,time";
    for (std::size_t e = 0; e < robot.scene().effectors.size(); ++e) {
      for (const char* k : {"target", "pos"}) {
        for (const char* a : {"x", "y", "z"}) out_ << ",e" << e << '_' << k << '_' << a;
      }
    }
    for (std::size_t a = 0; a < robot.scene().actuators.size(); ++a) out_ << ",lambda" << a << ",delta" << a;
    out_ << ",contacts,sticking,normal_force_sum,qpcc_status,pivots";
    for (const auto& p : kPhases) out_ << ',' << p << "_ms";
    out_ << ",correction_source,fallback_status,sliding\n";
    out_.precision(10);
  }
  void write(const StepRecord& r) {
    if (!out_.is_open()) return;
    out_ << r.step << ',' << r.time;
    for (std::size_t e = 0; e < r.effector_positions.size(); ++e) {
      for (const Vec3* p : {&r.effector_targets[e], &r.effector_positions[e]}) out_ << ',' << p->x() << ',' << p->y() << ',' << p->z();
    }
    for (Index a = 0; a < r.actuation.size(); ++a) out_ << ',' << r.actuation[a] << ',' << r.actuator_values[a];
    out_ << ',' << r.contacts << ',' << r.sticking << ',' << r.normal_force_sum << ',' << qpcc::to_string(r.status) << ','
         << r.pivots;
    for (double t : phase_values(r.ms)) out_ << ',' << t;
    out_ << ',' << to_string(r.correction) << ','
         << (r.correction == CorrectionSource::qpcc ? "" : qpcc::to_string(r.fallback_status)) << ','
         << r.sliding << '\n';
  }

 private:
  std::ofstream out_;
};

/// Accumulates the per-step statistics of the summary.
struct RunStats {
  std::vector<PhaseStat> phases = std::vector<PhaseStat>(kPhases.size());
  double contacts_sum = 0.0, contacts_max = 0.0, error_sum = 0.0, error_max = 0.0;
  double sticking_sum = 0.0, sliding_sum = 0.0;
  int steps = 0;
  std::map<std::string, int> status_counts;
  std::map<std::string, int> correction_counts;  ///< where each step's λ came from (CorrectionSource)
  Index course_recoveries = 0;                   ///< actuator-steps with a relaxed course limit

  void add(const StepRecord& r) {
    ++steps;
    const auto values = phase_values(r.ms);
    for (std::size_t p = 0; p < values.size(); ++p) {
      phases[p].mean += values[p];
      phases[p].max = std::max(phases[p].max, values[p]);
    }
    contacts_sum += 3.0 * static_cast<double>(r.contacts);
    contacts_max = std::max(contacts_max, 3.0 * static_cast<double>(r.contacts));
    sticking_sum += static_cast<double>(r.sticking);
    sliding_sum += static_cast<double>(r.sliding);
    double err = 0.0;
    for (std::size_t e = 0; e < r.effector_positions.size(); ++e) err += (r.effector_positions[e] - r.effector_targets[e]).norm();
    if (!r.effector_positions.empty()) err /= static_cast<double>(r.effector_positions.size());
    error_sum += err;
    error_max = std::max(error_max, err);
    ++status_counts[qpcc::to_string(r.status)];
    ++correction_counts[to_string(r.correction)];
    course_recoveries += r.course_recoveries;
  }
};

std::unique_ptr<qpcc::Solver> make_solver(const std::string& name) {
  if (name == "pivoting") return std::make_unique<qpcc::PivotingSolver>();
  if (name == "enumerate") return std::make_unique<qpcc::EnumerateSolver>();
  if (name == "branch-and-bound") return std::make_unique<qpcc::BranchAndBoundSolver>();
  throw InvalidArgument("expected solver pivoting, enumerate or branch-and-bound, got '" + name + "'");
}

nlohmann::json summarize(const Robot& robot, const std::string& backend, const RunStats& s) {
  nlohmann::json j;
  j["robot"] = robot.name();
  j["backend"] = backend;
  j["steps"] = s.steps;
  j["dt"] = robot.dt();
  j["dofs"] = robot.scene().num_dofs();
  nlohmann::json body_dofs = nlohmann::json::array();
  for (const auto& b : robot.scene().deformables) body_dofs.push_back(b->num_dofs());
  for (std::size_t i = 0; i < robot.scene().rigid_points.size(); ++i) body_dofs.push_back(3);
  j["body_dofs"] = body_dofs;
  const double n = std::max(1, s.steps);
  j["contact_variables_mean"] = s.contacts_sum / n;
  j["contact_variables_max"] = s.contacts_max;
  j["sticking_contacts_mean"] = s.sticking_sum / n;
  j["sliding_contacts_mean"] = s.sliding_sum / n;
  const auto& mu = robot.scene().control.friction_coefficient;
  j["friction_coefficient"] = mu ? nlohmann::json(*mu) : nlohmann::json(nullptr);
  for (std::size_t p = 0; p < kPhases.size(); ++p) {
    j["phase_ms"][kPhases[p]] = s.phases[p].mean / n;
    j["phase_ms_max"][kPhases[p]] = s.phases[p].max;
  }
  j["tracking_error_mean"] = s.error_sum / n;
  j["tracking_error_max"] = s.error_max;
  j["qpcc_status"] = s.status_counts;
  j["qpcc_correction"] = s.correction_counts;
  j["course_recoveries"] = s.course_recoveries;
  j["nan_detected"] = false;
  return j;
}

}  // namespace

nlohmann::json run_robot(Robot& robot, const RunOptions& options) {
  const int steps = options.steps > 0 ? options.steps : robot.default_steps();
  if (!options.out_dir.empty()) fs::create_directories(options.out_dir);
  const auto solver = make_solver(options.solver);
  const BackendKind kind = options.backend;
  Simulation sim(robot.scene(), [kind](Index n) { return make_backend(kind, n); }, *solver);
  if (options.dump_qpcc_step > 0 && !options.out_dir.empty()) {
    sim.dump_qpcc_at(options.dump_qpcc_step,
                     (fs::path(options.out_dir) / ("qpcc_step" + std::to_string(options.dump_qpcc_step) + ".json")).string());
  }
  FrameWriter frames(robot, options.frame_every > 0 ? options.out_dir : std::string());
  TrajectoryWriter trajectory(robot, options.out_dir);
  frames.write(robot, 0.0);
  RunStats stats;
  std::string error;
  for (int k = 1; k <= steps; ++k) {
    robot.update_targets(k, k * robot.dt());
    StepRecord r;
    try {
      r = sim.step();
    } catch (const NumericalError& e) {
      error = e.what();
      break;
    }
    robot.observe(r);
    stats.add(r);
    trajectory.write(r);
    if (options.frame_every > 0 && k % options.frame_every == 0) frames.write(robot, r.time);
    if (options.on_step) options.on_step(r);
  }
  nlohmann::json summary = summarize(robot, sim.backend_name(), stats);
  summary["qpcc_solver"] = options.solver;
  const nlohmann::json measures = robot.measures();
  summary["measures"] = measures;
  for (const auto& [key, value] : measures.items()) summary[key] = value;
  if (!error.empty()) {
    summary["nan_detected"] = true;
    summary["error"] = error;
  }
  if (!options.out_dir.empty()) {
    std::ofstream(fs::path(options.out_dir) / "summary.json") << summary.dump(2) << '\n';
  }
  return summary;
}

}  // namespace softinv::robots
