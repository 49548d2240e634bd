/* CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, no final XOR): docs/protocol.md. */
#ifndef HILSTATION_FIRMWARE_CORE_CRC16_H
#define HILSTATION_FIRMWARE_CORE_CRC16_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define FW_CRC16_INIT ((uint16_t)0xFFFFu)

/* Continues a running CRC over n more bytes (start from FW_CRC16_INIT). */
uint16_t fw_crc16_update(uint16_t crc, const uint8_t *data, size_t n);

#ifdef __cplusplus
}
#endif

#endif
