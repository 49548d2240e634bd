/* Protocol v1 message set and frame encoding (docs/protocol.md), as C structs packed field by field. */
#ifndef HILSTATION_FIRMWARE_CORE_MESSAGES_H
#define HILSTATION_FIRMWARE_CORE_MESSAGES_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "firmware/core/cobs.h"

#ifdef __cplusplus
extern "C" {
#endif

#define FW_PROTOCOL_VERSION 1u
#define FW_MAX_WHEELS 4u
#define FW_VALVE_COUNT 8u
#define FW_HOST_BOARD_ID 0u
#define FW_BROADCAST_BOARD_ID 255u

#define FW_HEADER_BYTES 5u
#define FW_CRC_BYTES 2u
#define FW_MAX_PAYLOAD_BYTES (2u + 1u + FW_MAX_WHEELS * 5u)
#define FW_MAX_PACKET_BYTES (FW_HEADER_BYTES + FW_MAX_PAYLOAD_BYTES + FW_CRC_BYTES)
#define FW_MAX_STUFFED_BYTES FW_COBS_MAX_ENCODED(FW_MAX_PACKET_BYTES)
#define FW_MAX_WIRE_BYTES (FW_MAX_STUFFED_BYTES + 2u)

typedef enum {
  FW_MSG_HELLO = 0x01,
  FW_MSG_HEARTBEAT = 0x02,
  FW_MSG_ARM = 0x03,
  FW_MSG_BOARD_STATUS = 0x04,
  FW_MSG_WHEEL_VOLTAGE = 0x10,
  FW_MSG_WHEEL_SPEED = 0x11,
  FW_MSG_VALVE_COMMAND = 0x20,
  FW_MSG_VALVE_REPORT = 0x21
} fw_msg_type;

typedef enum { FW_KIND_HOST = 0, FW_KIND_WHEEL_BOARD = 1, FW_KIND_VALVE_BOARD = 2 } fw_board_kind;

/* board_status.flags */
#define FW_BOARD_ARMED 0x01u
#define FW_BOARD_WATCHDOG_ACTIVE 0x02u
#define FW_BOARD_FAULT 0x04u
/* wheel_speed.status[i] */
#define FW_WHEEL_ZEROED 0x01u
#define FW_WHEEL_VOLTAGE_LIMITED 0x02u
#define FW_WHEEL_SPEED_LIMITED 0x04u
#define FW_WHEEL_FAILED 0x08u
/* valve_report.status */
#define FW_VALVE_CLOSED_SAFE 0x01u
#define FW_VALVE_INTERLOCK 0x02u
#define FW_VALVE_FAULT 0x04u

typedef struct {
  uint8_t board_kind; /* fw_board_kind */
  uint8_t channel_count;
  uint8_t firmware_version[3]; /* major, minor, patch */
} fw_hello;

typedef struct {
  uint8_t flags;
  uint16_t watchdog_trips;
  uint16_t crc_errors;
  uint32_t frames_rx;
} fw_board_status;

typedef struct {
  uint8_t wheel_count;
  float voltage_V[FW_MAX_WHEELS];
} fw_wheel_voltage;

typedef struct {
  uint16_t ack_seq;
  uint8_t wheel_count;
  float speed_rad_s[FW_MAX_WHEELS];
  uint8_t status[FW_MAX_WHEELS];
} fw_wheel_speed;

typedef struct {
  uint16_t ack_seq;
  uint8_t applied_mask;
  uint8_t status;
} fw_valve_report;

typedef struct {
  uint8_t type; /* fw_msg_type: selects the member of u */
  uint8_t board_id;
  uint16_t seq;
  union {
    fw_hello hello;
    uint32_t heartbeat_uptime_ms;
    bool arm;
    fw_board_status board_status;
    fw_wheel_voltage wheel_voltage;
    fw_wheel_speed wheel_speed;
    uint8_t valve_open_mask;
    fw_valve_report valve_report;
  } u;
} fw_frame;

/* Parse results, the status vocabulary of protocol::DecodeStatus. */
typedef enum {
  FW_DECODE_FRAME,
  FW_DECODE_NEED_MORE,
  FW_DECODE_BAD_LENGTH,
  FW_DECODE_BAD_CRC,
  FW_DECODE_BAD_FORMAT,
  FW_DECODE_NON_FINITE,
  FW_DECODE_VERSION_MISMATCH
} fw_decode_status;

/* Writes the wire frame (0x00, COBS(packet), 0x00) into out, room for FW_MAX_WIRE_BYTES; returns
 * its size, or 0 for a frame that must not go on the wire (wheel count outside 1..4, a non-finite
 * float, an unknown type). */
size_t fw_encode_frame(const fw_frame *frame, uint8_t *out);

/* Parses one unstuffed packet (header, payload, CRC) of n bytes into *frame. *version_seen gets
 * the version byte once the CRC matched. */
fw_decode_status fw_parse_packet(const uint8_t *packet, size_t n, fw_frame *frame,
                                 uint8_t *version_seen);

#ifdef __cplusplus
}
#endif

#endif
