#pragma once
// The daemon side of an emulator's pty in the e2e tests: the drivers' TtyTransport and
// FramedLink on their own I/O thread, frames to one board id, received frames to a handler.

#include <gtest/gtest.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <utility>

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <spdlog/logger.h>
#include <spdlog/sinks/null_sink.h>

#include "drivers/framed_link.hpp"
#include "drivers/tty_transport.hpp"

namespace hilstation::test {

class PtyHost {
 public:
  using FrameHandler = std::function<void(const protocol::Frame&)>;

  // on_frame runs on the I/O thread; empty: received frames are dropped.
  PtyHost(const std::string& pty_path, std::uint8_t board_id, FrameHandler on_frame = {})
      : board_id_(board_id),
        logger_("e2e", std::make_shared<spdlog::sinks::null_sink_mt>()),
        transport_(io_, logger_),
        link_(transport_, logger_) {
    transport_.open(drivers::PtyLink{.path = pty_path});
    link_.set_frame_handler([handler = std::move(on_frame)](const protocol::Frame& f) {
      if (handler) handler(f);
    });
    link_.set_error_handler([](const drivers::TransportError&) {});
    link_.start();
    thread_ = std::thread([this] { io_.run(); });
  }
  PtyHost(const PtyHost&) = delete;
  PtyHost& operator=(const PtyHost&) = delete;
  ~PtyHost() { close(); }

  // Sends one frame with the next sequence number and returns that number.
  std::uint16_t send(protocol::Message message) {
    const std::uint16_t seq = seq_++;
    EXPECT_EQ(link_.send(protocol::Frame{.board_id = board_id_, .seq = seq, .message = std::move(message)}),
              drivers::SendStatus::Ok);
    return seq;
  }
  void close() {
    transport_.close();
    guard_.reset();
    io_.stop();
    if (thread_.joinable()) thread_.join();
  }

 private:
  std::uint8_t board_id_;
  boost::asio::io_context io_;
  boost::asio::executor_work_guard<boost::asio::io_context::executor_type> guard_ =
      boost::asio::make_work_guard(io_);
  spdlog::logger logger_;
  drivers::TtyTransport transport_;
  drivers::FramedLink link_;
  std::thread thread_;
  std::uint16_t seq_ = 0;
};

}  // namespace hilstation::test
