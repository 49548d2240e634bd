/* The reaction-wheel board: wheel_voltage -> PWM duty and direction with limits, tachometer -> wheel_speed. */
#ifndef HILSTATION_FIRMWARE_CORE_WHEEL_BOARD_H
#define HILSTATION_FIRMWARE_CORE_WHEEL_BOARD_H

/* Costs are kept off the 1 ms tick, where an 8-bit MCU without an FPU has no room for float
 * arithmetic (docs/firmware.md "Timing"): a command's duty and direction are computed once when
 * it arrives, the tick hands the HAL only a drive that changed, and the tachometers are read
 * when a report is built unless the first-order filter asks for a sample every tick. */

#include <stdbool.h>
#include <stdint.h>

#include "firmware/core/board.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  uint8_t wheel_count;     /* 1..FW_MAX_WHEELS: a wheel_voltage for another count is refused */
  float supply_V;          /* H-bridge supply: full PWM duty applies it, > 0 */
  float voltage_limit_V;   /* |command| above it is clipped to it (status bit 1), <= supply_V */
  float speed_limit_rad_s; /* |speed| at or above it: status bit 2 */
  /* First-order low-pass on 1 ms tachometer samples: each sample moves the reported speed by
   * this fraction of the difference, in (0, 1). 1: no filter and no per-tick sampling; the
   * report carries a reading taken when it is built (a port may average behind it). */
  float tach_filter_alpha;
} fw_wheel_config;

typedef struct {
  fw_board board; /* first member: the lifecycle */
  fw_wheel_config config;
  float duty_per_V; /* FW_DUTY_FULL / supply_V: a multiplication per command, not a division */
  bool filtering;   /* tach_filter_alpha < 1, decided once: a float compare is ~60 AVR cycles */
  float command_V[FW_MAX_WHEELS]; /* the host's last applied command, 0 when forgotten */
  uint16_t duty[FW_MAX_WHEELS];   /* of the clipped command */
  bool reverse[FW_MAX_WHEELS];
  uint16_t driven_duty[FW_MAX_WHEELS]; /* what the HAL was last told, so it hears changes only */
  bool driven_reverse[FW_MAX_WHEELS];
  bool driven;                      /* the HAL has been told at least once */
  bool driven_following;            /* fw_board_following() when it was last told */
  bool drive_changed;               /* a command was set since: the tick has work */
  float speed_rad_s[FW_MAX_WHEELS]; /* filtered, or the last finite reading */
  bool speed_valid;                 /* a first tachometer sample has been taken */
} fw_wheel_board;

/* The config must hold the ranges above (a port's constants; not checked at run time). */
void fw_wheel_board_init(fw_wheel_board *wb, const fw_board_config *board_config,
                         const fw_wheel_config *config, const fw_hal *hal);

#ifdef __cplusplus
}
#endif

#endif
