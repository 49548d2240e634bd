// `hilstation ctl`: the command line's end of a running session's console (docs/console.md):
// `status` prints GET /api/status, every other word sequence goes as one command line to
// POST /api/command. Exit 0 when it was accepted, 1 when the session refused it (the reason on
// stderr), 2 when the console cannot be reached.

#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <nlohmann/json.hpp>

#include "daemon/cli/commands.hpp"

namespace hilstation::daemon {

namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;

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

// One request; the status and the body, or throws std::runtime_error when nothing answered.
std::pair<unsigned, std::string> exchange(const Endpoint& to, http::verb verb, const std::string& target,
                                          const std::string& body, const std::string& token) {
  asio::io_context io;
  beast::tcp_stream stream(io);
  asio::ip::tcp::resolver resolver(io);
  beast::error_code ec;
  const auto results = resolver.resolve(to.host, to.port, ec);
  if (ec) throw std::runtime_error("cannot resolve " + to.host + ": " + ec.message());
  stream.expires_after(std::chrono::seconds(5));
  stream.connect(results, ec);
  if (ec) throw std::runtime_error("no console at " + to.host + ":" + to.port + ": " + ec.message());
  http::request<http::string_body> req(verb, target, 11);
  req.set(http::field::host, to.host);
  if (!token.empty()) req.set(http::field::authorization, "Bearer " + token);
  if (verb == http::verb::post) {
    req.set(http::field::content_type, "application/json");
    req.body() = body;
  }
  req.prepare_payload();
  http::write(stream, req, ec);
  beast::flat_buffer buffer;
  http::response<http::string_body> res;
  if (!ec) http::read(stream, buffer, res, ec);
  if (ec) throw std::runtime_error("the console at " + to.host + ":" + to.port + " did not answer: " + ec.message());
  return {res.result_int(), res.body()};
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
  std::pair<unsigned, std::string> answer;
  try {
    const Endpoint to = parse_url(o.url);
    answer = status ? exchange(to, http::verb::get, "/api/status", "", token)
                    : exchange(to, http::verb::post, "/api/command",
                               nlohmann::json{{"command", line}}.dump(), token);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ctl: %s\n", e.what());
    return 2;
  }
  const auto json = nlohmann::json::parse(answer.second, nullptr, false);
  if (answer.first == 200) {
    std::printf("%s\n", json.is_discarded() ? answer.second.c_str() : json.dump(2).c_str());
    return 0;
  }
  const std::string why = !json.is_discarded() && json.is_object() && json.contains("error")
                              ? json["error"].get<std::string>()
                              : answer.second;
  std::fprintf(stderr, "ctl: %s (HTTP %u)\n", why.c_str(), answer.first);
  return answer.first == 401 ? 2 : 1;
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
