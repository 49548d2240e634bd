#pragma once
// The `[emulator]` keys every session file has: the radio and the command watchdog of the
// emulated board (daemon/emulator/radio_options.hpp), checked like every other key.

#include <string_view>

#include "daemon/config/toml_checker.hpp"
#include "daemon/emulator/radio_options.hpp"

namespace hilstation::daemon {

// Reads the `[emulator]` keys every emulated board has (radio, watchdog, seed) and refuses a
// watchdog shorter than two control periods at `rate_Hz`; `watchdog_effect` ends that message
// with what the board would do between commands ("zero the wheels").
void read_radio_options(TomlChecker& t, RadioOptions& e, double rate_Hz,
                        std::string_view watchdog_effect);

}  // namespace hilstation::daemon
