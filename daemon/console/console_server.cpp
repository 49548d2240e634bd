#include "daemon/console/console_server.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <set>
#include <thread>
#include <vector>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include "daemon/console/console_api.hpp"
#include "daemon/console/static_files.hpp"

namespace hilstation::daemon {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using nlohmann::ordered_json;

namespace {

constexpr std::size_t kBodyLimit = 64 * 1024;
constexpr std::size_t kHeaderLimit = 8 * 1024;
constexpr auto kRequestTimeout = std::chrono::seconds(30);
// Samples posted to the I/O thread and not yet handed out: past this the I/O thread is starved
// and the newest are dropped (counted) rather than queued without bound.
constexpr int kMaxPendingSamples = 1024;
constexpr const char* kTokenCookie = "hilstation_token";
constexpr int kWsSendBuffer = 64 * 1024;

std::string endpoint_text(const tcp::socket& socket) {
  beast::error_code ec;
  const tcp::endpoint e = socket.remote_endpoint(ec);
  return ec ? "unknown" : e.address().to_string() + ":" + std::to_string(e.port());
}

// The token from "Authorization: Bearer T", "?token=T" or the cookie the page was given.
bool carries_token(const http::request<http::string_body>& req, const std::string& token) {
  const auto equal = [&](std::string_view given) {
    // Every byte compared whatever the first difference: the time says nothing of the token.
    if (given.size() != token.size()) return false;
    unsigned char diff = 0;
    for (std::size_t i = 0; i < given.size(); ++i) {
      diff |= static_cast<unsigned char>(given[i] ^ token[i]);
    }
    return diff == 0;
  };
  if (const auto auth = req.find(http::field::authorization); auth != req.end()) {
    const std::string_view v(auth->value().data(), auth->value().size());
    if (v.starts_with("Bearer ") && equal(v.substr(7))) return true;
  }
  const std::string_view target(req.target().data(), req.target().size());
  if (const auto q = target.find('?'); q != std::string_view::npos) {
    if (const auto query = parse_query(target.substr(q + 1))) {
      if (const auto it = query->find("token"); it != query->end() && equal(it->second)) return true;
    }
  }
  if (const auto cookie = req.find(http::field::cookie); cookie != req.end()) {
    std::string_view v(cookie->value().data(), cookie->value().size());
    const std::string name = std::string(kTokenCookie) + "=";
    for (std::size_t at = v.find(name); at != std::string_view::npos; at = v.find(name, at + 1)) {
      if (at != 0 && v[at - 1] != ' ' && v[at - 1] != ';') continue;
      const std::string_view rest = v.substr(at + name.size());
      if (equal(rest.substr(0, rest.find(';')))) return true;
    }
  }
  return false;
}

}  // namespace

bool is_loopback_address(const std::string& address) {
  if (address == "localhost") return true;
  beast::error_code ec;
  const auto a = asio::ip::make_address(address, ec);
  return !ec && a.is_loopback();
}

class ConsoleServer::Impl {
 public:
  class WsClient;
  class HttpConnection;

  Impl(LiveSession& session, ConsoleOptions options)
      : api_(session),
        options_(std::move(options)),
        sample_period_s_(options_.rate_Hz > 0 ? 1.0 / options_.rate_Hz : 0.0) {}

  ~Impl() {
    io_.stop();
    if (thread_.joinable()) thread_.join();
  }

