/* Little-endian packing through shifts, never through the target's byte order or struct layout. */
#include "firmware/core/pack.h"

_Static_assert(sizeof(float) == 4, "the wire carries IEEE-754 binary32");

/* C11 allows reading a union member other than the one last written (6.5.2.3 footnote 95). */
typedef union {
  float f;
  uint32_t u;
} fw_f32_bits;

void fw_put_u16(uint8_t *p, uint16_t v) {
  p[0] = (uint8_t)(v & 0xFFu);
  p[1] = (uint8_t)(v >> 8);
}

void fw_put_u32(uint8_t *p, uint32_t v) {
  fw_put_u16(p, (uint16_t)(v & 0xFFFFu));
  fw_put_u16(p + 2, (uint16_t)(v >> 16));
}

void fw_put_f32(uint8_t *p, float v) {
  fw_f32_bits bits;
  bits.f = v;
  fw_put_u32(p, bits.u);
}

/* The byte is widened to uint16_t before the shift: with a 16-bit int, 0xFF << 8 overflows. */
uint16_t fw_get_u16(const uint8_t *p) {
  return (uint16_t)((uint16_t)p[0] | (uint16_t)((uint16_t)p[1] << 8));
}

uint32_t fw_get_u32(const uint8_t *p) {
  return (uint32_t)fw_get_u16(p) | ((uint32_t)fw_get_u16(p + 2) << 16);
}

float fw_get_f32(const uint8_t *p) {
  fw_f32_bits bits;
  bits.u = fw_get_u32(p);
  return bits.f;
}

bool fw_f32_is_finite(float v) {
  fw_f32_bits bits;
  bits.f = v;
  return (bits.u & 0x7F800000ul) != 0x7F800000ul;
}
