#include "robots/paper_tables.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "core/errors.hpp"
#include "core/gpu_backends.hpp"
#include "robots/robot_runner.hpp"

namespace softinv::robots {

namespace fs = std::filesystem;

const std::vector<PaperTable2Row>& paper_table2() {
  static const std::vector<PaperTable2Row> rows = {
      {RobotKind::Circular, "Circular", 9, "2238", 7.91, 0.21},
      {RobotKind::Spherical, "Spherical", 39, "3003", 79.56, 10.67},
      {RobotKind::TrunkCup, "Trunk(GPU)", 81, "2127, 3765", 76.53, 35.47},
      {RobotKind::Fingers, "Fingers", 12, "1335, 9", 2.87, 0.98},
  };
  return rows;
}

namespace {

std::string cpu_model() {
  std::ifstream f("/proc/cpuinfo");
  for (std::string line; std::getline(f, line);) {
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  }
  return "unknown CPU";
}

std::vector<BackendKind> usable_backends() {
  std::vector<BackendKind> out;
  for (const auto& info : list_backends()) {
    if (info.usable && info.name != "auto") out.push_back(parse_backend_kind(info.name));
  }
  return out;
}

RobotOptions options_for(RobotKind kind, const std::string& meshes_dir) {
  RobotOptions o;
  if (meshes_dir.empty()) return o;
  if (kind == RobotKind::Circular) o.mesh = (fs::path(meshes_dir) / "wheel.vtk").string();
  // trunk-cup keeps its generated trunk: the cup's placement is fitted to it, and on the shared trunk.vtk
  // (whose distal surface differs) the cup is not held (robots/trunk_cup.hpp).
  if (kind == RobotKind::Fingers) o.mesh = (fs::path(meshes_dir) / "bar.vtk").string();
  return o;
}

nlohmann::json table2_entry(const PaperTable2Row& paper, const nlohmann::json& s) {
  return {{"robot", paper.label},
          {"robot_name", s["robot"]},
          {"backend", s["backend"]},
          {"dofs", s["body_dofs"]},
          {"contact_variables", s["contact_variables_mean"]},
          {"w_ms", s["phase_ms"]["compliance"]},
          {"qp_ms", s["phase_ms"]["qpcc"]},
          {"factorization_ms", s["phase_ms"]["factorization"]},
          {"step_ms", s["phase_ms"]["step"]},
          {"steps", s["steps"]},
          {"nan_detected", s["nan_detected"]},
          {"paper_contact_variables", paper.contact_variables},
          {"paper_dofs", paper.dofs},
          {"paper_w_ms", paper.w_ms},
          {"paper_qp_ms", paper.qp_ms}};
}

nlohmann::json table1_entry(const nlohmann::json& s) {
  const nlohmann::json& m = s["measures"];
  // A run that ends inside the settle phase has no trajectory to measure: its errors are null, not 0.
  const bool measured = m.value("trajectory_steps", 0) > 0;
  const auto error = [&](const char* key) { return measured ? nlohmann::json(m.value(key, -1.0)) : nlohmann::json(); };
  return {{"backend", s["backend"]},
          {"trajectory_steps", m.value("trajectory_steps", 0)},
          {"com_error_mean_mm", error("com_error_mean")},
          {"com_error_std_mm", error("com_error_std")},
          {"orientation_error_mean_deg", error("orientation_error_mean_deg")},
          {"orientation_error_std_deg", error("orientation_error_std_deg")},
          {"orientation_error_plane_mean_deg", error("orientation_error_plane_mean_deg")},
          {"orientation_error_plane_std_deg", error("orientation_error_plane_std_deg")},
          {"cup_dropped", m.value("cup_dropped", true)},
          {"paper_com_error_mean_mm", 1.34},
          {"paper_com_error_std_mm", 0.37},
          {"paper_orientation_error_mean_deg", 2.21},
          {"paper_orientation_error_std_deg", 1.60}};
}

std::string dofs_text(const nlohmann::json& dofs) {
  std::string out;
  for (const auto& d : dofs) out += (out.empty() ? "" : ", ") + std::to_string(d.get<long>());
  return out;
}

}  // namespace

nlohmann::json run_paper(const PaperRunOptions& options) {
  const auto backends = options.backends.empty() ? usable_backends() : options.backends;
  nlohmann::json out = {{"table2", nlohmann::json::array()}, {"table1", nlohmann::json::array()}};
  out["machine"] = {{"cpu", cpu_model()},
                    {"threads", std::thread::hardware_concurrency()},
                    {"gpu", gpu::device_description()}};
  out["failures"] = nlohmann::json::array();
  for (const auto& paper : paper_table2()) {
    for (BackendKind backend : backends) {
      auto robot = make_robot(paper.robot, options_for(paper.robot, options.meshes_dir));
      RunOptions run;
      run.backend = backend;
      run.steps = options.steps;
      run.frame_every = 0;
      if (!options.out_dir.empty()) {
        run.out_dir = (fs::path(options.out_dir) / (robot->name() + "-" + std::string(backend_kind_name(backend)))).string();
      }
      nlohmann::json s;
      try {
        s = run_robot(*robot, run);
      } catch (const Error& e) {
        const std::string name(backend_kind_name(backend));
        std::fprintf(stderr, "paper: %-10s %-10s stopped: %s\n", robot->name().c_str(), name.c_str(),
                     e.what());
        out["failures"].push_back({{"robot", paper.label}, {"backend", name}, {"error", e.what()}});
        continue;
      }
      if (options.progress) {
        std::fprintf(stderr, "paper: %-10s %-10s %4d steps, W %.3f ms, QP %.3f ms, step %.3f ms\n", robot->name().c_str(),
                     s["backend"].get<std::string>().c_str(), s["steps"].get<int>(), s["phase_ms"]["compliance"].get<double>(),
                     s["phase_ms"]["qpcc"].get<double>(), s["phase_ms"]["step"].get<double>());
      }
      out["table2"].push_back(table2_entry(paper, s));
      if (paper.robot == RobotKind::TrunkCup) out["table1"].push_back(table1_entry(s));
    }
  }
  return out;
}

std::string table2_markdown(const nlohmann::json& table2) {
  std::ostringstream md;
  md << "| robot | backend | contact vars (paper) | DoFs (paper) | W ms (paper) | W ratio | QPs ms (paper) | QP ratio | "
        "factorisation ms | step ms |\n|---|---|---|---|---|---|---|---|---|---|\n";
  char buf[512];
  for (const auto& r : table2) {
    const double w = r["w_ms"], qp = r["qp_ms"], pw = r["paper_w_ms"], pq = r["paper_qp_ms"];
    std::snprintf(buf, sizeof buf, "| %s | %s | %.1f (%.0f) | %s (%s) | %.3f (%.2f) | %.1f× | %.3f (%.2f) | %.1f× | %.3f | %.3f |\n",
                  r["robot"].get<std::string>().c_str(), r["backend"].get<std::string>().c_str(),
                  r["contact_variables"].get<double>(), r["paper_contact_variables"].get<double>(),
                  dofs_text(r["dofs"]).c_str(), r["paper_dofs"].get<std::string>().c_str(), w, pw, pw / std::max(w, 1e-9), qp,
                  pq, pq / std::max(qp, 1e-9), r["factorization_ms"].get<double>(), r["step_ms"].get<double>());
    md << buf;
  }
  md << "\nRatios are the paper's time over ours (× faster). W ms is the compliance phase (W = h² Σ H A⁻¹ Hᵀ given the "
        "factor); factorisation is reported separately.\n";
  return md.str();
}

std::string table1_markdown(const nlohmann::json& table1) {
  std::ostringstream md;
  md << "| backend | c. of mass mean (paper) | c. of mass stdev (paper) | orientation mean (paper) | "
        "orientation stdev (paper) | in-plane orientation mean ± stdev | cup dropped |\n"
        "|---|---|---|---|---|---|---|\n";
  char buf[512];
  for (const auto& r : table1) {
    if (r["com_error_mean_mm"].is_null()) {
      md << "| " << r["backend"].get<std::string>()
         << " | n/a (1.34) | n/a (0.37) | n/a (2.21) | n/a (1.60) | n/a | "
         << (r["cup_dropped"].get<bool>() ? "yes" : "no") << " |\n";
      continue;
    }
    std::snprintf(
        buf, sizeof buf,
        "| %s | %.3f mm (1.34) | %.3f mm (0.37) | %.3f° (2.21) | %.3f° (1.60) | %.3f ± %.3f° | %s |\n",
        r["backend"].get<std::string>().c_str(), r["com_error_mean_mm"].get<double>(),
        r["com_error_std_mm"].get<double>(), r["orientation_error_mean_deg"].get<double>(),
        r["orientation_error_std_deg"].get<double>(), r["orientation_error_plane_mean_deg"].get<double>(),
        r["orientation_error_plane_std_deg"].get<double>(), r["cup_dropped"].get<bool>() ? "yes" : "no");
    md << buf;
  }
  md << "\nTarget vs simulation over the trajectory, as the paper's Table I (left half); n/a: the run ended "
        "before the trajectory began (inside the settle phase). The orientation columns give the 3-D angle "
        "between the cup's axis and its target's; the in-plane column is Table I's own definition "
        "(\"calculated on the plan of the greater displacement\"): both axes projected onto the plane the "
        "target's axis sweeps.\n";
  return md.str();
}

}  // namespace softinv::robots
