#include "daemon/session/board_link.hpp"

#include "drivers/transport_factory.hpp"

namespace hilstation::daemon {

BoardLink::BoardLink(const drivers::LinkConfig& link, spdlog::logger& logger)
    : work_(io_.get_executor()),
      transport_(drivers::open_transport(link, io_, logger)),
      framed_(*transport_, logger) {
  io_thread_ = std::thread([this] { io_.run(); });
}

void BoardLink::drain_tx(std::chrono::milliseconds limit) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (transport_->tx_pending_bytes() > 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

void BoardLink::shutdown() {
  if (!io_thread_.joinable()) return;
  transport_->close();
  work_.reset();
  io_.stop();
  io_thread_.join();
}

}  // namespace hilstation::daemon
