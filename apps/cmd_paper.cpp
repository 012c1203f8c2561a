/// @file cmd_paper.cpp
/// `softinv paper`: the paper's Table II on every backend available here, beside the paper's figures, and
/// Table I for the trunk and cup. The README's main job.

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "apps/commands.hpp"
#include "core/errors.hpp"
#include "robots/paper_tables.hpp"

namespace softinv::app {

namespace {

struct PaperOptions {
  std::vector<std::string> backends;
  int steps = 0;
  std::string meshes;
  std::string out = "paper-out";
};

void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream f(path);
  if (!f) throw Error("cannot write " + path.string());
  f << text;
}

void run_paper_command(const PaperOptions& o) {
  robots::PaperRunOptions p;
  for (const auto& b : o.backends) p.backends.push_back(parse_backend_kind(b));
  p.steps = o.steps;
  p.meshes_dir = o.meshes;
  p.out_dir = o.out;
  std::filesystem::create_directories(o.out);
  const nlohmann::json tables = robots::run_paper(p);
  const std::string t2 = robots::table2_markdown(tables["table2"]);
  const std::string t1 = robots::table1_markdown(tables["table1"]);
  const std::string machine = "Machine: " + tables["machine"]["cpu"].get<std::string>() + ", " +
                              std::to_string(tables["machine"]["threads"].get<unsigned>()) + " threads; GPU: " +
                              tables["machine"]["gpu"].get<std::string>() + "\n";
  std::string failures;
  for (const auto& f : tables["failures"]) {
    failures += "- " + f["robot"].get<std::string>() + " on " + f["backend"].get<std::string>() + ": " +
                f["error"].get<std::string>() + "\n";
  }
  if (!failures.empty())
    failures = "\nRuns that stopped with an error (left out of the tables):\n" + failures;
  std::printf("\nTable II (ours beside the paper's)\n\n%s%s\nTable I, trunk and cup\n\n%s\n%s", t2.c_str(),
              failures.c_str(), t1.c_str(), machine.c_str());
  const std::filesystem::path dir(o.out);
  write_text(dir / "table2.md", t2 + failures + "\n" + machine);
  write_text(dir / "table1.md", t1 + "\n" + machine);
  write_text(dir / "table2.json", tables["table2"].dump(2) + "\n");
  write_text(dir / "table1.json", tables["table1"].dump(2) + "\n");
  write_text(dir / "machine.json", tables["machine"].dump(2) + "\n");
  write_text(dir / "failures.json", tables["failures"].dump(2) + "\n");
  std::printf("wrote %s/table2.md, table2.json, table1.md, table1.json and one folder per run\n", o.out.c_str());
  if (!tables["failures"].empty()) {
    throw Error("paper: " + std::to_string(tables["failures"].size()) +
                " run(s) stopped with an error (listed above)");
  }
}

}  // namespace

void add_paper_command(CLI::App& app) {
  auto o = std::make_shared<PaperOptions>();
  CLI::App* cmd = app.add_subcommand("paper", "the paper's Tables II and I on every backend available here");
  cmd->add_option("--backend", o->backends, "backends to run (default: every usable one)");
  cmd->add_option("--steps", o->steps, "steps per run (default: each robot's scenario)");
  cmd->add_option("--meshes", o->meshes, "directory of the shared reference meshes (wheel, trunk, bar)")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--out", o->out, "output directory")->capture_default_str();
  cmd->callback([o] { run_paper_command(*o); });
}

}  // namespace softinv::app
