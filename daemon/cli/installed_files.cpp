#include "daemon/cli/installed_files.hpp"

#include <stdexcept>
#include <vector>

namespace hilstation::daemon {

std::filesystem::path self_binary() {
  std::error_code ec;
  const auto path = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path("hilstation") : path;
}

std::optional<std::filesystem::path> installed_share_dir() {
  const auto share = self_binary().parent_path().parent_path() / "share" / "hilstation";
  std::error_code ec;
  if (!std::filesystem::is_directory(share, ec)) return std::nullopt;
  return share;
}

std::optional<std::filesystem::path> console_page_dir() {
  std::error_code ec;
  const auto has_page = [&](const std::filesystem::path& dir) {
    return std::filesystem::is_regular_file(dir / "index.html", ec);
  };
  if (const auto share = installed_share_dir(); share && has_page(*share / "web")) return *share / "web";
  const std::filesystem::path source = std::filesystem::path(HILSTATION_SOURCE_DIR) / "web";
  if (has_page(source)) return source;
  return std::nullopt;
}

std::filesystem::path resolve_session_file(const std::string& name) {
  const std::filesystem::path given(name);
  std::error_code ec;
  if (std::filesystem::is_regular_file(given, ec)) return given;
  std::vector<std::filesystem::path> tried{given};
  const auto share = installed_share_dir();
  if (share && !given.has_parent_path()) {
    for (const std::string& file : {name, name + ".toml"}) {
      tried.push_back(*share / "config" / file);
      if (std::filesystem::is_regular_file(tried.back(), ec)) return tried.back();
    }
  }
  std::string where;
  for (const auto& p : tried) where += (where.empty() ? "" : ", ") + p.string();
  throw std::invalid_argument("no session file \"" + name + "\" (looked for " + where + ")" +
                              (share ? "" : "; this binary is not installed, so only paths work"));
}

}  // namespace hilstation::daemon
