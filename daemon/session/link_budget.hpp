#pragma once
// Link budget (design.md §5): bytes per second a session's board traffic needs against the share
// of the radio's baud rate it may use. A configuration that exceeds it is refused before anything
// starts, with the numbers and the rate that would fit.

#include <cstddef>
#include <cstdint>

namespace hilstation::daemon {

struct LinkBudget {
  double rate_Hz = 50.0;             // control cycles per second
  std::size_t cycle_bytes = 0;       // wire bytes of one command and one report
  double status_bytes_s = 19.0;      // board_status at 1 Hz
  std::uint32_t baud_Bd = 57600;     // 8N1: 10 bits a byte; a half-duplex radio carries both ways
  double max_utilisation = 0.6;      // share of the channel the traffic may use
};

// Throws std::runtime_error when the traffic exceeds the allowed share, saying by how much and
// which loop.rate_hz would fit.
void check_link_budget(const LinkBudget& budget);

}  // namespace hilstation::daemon
