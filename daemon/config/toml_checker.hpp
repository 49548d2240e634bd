#pragma once
// Reading a session file (config/*.toml) the same way for every kind of session: every key
// consumed is remembered, so unknown tables and keys are refused, and every problem is collected
// with its file and line ("FILE:LINE: what is wrong (allowed ...)") so that the operator fixes
// them all in one go. Only daemon/ sees TOML nodes.
//
// The same key table also runs the other way: a checker made with TomlChecker::writer() reads
// nothing and records, for every key a loader asks for, the value its config holds, with the
// range and unit, as TOML text (`hilstation config defaults`, a run's effective-config.toml). A
// key that is read is then a key that is written, with the same bounds, by construction.

#include <toml++/toml.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "daemon/config/config_error.hpp"

namespace hilstation::daemon {

// Parses the file; a syntax error becomes ConfigError "FILE:LINE: description".
[[nodiscard]] toml::table parse_toml_file(const std::filesystem::path& path);

// session.kind of a session file ("rwa" when absent: the first kind there was), so that
// `hilstation run` and `simulate` can hand the file to its loader.
[[nodiscard]] std::string session_kind(const std::filesystem::path& path);

// TOML text of every key a TomlChecker::writer() was asked for: a [table] per table in the
// order first asked, its keys in the order asked, each with a comment on its range or choices.
class TomlKeyWriter {
 public:
  void key(const std::string& table, const std::string& key, const std::string& value,
           const std::string& note);
  // A key that holds no value (an optional one left to the session): written as a comment.
  void unset_key(const std::string& table, const std::string& key, const std::string& note);
  [[nodiscard]] std::string text() const;

  [[nodiscard]] static std::string number_text(double value);
  [[nodiscard]] static std::string integer_text(double value);
  [[nodiscard]] static std::string string_text(const std::string& value);
  [[nodiscard]] static std::string range_note(double min, double max, const char* unit,
                                              bool integral = false);

 private:
  std::vector<std::pair<std::string, std::vector<std::string>>> tables_;
  std::vector<std::string>& lines(const std::string& table);
};

class TomlChecker {
 public:
  TomlChecker(const std::filesystem::path& path, const toml::table& root)
      : path_(path.string()), root_(root) {}

  // A checker that reads no file and writes every key's current value (see the header comment).
  [[nodiscard]] static TomlChecker writer() { return TomlChecker(); }
  [[nodiscard]] bool writing() const noexcept { return writing_; }
  // The TOML text recorded so far (a writer only).
  [[nodiscard]] std::string written_text() const { return written_.text(); }

  void error(const toml::source_region& where, const std::string& what) {
    std::ostringstream line;
    line << path_ << ':' << where.begin.line << ": " << what;
    errors_.push_back(line.str());
  }

  const toml::node* find(const std::string& table, const std::string& key) {
    known_[table].insert(key);
    const toml::table* t = root_[table].as_table();
    return t == nullptr ? nullptr : t->get(key);
  }

  template <class T>
  void number(const std::string& table, const std::string& key, T& out, double min, double max,
              const char* unit = "") {
    if (writing_) {
      const auto v = static_cast<double>(out);
      written_.key(table, key,
                   std::is_integral_v<T> ? TomlKeyWriter::integer_text(v)
                                         : TomlKeyWriter::number_text(v),
                   TomlKeyWriter::range_note(min, max, unit, std::is_integral_v<T>));
      return;
    }
    const toml::node* node = find(table, key);
    if (node == nullptr) return;
    const auto value = node->value<double>();
    if (!value || !node->is_number()) {
      error(node->source(), table + "." + key + " must be a number");
      return;
    }
    if (!std::isfinite(*value) || *value < min || *value > max) {
      std::ostringstream msg;
      msg << table << '.' << key << " = " << *value << " is out of range (allowed " << min
          << " to " << max << (*unit ? " " : "") << unit << ")";
      error(node->source(), msg.str());
      return;
    }
    if constexpr (std::is_integral_v<T>) {
      if (!node->is_integer()) {
        error(node->source(), table + "." + key + " must be an integer");
        return;
      }
    }
    out = static_cast<T>(*value);
  }

  void optional_number(const std::string& table, const std::string& key,
                       std::optional<double>& out, double min, double max) {
    if (writing_) {
      const std::string note = TomlKeyWriter::range_note(min, max, "");
      if (out) {
        written_.key(table, key, TomlKeyWriter::number_text(*out), note);
      } else {
        written_.unset_key(table, key, note);
      }
      return;
    }
    double value = 0.0;
    const std::size_t before = errors_.size();
    if (find(table, key) == nullptr) return;
    number(table, key, value, min, max);
    if (errors_.size() == before) out = value;
  }

