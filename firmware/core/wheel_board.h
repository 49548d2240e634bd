/* The reaction-wheel board: wheel_voltage -> PWM duty and direction with limits, tachometer -> wheel_speed. */
#ifndef HILSTATION_FIRMWARE_CORE_WHEEL_BOARD_H
#define HILSTATION_FIRMWARE_CORE_WHEEL_BOARD_H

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
  /* First-order low-pass on the 1 ms tachometer samples: each sample moves the reported speed
   * by this fraction of the difference; (0, 1], 1 reports the last sample unfiltered. */
  float tach_filter_alpha;
} fw_wheel_config;

typedef struct {
  fw_board board; /* first member: the lifecycle */
  fw_wheel_config config;
  float command_V[FW_MAX_WHEELS]; /* the host's last applied command, 0 when forgotten */
  float speed_rad_s[FW_MAX_WHEELS];
  bool speed_valid; /* a first tachometer sample has been taken */
} fw_wheel_board;

/* The config must hold the ranges above (a port's constants; not checked at run time). */
void fw_wheel_board_init(fw_wheel_board *wb, const fw_board_config *board_config,
                         const fw_wheel_config *config, const fw_hal *hal);

/* What wheel `wheel`'s next report says in its status byte. */
uint8_t fw_wheel_status(const fw_wheel_board *wb, uint8_t wheel);

#ifdef __cplusplus
}
#endif

#endif