  std::optional<std::string> start() {
    beast::error_code ec;
    const std::string host = options_.address == "localhost" ? "127.0.0.1" : options_.address;
    const auto address = asio::ip::make_address(host, ec);
    if (ec) return "\"" + options_.address + "\" is not an IP address";
    const tcp::endpoint endpoint(address, options_.port);
    acceptor_.open(endpoint.protocol(), ec);
    if (!ec) acceptor_.set_option(asio::socket_base::reuse_address(true), ec);
    if (!ec) acceptor_.bind(endpoint, ec);
    if (!ec) acceptor_.listen(asio::socket_base::max_listen_connections, ec);
    if (ec) {
      return host + ":" + std::to_string(options_.port) + ": " + ec.message() +
             (ec == asio::error::address_in_use ? " (another program has this port; --listen "
                                                  "ADDR:0 picks a free one)"
                                                : "");
    }
    const tcp::endpoint bound = acceptor_.local_endpoint();
    url_ = "http://" + (bound.address().is_v6() ? "[" + bound.address().to_string() + "]"
                                                 : bound.address().to_string()) +
           ":" + std::to_string(bound.port()) + "/";
    accept();
    thread_ = std::thread([this] { io_.run(); });
    pthread_setname_np(thread_.native_handle(), "hil-console");
    return std::nullopt;
  }

  [[nodiscard]] const std::string& url() const { return url_; }

  // Recorder thread.
  void post_sample(double t_s, std::span<const double> values);
  // Any thread.
  void post_event(double t_s, std::string_view line);
  // I/O thread from here on.
  [[nodiscard]] ordered_json console_counters() const;

  ConsoleApi api_;
  const ConsoleOptions options_;
  const double sample_period_s_;
  std::set<WsClient*> clients_;
  std::uint64_t dropped_closed_ = 0;  // messages dropped by clients that have gone

 private:
  void accept();

  asio::io_context io_{1};
  tcp::acceptor acceptor_{io_};
  std::thread thread_;
  std::string url_;
  std::atomic<int> pending_{0};
  std::atomic<std::uint64_t> starved_drops_{0};
};

// One WebSocket client: its subscriptions, its rate limit and its bounded queue.
class ConsoleServer::Impl::WsClient : public std::enable_shared_from_this<WsClient> {
 public:
  WsClient(tcp::socket socket, Impl& server)
      : ws_(std::move(socket)),
        server_(server),
        source_("ws " + endpoint_text(beast::get_lowest_layer(ws_).socket())),
        subscribed_(server.api_.points().size(), false) {}

  void accept(http::request<http::string_body> req) {
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.read_message_max(kBodyLimit);
    ws_.async_accept(req, [self = shared_from_this()](beast::error_code ec) {
      if (ec) return;
      self->server_.clients_.insert(self.get());
      self->read();
    });
  }

  [[nodiscard]] std::uint64_t dropped() const noexcept { return dropped_; }

  void on_sample(double t_s, const std::vector<double>& values) {
    if (subscriptions_ == 0 || t_s < next_due_s_) return;
    // Never two sends closer than the period; a late row takes the next slot, not two.
    next_due_s_ = std::isfinite(next_due_s_) ? std::max(next_due_s_ + server_.sample_period_s_, t_s)
                                             : t_s + server_.sample_period_s_;
    ordered_json batch = ordered_json::array();
    for (std::size_t k = 0; k < values.size(); ++k) {
      if (!subscribed_[k]) continue;
      batch.push_back({{"key", server_.api_.points()[k].key},
                       {"t", t_s},
                       {"value", std::isfinite(values[k]) ? ordered_json(values[k]) : nullptr}});
    }
    if (!batch.empty()) send(batch.dump());
  }

  void on_event(double t_s, const std::string& line) {
    if (!subscribed_[server_.api_.events_index()]) return;
    send(ordered_json::array({{{"key", "events"}, {"t", t_s}, {"value", line}}}).dump());
  }

