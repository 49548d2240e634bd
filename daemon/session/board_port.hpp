#pragma once
// What a session's control cycle needs from its board (the wheel board of RWA, the valve board of
// SAFE), one interface for both set-ups:
//   LinkBoardPort     the board behind a link: a HIL board, or the emulator process on a pty;
//   in process        the emulator's board stepped frame by frame on the session's manual clock
//                     (`hilstation simulate`, daemon/session/in_process_board.hpp).
// The cycle calls command() and latest() from the control thread (never blocking), the session
// calls safe_stop() once after the loop.

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>

#include <spdlog/logger.h>

#include "daemon/session/board_link.hpp"
#include "drivers/board_client.hpp"
#include "drivers/latest_value.hpp"
#include "drivers/link_config.hpp"
#include "drivers/link_stats.hpp"
#include "timing/clock.hpp"

namespace hilstation::daemon {

template <class Command, class Report>
class BoardPort {
 public:
  BoardPort() = default;
  BoardPort(const BoardPort&) = delete;
  BoardPort& operator=(const BoardPort&) = delete;
  virtual ~BoardPort() = default;

  virtual void command(const Command& command, timing::TimePoint now) noexcept = 0;
  // The newest report with its generation (a fresh one has a new generation).
  virtual std::optional<drivers::Versioned<Report>> latest(timing::TimePoint now) noexcept = 0;
  // Sequence number of the newest command sent (a report's ack_seq names the one it answers).
  [[nodiscard]] virtual std::uint16_t last_command_seq() const noexcept = 0;
  [[nodiscard]] virtual drivers::LinkStats link_stats() const noexcept = 0;
  [[nodiscard]] virtual bool failed() const noexcept = 0;
  [[nodiscard]] virtual std::string failure() const = 0;
  // Every output safe (0 V, all valves closed), then disarmed; acknowledged by the board or not
  // (then its watchdog takes over).
  virtual drivers::DeactivateResult safe_stop() = 0;
};

// The board behind a link: BoardLink (transport, framing, I/O thread) and the board client on
// it (drivers::WheelBoardClient, drivers::ValveBoardClient).
template <class Client>
class LinkBoardPort final : public BoardPort<typename Client::Command, typename Client::Report> {
 public:
  // Opens the link, exchanges hello and arms within `handshake`; throws std::runtime_error
  // naming the cause. `client_args` follow the client's link and clock (board id, channels).
  template <class... ClientArgs>
  LinkBoardPort(const drivers::LinkConfig& link, timing::Clock& clock,
                std::chrono::milliseconds handshake, spdlog::logger& logger,
                ClientArgs&&... client_args)
      : link_(link, logger),
        client_(link_.framed(), clock, std::forward<ClientArgs>(client_args)..., logger) {
    try {
      (void)client_.configure(handshake);
      client_.activate(handshake);
    } catch (...) {
      link_.shutdown();
      throw;
    }
  }
  // An exception between arming and safe_stop() still makes the outputs safe and disarms; then
  // the I/O thread, which calls into client_, stops.
  ~LinkBoardPort() override {
    if (client_.state() == drivers::BoardState::Active) (void)safe_stop();
    link_.shutdown();
  }

  void command(const typename Client::Command& command, timing::TimePoint) noexcept override {
    (void)client_.command(command);
  }
  std::optional<drivers::Versioned<typename Client::Report>> latest(
      timing::TimePoint) noexcept override {
    return client_.latest_report();
  }
  std::uint16_t last_command_seq() const noexcept override { return client_.last_command_seq(); }
  drivers::LinkStats link_stats() const noexcept override { return link_.stats(); }
  bool failed() const noexcept override { return client_.link_failed(); }
  std::string failure() const override { return client_.link_error(); }
  drivers::DeactivateResult safe_stop() override {
    const auto result = client_.deactivate(std::chrono::milliseconds(1000));
    link_.drain_tx(std::chrono::milliseconds(200));  // the disarm frame leaves before the close
    return result;
  }

 private:
  BoardLink link_;
  Client client_;
};

}  // namespace hilstation::daemon
