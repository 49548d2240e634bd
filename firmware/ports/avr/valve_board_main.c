/* The valve board firmware for the ATmega2560: the core's valve application on the AVR port. */
#include "firmware/core/valve_board.h"
#include "firmware/ports/avr/avr_port.h"

/* Valve timing of sim::ValveTiming's defaults (docs/thesis-deviations.md: the thesis gives none). */
int main(void) {
  fw_hal hal;
  fw_avr_port_init(&hal);
  const fw_board_config board_config = {.board_id = 2,
                                        .watchdog_ms = 250,
                                        .status_period_ms = 1000,
                                        .report_period_ms = 0,
                                        .firmware_version = {1, 0, 0}};
  const fw_valve_config valve_config = {.open_delay_ms = 10, .close_delay_ms = 10, .min_on_ms = 20};
  fw_valve_board board;
  fw_valve_board_init(&board, &board_config, &valve_config, &hal);
  for (;;) fw_board_poll(&board.board);
}
