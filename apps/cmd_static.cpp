/// @file cmd_static.cpp
/// `softinv static`: static equilibrium of a mesh under gravity and loads; writes the displacements.

#include <cstdio>
#include <fstream>

#include "apps/body_options.hpp"
#include "apps/commands.hpp"
#include "core/errors.hpp"
#include "core/static_solver.hpp"

namespace softinv::app {

namespace {

struct StaticOptions {
  BodyOptions body;
  std::string out = "disp.csv";
  int load_steps = 1;
};

void write_displacements(const std::string& path, const DeformableBody& body) {
  std::ofstream f(path);
  if (!f) throw Error("cannot write " + path);
  f << "id,x,y,z,ux,uy,uz\n";
  f.precision(12);
  const auto& V = body.mesh().V;
  for (Index i = 0; i < V.rows(); ++i) {
    const Vec3 u = body.x.segment<3>(3 * i) - V.row(i).transpose();
    f << i << ',' << V(i, 0) << ',' << V(i, 1) << ',' << V(i, 2) << ',' << u.x() << ',' << u.y() << ',' << u.z() << '\n';
  }
}

void run_static(const StaticOptions& o) {
  std::vector<Index> loaded;
  auto body = make_body(o.body, loaded);
  StaticSettings settings;
  settings.load_steps = o.load_steps;
  const StaticResult r = solve_static(*body, settings);
  if (r.status != StaticStatus::Converged) {
    throw NumericalError("static solve did not converge: relative residual " + std::to_string(r.residual) + " after " +
                         std::to_string(r.iterations) + " Newton iterations and " + std::to_string(r.load_steps) +
                         " load steps");
  }
  write_displacements(o.out, *body);
  Vec3 mean = Vec3::Zero();
  for (Index i : loaded) mean += body->x.segment<3>(3 * i) - body->mesh().V.row(i).transpose();
  mean /= static_cast<double>(loaded.size());
  std::printf("static: %ld nodes, %ld tets, %d Newton iterations, %d load steps, residual %.2e\n",
              static_cast<long>(body->mesh().num_nodes()), static_cast<long>(body->mesh().num_tets()), r.iterations,
              r.load_steps, r.residual);
  std::printf("mean displacement of the %s (%zu nodes): %.6g %.6g %.6g\n",
              o.body.tip_load.empty() ? "free end" : "loaded nodes", loaded.size(), mean.x(), mean.y(), mean.z());
  std::printf("wrote %s\n", o.out.c_str());
}

}  // namespace

void add_static_command(CLI::App& app) {
  auto options = std::make_shared<StaticOptions>();
  CLI::App* cmd = app.add_subcommand("static", "static equilibrium under gravity and loads (Newton, load stepping)");
  add_body_options(*cmd, options->body, false);
  cmd->add_option("--out", options->out, "CSV of displacements id,x,y,z,ux,uy,uz")->capture_default_str();
  cmd->add_option("--load-steps", options->load_steps, "initial load increments")->capture_default_str();
  cmd->callback([options] { run_static(*options); });
}

}  // namespace softinv::app
