#include "daemon/session/link_budget.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace hilstation::daemon {

void check_link_budget(const LinkBudget& b) {
  const double cycle_bytes = static_cast<double>(b.cycle_bytes);
  const double needed_B_s = b.rate_Hz * cycle_bytes + b.status_bytes_s;
  const double channel_B_s = b.baud_Bd / 10.0;
  const double allowed_B_s = b.max_utilisation * channel_B_s;
  if (needed_B_s <= allowed_B_s) return;
  char text[512];
  std::snprintf(text, sizeof text,
                "link budget exceeded: %.0f Hz x %.0f bytes per cycle (command + report) + "
                "%.0f B/s status = %.0f B/s, but %u Bd carries %.0f B/s and link.max_utilisation"
                " = %.2f allows %.0f B/s; lower loop.rate_hz to %.0f Hz or raise the baud rate",
                b.rate_Hz, cycle_bytes, b.status_bytes_s, needed_B_s, b.baud_Bd, channel_B_s,
                b.max_utilisation, allowed_B_s,
                std::floor((allowed_B_s - b.status_bytes_s) / cycle_bytes));
  throw std::runtime_error(text);
}

}  // namespace hilstation::daemon
