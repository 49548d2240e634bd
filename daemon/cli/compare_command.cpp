#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include "daemon/cli/commands.hpp"
#include "daemon/results/comparison_figure.hpp"
#include "daemon/results/run_summary.hpp"
#include "daemon/results/summary_comparison.hpp"

namespace hilstation::daemon {
namespace {

namespace fs = std::filesystem;

struct CompareOptions {
  std::string run_a, run_b;
  std::string out;  // default: A-vs-B.png in the current directory
};

struct LoadedRun {
  ComparedRun compared;
  RunSummary summary;
};

LoadedRun load(const std::string& dir, const char* which) {
  LoadedRun run;
  run.compared.dir = dir;
  run.compared.label = std::string(which) + ": " + fs::path(dir).filename().string();
  run.compared.summary = read_summary_file(dir);
  try {
    run.summary = interpret_summary(run.compared.summary);
  } catch (const std::exception& e) {
    throw std::runtime_error((fs::path(dir) / "summary.json").string() + ": " + e.what());
  }
  return run;
}

// "rwa_orthogonal3-20261218T005447Z (rwa, rwa_orthogonal3, pass)"
std::string heading(const LoadedRun& run) {
  return run.compared.dir.filename().string() + " (" + run.summary.kind + ", " +
         run.summary.config + ", " + verdict_text(run.summary) + ")";
}

}  // namespace

void add_compare_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "compare", "Two runs side by side: summary values (A, B, B-A) and the overlaid figure");
  auto o = std::make_shared<CompareOptions>();
  cmd->add_option("run_a", o->run_a, "Run directory A")->required();
  cmd->add_option("run_b", o->run_b, "Run directory B")->required();
  cmd->add_option("--out", o->out, "PNG of the overlaid figure (default: <A>-vs-<B>.png)");
  cmd->callback([o, &exit_code] {
    const LoadedRun a = load(o->run_a, "A"), b = load(o->run_b, "B");
    if (a.summary.kind != b.summary.kind) {
      throw std::runtime_error("compare: A (" + o->run_a + ") is a " + a.summary.kind +
                               " run and B (" + o->run_b + ") a " + b.summary.kind +
                               " run; only runs of one kind compare");
    }
    std::fputs(comparison_table(shared_leaves(a.compared.summary, b.compared.summary), heading(a),
                                heading(b))
                   .c_str(),
               stdout);
    const fs::path out = o->out.empty() ? fs::path(a.compared.dir.filename().string() + "-vs-" +
                                                   b.compared.dir.filename().string() + ".png")
                                        : fs::path(o->out);
    std::string error;
    if (!write_figure_png(out, comparison_figure(a.summary.kind, a.compared, b.compared), &error)) {
      throw std::runtime_error("compare: " + error);
    }
    std::printf("figure: %s\n", out.string().c_str());
    exit_code = 0;
  });
}

}  // namespace hilstation::daemon
