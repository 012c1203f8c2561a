/// @file cmd_run.cpp
/// `softinv run ROBOT` and `softinv robots`: the closed-loop control of one of the paper's robots.

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <iostream>

#include "apps/commands.hpp"
#include "core/errors.hpp"
#include "robots/robot_catalog.hpp"
#include "robots/robot_runner.hpp"

namespace softinv::app {

namespace {

struct RunCommandOptions {
  std::string robot;
  std::string backend = "cpu";
  std::string solver = "pivoting";
  int steps = 0;
  double dt = 0.0;
  std::string mesh;
  double size = 1.0;
  double slope = 10.0;
  double contact_spacing = -1.0;
  double contact_energy_weight = 0.0;
  double friction = 0.0;
  double penetration_depth = -1.0;
  bool no_slip = false;
  std::string out = "run-out";
  int dump_qpcc = -1;
  int frame_every = 1;
};

/// A one-line progress bar with the running step rate, on a terminal only.
class ProgressBar {
 public:
  explicit ProgressBar(int total) : total_(total), tty_(isatty(fileno(stderr)) != 0), t0_(Clock::now()) {}
  void update(const StepRecord& r) {
    if (!tty_) return;
    const double s = std::chrono::duration<double>(Clock::now() - t0_).count();
    const int width = 30;
    const int filled = total_ > 0 ? width * r.step / total_ : 0;
    std::fprintf(stderr, "\r[%-*s] %d/%d  %.1f steps/s  contacts %ld  %s", width, std::string(filled, '#').c_str(),
                 r.step, total_, r.step / std::max(s, 1e-9), static_cast<long>(r.contacts), qpcc::to_string(r.status));
    if (r.step == total_) std::fprintf(stderr, "\n");
  }

