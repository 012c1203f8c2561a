/// @file main.cpp
/// The `softinv` command-line program. All behaviour lives in the libraries; this only parses and prints.

#include <iostream>

#include "apps/commands.hpp"
#include "core/errors.hpp"

namespace {

/// The program's commands and their options.
void add_commands(CLI::App& app) {
  app.require_subcommand(1);
  softinv::app::add_static_command(app);
  softinv::app::add_simulate_command(app);
  softinv::app::add_qpcc_command(app);
  softinv::app::add_backends_command(app);
  softinv::app::add_compliance_command(app);
  auto& mesh = softinv::app::add_mesh_command(app);
  softinv::app::add_mesh_generate_command(mesh);
  softinv::app::add_run_command(app);
  softinv::app::add_paper_command(app);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    CLI::App app{"softinv: FEM-based inverse control of soft robots (units: mm, kg, s)"};
    add_commands(app);
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      return app.exit(e);
    }
  } catch (const softinv::Error& e) {
    std::cerr << "softinv: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "softinv: unexpected error: " << e.what() << "\n";
    return 3;
  } catch (...) {
    std::cerr << "softinv: unexpected error (not a std::exception)\n";
    return 3;
  }
  return 0;
}
