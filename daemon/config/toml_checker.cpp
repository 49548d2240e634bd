#include "daemon/config/toml_checker.hpp"

#include <charconv>
#include <cstdio>

namespace hilstation::daemon {

std::vector<std::string>& TomlKeyWriter::lines(const std::string& table) {
  for (auto& [name, table_lines] : tables_) {
    if (name == table) return table_lines;
  }
  return tables_.emplace_back(table, std::vector<std::string>{}).second;
}

void TomlKeyWriter::key(const std::string& table, const std::string& key, const std::string& value,
                        const std::string& note) {
  lines(table).push_back(key + " = " + value + (note.empty() ? "" : "  # " + note));
}

void TomlKeyWriter::unset_key(const std::string& table, const std::string& key,
                              const std::string& note) {
  lines(table).push_back("# " + key + ": not set, the session derives it (" + note + ")");
}

std::string TomlKeyWriter::text() const {
  std::string out;
  for (const auto& [table, table_lines] : tables_) {
    out += (out.empty() ? "[" : "\n[") + table + "]\n";
    for (const auto& line : table_lines) out += line + "\n";
  }
  return out;
}

// The shortest decimal that reads back as the same double, always with a '.' or an exponent so
// that TOML reads a float.
std::string TomlKeyWriter::number_text(double value) {
  char text[32];
  const auto end = std::to_chars(text, text + sizeof text, value).ptr;
  std::string s(text, end);
  if (s.find_first_of(".ein") == std::string::npos) s += ".0";
  return s;
}

std::string TomlKeyWriter::integer_text(double value) {
  return std::to_string(static_cast<long long>(value));
}

std::string TomlKeyWriter::string_text(const std::string& value) {
  std::string out = "\"";
  for (const char ch : value) {
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (static_cast<unsigned char>(ch) < 0x20) {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\u%04x", static_cast<unsigned>(ch));
      out += escaped;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

std::string TomlKeyWriter::range_note(double min, double max, const char* unit, bool integral) {
  const auto text = integral ? integer_text : number_text;
  std::string note = "allowed " + text(min) + " to " + text(max);
  if (*unit != '\0') note += std::string(" ") + unit;
  return note;
}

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
