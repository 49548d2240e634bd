#pragma once
// The daemon side of an emulator's pty in the e2e tests: the drivers' TtyTransport and
// FramedLink on their own I/O thread, as a session holds them. PtyHost sends raw frames to one
// board id; a board client (ValveBoardClient, WheelBoardClient) can sit on PtyLink instead.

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

// Opens the pty; the I/O thread runs from start(), so install the link's handlers before it.
// Whoever installed handlers that capture an object must close() before that object goes.
class PtyLink {
 public:
  explicit PtyLink(const std::string& pty_path)
      : logger_("e2e", std::make_shared<spdlog::sinks::null_sink_mt>()),
        transport_(io_, logger_),
        link_(transport_, logger_) {
    transport_.open(drivers::PtyLink{.path = pty_path});
    link_.set_error_handler([](const drivers::TransportError&) {});
  }
  PtyLink(const PtyLink&) = delete;
  PtyLink& operator=(const PtyLink&) = delete;
  ~PtyLink() { close(); }

  drivers::FramedLink& link() noexcept { return link_; }
  spdlog::logger& logger() noexcept { return logger_; }
  void start() {
    link_.start();
    thread_ = std::thread([this] { io_.run(); });
  }
  void close() {
    transport_.close();
    guard_.reset();
    io_.stop();
    if (thread_.joinable()) thread_.join();
  }

 private:
  boost::asio::io_context io_;
  boost::asio::executor_work_guard<boost::asio::io_context::executor_type> guard_ =
      boost::asio::make_work_guard(io_);
  spdlog::logger logger_;
  drivers::TtyTransport transport_;
  drivers::FramedLink link_;
  std::thread thread_;
};

class PtyHost {
 public:
  using FrameHandler = std::function<void(const protocol::Frame&)>;

  // on_frame runs on the I/O thread; empty: received frames are dropped.
  PtyHost(const std::string& pty_path, std::uint8_t board_id, FrameHandler on_frame = {})
      : board_id_(board_id), pty_(pty_path) {
    pty_.link().set_frame_handler([handler = std::move(on_frame)](const protocol::Frame& f) {
      if (handler) handler(f);
    });
    pty_.start();
  }

  // Sends one frame with the next sequence number and returns that number.
  std::uint16_t send(protocol::Message message) {
    const std::uint16_t seq = seq_++;
    EXPECT_EQ(pty_.link().send(protocol::Frame{.board_id = board_id_, .seq = seq,
                                               .message = std::move(message)}),
              drivers::SendStatus::Ok);
    return seq;
  }
  void close() { pty_.close(); }

 private:
  std::uint8_t board_id_;
  PtyLink pty_;
  std::uint16_t seq_ = 0;
};

}  // namespace hilstation::test
