/* The board lifecycle every board shares: addressing, hello, heartbeat, arm, watchdog, status, reports. */
#ifndef HILSTATION_FIRMWARE_CORE_BOARD_H
#define HILSTATION_FIRMWARE_CORE_BOARD_H

/* The rules are docs/emulator.md "Board rules", with one change (docs/firmware.md): a
 * board_status also goes out at once when the watchdog trips, not only at the next periodic one.
 *   * frames for another board id are ignored; broadcast (255) is taken, and so is a hello to 0;
 *   * hello and heartbeat are answered; arm{1} arms and feeds the watchdog, arm{0} disarms; both
 *     forget the stored command and are answered at once with a board_status;
 *   * the board's command (wheel_voltage or valve_command) is refused (not answered, counted)
 *     when the application says it is malformed; else it sets ack_seq and, armed, is applied and
 *     feeds the watchdog; disarmed it is not applied; either way a report answers it;
 *   * watchdog: armed and no applied command for watchdog_ms -> outputs safe, trip counted, a
 *     board_status at once; the next applied command clears it. Heartbeat does not feed it;
 *   * nothing is transmitted before a valid frame for this board; then a board_status every
 *     status_period_ms and, with report_period_ms > 0, a report whenever none went out for it.
 * Time is the HAL's millisecond tick: the application's control tick runs once per millisecond,
 * caught up one by one if a poll came late, so the watchdog trips at the tick where it falls. */

#include <stdbool.h>
#include <stdint.h>

#include "firmware/core/decoder.h"
#include "firmware/core/messages.h"
#include "firmware/hal/hal.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  uint8_t board_id;          /* 1..254 */
  uint16_t watchdog_ms;      /* > 0 */
  uint16_t status_period_ms; /* 0: no periodic board_status */
  uint16_t report_period_ms; /* 0: reports answer commands only */
  uint8_t firmware_version[3];
} fw_board_config;

typedef struct {
  uint32_t frames_rx;         /* valid frames for this board (or broadcast) */
  uint32_t frames_ignored;    /* valid frames for another board id */
  uint32_t frames_tx;         /* frames handed to the UART */
  uint32_t frames_dropped;    /* frames the UART's transmit queue had no room for */
  uint32_t commands_applied;  /* commands applied while armed */
  uint32_t commands_disarmed; /* commands received while disarmed (outputs held safe) */
  uint32_t commands_refused;  /* commands the application cannot apply (not answered) */
  uint32_t watchdog_trips;
} fw_board_stats;

/* What a board application (wheel, valve) supplies. `app` is the application's own struct,
 * which holds the fw_board and reaches the HAL and fw_board_following() through it. */
typedef struct {
  uint8_t board_kind;   /* fw_board_kind, for hello */
  uint8_t command_type; /* the one command message it takes */
  uint8_t (*channel_count)(const void *app);
  /* False for a command the board cannot apply (wrong channel count, a non-finite value). */
  bool (*command_valid)(const void *app, const fw_frame *command);
  /* A valid command: applied (armed) or to be held safe (disarmed: forget any stored command). */
  void (*take_command)(void *app, const fw_frame *command, bool applied);
  /* Arm, disarm, host lost: the stored command is forgotten (a re-armed board holds safe). */
  void (*forget_command)(void *app);
  /* One millisecond, the tick's time in board.last_tick_ms: sample inputs, drive outputs (safe
   * unless fw_board_following()). */
  void (*control_tick)(void *app);
  /* Fills the report's type and payload, ack_seq included; board id and seq are the core's.
   * May sample inputs (the wheel board reads its tachometers here). */
  void (*fill_report)(void *app, fw_frame *report);
  /* A board-side fault is present (board_status bit 2). */
  bool (*fault_present)(const void *app);
} fw_app_ops;

typedef struct {
  fw_board_config config;
  const fw_hal *hal;
  const fw_app_ops *ops;
  void *app;
  fw_decoder decoder;
  fw_board_stats stats;
  bool armed;
  bool watchdog_active;
  bool talking; /* a valid frame for this board has been received */
  uint16_t ack_seq;
  uint16_t tx_seq;
  uint32_t last_tick_ms;
  uint32_t watchdog_deadline_ms;
  uint32_t next_status_ms;
  uint32_t next_report_ms;
} fw_board;

/* Powers up disarmed, silent, outputs safe (one control tick runs at once). */
void fw_board_init(fw_board *board, const fw_board_config *config, const fw_hal *hal,
                   const fw_app_ops *ops, void *app);

/* The main loop's one call: kicks the hardware watchdog, runs the control ticks due, handles
 * every received byte, then the periodic transmissions. */
void fw_board_poll(fw_board *board);

/* The host is gone (a port that can tell, such as a pty hang-up): disarm, outputs safe, silent
 * until the next valid frame. */
void fw_board_host_lost(fw_board *board);

/* Outputs follow the host's command: armed and the watchdog not tripped. Inline: the
 * applications ask at every tick, and a call costs more than the test on an AVR. */
static inline bool fw_board_following(const fw_board *board) {
  return board->armed && !board->watchdog_active;
}

#ifdef __cplusplus
}
#endif

#endif
