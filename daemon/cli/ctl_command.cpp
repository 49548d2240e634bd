// `hilstation ctl`: the command line's end of a running session's console (docs/console.md):
// `status` prints GET /api/status, every other word sequence goes as one command line to
// POST /api/command. Exit 0 when it was accepted, 1 when the session refused it (the reason on
// stderr), 2 when the console cannot be reached.

#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "daemon/cli/commands.hpp"
#include "daemon/console/console_client.hpp"

namespace hilstation::daemon {

namespace {

namespace http = boost::beast::http;

struct CtlOptions {
  std::string url = "http://127.0.0.1:8080";
  std::string token_file;
  std::vector<std::string> words;
};

struct Endpoint {
  std::string host;
  std::string port;
};

Endpoint parse_url(const std::string& url) {
  std::string rest = url;
  if (rest.starts_with("http://")) rest = rest.substr(7);
  else if (rest.find("://") != std::string::npos) {
    throw std::invalid_argument("--url " + url + ": only http:// consoles (docs/console.md)");
  }
  rest = rest.substr(0, rest.find('/'));
  const auto colon = rest.rfind(':');
  if (colon == std::string::npos || colon + 1 == rest.size()) {
    throw std::invalid_argument("--url " + url + ": expected http://HOST:PORT");
  }
  std::string host = rest.substr(0, colon);
  if (host.size() > 2 && host.front() == '[') host = host.substr(1, host.size() - 2);
  return {host, rest.substr(colon + 1)};
}

int ctl(const CtlOptions& o) {
  std::string token;
  if (!o.token_file.empty()) {
    std::ifstream in(o.token_file);
    if (!in || !std::getline(in, token) || token.empty()) {
      std::fprintf(stderr, "ctl: --token-file %s: cannot read a token from its first line\n",
                   o.token_file.c_str());
      return 2;
    }
  }
  std::string line;
  for (const auto& w : o.words) line += (line.empty() ? "" : " ") + w;
  const bool status = line == "status";
  ConsoleRequest request;
  try {
    const Endpoint to = parse_url(o.url);
    request.host = to.host;
    request.port = to.port;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ctl: %s\n", e.what());
    return 2;
  }
  if (!token.empty()) request.headers = {{"Authorization", "Bearer " + token}};
  if (!status) {
    request.verb = http::verb::post;
    request.target = "/api/command";
    request.body = nlohmann::json{{"command", line}}.dump();
  }
  const ConsoleAnswer answer = console_request(request);
  if (answer.status == 0) {
    std::fprintf(stderr, "ctl: %s\n", answer.body.c_str());
    return 2;
  }
  const auto json = nlohmann::json::parse(answer.body, nullptr, false);
  if (answer.status == 200) {
    std::printf("%s\n", json.is_discarded() ? answer.body.c_str() : json.dump(2).c_str());
    return 0;
  }
  const std::string why = !json.is_discarded() && json.is_object() && json.contains("error")
                              ? json["error"].get<std::string>()
                              : answer.body;
  std::fprintf(stderr, "ctl: %s (HTTP %u)\n", why.c_str(), answer.status);
  return answer.status == 401 ? 2 : 1;
}

}  // namespace

void add_ctl_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<CtlOptions>();
  auto* cmd = app.add_subcommand(
      "ctl", "Steer a running session through its console: status | fault SPEC | clear TARGET | "
             "target euler X Y Z | target quat Q1 Q2 Q3 Q4 | target X Y | mark TEXT | stop");
  cmd->add_option("--url", o->url, "The console (printed by `hilstation run`)")->capture_default_str();
  cmd->add_option("--token-file", o->token_file, "File whose first line is the console's token");
  cmd->add_option("command", o->words, "status, or a command line (docs/console.md)")->required();
  cmd->positionals_at_end(false);
  cmd->callback([o, &exit_code] { exit_code = ctl(*o); });
}

}  // namespace hilstation::daemon
