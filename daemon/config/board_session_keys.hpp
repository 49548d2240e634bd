#pragma once
// The keys every board session file has (RWA and SAFE): [output] what the run directory holds, [loop] rate, overrun policy, real-time
// priority and spin margin, [link] device, baud, board id and timeouts, and [emulator] the radio
// and the command watchdog of the emulated board (daemon/emulator/radio_options.hpp).

#include <string>
#include <string_view>

#include "daemon/config/output_options.hpp"
#include "daemon/config/toml_checker.hpp"
#include "daemon/core/scheduler.hpp"
#include "daemon/emulator/radio_options.hpp"

namespace hilstation::daemon {

// Reads loop.spin_margin_us (a whole number of µs, 0 up to 1 s) and refuses one that is not
// shorter than the control period at `rate_Hz`: the thread would spin through whole cycles.
void read_spin_margin(TomlChecker& t, int& spin_margin_us, double rate_Hz);

// [loop], [link] and [console] into the fields of the same names of an RwaConfig or SafeConfig
// (rate_Hz up to max_rate_Hz, overrun, realtime_priority, spin_margin_us, link, baud_Bd,
// board_id, report_timeout_s, handshake_timeout_s, console_rate_Hz).
template <class Config>
void read_loop_and_link(TomlChecker& t, Config& c, double max_rate_Hz) {
  t.number("loop", "rate_hz", c.rate_Hz, 1.0, max_rate_Hz, "Hz");
  t.choice<OverrunPolicy>("loop", "overrun", c.overrun,
                          {{"skip_missed", OverrunPolicy::SkipMissed},
                           {"catch_up", OverrunPolicy::CatchUp}});
  t.number("loop", "realtime_priority", c.realtime_priority, 0, 99);
  read_spin_margin(t, c.spin_margin_us, c.rate_Hz);
  t.string("link", "device", c.link,
           "\"emulate\", serial:DEVICE:BAUD, pty:PATH or tcp:HOST:PORT (docs/drivers.md)");
  t.number("link", "baud", c.baud_Bd, 1200, 4000000, "Bd");
  t.number("link", "board_id", c.board_id, 1, 254);
  t.number("link", "report_timeout_s", c.report_timeout_s, 0.01, 60.0, "s");
  t.number("link", "handshake_timeout_s", c.handshake_timeout_s, 0.1, 60.0, "s");
  t.number("console", "rate_hz", c.console_rate_Hz, 0.1, 1000.0, "Hz");
}

// Refuses a report timeout shorter than three control periods (one lost report would stop the
// session). Call after the whole file is read.
void check_report_timeout(TomlChecker& t, double report_timeout_s, double rate_Hz);

// [output] telemetry and figures (daemon/config/output_options.hpp).
void read_output_options(TomlChecker& t, OutputOptions& o);

// Reads the `[emulator]` keys every emulated board has (radio, watchdog, seed) and refuses a
// watchdog shorter than two control periods at `rate_Hz`; `watchdog_effect` ends that message
// with what the board would do between commands ("zero the wheels").
void read_radio_options(TomlChecker& t, RadioOptions& e, double rate_Hz,
                        std::string_view watchdog_effect);

}  // namespace hilstation::daemon
