#pragma once
// The settings of an emulated board and its radio, shared by the two places a board is emulated:
// the `hilstation emulate rwa|safe` process (command-line options) and the session's in-process
// board (`[emulator]` of the session file, read by daemon/config/emulator_keys). Plain values:
// the board side knows nothing of session files. docs/emulator.md describes each.

#include <cstdint>
#include <filesystem>

namespace hilstation::daemon {

// What every emulated board has: the radio between it and the host, its command watchdog.
struct RadioOptions {
  double latency_ms = 5.0;     // one-way radio latency, each direction
  double jitter_ms = 2.0;      // extra one-way latency, uniform in [0, jitter] per frame
  double loss = 0.0;           // probability a frame is lost, each direction
  double corrupt = 0.0;        // probability a byte gets a bit flipped, each direction
  double watchdog_ms = 250.0;  // no valid command for this long -> the board's safe state
  std::uint64_t seed = 1;      // noise, loss, corruption and jitter
};

// The wheel board adds its tachometer.
struct EmulatorOptions : RadioOptions {
  double tach_quantum_rad_s = 0.1;  // tachometer resolution (0: none)
  double tach_noise_rad_s = 0.05;   // tachometer Gaussian noise sigma (0: none)
  double tach_delay_ms = 0.0;       // tachometer measurement to report
  // Kt and Kb of every emulated wheel times this: a plant that is not the wheel the law models
  // (campaigns vary it; 1 is the datasheet wheel of Table 4.1).
  double motor_constant_scale = 1.0;
  // An ATmega2560 ELF of the wheel firmware run in simavr as the board (`emulate rwa
  // --firmware`, docs/firmware.md); empty: the C++ board. The firmware's rules and ADC replace
  // the watchdog and the tachometer quantum and delay above.
  std::filesystem::path firmware;
};

}  // namespace hilstation::daemon