 private:
  void read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) {
        self->close();
        return;
      }
      const std::string text = beast::buffers_to_string(self->buffer_.data());
      self->buffer_.consume(self->buffer_.size());
      self->handle(text);
      self->read();
    });
  }

  void handle(const std::string& text) {
    const ordered_json msg = ordered_json::parse(text, nullptr, false);
    if (msg.is_discarded() || !msg.is_object()) {
      send(ordered_json{{"error", "not a JSON object"}}.dump());
      return;
    }
    if (msg.contains("command")) {
      ordered_json reply = msg["command"].is_string()
                               ? server_.api_.run_command(msg["command"].get<std::string>(), source_)
                               : ordered_json{{"ok", false}, {"error", "\"command\" must be a string"}};
      reply["reply"] = msg.contains("id") ? msg["id"] : ordered_json(nullptr);
      send(reply.dump());
      return;
    }
    for (const char* verb : {"subscribe", "unsubscribe"}) {
      if (!msg.contains(verb)) continue;
      const ordered_json& keys = msg[verb];
      std::vector<std::size_t> indices;
      for (const auto& key : keys.is_array() ? keys : ordered_json::array({keys})) {
        const auto k = key.is_string() ? server_.api_.index_of(key.get<std::string>()) : std::nullopt;
        if (!k) {
          send(ordered_json{{"error", "unknown key " + key.dump() + "; nothing " + verb + "d"}}.dump());
          return;
        }
        indices.push_back(*k);
      }
      const bool on = std::string_view(verb) == "subscribe";
      // A client that had nothing subscribed starts its rate afresh (no burst from an old slot).
      if (subscriptions_ == 0) next_due_s_ = -std::numeric_limits<double>::infinity();
      for (const std::size_t k : indices) {
        if (subscribed_[k] != on) subscriptions_ += on ? 1 : -1;
        subscribed_[k] = on;
      }
      return;
    }
    send(ordered_json{{"error", "expected {\"subscribe\": [...]}, {\"unsubscribe\": [...]} or "
                                "{\"command\": TEXT, \"id\": ID}"}}.dump());
  }

  // The oldest waiting message goes when the queue is full; the one being written stays.
  void send(std::string message) {
    if (closed_) return;
    if (queue_.size() >= server_.options_.client_queue) {
      queue_.erase(queue_.begin() + (writing_ ? 1 : 0));
      ++dropped_;
    }
    queue_.push_back(std::move(message));
    if (!writing_) write_next();
  }

  void write_next() {
    if (dropped_ != dropped_told_) {
      queue_.push_front(ordered_json{{"dropped", dropped_}}.dump());
      dropped_told_ = dropped_;
    }
    writing_ = true;
    ws_.text(true);
    ws_.async_write(asio::buffer(queue_.front()),
                    [self = shared_from_this()](beast::error_code ec, std::size_t) {
                      self->queue_.pop_front();
                      self->writing_ = false;
                      if (ec) {
                        self->close();
                        return;
                      }
                      if (!self->queue_.empty()) self->write_next();
                    });
  }

  void close() {
    if (closed_) return;
    closed_ = true;
    server_.dropped_closed_ += dropped_;
    server_.clients_.erase(this);
    queue_.erase(queue_.begin() + (writing_ ? 1 : 0), queue_.end());
  }

  websocket::stream<beast::tcp_stream> ws_;
  Impl& server_;
  const std::string source_;
  beast::flat_buffer buffer_;
  std::vector<bool> subscribed_;
  int subscriptions_ = 0;
  double next_due_s_ = -std::numeric_limits<double>::infinity();
  std::deque<std::string> queue_;
  bool writing_ = false;
  bool closed_ = false;
  std::uint64_t dropped_ = 0;
  std::uint64_t dropped_told_ = 0;
};

// One HTTP connection: requests one after the other (keep-alive), or the upgrade to /ws.
class ConsoleServer::Impl::HttpConnection : public std::enable_shared_from_this<HttpConnection> {
 public:
  HttpConnection(tcp::socket socket, Impl& server)
      : stream_(std::move(socket)), server_(server), source_("http " + endpoint_text(stream_.socket())) {}

  void read() {
    parser_.emplace();
    parser_->header_limit(kHeaderLimit);
    parser_->body_limit(kBodyLimit);
    stream_.expires_after(kRequestTimeout);
    http::async_read(stream_, buffer_, *parser_,
                     [self = shared_from_this()](beast::error_code ec, std::size_t) {
                       self->on_read(ec);
                     });
  }

