#pragma once
// The console server (docs/console.md): HTTP and WebSocket on Boost.Beast, on its own I/O
// thread, never the control thread. It is the session's LiveSink: live samples arrive on the
// recorder thread and are posted to the I/O thread, where each WebSocket client gets those of its
// keys at most `rate_Hz` times a second through a bounded queue that loses its oldest messages
// when the client does not read (counted, and told to the client). A client can never block the
// session: nothing the console does waits on the recorder or the control thread.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "daemon/session/live_session.hpp"

namespace hilstation::daemon {

struct ConsoleOptions {
  std::string address = "127.0.0.1";
  std::uint16_t port = 8080;           // 0: any free port
  std::optional<std::string> token;    // every request must carry it (required off loopback)
  std::filesystem::path web_root;      // the page's files; empty: the API only
  double rate_Hz = 20.0;               // samples per second per key and client, at most
  std::size_t client_queue = 256;      // messages a client may have waiting
};

// True for 127.0.0.0/8, ::1 and "localhost".
[[nodiscard]] bool is_loopback_address(const std::string& address);

class ConsoleServer final : public LiveSink {
 public:
  ConsoleServer(LiveSession& session, ConsoleOptions options);
  ~ConsoleServer() override;  // closes every connection and joins the I/O thread
  ConsoleServer(const ConsoleServer&) = delete;
  ConsoleServer& operator=(const ConsoleServer&) = delete;

  // Binds and starts serving; what went wrong (the address taken, not an address) if it cannot.
  [[nodiscard]] std::optional<std::string> start();
  // After start(): http://ADDRESS:PORT/ with the port actually bound.
  [[nodiscard]] std::string url() const;

  void on_sample(double t_s, std::span<const double> values) override;
  void on_event(double t_s, std::string_view line) override;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hilstation::daemon
