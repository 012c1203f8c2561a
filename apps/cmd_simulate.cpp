/// @file cmd_simulate.cpp
/// `softinv simulate`: implicit Euler dynamics of a mesh; VTU/PVD frames and the free end's displacement.

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "apps/body_options.hpp"
#include "apps/commands.hpp"
#include "core/compliance_backend.hpp"
#include "core/errors.hpp"
#include "core/implicit_euler.hpp"
#include "core/vtu_writer.hpp"

namespace softinv::app {

namespace {

struct SimulateOptions {
  BodyOptions body;
  double dt = 0.01;
  int steps = 100;
  int newton = 1;
  int frame_every = 1;
  std::string out = "simulate-out";
  std::string backend = "cpu";
};

Eigen::MatrixX3d positions(const DeformableBody& body) {
  Eigen::MatrixX3d X(body.mesh().num_nodes(), 3);
  for (Index i = 0; i < X.rows(); ++i) X.row(i) = body.x.segment<3>(3 * i).transpose();
  return X;
}

VtuFields fields(const DeformableBody& body) {
  const Index n = body.mesh().num_nodes();
  VtuFields f;
  Eigen::MatrixXd u(n, 3), v(n, 3);
  for (Index i = 0; i < n; ++i) {
    u.row(i) = (body.x.segment<3>(3 * i) - body.rest_positions().segment<3>(3 * i)).transpose();
    v.row(i) = body.v.segment<3>(3 * i).transpose();
  }
  f.point_data.push_back({"displacement", u});
  f.point_data.push_back({"velocity", v});
  f.cell_data.push_back({"region", body.mesh().region.cast<double>(), VtuArray::Type::int32});
  f.cell_data.push_back({"von_mises", body.elastic().von_mises_stress(body.x)});
  return f;
}

Vec3 mean_displacement(const DeformableBody& body, const std::vector<Index>& nodes) {
  Vec3 m = Vec3::Zero();
  for (Index i : nodes) m += body.x.segment<3>(3 * i) - body.rest_positions().segment<3>(3 * i);
  return m / static_cast<double>(nodes.size());
}

void run_simulate(const SimulateOptions& o) {
  std::vector<Index> end_nodes;
  auto body = make_body(o.body, end_nodes);
  auto backend = make_backend(parse_backend_kind(o.backend), body->num_dofs());
  std::filesystem::create_directories(o.out);
  PvdWriter pvd(std::filesystem::path(o.out) / "frames.pvd");
  std::ofstream csv(std::filesystem::path(o.out) / "free_end.csv");
  csv << "step,time,ux,uy,uz,kinetic_energy,step_ms\n";
  ImplicitEulerSettings ie;
  ie.dt = o.dt;
  ie.max_newton_iterations = o.newton;
  body->assemble(o.dt);
  backend->analyze(body->system_matrix());
  pvd.write_step(0.0, positions(*body), body->mesh().T, fields(*body));
  double total_ms = 0.0;
  for (int step = 1; step <= o.steps; ++step) {
    const auto t0 = std::chrono::steady_clock::now();
    implicit_euler_step(*body, *backend, ie);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    total_ms += ms;
    if (!body->x.allFinite()) throw NumericalError("simulate: non-finite position at step " + std::to_string(step));
    const Vec3 u = mean_displacement(*body, end_nodes);
    csv << step << ',' << step * o.dt << ',' << u.x() << ',' << u.y() << ',' << u.z() << ',' << body->kinetic_energy()
        << ',' << ms << '\n';
    if (step % o.frame_every == 0) pvd.write_step(step * o.dt, positions(*body), body->mesh().T, fields(*body));
  }
  const Vec3 u = mean_displacement(*body, end_nodes);
  std::printf("simulate: %ld DoFs, %d steps of %g s on %s, %.3f ms/step\n", static_cast<long>(body->num_dofs()), o.steps,
              o.dt, backend->name().c_str(), total_ms / o.steps);
  std::printf("final mean displacement of the free end (%zu nodes): %.6g %.6g %.6g\n", end_nodes.size(), u.x(), u.y(),
              u.z());
  std::printf("wrote %s/frames.pvd (%zu frames) and %s/free_end.csv\n", o.out.c_str(), pvd.num_steps(), o.out.c_str());
}

}  // namespace

void add_simulate_command(CLI::App& app) {
  auto options = std::make_shared<SimulateOptions>();
  CLI::App* cmd = app.add_subcommand("simulate", "implicit Euler dynamics of a mesh (VTU/PVD frames, CSV)");
  add_body_options(*cmd, options->body, true);
  cmd->add_option("--dt", options->dt, "time step, s")->capture_default_str();
  cmd->add_option("--steps", options->steps, "number of steps")->capture_default_str();
  cmd->add_option("--newton", options->newton, "Newton iterations per step (1: one linearisation, as SOFA)")
      ->capture_default_str();
  cmd->add_option("--frame-every", options->frame_every, "write a VTU frame every N steps")->capture_default_str();
  cmd->add_option("--backend", options->backend, "linear solver backend (cpu-ref, cpu, gpu-sparse, gpu-dense, auto)")
      ->capture_default_str();
  cmd->add_option("--out", options->out, "output directory")->capture_default_str();
  cmd->callback([options] { run_simulate(*options); });
}

}  // namespace softinv::app
