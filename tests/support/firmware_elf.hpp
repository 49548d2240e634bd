#pragma once
// The ATmega2560 wheel firmware the build made (target firmware_avr, scripts/build-firmware.sh),
// or empty where avr-gcc is missing and nothing was built: the firmware tests then skip.

#include <string>

namespace hilstation::test {

inline std::string wheel_firmware_elf() {
#ifdef HILSTATION_FIRMWARE_AVR_DIR
  return HILSTATION_FIRMWARE_AVR_DIR "/wheel_board.elf";
#else
  return {};
#endif
}

}  // namespace hilstation::test
