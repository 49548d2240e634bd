/* Streaming frame decoder with protocol::FrameDecoder's classification and counters (docs/protocol.md). */
#ifndef HILSTATION_FIRMWARE_CORE_DECODER_H
#define HILSTATION_FIRMWARE_CORE_DECODER_H

#include <stdint.h>

#include "firmware/core/messages.h"

#ifdef __cplusplus
extern "C" {
#endif

/* 32-bit counters: at 115200 Bd the fastest of them, bytes_discarded, wraps after 4 days. */
typedef struct {
  uint32_t frames;
  uint32_t crc_errors;
  uint32_t framing_errors;
  uint32_t oversize_frames;
  uint32_t non_finite;
  uint32_t version_mismatches;
  uint32_t bytes_discarded; /* every byte of every rejected frame, delimiters aside */
} fw_decoder_stats;

typedef struct {
  uint8_t buffer[FW_MAX_STUFFED_BYTES];
  uint8_t size;
  uint32_t overflow_bytes;
  uint8_t peer_version; /* of the last frame refused for its version (0: none yet) */
  fw_decoder_stats stats;
} fw_decoder;

void fw_decoder_init(fw_decoder *d);

/* Consumes one byte. FW_DECODE_FRAME with *frame filled when the byte completed a valid frame;
 * FW_DECODE_NEED_MORE while a frame is under way; otherwise why the frame just ended was refused.
 * *frame is scratch for the decoder unless FW_DECODE_FRAME is returned. */
fw_decode_status fw_decoder_push(fw_decoder *d, uint8_t byte, fw_frame *frame);

#ifdef __cplusplus
}
#endif

#endif
