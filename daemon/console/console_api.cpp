#include "daemon/console/console_api.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

#include "daemon/console/command_parser.hpp"

namespace hilstation::daemon {
namespace {

using nlohmann::ordered_json;

constexpr std::size_t kDefaultHistoryMax = 5000;
constexpr std::size_t kHistoryMaxLimit = 100'000;

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::optional<std::string> percent_decode(std::string_view s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '+') {
      out.push_back(' ');
    } else if (s[i] == '%') {
      if (i + 2 >= s.size()) return std::nullopt;
      const int hi = hex_digit(s[i + 1]), lo = hex_digit(s[i + 2]);
      if (hi < 0 || lo < 0) return std::nullopt;
      out.push_back(static_cast<char>(hi * 16 + lo));
      i += 2;
    } else {
      out.push_back(s[i]);
    }
  }
  return out;
}

std::optional<double> number(const std::string& text) {
  double v = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc{} || end != text.data() + text.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

}  // namespace

std::optional<std::unordered_map<std::string, std::string>> parse_query(std::string_view query) {
  std::unordered_map<std::string, std::string> out;
  while (!query.empty()) {
    const std::size_t amp = query.find('&');
    const std::string_view pair = query.substr(0, amp);
    query = amp == std::string_view::npos ? std::string_view{} : query.substr(amp + 1);
    if (pair.empty()) continue;
    const std::size_t eq = pair.find('=');
    const auto key = percent_decode(pair.substr(0, eq));
    const auto value = percent_decode(eq == std::string_view::npos ? "" : pair.substr(eq + 1));
    if (!key || !value) return std::nullopt;
    out[*key] = *value;
  }
  return out;
}

ApiResponse api_error(unsigned status, const std::string& why) {
  return {status, ordered_json{{"error", why}}.dump()};
}

ConsoleApi::ConsoleApi(LiveSession& session) : session_(session), points_(session.points()) {
  points_.push_back({"events", "Events (events.log)", "", "string"});
  for (std::size_t k = 0; k < points_.size(); ++k) index_.emplace(points_[k].key, k);
}

std::optional<std::size_t> ConsoleApi::index_of(std::string_view key) const {
  const auto it = index_.find(std::string(key));
  if (it == index_.end()) return std::nullopt;
  return it->second;
}

ApiResponse ConsoleApi::dictionary() const {
  ordered_json points = ordered_json::array();
  for (const LivePoint& p : points_) {
    points.push_back({{"key", p.key}, {"name", p.name}, {"unit", p.unit}, {"format", p.format}});
  }
  const ordered_json status = session_.status();
  return {200, ordered_json{{"kind", status.value("kind", "")}, {"points", points}}.dump()};
}

ApiResponse ConsoleApi::status(const ordered_json& console) const {
  ordered_json s = session_.status();
  s["console"] = console;
  return {200, s.dump()};
}

ApiResponse ConsoleApi::history(std::string_view query) const {
  const auto q = parse_query(query);
  if (!q) return api_error(400, "malformed query string (a broken %-escape)");
  const auto get = [&](const char* name) -> const std::string* {
    const auto it = q->find(name);
    return it == q->end() ? nullptr : &it->second;
  };
  const std::string* keys = get("keys");
  if (keys == nullptr || keys->empty()) return api_error(400, "history needs keys=K1,K2,...");
  double start = -std::numeric_limits<double>::infinity();
  double end = std::numeric_limits<double>::infinity();
  std::size_t max = kDefaultHistoryMax;
  for (const auto& [name, out] : {std::pair{"start", &start}, std::pair{"end", &end}}) {
    if (const std::string* text = get(name)) {
      const auto v = number(*text);
      if (!v) return api_error(400, std::string(name) + "=\"" + *text + "\" is not a number of seconds");
      *out = *v;
    }
  }
  if (const std::string* text = get("max")) {
    const auto v = number(*text);
    if (!v || *v < 1 || *v > static_cast<double>(kHistoryMaxLimit) || *v != std::floor(*v)) {
      return api_error(400, "max=\"" + *text + "\" must be a whole number 1.." +
                                std::to_string(kHistoryMaxLimit));
    }
    max = static_cast<std::size_t>(*v);
  }
  std::vector<std::string> names;
  std::vector<std::size_t> indices;
  bool events = false;
  for (std::size_t from = 0; from <= keys->size();) {
    const std::size_t comma = std::min(keys->find(',', from), keys->size());
    const std::string key = keys->substr(from, comma - from);
    from = comma + 1;
    if (key.empty()) continue;
    const auto k = index_of(key);
    if (!k) return api_error(400, "unknown key \"" + key + "\" (GET /api/dictionary lists them)");
    if (*k == events_index()) {
      events = true;
    } else if (std::find(indices.begin(), indices.end(), *k) == indices.end()) {
      indices.push_back(*k);
      names.push_back(key);
    }
  }
  ordered_json samples = ordered_json::object();
  const std::vector<PointHistory> h = session_.history(indices, start, end, max);
  for (std::size_t k = 0; k < names.size(); ++k) {
    ordered_json series = ordered_json::array();
    for (const auto& [t, v] : h[k]) series.push_back({t, v});
    samples[names[k]] = std::move(series);
  }
  if (events) {
    ordered_json series = ordered_json::array();
    for (const auto& [t, line] : session_.event_lines()) {
      if (t >= start && t <= end) series.push_back({t, line});
    }
    samples["events"] = std::move(series);
  }
  return {200, ordered_json{{"samples", samples}}.dump()};
}

ordered_json ConsoleApi::run_command(std::string_view text, std::string_view source) const {
  ParsedCommand parsed = parse_command(text);
  if (!parsed.command) return {{"ok", false}, {"error", parsed.error}};
  const CommandReply reply = session_.submit(std::move(*parsed.command), source);
  if (!reply.ok) return {{"ok", false}, {"error", reply.error}};
  return {{"ok", true}, {"t_s", reply.t_s}};
}

ApiResponse ConsoleApi::command(std::string_view body, std::string_view source) const {
  const ordered_json request = ordered_json::parse(body, nullptr, false);
  if (request.is_discarded() || !request.is_object() || !request.contains("command") ||
      !request["command"].is_string()) {
    return api_error(400, "the body must be JSON {\"command\": \"TEXT\"}");
  }
  ordered_json reply = run_command(request["command"].get<std::string>(), source);
  return {reply["ok"].get<bool>() ? 200u : 400u, reply.dump()};
}

}  // namespace hilstation::daemon
