/* The SAFE valve board: valve_command -> 8 coils with the minimum on-time and the opposing-valve interlock. */
#ifndef HILSTATION_FIRMWARE_CORE_VALVE_BOARD_H
#define HILSTATION_FIRMWARE_CORE_VALVE_BOARD_H

/* Valve i is bit i in the firing-table order (sim/safe/valve_bank.hpp): Lt Lb Rt Rb Bl Br Tl Tr.
 * Sides L (bits 0-1) and R (2-3) oppose each other on one axis, B (4-5) and T (6-7) on the other.
 *   * a command opening both sides of an axis has that axis closed (interlock bit in the report),
 *     the other axis applied (spec G11);
 *   * a coil is not energised while a valve of the opposing side may be open: its coil on, or
 *     released less than close_delay_ms ago; it is energised at the first tick the opposing side
 *     is closed, if the command still stands;
 *   * a coil once on stays on min_on_ms (spec G10: the minimum impulse bit);
 *   * the report's applied_mask is the board's model of the valve positions: open from
 *     open_delay_ms after the coil is energised until close_delay_ms after it is released;
 *     a valve the HAL reports as not following its coil is taken to be in the coil's other
 *     state (stuck open while released, or closed while energised). */

#include <stdbool.h>
#include <stdint.h>

#include "firmware/core/board.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  uint16_t open_delay_ms;
  uint16_t close_delay_ms;
  uint16_t min_on_ms;
} fw_valve_config;

typedef struct {
  fw_board board; /* first member: the lifecycle */
  fw_valve_config config;
  uint8_t host_mask;   /* the host's last applied mask after the interlock, 0 when forgotten */
  bool interlocked;    /* the interlock closed an axis of that mask */
  uint8_t coils;       /* energised now */
  uint8_t open;        /* modelled open now */
  uint8_t written;     /* the coil mask the HAL was last told (coils differ from it: a change) */
  uint32_t coil_changed_ms[FW_VALVE_COUNT]; /* tick at which the coil last changed state */
} fw_valve_board;

void fw_valve_board_init(fw_valve_board *vb, const fw_board_config *board_config,
                         const fw_valve_config *config, const fw_hal *hal);

/* Closes every axis whose opposing sides are both in `mask`. */
uint8_t fw_valve_interlock(uint8_t mask);

#ifdef __cplusplus
}
#endif

#endif
