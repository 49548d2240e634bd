/* Packet layout of each message, both ways, with the field checks of protocol/frame_decoder.cpp. */
#include "firmware/core/messages.h"

#include "firmware/core/crc16.h"
#include "firmware/core/pack.h"

static bool valid_wheel_count(uint8_t count) { return count >= 1u && count <= FW_MAX_WHEELS; }

static bool all_finite(const float *values, uint8_t count) {
  for (uint8_t i = 0; i < count; ++i) {
    if (!fw_f32_is_finite(values[i])) return false;
  }
  return true;
}

/* Writes the payload at p; returns its size, or -1 when the frame must not be sent. */
static int write_payload(const fw_frame *f, uint8_t *p) {
  switch (f->type) {
    case FW_MSG_HELLO:
      p[0] = f->u.hello.board_kind;
      p[1] = f->u.hello.channel_count;
      for (uint8_t i = 0; i < 3u; ++i) p[2u + i] = f->u.hello.firmware_version[i];
      return 5;
    case FW_MSG_HEARTBEAT:
      fw_put_u32(p, f->u.heartbeat_uptime_ms);
      return 4;
    case FW_MSG_ARM:
      p[0] = f->u.arm ? 1u : 0u;
      return 1;
    case FW_MSG_BOARD_STATUS:
      p[0] = f->u.board_status.flags;
      fw_put_u16(p + 1, f->u.board_status.watchdog_trips);
      fw_put_u16(p + 3, f->u.board_status.crc_errors);
      fw_put_u32(p + 5, f->u.board_status.frames_rx);
      return 9;
    case FW_MSG_WHEEL_VOLTAGE: {
      const fw_wheel_voltage *m = &f->u.wheel_voltage;
      if (!valid_wheel_count(m->wheel_count) || !all_finite(m->voltage_V, m->wheel_count)) {
        return -1;
      }
      p[0] = m->wheel_count;
      for (uint8_t i = 0; i < m->wheel_count; ++i) fw_put_f32(p + 1u + 4u * i, m->voltage_V[i]);
      return 1 + 4 * (int)m->wheel_count;
    }
    case FW_MSG_WHEEL_SPEED: {
      const fw_wheel_speed *m = &f->u.wheel_speed;
      if (!valid_wheel_count(m->wheel_count) || !all_finite(m->speed_rad_s, m->wheel_count)) {
        return -1;
      }
      fw_put_u16(p, m->ack_seq);
      p[2] = m->wheel_count;
      for (uint8_t i = 0; i < m->wheel_count; ++i) {
        fw_put_f32(p + 3u + 4u * i, m->speed_rad_s[i]);
        p[3u + 4u * m->wheel_count + i] = m->status[i];
      }
      return 3 + 5 * (int)m->wheel_count;
    }
    case FW_MSG_VALVE_COMMAND:
      p[0] = f->u.valve_open_mask;
      return 1;
    case FW_MSG_VALVE_REPORT:
      fw_put_u16(p, f->u.valve_report.ack_seq);
      p[2] = f->u.valve_report.applied_mask;
      p[3] = f->u.valve_report.status;
      return 4;
    default:
      return -1;
  }
}

size_t fw_encode_frame(const fw_frame *frame, uint8_t *out) {
  uint8_t packet[FW_MAX_PACKET_BYTES];
  packet[0] = FW_PROTOCOL_VERSION;
  packet[1] = frame->type;
  packet[2] = frame->board_id;
  fw_put_u16(packet + 3, frame->seq);
  const int payload = write_payload(frame, packet + FW_HEADER_BYTES);
  if (payload < 0) return 0;
  const size_t body = FW_HEADER_BYTES + (size_t)payload;
  fw_put_u16(packet + body, fw_crc16_update(FW_CRC16_INIT, packet, body));
  out[0] = 0u;
  const size_t stuffed = fw_cobs_encode(packet, body + FW_CRC_BYTES, out + 1);
  out[1u + stuffed] = 0u;
  return stuffed + 2u;
}

/* Payload size a message type must have (wheel messages: given the count); 0 for an unknown type. */
static size_t payload_size(uint8_t type, uint8_t wheel_count) {
  switch (type) {
    case FW_MSG_HELLO: return 5u;
    case FW_MSG_HEARTBEAT: return 4u;
    case FW_MSG_ARM: return 1u;
    case FW_MSG_BOARD_STATUS: return 9u;
    case FW_MSG_WHEEL_VOLTAGE: return 1u + 4u * (size_t)wheel_count;
    case FW_MSG_WHEEL_SPEED: return 3u + 5u * (size_t)wheel_count;
    case FW_MSG_VALVE_COMMAND: return 1u;
    case FW_MSG_VALVE_REPORT: return 4u;
    default: return 0u;
  }
}

