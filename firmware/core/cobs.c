/* COBS stuffing and unstuffing, the same acceptance rules as protocol/cobs.cpp. */
#include "firmware/core/cobs.h"

size_t fw_cobs_encode(const uint8_t *in, size_t n, uint8_t *out) {
  size_t code_index = 0;
  size_t write = 1;
  uint8_t code = 1;
  for (size_t i = 0; i < n; ++i) {
    if (in[i] == 0u) {
      out[code_index] = code;
      code_index = write++;
      code = 1;
      continue;
    }
    out[write++] = in[i];
    if (++code == 0xFFu) {
      out[code_index] = code;
      code_index = write++;
      code = 1;
    }
  }
  out[code_index] = code;
  return write;
}

bool fw_cobs_decode(const uint8_t *in, size_t n, uint8_t *out, size_t cap, size_t *out_n) {
  size_t read = 0;
  size_t write = 0;
  while (read < n) {
    const uint8_t code = in[read++];
    if (code == 0u) return false;
    const size_t run = (size_t)code - 1u;
    if (run > n - read || run > cap - write) return false;
    for (size_t i = 0; i < run; ++i) {
      if (in[read] == 0u) return false;
      out[write++] = in[read++];
    }
    /* A code below 0xFF stands for a zero, except after the last block. */
    if (code != 0xFFu && read < n) {
      if (write >= cap) return false;
      out[write++] = 0u;
    }
  }
  *out_n = write;
  return true;
}
