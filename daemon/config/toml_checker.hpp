#pragma once
// Reading a session file (config/*.toml) the same way for every kind of session: every key
// consumed is remembered, so unknown tables and keys are refused, and every problem is collected
// with its file and line ("FILE:LINE: what is wrong (allowed ...)") so that the operator fixes
// them all in one go. Only daemon/ sees TOML nodes.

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

class TomlChecker {
 public:
  TomlChecker(const std::filesystem::path& path, const toml::table& root)
      : path_(path.string()), root_(root) {}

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
    double value = 0.0;
    const std::size_t before = errors_.size();
    if (find(table, key) == nullptr) return;
    number(table, key, value, min, max);
    if (errors_.size() == before) out = value;
  }

  void boolean(const std::string& table, const std::string& key, bool& out) {
    const toml::node* node = find(table, key);
    if (node == nullptr) return;
    if (!node->is_boolean()) {
      error(node->source(), table + "." + key + " must be true or false");
      return;
    }
    out = *node->value<bool>();
  }

  void string(const std::string& table, const std::string& key, std::string& out) {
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
    std::vector<double> values;
    numbers(table, key, values, min, max, N, N);
    if (values.size() == N) std::copy(values.begin(), values.end(), out.begin());
  }

  void numbers(const std::string& table, const std::string& key, std::vector<double>& out,
               double min, double max, std::size_t min_count, std::size_t max_count) {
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


  void strings(const std::string& table, const std::string& key, std::vector<std::string>& out) {
    const toml::node* node = find(table, key);
    if (node == nullptr) return;
    const toml::array* array = node->as_array();
    if (array == nullptr) {
      error(node->source(), table + "." + key + " must be an array of strings");
      return;
    }
    for (const toml::node& item : *array) {
      if (!item.is_string()) {
        error(item.source(), table + "." + key + " must hold strings only");
        continue;
      }
      out.push_back(*item.value<std::string>());
    }
  }

  // Every table and key the file has but nobody asked for is a typo or a wrong section.
  void reject_unknown() {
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
    std::string kind = "rwa";
    string("session", "kind", kind);
    check(kind == expected, "session", "kind",
          "session.kind = \"" + kind + "\" is not " + what + " (expected \"" + expected + "\")");
  }

  void check(bool ok, const std::string& table, const std::string& key, const std::string& what) {
    if (ok) return;
    const toml::node* node = root_[table].as_table() ? root_[table].as_table()->get(key) : nullptr;
    if (node != nullptr) {
      error(node->source(), what);
    } else {
      errors_.push_back(path_ + ": " + what);
    }
  }

  void throw_if_errors() const {
    if (errors_.empty()) return;
    std::string all;
    for (const auto& e : errors_) all += (all.empty() ? "" : "\n") + e;
    throw ConfigError(all);
  }

 private:
  std::string path_;
  const toml::table& root_;
  std::map<std::string, std::set<std::string>> known_;
  std::vector<std::string> errors_;
};


}  // namespace hilstation::daemon
