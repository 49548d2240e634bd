/* The hardware the board core drives: a table of functions a port fills in (docs/firmware.md "HAL"). */
#ifndef HILSTATION_FIRMWARE_HAL_HAL_H
#define HILSTATION_FIRMWARE_HAL_HAL_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Full-scale PWM duty: duty / FW_DUTY_FULL is the fraction of the supply applied to a wheel. */
#define FW_DUTY_FULL 0xFFFFu

/* A table rather than link-time functions, so one host process can run several boards (the
 * emulator, a test, the in-process board of simulate) with their state in ctx. Every function is
 * called from the core's poll only (never from an interrupt), with the port's ctx. None may
 * block for longer than a byte time; none is called re-entrantly. */
typedef struct {
  void *ctx;

  /* Milliseconds since power-on, monotonic, wrapping from 2^32 - 1 to 0 (49.7 days). The core
   * handles the wrap. Resolution 1 ms; may advance by more than 1 between two calls. */
  uint32_t (*millis)(void *ctx);

  /* Takes the oldest received byte into *byte and returns true, or returns false when none is
   * waiting. Bytes come in wire order; a port whose receive buffer overflowed drops bytes (the
   * decoder's CRC catches the damaged frame), it never reorders them. */
  bool (*uart_read)(void *ctx, uint8_t *byte);

  /* Queues one whole wire frame of n bytes (n <= FW_MAX_WIRE_BYTES) for transmission and returns
   * at once. When the frame does not fit in the transmit queue the port drops all of it and
   * returns false (a radio has no flow control; a partial frame would only cost the host a CRC
   * error). */
  bool (*uart_write)(void *ctx, const uint8_t *bytes, size_t n);

  /* Drives wheel `wheel` (0-based, below the board's wheel count) with duty/FW_DUTY_FULL of the
   * supply, in reverse when `reverse`. Takes effect at once and holds until the next call; duty 0
   * is 0 V whatever `reverse` says. Called at power-up and at the control tick (1 ms) where the
   * wheel's drive changes, not otherwise. */
  void (*wheel_drive)(void *ctx, uint8_t wheel, uint16_t duty, bool reverse);

  /* The tachometer of wheel `wheel` now, in rad/s relative to the housing, signed like the drive
   * (positive: the direction duty with reverse == false accelerates it). Must be finite. */
  float (*tach_read_rad_s)(void *ctx, uint8_t wheel);

  /* The wheel driver's own fault detection (open load, over-current) for `wheel`: true while it
   * reports a fault. A driver without detection returns false. */
  bool (*wheel_fault)(void *ctx, uint8_t wheel);

  /* Energises the coils of the valves whose bit is set (bit i = valve i+1) and releases the
   * others, at once. Called at power-up and at the control tick (1 ms) where the mask changes. */
  void (*valves_write)(void *ctx, uint8_t coil_mask);

  /* The valve driver's fault detection: bit i set while valve i+1 is not in its coil's state
   * (an open coil, a jammed spool a position sensor sees); the core then reports that valve in
   * the other state. 0 from a driver without detection. */
  uint8_t (*valve_fault_mask)(void *ctx);

  /* Restarts the hardware watchdog. The core calls it once per poll; a port whose hardware
   * watchdog runs out resets the MCU, which comes back disarmed with its outputs off. */
  void (*watchdog_kick)(void *ctx);
} fw_hal;

#ifdef __cplusplus
}
#endif

#endif
