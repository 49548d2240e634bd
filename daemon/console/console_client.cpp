#include "daemon/console/console_client.hpp"

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

namespace hilstation::daemon {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;

ConsoleAnswer console_request(const ConsoleRequest& r) {
  const std::string where = r.host + ":" + r.port;
  asio::io_context io;
  beast::tcp_stream stream(io);
  asio::ip::tcp::resolver resolver(io);
  beast::error_code ec;
  const auto results = resolver.resolve(r.host, r.port, ec);
  if (ec) return {0, "cannot resolve " + r.host + ": " + ec.message(), ""};
  stream.expires_after(r.timeout);
  stream.connect(results, ec);
  if (ec) return {0, "no console at " + where + ": " + ec.message(), ""};
  http::request<http::string_body> req(r.verb, r.target, 11);
  req.set(http::field::host, r.host);
  for (const auto& [name, value] : r.headers) req.set(name, value);
  if (!r.body.empty()) {
    req.set(http::field::content_type, "application/json");
    req.body() = r.body;
  }
  req.prepare_payload();
  http::write(stream, req, ec);
  beast::flat_buffer buffer;
  http::response_parser<http::string_body> parser;
  parser.body_limit(64U << 20);  // the history of a long session
  if (!ec) http::read(stream, buffer, parser, ec);
  if (ec) return {0, "the console at " + where + " did not answer: " + ec.message(), ""};
  const auto& res = parser.get();
  return {res.result_int(), res.body(), std::string(res[http::field::content_type])};
}

}  // namespace hilstation::daemon