 private:
  void on_read(beast::error_code ec) {
    if (ec == http::error::body_limit || ec == http::error::header_limit) {
      reply_json(api_error(413, "request larger than " + std::to_string(kBodyLimit / 1024) +
                                    " KiB (headers " + std::to_string(kHeaderLimit / 1024) + " KiB)"),
                 11, true);
      return;
    }
    if (ec) {
      beast::error_code ignored;
      stream_.socket().shutdown(tcp::socket::shutdown_both, ignored);
      return;
    }
    http::request<http::string_body> req = parser_->release();
    const bool authorized = !server_.options_.token || carries_token(req, *server_.options_.token);
    if (!authorized) {
      reply_json(api_error(401, "this console needs its token (Authorization: Bearer TOKEN or "
                                "?token=TOKEN)"),
                 req.version(), !req.keep_alive());
      return;
    }
    const std::string_view target(req.target().data(), req.target().size());
    const std::string_view path = target.substr(0, target.find('?'));
    const std::string_view query =
        path.size() < target.size() ? target.substr(path.size() + 1) : std::string_view{};
    if (websocket::is_upgrade(req)) {
      if (path != "/ws") {
        reply_json(api_error(404, "the WebSocket is at /ws"), req.version(), true);
        return;
      }
      stream_.expires_never();
      // The kernel's share of a slow client's backlog stays small: the bounded queue is the rest.
      beast::error_code ignored;
      stream_.socket().set_option(asio::socket_base::send_buffer_size(kWsSendBuffer), ignored);
      std::make_shared<WsClient>(stream_.release_socket(), server_)->accept(std::move(req));
      return;
    }
    route(req, path, query);
  }

  void route(const http::request<http::string_body>& req, std::string_view path, std::string_view query) {
    const bool close = !req.keep_alive();
    const unsigned version = req.version();
    const bool get = req.method() == http::verb::get;
    const auto only = [&](bool allowed, const char* method) {
      if (!allowed) reply_json(api_error(405, std::string(path) + " takes " + method), version, close);
      return allowed;
    };
    const ConsoleApi& api = server_.api_;
    if (path == "/api/dictionary") {
      if (only(get, "GET")) reply_json(api.dictionary(), version, close);
    } else if (path == "/api/status") {
      if (only(get, "GET")) reply_json(api.status(server_.console_counters()), version, close);
    } else if (path == "/api/history") {
      if (only(get, "GET")) reply_json(api.history(query), version, close);
    } else if (path == "/api/camera.jpg") {
      if (only(get, "GET")) {
        const CameraImage image = api.camera_image();
        if (image.status != 200) {
          reply_json(api_error(image.status, image.error), version, close);
        } else {
          reply_body(image.jpeg, "image/jpeg", version, close);
        }
      }
    } else if (path == "/api/command") {
      if (only(req.method() == http::verb::post, "POST")) {
        reply_json(api.command(req.body(), source_), version, close);
      }
    } else if (path.starts_with("/api/")) {
      reply_json(api_error(404, "no endpoint " + std::string(path) +
                                    " (dictionary, status, history, command, camera.jpg)"),
                 version, close);
    } else if (only(get, "GET")) {
      serve_file(req, path);
    }
  }

