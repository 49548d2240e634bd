/* Little-endian field packing; floats travel as their IEEE-754 binary32 bit pattern. */
#ifndef HILSTATION_FIRMWARE_CORE_PACK_H
#define HILSTATION_FIRMWARE_CORE_PACK_H

#include <stdbool.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Physical values are float (binary32, as on the wire) everywhere in the core: avr-gcc and
 * XC16 make double 32-bit by default, a host makes it 64-bit, and no port depends on either. */
void fw_put_u16(uint8_t *p, uint16_t v);
void fw_put_u32(uint8_t *p, uint32_t v);
void fw_put_f32(uint8_t *p, float v);
uint16_t fw_get_u16(const uint8_t *p);
uint32_t fw_get_u32(const uint8_t *p);
float fw_get_f32(const uint8_t *p);

/* Neither NaN nor +-Inf, decided on the bit pattern (no libm on a freestanding target). */
bool fw_f32_is_finite(float v);

#ifdef __cplusplus
}
#endif

#endif