  // `note` says what the key does, for the written file's comment.
  void boolean(const std::string& table, const std::string& key, bool& out,
               const char* note = "true or false") {
    if (writing_) {
      written_.key(table, key, out ? "true" : "false", note);
      return;
    }
    const toml::node* node = find(table, key);
    if (node == nullptr) return;
    if (!node->is_boolean()) {
      error(node->source(), table + "." + key + " must be true or false");
      return;
    }
    out = *node->value<bool>();
  }

  // `note` says what the string may be, for the written file's comment.
  void string(const std::string& table, const std::string& key, std::string& out,
              const char* note = "") {
    if (writing_) {
      written_.key(table, key, TomlKeyWriter::string_text(out), note);
      return;
    }
    const toml::node* node = find(table, key);
    if (node == nullptr) return;
    if (!node->is_string()) {
      error(node->source(), table + "." + key + " must be a string");
      return;
    }
    out = *node->value<std::string>();
  }

  template <class E>
  void choice(const std::string& table, const std::string& key, E& out,
              const std::vector<std::pair<std::string, E>>& options) {
    if (writing_) {
      std::string held, allowed;
      for (const auto& [name, value] : options) {
        if (value == out && held.empty()) held = name;
        allowed += (allowed.empty() ? "one of " : ", ") + name;
      }
      written_.key(table, key, TomlKeyWriter::string_text(held), allowed);
      return;
    }
    std::string text;
    const toml::node* node = find(table, key);
    if (node == nullptr) return;
    string(table, key, text);
    std::string allowed;
    for (const auto& [name, value] : options) {
      if (name == text) {
        out = value;
        return;
      }
      allowed += (allowed.empty() ? "" : ", ") + name;
    }
    if (node->is_string()) {
      error(node->source(), table + "." + key + " = \"" + text + "\" is not allowed (allowed: " +
                                allowed + ")");
    }
  }

  template <std::size_t N>
  void vector(const std::string& table, const std::string& key, std::array<double, N>& out,
              double min, double max) {
    std::vector<double> values(out.begin(), out.end());
    numbers(table, key, values, min, max, N, N);
    if (values.size() == N) std::copy(values.begin(), values.end(), out.begin());
  }

  void numbers(const std::string& table, const std::string& key, std::vector<double>& out,
               double min, double max, std::size_t min_count, std::size_t max_count) {
    if (writing_) {
      std::string items;
      for (const double v : out) items += (items.empty() ? "" : ", ") + TomlKeyWriter::number_text(v);
      written_.key(table, key, "[" + items + "]", TomlKeyWriter::range_note(min, max, "") +
                                                      (min_count == max_count ? "" : ", 1 or more"));
      return;
    }
    const toml::node* node = find(table, key);
    if (node == nullptr) return;
    const toml::array* array = node->as_array();
    if (array == nullptr || array->size() < min_count || array->size() > max_count) {
      const std::string count = min_count == max_count
                                    ? std::to_string(max_count)
                                    : std::to_string(min_count) + " to " + std::to_string(max_count);
      error(node->source(), table + "." + key + " must be an array of " + count + " numbers");
      return;
    }
    std::vector<double> values;
    for (std::size_t i = 0; i < array->size(); ++i) {
      const auto v = (*array)[i].value<double>();
      if (!v || !std::isfinite(*v) || *v < min || *v > max) {
        std::ostringstream msg;
        msg << table << '.' << key << '[' << i << "] is out of range (allowed " << min << " to "
            << max << ")";
        error(node->source(), msg.str());
        return;
      }
      values.push_back(*v);
    }
    out = std::move(values);
  }


  // Replaces `out` with the file's strings.
  void strings(const std::string& table, const std::string& key, std::vector<std::string>& out,
               const char* note = "") {
    if (writing_) {
      std::string items;
      for (const auto& v : out) items += (items.empty() ? "" : ", ") + TomlKeyWriter::string_text(v);
      written_.key(table, key, "[" + items + "]", note);
      return;
    }
    const toml::node* node = find(table, key);
    if (node == nullptr) return;
    const toml::array* array = node->as_array();
    if (array == nullptr) {
      error(node->source(), table + "." + key + " must be an array of strings");
      return;
    }
    std::vector<std::string> values;
    for (const toml::node& item : *array) {
      if (!item.is_string()) {
        error(item.source(), table + "." + key + " must hold strings only");
        continue;
      }
      values.push_back(*item.value<std::string>());
    }
    out = std::move(values);
  }