 private:
  using Clock = std::chrono::steady_clock;
  int total_;
  bool tty_;
  Clock::time_point t0_;
};

void print_summary(const nlohmann::json& s) {
  std::printf("robot %s, backend %s, %d steps of %g s\n", s["robot"].get<std::string>().c_str(),
              s["backend"].get<std::string>().c_str(), s["steps"].get<int>(), s["dt"].get<double>());
  std::printf("DoFs %ld, contact variables mean %.1f, max %.0f\n", s["dofs"].get<long>(),
              s["contact_variables_mean"].get<double>(), s["contact_variables_max"].get<double>());
  std::printf("%-14s %10s %10s\n", "phase", "mean ms", "max ms");
  for (const char* phase :
       {"assembly", "factorization", "free_motion", "collision", "compliance", "qpcc", "correction", "step"}) {
    std::printf("%-14s %10.3f %10.3f\n", phase, s["phase_ms"][phase].get<double>(), s["phase_ms_max"][phase].get<double>());
  }
  std::printf("tracking error mean %.3f mm, max %.3f mm\n", s["tracking_error_mean"].get<double>(),
              s["tracking_error_max"].get<double>());
  std::printf("measures: %s\n", s["measures"].dump().c_str());
  std::printf("QPCC status counts: %s\n", s["qpcc_status"].dump().c_str());
}

void run_command(const RunCommandOptions& o) {
  robots::RobotOptions ro;
  ro.size = o.size;
  ro.mesh = o.mesh;
  ro.slope_deg = o.slope;
  ro.contact_spacing = o.contact_spacing;
  auto robot = robots::make_robot(robots::parse_robot_kind(o.robot), ro);
  if (o.dt > 0.0) robot->scene().dt = o.dt;
  robot->scene().control.contact_energy_weight = o.contact_energy_weight;
  if (o.friction > 0.0) robot->scene().control.friction_coefficient = o.friction;
  robot->scene().control.friction_sliding = !o.no_slip;
  if (o.penetration_depth >= 0.0) robot->scene().proximity.penetration_depth = o.penetration_depth;
  robots::RunOptions run;
  run.backend = parse_backend_kind(o.backend);
  run.solver = o.solver;
  run.steps = o.steps > 0 ? o.steps : robot->default_steps();
  run.out_dir = o.out;
  run.dump_qpcc_step = o.dump_qpcc;
  run.frame_every = o.frame_every;
  ProgressBar bar(run.steps);
  run.on_step = [&bar](const StepRecord& r) { bar.update(r); };
  const nlohmann::json summary = robots::run_robot(*robot, run);
  print_summary(summary);
  std::printf("wrote %s/summary.json, trajectory.csv and the VTU/PVD frames\n", o.out.c_str());
  if (summary.value("nan_detected", false)) throw NumericalError(summary.value("error", std::string("NaN")));
}

}  // namespace

void add_run_command(CLI::App& app) {
  auto o = std::make_shared<RunCommandOptions>();
  CLI::App* cmd = app.add_subcommand("run", "closed-loop inverse control of a robot (softinv robots lists them)");
  cmd->add_option("robot", o->robot, "robot name")->required();
  cmd->add_option("--backend", o->backend,
                  "cpu-ref | cpu | gpu-sparse | gpu-dense | gpu-cudss | gpu-multifrontal | auto")
      ->capture_default_str();
  cmd->add_option("--solver", o->solver, "pivoting | enumerate | branch-and-bound")->capture_default_str();
  cmd->add_option("--steps", o->steps, "steps (default: the robot's scenario)");
  cmd->add_option("--dt", o->dt, "time step, s (default: the robot's)");
  cmd->add_option("--mesh", o->mesh, "mesh file replacing the generated main body")->check(CLI::ExistingFile);
  cmd->add_option("--size", o->size, "DoF scale: 1 = the paper's size")->capture_default_str();
  cmd->add_option("--slope", o->slope, "slope of the circular robot, degrees")->capture_default_str();
  cmd->add_option(
         "--contact-spacing", o->contact_spacing,
         "trunk-cup: minimum spacing of the cup's contact nodes, mm (0: every surface node; < 0: the "
         "paper's contact resolution at every --size)")
      ->capture_default_str();
  cmd->add_option(
         "--contact-energy-weight", o->contact_energy_weight,
         "QPCC variant: ε_c of a contact-work term ½ ε_c λcᵀ Wcc λc, scaled like ε (0: the paper's QPCC)")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
  cmd->add_option(
         "--friction", o->friction,
         "QPCC variant: Coulomb friction μ of every contact, sticking within the friction pyramid or "
         "sliding (0: the paper's sticking-or-inactive contacts)")
      ->check(CLI::Range(0.0, 1e3))
      ->capture_default_str();
  cmd->add_flag(
      "--no-slip", o->no_slip,
      "with --friction: the QPCC may not let a contact slide; it sticks within the friction pyramid or "
      "is inactive, so the actuation keeps a grasp from slipping");
  cmd->add_option(
         "--penetration-depth", o->penetration_depth,
         "mesh contacts: a node inside the other body up to this deep (mm) beyond the alarm distance also "
         "becomes a contact (default: the robot's, 0 = SOFA's proximity, the alarm distance only)")
      ->check(CLI::Range(0.0, 1e3));
  cmd->add_option("--out", o->out, "output directory")->capture_default_str();
  cmd->add_option("--dump-qpcc", o->dump_qpcc, "write the QPCC of this step (softinv-qpcc-1)");
  cmd->add_option("--frame-every", o->frame_every, "VTU frame every N steps (0: none)")->capture_default_str();
  cmd->callback([o] { run_command(*o); });

  CLI::App* list = app.add_subcommand("robots", "list the robots with their default sizes");
  list->callback([] {
    for (const auto& d : robots::robot_catalog()) {
      auto robot = robots::make_robot(d.kind, {});
      std::printf("%-10s %6ld DoFs, %4d steps of %g s  %s\n", d.name.c_str(), static_cast<long>(robot->scene().num_dofs()),
                  robot->default_steps(), robot->dt(), d.description.c_str());
    }
  });
}

}  // namespace softinv::app
