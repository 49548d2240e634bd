/* The HAL on an ATmega2560 at 16 MHz (Arduino Mega class): pins and peripherals in docs/firmware.md. */
#ifndef HILSTATION_FIRMWARE_PORTS_AVR_AVR_PORT_H
#define HILSTATION_FIRMWARE_PORTS_AVR_AVR_PORT_H

#include <stdint.h>

#include "firmware/hal/hal.h"

/* Sets up USART0 at FW_AVR_BAUD, the 1 ms tick, the wheel PWM and direction pins, the ADC
 * tachometer scan, the valve outputs (all off) and the hardware watchdog, enables interrupts and
 * fills *hal. The port's state is the interrupt handlers' and so file-scope: one board per MCU. */
void fw_avr_port_init(fw_hal *hal);

/* Wheels strapped on PA4 (bit 0) and PA5 (bit 1), pulled up: count = 1 + straps, so an open
 * board is a 4-wheel board and grounding PA4 (Mega pin 26) makes it a 3-wheel board. */
uint8_t fw_avr_strapped_wheel_count(void);

#endif