  // A file name: relative to the session file when read; written absolute, so that the written
  // file works from wherever it is kept (a run directory).
  void path(const std::string& table, const std::string& key, std::filesystem::path& out,
            const char* note = "") {
    std::string text = out.empty() ? std::string() : std::filesystem::absolute(out).string();
    string(table, key, text, note);
    if (writing_) return;
    if (text.empty()) {
      out.clear();
      return;
    }
    const std::filesystem::path p(text);
    out = p.is_absolute() ? p : std::filesystem::path(path_).parent_path() / p;
  }

  // Every table and key the file has but nobody asked for is a typo or a wrong section.
  void reject_unknown() {
    if (writing_) return;
    for (const auto& [table_name, table_node] : root_) {
      const std::string table(table_name.str());
      const auto known = known_.find(table);
      if (known == known_.end()) {
        std::string allowed;
        for (const auto& [name, keys] : known_) allowed += (allowed.empty() ? "" : ", ") + name;
        error(table_node.source(), "unknown table [" + table + "] (allowed: " + allowed + ")");
        continue;
      }
      const toml::table* t = table_node.as_table();
      if (t == nullptr) {
        error(table_node.source(), "\"" + table + "\" must be a table [" + table + "]");
        continue;
      }
      for (const auto& [key, value] : *t) {
        if (known->second.count(std::string(key.str())) == 0) {
          std::string allowed;
          for (const auto& k : known->second) allowed += (allowed.empty() ? "" : ", ") + k;
          error(value.source(), "unknown key " + table + "." + std::string(key.str()) +
                                    " (allowed: " + allowed + ")");
        }
      }
    }
  }

  // session.kind must be `expected` (absent counts as "rwa", the first kind there was); `what`
  // names the loader's kind in the message, e.g. "a SAFE session".
  void session_kind_is(const std::string& expected, const std::string& what) {
    std::string kind = writing_ ? expected : "rwa";
    string("session", "kind", kind);
    check(kind == expected, "session", "kind",
          "session.kind = \"" + kind + "\" is not " + what + " (expected \"" + expected + "\")");
  }

  // session.name: what the run directory and the summary call the session (the loader sets the
  // file's stem first, so a file without the key is named after itself).
  void session_name(std::string& name) {
    string("session", "name", name);
    check(!name.empty() && name.find('/') == std::string::npos, "session", "name",
          "session.name = \"" + name + "\" must be a non-empty file name (no '/')");
  }

  void check(bool ok, const std::string& table, const std::string& key, const std::string& what) {
    if (ok || writing_) return;
    const toml::node* node = root_[table].as_table() ? root_[table].as_table()->get(key) : nullptr;
    if (node != nullptr) {
      error(node->source(), what);
    } else {
      errors_.push_back(path_ + ": " + what);
    }
  }

  [[nodiscard]] std::size_t error_count() const noexcept { return errors_.size(); }

  void throw_if_errors() const {
    if (errors_.empty()) return;
    std::string all;
    for (const auto& e : errors_) all += (all.empty() ? "" : "\n") + e;
    throw ConfigError(all);
  }

 private:
  TomlChecker() : root_(empty_table()), writing_(true) {}
  static const toml::table& empty_table() {
    static const toml::table empty;
    return empty;
  }

  std::string path_;
  const toml::table& root_;
  bool writing_ = false;
  TomlKeyWriter written_;
  std::map<std::string, std::set<std::string>> known_;
  std::vector<std::string> errors_;
};

// A session file read through its loader's key table `keys(TomlChecker&, Config&)` into `c`
// (its defaults), named after the file: every problem at once, unknown tables and keys refused.
template <class Config, class Keys>
[[nodiscard]] Config load_session_file(const std::filesystem::path& path, Config c, Keys keys) {
  const toml::table root = parse_toml_file(path);
  c.source = path;
  c.name = path.stem().string();
  TomlChecker t(path, root);
  keys(t, c);
  t.reject_unknown();
  t.throw_if_errors();
  return c;
}

// Every key of the same table with the value `c` holds, as TOML the loader reads back.
template <class Config, class Keys>
[[nodiscard]] std::string session_file_toml(Config c, Keys keys) {
  TomlChecker t = TomlChecker::writer();
  keys(t, c);
  return t.written_text();
}

}  // namespace hilstation::daemon
