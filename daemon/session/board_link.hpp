#pragma once
// The I/O side of a board behind a link, as every HIL session port holds it: the transport the
// link spec names (serial, pty, tcp, ...), the framing on top of it and the Asio I/O thread
// that runs both, from construction to shutdown(). The board client (wheels, valves) is built
// on framed() and owned by the caller, whose destructor must call shutdown() first: the I/O
// thread calls into the client.

#include <chrono>
#include <memory>
#include <thread>

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <spdlog/logger.h>

#include "drivers/framed_link.hpp"
#include "drivers/link_config.hpp"
#include "drivers/transport.hpp"

namespace hilstation::daemon {

class BoardLink {
 public:
  // Throws std::runtime_error when the transport cannot be opened (message names the device).
  BoardLink(const drivers::LinkConfig& link, spdlog::logger& logger);
  ~BoardLink() { shutdown(); }
  BoardLink(const BoardLink&) = delete;
  BoardLink& operator=(const BoardLink&) = delete;

  [[nodiscard]] drivers::FramedLink& framed() noexcept { return framed_; }
  [[nodiscard]] drivers::LinkStats stats() const noexcept { return framed_.stats(); }
  // Waits up to `limit` for the transport to put its queued bytes on the wire (the last frame
  // of a safe stop must leave before the port closes).
  void drain_tx(std::chrono::milliseconds limit);
  // Closes the transport and joins the I/O thread. Idempotent.
  void shutdown();

 private:
  boost::asio::io_context io_;
  boost::asio::executor_work_guard<boost::asio::io_context::executor_type> work_;
  std::unique_ptr<drivers::Transport> transport_;
  drivers::FramedLink framed_;
  std::thread io_thread_;
};

}  // namespace hilstation::daemon
