/* COBS (Cheshire & Baker 1999): removes every 0x00 from a packet so 0x00 only delimits frames. */
#ifndef HILSTATION_FIRMWARE_CORE_COBS_H
#define HILSTATION_FIRMWARE_CORE_COBS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Stuffed size of an n-byte packet at most: one code byte per started 254 bytes. */
#define FW_COBS_MAX_ENCODED(n) ((n) + (n) / 254u + 1u)

/* Stuffs n bytes into out (room for FW_COBS_MAX_ENCODED(n)); returns the stuffed size. */
size_t fw_cobs_encode(const uint8_t *in, size_t n, uint8_t *out);

/* Unstuffs n bytes into out (capacity cap). False on a zero byte, a code running past the end,
 * or a packet larger than cap; *out_n is then unspecified. */
bool fw_cobs_decode(const uint8_t *in, size_t n, uint8_t *out, size_t cap, size_t *out_n);

#ifdef __cplusplus
}
#endif

#endif
