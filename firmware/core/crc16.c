/* CRC-16/CCITT-FALSE a byte at a time: avr-libc's hand-written step on an AVR, elsewhere C. */
#include "firmware/core/crc16.h"

#if defined(__AVR__)
/* _crc_xmodem_update is the same register step (poly 0x1021, no reflection; XMODEM differs only
 * in its initial value): ~20 cycles a byte against ~65 for the C below, a third of a frame's
 * handling on the ATmega2560 (docs/firmware.md "Timing"). The simavr tests check it. */
#include <util/crc16.h>
#define CRC_STEP(crc, byte) _crc_xmodem_update((crc), (byte))
#else
/* The polynomial x^16 + x^12 + x^5 + 1 folded into three shifts: no 512-byte table. */
static uint16_t crc_step(uint16_t crc, uint8_t byte) {
  uint16_t x = (uint16_t)((crc >> 8) ^ byte);
  x = (uint16_t)(x ^ (x >> 4));
  return (uint16_t)((uint16_t)(crc << 8) ^ (uint16_t)(x << 12) ^ (uint16_t)(x << 5) ^ x);
}
#define CRC_STEP(crc, byte) crc_step((crc), (byte))
#endif

uint16_t fw_crc16_update(uint16_t crc, const uint8_t *data, size_t n) {
  for (size_t i = 0; i < n; ++i) crc = CRC_STEP(crc, data[i]);
  return crc;
}
