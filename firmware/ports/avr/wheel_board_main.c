/* The wheel board firmware for the ATmega2560: the core's wheel application on the AVR port. */
#include "firmware/core/wheel_board.h"
#include "firmware/ports/avr/avr_port.h"

/* The lab wheels (sim/attitude wheel_motor_params, lab profile): a 5 V H-bridge, +-5 V commands,
 * 5000 rpm. No core filter: the port averages the ADC samples over each report period. */
int main(void) {
  fw_hal hal;
  fw_avr_port_init(&hal);
  const fw_board_config board_config = {.board_id = 1,
                                        .watchdog_ms = 250,
                                        .status_period_ms = 1000,
                                        .report_period_ms = 0,
                                        .firmware_version = {1, 0, 0}};
  const fw_wheel_config wheel_config = {.wheel_count = fw_avr_strapped_wheel_count(),
                                        .supply_V = 5.0f,
                                        .voltage_limit_V = 5.0f,
                                        .speed_limit_rad_s = 523.6f,
                                        .tach_filter_alpha = 1.0f};
  fw_wheel_board board;
  fw_wheel_board_init(&board, &board_config, &wheel_config, &hal);
  for (;;) fw_board_poll(&board.board);
}
