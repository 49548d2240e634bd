#include "daemon/config/toml_checker.hpp"

namespace hilstation::daemon {

toml::table parse_toml_file(const std::filesystem::path& path) {
  try {
    return toml::parse_file(path.string());
  } catch (const toml::parse_error& e) {
    std::ostringstream msg;
    msg << path.string() << ':' << e.source().begin.line << ": " << e.description();
    throw ConfigError(msg.str());
  }
}

std::string session_kind(const std::filesystem::path& path) {
  const toml::table root = parse_toml_file(path);
  return root["session"]["kind"].value_or(std::string("rwa"));
}

}  // namespace hilstation::daemon
