#pragma once
// The ATmega2560 firmware the build made (target firmware_avr, scripts/build-firmware.sh), or
// empty where avr-gcc is missing and nothing was built: the firmware tests then skip.

#include <string>

namespace hilstation::test {

// `board`: "wheel_board" or "valve_board".
inline std::string firmware_elf(const std::string& board) {
#ifdef HILSTATION_FIRMWARE_AVR_DIR
  return std::string(HILSTATION_FIRMWARE_AVR_DIR) + "/" + board + ".elf";
#else
  (void)board;
  return {};
#endif
}

inline std::string wheel_firmware_elf() { return firmware_elf("wheel_board"); }

}  // namespace hilstation::test
