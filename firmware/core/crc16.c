/* CRC-16/CCITT-FALSE bit by bit: no 512-byte table, which would be a sixteenth of an AVR's RAM. */
#include "firmware/core/crc16.h"

#include <stdbool.h>

uint16_t fw_crc16_update(uint16_t crc, const uint8_t *data, size_t n) {
  for (size_t i = 0; i < n; ++i) {
    crc = (uint16_t)(crc ^ (uint16_t)((uint16_t)data[i] << 8));
    for (uint8_t bit = 0; bit < 8u; ++bit) {
      const bool top = (crc & 0x8000u) != 0u;
      crc = (uint16_t)(crc << 1);
      if (top) crc = (uint16_t)(crc ^ 0x1021u);
    }
  }
  return crc;
}
