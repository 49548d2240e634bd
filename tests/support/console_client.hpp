#pragma once
// The client side of the daemon's console (docs/console.md) as the e2e tests use it: plain HTTP
// requests and a WebSocket with a read timeout, on Boost.Beast, plus the URL the daemon prints.

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include "daemon/console/console_client.hpp"

namespace hilstation::test {

namespace console_net {
namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
}  // namespace console_net

// The port of "console: http://127.0.0.1:PORT/" once the daemon wrote it to `stderr_file`; 0
// when it did not within the timeout.
inline unsigned short wait_for_console_port(const std::filesystem::path& stderr_file,
                                            std::chrono::seconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  const std::regex url(R"(console: http://[0-9.]+:([0-9]+)/)");
  while (std::chrono::steady_clock::now() < deadline) {
    std::ifstream in(stderr_file);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::smatch m;
    if (std::regex_search(text, m, url)) return static_cast<unsigned short>(std::stoi(m[1]));
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return 0;
}

struct HttpAnswer : daemon::ConsoleAnswer {
  [[nodiscard]] nlohmann::json json() const { return nlohmann::json::parse(body, nullptr, false); }
};

inline HttpAnswer http_request(unsigned short port, console_net::http::verb verb,
                               const std::string& target, const std::string& body = "",
                               const std::vector<std::pair<std::string, std::string>>& headers = {}) {
  return {daemon::console_request({.host = "127.0.0.1", .port = std::to_string(port), .verb = verb,
                                   .target = target, .body = body, .headers = headers,
                                   .timeout = std::chrono::seconds(30)})};
}

inline HttpAnswer http_get(unsigned short port, const std::string& target,
                           const std::vector<std::pair<std::string, std::string>>& headers = {}) {
  return http_request(port, console_net::http::verb::get, target, "", headers);
}

inline HttpAnswer post_command(unsigned short port, const std::string& command) {
  return http_request(port, console_net::http::verb::post, "/api/command",
                      nlohmann::json{{"command", command}}.dump());
}

// A WebSocket client of /ws. `receive_buffer` > 0 shrinks the socket's receive buffer (a client
// that reads slowly, or not at all, fills the server's queue sooner).
class ConsoleWebSocket {
 public:
  explicit ConsoleWebSocket(unsigned short port, int receive_buffer = 0,
                            const std::string& target = "/ws")
      : ws_(io_) {
    using namespace console_net;
    auto& socket = beast::get_lowest_layer(ws_).socket();
    socket.open(tcp::v4());
    if (receive_buffer > 0) socket.set_option(asio::socket_base::receive_buffer_size(receive_buffer));
    beast::error_code ec;
    socket.connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port), ec);
    if (!ec) ws_.handshake("127.0.0.1", target, ec);
    error_ = ec;
  }
  [[nodiscard]] bool connected() const { return !error_; }
  [[nodiscard]] std::string error() const { return error_.message(); }

  void send(const nlohmann::json& message) {
    console_net::beast::error_code ec;
    ws_.text(true);
    ws_.write(console_net::asio::buffer(message.dump()), ec);
    EXPECT_FALSE(ec) << ec.message();
  }

  ~ConsoleWebSocket() {
    console_net::beast::error_code ignored;
    console_net::beast::get_lowest_layer(ws_).socket().close(ignored);
    io_.restart();
    io_.run();
  }

  // The next message, or nothing within `timeout` (a read that times out stays pending: the
  // next call goes on waiting for the same message).
  std::optional<nlohmann::json> read(std::chrono::milliseconds timeout) {
    using namespace console_net;
    if (inbox_.empty() && !reading_ && !closed_) {
      reading_ = true;
      ws_.async_read(buffer_, [this](beast::error_code ec, std::size_t) {
        reading_ = false;
        if (ec) {
          closed_ = true;
          return;
        }
        inbox_.push_back(nlohmann::json::parse(beast::buffers_to_string(buffer_.data()), nullptr, false));
        buffer_.consume(buffer_.size());
      });
    }
    const auto end = std::chrono::steady_clock::now() + timeout;
    io_.restart();
    while (inbox_.empty() && !closed_ && std::chrono::steady_clock::now() < end) {
      io_.run_one_until(end);
    }
    if (inbox_.empty()) return std::nullopt;
    nlohmann::json m = std::move(inbox_.front());
    inbox_.erase(inbox_.begin());
    return m;
  }

  // Every message until `duration` has passed.
  std::vector<nlohmann::json> read_for(std::chrono::milliseconds duration) {
    std::vector<nlohmann::json> all;
    const auto end = std::chrono::steady_clock::now() + duration;
    while (true) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          end - std::chrono::steady_clock::now());
      if (left.count() <= 0 || closed_) break;
      auto m = read(left);
      if (!m) continue;
      all.push_back(std::move(*m));
    }
    return all;
  }

 private:
  console_net::asio::io_context io_;
  console_net::websocket::stream<console_net::beast::tcp_stream> ws_;
  console_net::beast::flat_buffer buffer_;
  console_net::beast::error_code error_;
  std::vector<nlohmann::json> inbox_;
  bool reading_ = false;
  bool closed_ = false;
};

// The samples of `key` in a list of messages (arrays of {"key", "t", "value"}).
inline std::vector<nlohmann::json> samples_of(const std::vector<nlohmann::json>& messages,
                                              const std::string& key) {
  std::vector<nlohmann::json> out;
  for (const auto& m : messages) {
    if (!m.is_array()) continue;
    for (const auto& s : m) {
      if (s.value("key", "") == key) out.push_back(s);
    }
  }
  return out;
}

}  // namespace hilstation::test
