/// @file cmd_backends.cpp
/// `softinv backends`: the compliance backends compiled in, whether each is usable here, and the GPU.

#include <cstdio>

#include "apps/commands.hpp"
#include "core/compliance_backend.hpp"
#include "core/gpu_backends.hpp"

namespace softinv::app {

namespace {

void run_backends() {
  std::string why;
  const bool gpu = gpu::device_available(&why);
  std::printf("GPU: %s\n", gpu ? gpu::device_description().c_str() : ("none (" + why + ")").c_str());
  std::printf("%-17s %-9s %-7s %s\n", "backend", "compiled", "usable", "note");
  for (const BackendInfo& b : list_backends())
    std::printf("%-17s %-9s %-7s %s\n", b.name.c_str(), b.compiled ? "yes" : "no", b.usable ? "yes" : "no",
                b.note.c_str());
}

}  // namespace

void add_backends_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("backends", "list the compliance backends compiled in and whether a GPU is present");
  cmd->callback(run_backends);
}

}  // namespace softinv::app