static fw_decode_status parse_payload(const uint8_t *p, size_t n, fw_frame *f) {
  const uint8_t type = f->type;
  const bool wheel = type == FW_MSG_WHEEL_VOLTAGE || type == FW_MSG_WHEEL_SPEED;
  uint8_t count = 0;
  if (wheel) {
    const size_t count_at = type == FW_MSG_WHEEL_VOLTAGE ? 0u : 2u;
    if (n <= count_at) return FW_DECODE_BAD_FORMAT;
    count = p[count_at];
    if (!valid_wheel_count(count)) return FW_DECODE_BAD_FORMAT;
  }
  const size_t expected = payload_size(type, count);
  if (expected == 0u || n != expected) return FW_DECODE_BAD_FORMAT;
  switch (type) {
    case FW_MSG_HELLO:
      if (p[0] > (uint8_t)FW_KIND_VALVE_BOARD) return FW_DECODE_BAD_FORMAT;
      f->u.hello.board_kind = p[0];
      f->u.hello.channel_count = p[1];
      for (uint8_t i = 0; i < 3u; ++i) f->u.hello.firmware_version[i] = p[2u + i];
      return FW_DECODE_FRAME;
    case FW_MSG_HEARTBEAT:
      f->u.heartbeat_uptime_ms = fw_get_u32(p);
      return FW_DECODE_FRAME;
    case FW_MSG_ARM:
      if (p[0] > 1u) return FW_DECODE_BAD_FORMAT;
      f->u.arm = p[0] == 1u;
      return FW_DECODE_FRAME;
    case FW_MSG_BOARD_STATUS:
      f->u.board_status.flags = p[0];
      f->u.board_status.watchdog_trips = fw_get_u16(p + 1);
      f->u.board_status.crc_errors = fw_get_u16(p + 3);
      f->u.board_status.frames_rx = fw_get_u32(p + 5);
      return FW_DECODE_FRAME;
    case FW_MSG_WHEEL_VOLTAGE: {
      fw_wheel_voltage *m = &f->u.wheel_voltage;
      m->wheel_count = count;
      for (uint8_t i = 0; i < FW_MAX_WHEELS; ++i) {
        m->voltage_V[i] = i < count ? fw_get_f32(p + 1u + 4u * i) : 0.0f;
      }
      return all_finite(m->voltage_V, count) ? FW_DECODE_FRAME : FW_DECODE_NON_FINITE;
    }
    case FW_MSG_WHEEL_SPEED: {
      fw_wheel_speed *m = &f->u.wheel_speed;
      m->ack_seq = fw_get_u16(p);
      m->wheel_count = count;
      for (uint8_t i = 0; i < FW_MAX_WHEELS; ++i) {
        m->speed_rad_s[i] = i < count ? fw_get_f32(p + 3u + 4u * i) : 0.0f;
        m->status[i] = i < count ? p[3u + 4u * count + i] : 0u;
      }
      return all_finite(m->speed_rad_s, count) ? FW_DECODE_FRAME : FW_DECODE_NON_FINITE;
    }
    case FW_MSG_VALVE_COMMAND:
      f->u.valve_open_mask = p[0];
      return FW_DECODE_FRAME;
    default: /* FW_MSG_VALVE_REPORT: payload_size() let no other type through */
      f->u.valve_report.ack_seq = fw_get_u16(p);
      f->u.valve_report.applied_mask = p[2];
      f->u.valve_report.status = p[3];
      return FW_DECODE_FRAME;
  }
}

fw_decode_status fw_parse_packet(const uint8_t *packet, size_t n, fw_frame *frame,
                                 uint8_t *version_seen) {
  if (n < FW_HEADER_BYTES + FW_CRC_BYTES) return FW_DECODE_BAD_FORMAT;
  const size_t body = n - FW_CRC_BYTES;
  if (fw_get_u16(packet + body) != fw_crc16_update(FW_CRC16_INIT, packet, body)) {
    return FW_DECODE_BAD_CRC;
  }
  *version_seen = packet[0];
  if (packet[0] != FW_PROTOCOL_VERSION) return FW_DECODE_VERSION_MISMATCH;
  frame->type = packet[1];
  frame->board_id = packet[2];
  frame->seq = fw_get_u16(packet + 3);
  return parse_payload(packet + FW_HEADER_BYTES, body - FW_HEADER_BYTES, frame);
}
