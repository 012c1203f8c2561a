#pragma once
/// @file commands.hpp
/// Each `softinv` subcommand is one function that adds itself to the CLI11 app; one file per command.

#include <CLI/CLI.hpp>

namespace softinv::app {

void add_static_command(CLI::App& app);    // cmd_static.cpp: softinv static
void add_simulate_command(CLI::App& app);  // cmd_simulate.cpp: softinv simulate
void add_qpcc_command(CLI::App& app);      // cmd_qpcc.cpp: softinv qpcc
void add_backends_command(CLI::App& app);    // cmd_backends.cpp: softinv backends
void add_compliance_command(CLI::App& app);  // cmd_compliance.cpp: softinv compliance
/// cmd_mesh.cpp: softinv mesh (with `mesh info`); returns the `mesh` subcommand for further subcommands.
CLI::App& add_mesh_command(CLI::App& app);
void add_mesh_generate_command(CLI::App& mesh);  // cmd_mesh_generate.cpp: softinv mesh generate

void add_run_command(CLI::App& app);    // cmd_run.cpp: softinv run ROBOT, softinv robots
void add_paper_command(CLI::App& app);  // cmd_paper.cpp: softinv paper (the main job)

}  // namespace softinv::app
