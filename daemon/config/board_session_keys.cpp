#include "daemon/config/board_session_keys.hpp"

#include <string>

namespace hilstation::daemon {

void read_radio_options(TomlChecker& t, RadioOptions& e, double rate_Hz,
                        std::string_view watchdog_effect) {
  t.number("emulator", "latency_ms", e.latency_ms, 0.0, 5000.0, "ms");
  t.number("emulator", "jitter_ms", e.jitter_ms, 0.0, 5000.0, "ms");
  t.number("emulator", "loss", e.loss, 0.0, 1.0);
  t.number("emulator", "corrupt", e.corrupt, 0.0, 1.0);
  t.number("emulator", "watchdog_ms", e.watchdog_ms, 10.0, 60000.0, "ms");
  t.number("emulator", "seed", e.seed, 0, 4294967295.0);
  const double period_ms = 1000.0 / rate_Hz;
  t.check(e.watchdog_ms >= 2.0 * period_ms, "emulator", "watchdog_ms",
          "emulator.watchdog_ms = " + std::to_string(e.watchdog_ms) +
              " is shorter than two control periods (" + std::to_string(2.0 * period_ms) +
              " ms at loop.rate_hz): the board would " + std::string(watchdog_effect) +
              " between commands");
}

void read_output_options(TomlChecker& t, OutputOptions& o) {
  t.boolean("output", "telemetry", o.telemetry,
            "true or false: write telemetry.csv (summary.json, events.log and "
            "effective-config.toml are always written)");
  t.boolean("output", "figures", o.figures, "true or false: write the PNG figures");
}

void read_spin_margin(TomlChecker& t, int& spin_margin_us, double rate_Hz) {
  t.number("loop", "spin_margin_us", spin_margin_us, 0, 999999, "us");
  const double period_us = 1e6 / rate_Hz;
  t.check(spin_margin_us < period_us, "loop", "spin_margin_us",
          "loop.spin_margin_us = " + std::to_string(spin_margin_us) +
              " is not shorter than the control period (" + std::to_string(period_us) +
              " us at loop.rate_hz): the loop would spin through whole cycles");
}

void check_report_timeout(TomlChecker& t, double report_timeout_s, double rate_Hz) {
  const double period_ms = 1000.0 / rate_Hz;
  t.check(report_timeout_s * 1000.0 >= 3.0 * period_ms, "link", "report_timeout_s",
          "link.report_timeout_s must cover at least three control periods (" +
              std::to_string(3.0 * period_ms / 1000.0) + " s), or one lost report stops the session");
}

}  // namespace hilstation::daemon
