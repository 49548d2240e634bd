/* Deframing on 0x00 delimiters: the same buffer bound and counters as protocol/frame_decoder.cpp. */
#include "firmware/core/decoder.h"

#include "firmware/core/cobs.h"

void fw_decoder_init(fw_decoder *d) {
  d->size = 0;
  d->overflow_bytes = 0;
  d->peer_version = 0;
  d->stats = (fw_decoder_stats){0};
}

static void count(fw_decoder *d, fw_decode_status status, uint8_t version_seen) {
  switch (status) {
    case FW_DECODE_BAD_CRC: ++d->stats.crc_errors; break;
    case FW_DECODE_NON_FINITE: ++d->stats.non_finite; break;
    case FW_DECODE_VERSION_MISMATCH:
      ++d->stats.version_mismatches;
      d->peer_version = version_seen;
      break;
    default: ++d->stats.framing_errors; break;
  }
}

fw_decode_status fw_decoder_push(fw_decoder *d, uint8_t byte, fw_frame *frame) {
  if (byte != 0u) {
    if (d->size < sizeof d->buffer) {
      d->buffer[d->size++] = byte;
    } else {
      ++d->overflow_bytes;
    }
    return FW_DECODE_NEED_MORE;
  }
  /* Delimiter: an empty body is the gap between two frames, not an error. */
  if (d->size == 0u) return FW_DECODE_NEED_MORE;
  const uint8_t body = d->size;
  d->size = 0;
  if (d->overflow_bytes > 0u) {
    d->stats.bytes_discarded += body + d->overflow_bytes;
    d->overflow_bytes = 0;
    ++d->stats.oversize_frames;
    return FW_DECODE_BAD_LENGTH;
  }
  uint8_t packet[FW_MAX_PACKET_BYTES];
  size_t packet_size = 0;
  uint8_t version_seen = 0;
  fw_decode_status status = FW_DECODE_BAD_FORMAT;
  if (fw_cobs_decode(d->buffer, body, packet, sizeof packet, &packet_size)) {
    status = fw_parse_packet(packet, packet_size, frame, &version_seen);
  }
  if (status == FW_DECODE_FRAME) {
    ++d->stats.frames;
    return status;
  }
  d->stats.bytes_discarded += body;
  count(d, status, version_seen);
  return status;
}
