#pragma once
// The console's answers without the sockets (docs/console.md "Endpoints"): the dictionary, the
// status, a history query and a command, each from a request's query or body to a status code
// and a JSON body. console_server.cpp routes requests here; tests call it directly.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include <nlohmann/json.hpp>

#include "daemon/session/live_session.hpp"

namespace hilstation::daemon {

struct ApiResponse {
  unsigned status = 200;
  std::string body;  // JSON
};

// "a=1&b=x%2Cy" -> {a: "1", b: "x,y"}; nothing when a %-escape is broken.
[[nodiscard]] std::optional<std::unordered_map<std::string, std::string>> parse_query(
    std::string_view query);

class ConsoleApi {
 public:
  explicit ConsoleApi(LiveSession& session);

  // The session's points and, last, "events".
  [[nodiscard]] const std::vector<LivePoint>& points() const noexcept { return points_; }
  [[nodiscard]] std::optional<std::size_t> index_of(std::string_view key) const;
  [[nodiscard]] std::size_t events_index() const noexcept { return points_.size() - 1; }

  [[nodiscard]] ApiResponse dictionary() const;
  // The session's status with the console's own counters as "console".
  [[nodiscard]] ApiResponse status(const nlohmann::ordered_json& console) const;
  [[nodiscard]] ApiResponse history(std::string_view query) const;
  // A body {"command": "TEXT"}.
  [[nodiscard]] ApiResponse command(std::string_view body, std::string_view source) const;
  // One command line: {"ok": true, "t_s": T} or {"ok": false, "error": "..."}.
  [[nodiscard]] nlohmann::ordered_json run_command(std::string_view text, std::string_view source) const;

 private:
  LiveSession& session_;
  std::vector<LivePoint> points_;
  std::unordered_map<std::string, std::size_t> index_;
};

// {"error": why} with `status`.
[[nodiscard]] ApiResponse api_error(unsigned status, const std::string& why);

}  // namespace hilstation::daemon
