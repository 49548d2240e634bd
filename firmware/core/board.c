/* Board lifecycle on wrapping millisecond time; the application does the channels. */
#include "firmware/core/board.h"

/* a is at or after b on the wrapping millisecond axis (they are less than 2^31 ms apart). */
static bool reached(uint32_t a, uint32_t b) { return (uint32_t)(a - b) < 0x80000000ul; }

static uint16_t saturate_u16(uint32_t v) { return v > 0xFFFFu ? (uint16_t)0xFFFFu : (uint16_t)v; }

static void send(fw_board *b, fw_frame *frame) {
  uint8_t wire[FW_MAX_WIRE_BYTES];
  frame->board_id = b->config.board_id;
  frame->seq = b->tx_seq++;
  const size_t n = fw_encode_frame(frame, wire);
  if (n > 0u && b->hal->uart_write(b->hal->ctx, wire, n)) {
    ++b->stats.frames_tx;
  } else {
    ++b->stats.frames_dropped;
  }
}

static void send_board_status(fw_board *b, uint32_t now_ms) {
  fw_frame f;
  f.type = FW_MSG_BOARD_STATUS;
  uint8_t flags = 0;
  if (b->armed) flags |= FW_BOARD_ARMED;
  if (b->armed && b->watchdog_active) flags |= FW_BOARD_WATCHDOG_ACTIVE;
  if (b->ops->fault_present(b->app)) flags |= FW_BOARD_FAULT;
  f.u.board_status.flags = flags;
  f.u.board_status.watchdog_trips = saturate_u16(b->stats.watchdog_trips);
  f.u.board_status.crc_errors = saturate_u16(b->decoder.stats.crc_errors);
  f.u.board_status.frames_rx = b->stats.frames_rx;
  send(b, &f);
  b->next_status_ms = now_ms + b->config.status_period_ms;
}

static void send_report(fw_board *b, uint32_t now_ms) {
  fw_frame f;
  b->ops->fill_report(b->app, &f);
  send(b, &f);
  b->next_report_ms = now_ms + b->config.report_period_ms;
}

static void control_tick(fw_board *b, uint32_t t_ms) {
  if (b->armed && !b->watchdog_active && reached(t_ms, b->watchdog_deadline_ms)) {
    b->watchdog_active = true;
    ++b->stats.watchdog_trips;
    /* The one change to the emulator's rules: the host hears of the trip now, not up to a
     * status period later. talking is set: only an arm frame can have armed the board. */
    send_board_status(b, t_ms);
  }
  b->ops->control_tick(b->app);
}

/* Inline so that the usual poll, with no tick or one due, pays no call of its own. */
static inline void catch_up(fw_board *b, uint32_t now_ms) {
  while (b->last_tick_ms != now_ms) {
    ++b->last_tick_ms;
    control_tick(b, b->last_tick_ms);
  }
}

static bool accepts(const fw_board *b, const fw_frame *f) {
  const bool hello_to_any = f->type == FW_MSG_HELLO && f->board_id == FW_HOST_BOARD_ID;
  return f->board_id == b->config.board_id || f->board_id == FW_BROADCAST_BOARD_ID || hello_to_any;
}

static void on_arm(fw_board *b, bool armed, uint32_t now_ms) {
  b->armed = armed;
  b->watchdog_active = false;
  b->watchdog_deadline_ms = now_ms + b->config.watchdog_ms; /* arm counts as the first command */
  b->ops->forget_command(b->app);
  send_board_status(b, now_ms);
}

static void on_command(fw_board *b, const fw_frame *f, uint32_t now_ms) {
  if (!b->ops->command_valid(b->app, f)) {
    ++b->stats.commands_refused;
    return;
  }
  b->ack_seq = f->seq;
  if (b->armed) {
    b->watchdog_active = false;
    b->watchdog_deadline_ms = now_ms + b->config.watchdog_ms;
    ++b->stats.commands_applied;
  } else {
    ++b->stats.commands_disarmed;
  }
  b->ops->take_command(b->app, f, b->armed);
  send_report(b, now_ms);
}

static void on_frame(fw_board *b, const fw_frame *f, uint32_t now_ms) {
  if (!accepts(b, f)) {
    ++b->stats.frames_ignored;
    return;
  }
  ++b->stats.frames_rx;
  if (!b->talking) {
    b->talking = true;
    b->next_status_ms = now_ms + b->config.status_period_ms;
    b->next_report_ms = now_ms + b->config.report_period_ms;
  }
  fw_frame reply;
  switch (f->type) {
    case FW_MSG_HELLO:
      reply.type = FW_MSG_HELLO;
      reply.u.hello.board_kind = b->ops->board_kind;
      reply.u.hello.channel_count = b->ops->channel_count(b->app);
      for (uint8_t i = 0; i < 3u; ++i) reply.u.hello.firmware_version[i] = b->config.firmware_version[i];
      send(b, &reply);
      break;
    case FW_MSG_HEARTBEAT:
      reply.type = FW_MSG_HEARTBEAT;
      reply.u.heartbeat_uptime_ms = now_ms;
      send(b, &reply);
      break;
    case FW_MSG_ARM:
      on_arm(b, f->u.arm, now_ms);
      break;
    default:
      if (f->type == b->ops->command_type) on_command(b, f, now_ms);
      break; /* board-to-host and the other board's messages: received, no action */
  }
}

void fw_board_init(fw_board *board, const fw_board_config *config, const fw_hal *hal,
                   const fw_app_ops *ops, void *app) {
  board->config = *config;
  board->hal = hal;
  board->ops = ops;
  board->app = app;
  fw_decoder_init(&board->decoder);
  board->stats = (fw_board_stats){0};
  board->armed = false;
  board->watchdog_active = false;
  board->talking = false;
  board->ack_seq = 0;
  board->tx_seq = 0;
  board->last_tick_ms = hal->millis(hal->ctx);
  board->watchdog_deadline_ms = board->last_tick_ms;
  board->next_status_ms = board->last_tick_ms;
  board->next_report_ms = board->last_tick_ms;
  ops->forget_command(app);
  ops->control_tick(app);
}

void fw_board_poll(fw_board *board) {
  const fw_hal *hal = board->hal;
  hal->watchdog_kick(hal->ctx);
  const uint32_t now_ms = hal->millis(hal->ctx);
  catch_up(board, now_ms);
  uint8_t byte;
  fw_frame frame;
  while (hal->uart_read(hal->ctx, &byte)) {
    if (fw_decoder_push(&board->decoder, byte, &frame) == FW_DECODE_FRAME) {
      on_frame(board, &frame, now_ms);
    }
  }
  if (!board->talking) return;
  if (board->config.status_period_ms > 0u && reached(now_ms, board->next_status_ms)) {
    send_board_status(board, now_ms);
  }
  if (board->config.report_period_ms > 0u && reached(now_ms, board->next_report_ms)) {
    send_report(board, now_ms);
  }
}

void fw_board_host_lost(fw_board *board) {
  catch_up(board, board->hal->millis(board->hal->ctx));
  board->armed = false;
  board->watchdog_active = false;
  board->talking = false;
  board->ops->forget_command(board->app);
}
