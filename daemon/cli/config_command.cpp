// `hilstation config defaults rwa|safe|formation` and `hilstation config show CONFIG`: every key
// of a session file with its value, range and unit, written by the loaders' own key tables
// (daemon/config/toml_checker.hpp), so the listing cannot drift from what the checker accepts.

#include <cstdio>
#include <memory>
#include <stdexcept>

#include "daemon/cli/commands.hpp"
#include "daemon/cli/installed_files.hpp"
#include "daemon/config/formation_config.hpp"
#include "daemon/config/rwa_config.hpp"
#include "daemon/config/safe_config.hpp"
#include "daemon/config/toml_checker.hpp"

namespace hilstation::daemon {

namespace {

std::string defaults_toml(const std::string& kind) {
  // A file needs a name for its run directories; the defaults are named after their kind.
  if (kind == "rwa") {
    RwaConfig c;
    c.name = kind;
    return rwa_config_toml(c);
  }
  if (kind == "safe") {
    SafeConfig c;
    c.name = kind;
    return safe_config_toml(c);
  }
  FormationConfig c;
  c.name = c.title = kind;
  return formation_config_toml(c);
}

std::string session_file_toml(const std::filesystem::path& path) {
  const std::string kind = session_kind(path);
  if (kind == "safe") return safe_config_toml(load_safe_config(path));
  if (kind == "formation") return formation_config_toml(load_formation_config(path));
  return rwa_config_toml(load_rwa_config(path));
}

}  // namespace

void add_config_command(CLI::App& app, int& exit_code) {
  auto* config = app.add_subcommand("config", "Session files: every key, its default, range and unit");
  config->require_subcommand(1);

  auto kind = std::make_shared<std::string>();
  auto* defaults = config->add_subcommand(
      "defaults", "Print a complete session file of one kind with every key at its default");
  defaults->add_option("kind", *kind, "rwa, safe or formation")
      ->required()
      ->check(CLI::IsMember({"rwa", "safe", "formation"}));
  defaults->callback([kind, &exit_code] {
    std::printf("# hilstation %s session file: every key at its built-in default, with its range "
                "and unit\n# (`hilstation config defaults %s`). Keys marked \"not set\" are derived "
                "by the session\n# from the profile unless given.\n%s",
                kind->c_str(), kind->c_str(), defaults_toml(*kind).c_str());
    exit_code = 0;
  });

  auto file = std::make_shared<std::string>();
  auto* show = config->add_subcommand(
      "show", "Check a session file and print every key as it sets it (defaults filled in)");
  show->add_option("config", *file, "Session file, or the name of an installed one")->required();
  show->callback([file, &exit_code] {
    const auto path = resolve_session_file(*file);
    std::printf("# %s with every key (`hilstation config show`)\n%s", path.c_str(),
                session_file_toml(path).c_str());
    exit_code = 0;
  });
}

}  // namespace hilstation::daemon
