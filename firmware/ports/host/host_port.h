/* The HAL on the host: plain state a C++ emulator or a test drives (bytes in and out, time, pins). */
#ifndef HILSTATION_FIRMWARE_PORTS_HOST_HOST_PORT_H
#define HILSTATION_FIRMWARE_PORTS_HOST_HOST_PORT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "firmware/core/messages.h"
#include "firmware/hal/hal.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Sized like a UART driver's buffers on a small MCU, so a host that floods the board loses bytes
 * as a board would, not later. */
#define FW_HOST_RX_BYTES 256u
#define FW_HOST_TX_BYTES 512u

/* The owner sets now_ms, tach_rad_s, wheel_failed and valve_fault_mask, and reads the outputs.
 * Nothing here is touched behind its back: the core only runs inside fw_board_poll(). hal.ctx
 * points at the struct itself: initialise it where it stays, never copy or move it after. */
typedef struct {
  fw_hal hal; /* hal.ctx points at this struct */

  uint32_t now_ms;

  uint8_t rx[FW_HOST_RX_BYTES]; /* ring: host -> board */
  size_t rx_head;
  size_t rx_count;
  uint32_t rx_dropped; /* bytes that found the ring full */

  uint8_t tx[FW_HOST_TX_BYTES]; /* board -> host, in order, until taken */
  size_t tx_count;

  uint16_t wheel_duty[FW_MAX_WHEELS];
  bool wheel_reverse[FW_MAX_WHEELS];
  float tach_rad_s[FW_MAX_WHEELS];
  bool wheel_failed[FW_MAX_WHEELS];

  uint8_t valve_coils;
  uint8_t valve_fault_mask;

  uint32_t watchdog_kicks;
} fw_host_port;

/* Everything zero, time 0, the HAL table filled. */
void fw_host_port_init(fw_host_port *port);

/* Appends received bytes to the ring; returns how many fitted (the rest is dropped and counted). */
size_t fw_host_port_feed(fw_host_port *port, const uint8_t *bytes, size_t n);

/* Moves up to cap transmitted bytes, oldest first, into out; returns how many. */
size_t fw_host_port_take(fw_host_port *port, uint8_t *out, size_t cap);

/* The signed voltage the driver puts on wheel `wheel` for a given supply. */
float fw_host_port_wheel_V(const fw_host_port *port, uint8_t wheel, float supply_V);

#ifdef __cplusplus
}
#endif

#endif