  void serve_file(const http::request<http::string_body>& req, std::string_view path) {
    const unsigned version = req.version();
    const bool close = !req.keep_alive();
    if (server_.options_.web_root.empty()) {
      reply_json(api_error(404, "no web root: this console serves the API only"), version, close);
      return;
    }
    const StaticFile file = resolve_static_file(server_.options_.web_root, path);
    if (!file.error.empty()) {
      reply_json(api_error(file.status, file.error), version, close);
      return;
    }
    http::file_body::value_type body;
    beast::error_code ec;
    body.open(file.path.c_str(), beast::file_mode::scan, ec);
    if (ec) {
      reply_json(api_error(404, "cannot read " + std::string(path)), version, close);
      return;
    }
    auto res = std::make_shared<http::response<http::file_body>>(
        std::piecewise_construct, std::make_tuple(std::move(body)),
        std::make_tuple(http::status::ok, version));
    res->set(http::field::content_type, file.content_type);
    res->set(http::field::cache_control, "no-cache");
    // The page's own requests (scripts, the API, the WebSocket) carry the token as a cookie.
    if (server_.options_.token && path == "/") {
      res->set(http::field::set_cookie, std::string(kTokenCookie) + "=" + *server_.options_.token +
                                            "; Path=/; HttpOnly; SameSite=Strict");
    }
    res->keep_alive(!close);
    res->prepare_payload();
    write(res, close);
  }

  void reply_json(const ApiResponse& r, unsigned version, bool close) {
    reply_body(r.body, "application/json", version, close, r.status);
  }

  void reply_body(std::string body, const char* content_type, unsigned version, bool close,
                  unsigned status = 200) {
    auto res = std::make_shared<http::response<http::string_body>>(
        static_cast<http::status>(status), version);
    res->set(http::field::content_type, content_type);
    res->set(http::field::cache_control, "no-store");
    res->keep_alive(!close);
    res->body() = std::move(body);
    res->prepare_payload();
    write(res, close);
  }

  template <class Body>
  void write(const std::shared_ptr<http::response<Body>>& res, bool close) {
    http::async_write(stream_, *res,
                      [self = shared_from_this(), res, close](beast::error_code ec, std::size_t) {
                        if (ec || close) {
                          beast::error_code ignored;
                          self->stream_.socket().shutdown(tcp::socket::shutdown_both, ignored);
                          return;
                        }
                        self->read();
                      });
  }

  beast::tcp_stream stream_;
  Impl& server_;
  const std::string source_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
};

void ConsoleServer::Impl::post_sample(double t_s, std::span<const double> values) {
  if (pending_.load(std::memory_order_relaxed) >= kMaxPendingSamples) {
    starved_drops_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  pending_.fetch_add(1, std::memory_order_relaxed);
  asio::post(io_, [this, t_s, v = std::vector<double>(values.begin(), values.end())] {
    pending_.fetch_sub(1, std::memory_order_relaxed);
    for (WsClient* c : clients_) c->on_sample(t_s, v);
  });
}

void ConsoleServer::Impl::post_event(double t_s, std::string_view line) {
  asio::post(io_, [this, t_s, text = std::string(line)] {
    for (WsClient* c : clients_) c->on_event(t_s, text);
  });
}

ordered_json ConsoleServer::Impl::console_counters() const {
  std::uint64_t dropped = dropped_closed_;
  for (const WsClient* c : clients_) dropped += c->dropped();
  return {{"url", url_},
          {"clients", clients_.size()},
          {"dropped_messages", dropped},
          {"dropped_unsent_samples", starved_drops_.load(std::memory_order_relaxed)}};
}

void ConsoleServer::Impl::accept() {
  acceptor_.async_accept([this](beast::error_code ec, tcp::socket socket) {
    if (ec == asio::error::operation_aborted) return;
    if (!ec) std::make_shared<HttpConnection>(std::move(socket), *this)->read();
    accept();
  });
}

ConsoleServer::ConsoleServer(LiveSession& session, ConsoleOptions options)
    : impl_(std::make_unique<Impl>(session, std::move(options))) {}

ConsoleServer::~ConsoleServer() = default;

std::optional<std::string> ConsoleServer::start() { return impl_->start(); }

std::string ConsoleServer::url() const { return impl_->url(); }

void ConsoleServer::on_sample(double t_s, std::span<const double> values) {
  impl_->post_sample(t_s, values);
}

void ConsoleServer::on_event(double t_s, std::string_view line) { impl_->post_event(t_s, line); }

}  // namespace hilstation::daemon
