#pragma once
// One HTTP request to a console (docs/console.md) on Boost.Beast, for `hilstation ctl` and the
// e2e tests: resolve, connect, send, read the whole answer, within one deadline.

#include <chrono>
#include <string>
#include <utility>
#include <vector>

#include <boost/beast/http/verb.hpp>

namespace hilstation::daemon {

struct ConsoleAnswer {
  unsigned status = 0;  // the HTTP status; 0 when nothing answered (then `body` says why)
  std::string body;
  std::string content_type;
};

struct ConsoleRequest {
  std::string host = "127.0.0.1";
  std::string port;
  boost::beast::http::verb verb = boost::beast::http::verb::get;
  std::string target = "/api/status";
  std::string body;  // sent as application/json when not empty
  std::vector<std::pair<std::string, std::string>> headers;
  std::chrono::milliseconds timeout{5000};
};

[[nodiscard]] ConsoleAnswer console_request(const ConsoleRequest& request);

}  // namespace hilstation::daemon
