#include <cstdio>
#include <memory>
#include <string>

#include "daemon/cli/commands.hpp"
#include "daemon/results/run_listing.hpp"

namespace hilstation::daemon {
namespace {

struct RunsOptions {
  std::string root = "runs";
  bool json = false;
};

}  // namespace

void add_runs_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "runs", "List run directories, newest first: config, kind, date, verdict, key figures");
  auto o = std::make_shared<RunsOptions>();
  cmd->add_option("dir", o->root, "Folder holding the run directories")->capture_default_str();
  cmd->add_flag("--json", o->json, "A JSON array instead of the table");
  cmd->callback([o, &exit_code] {
    const std::vector<RunListing> runs = list_runs(o->root);
    const std::string text = o->json ? runs_json(runs).dump(2) + "\n" : runs_table(runs);
    std::fputs(text.c_str(), stdout);
    exit_code = 0;
  });
}

}  // namespace hilstation::daemon
