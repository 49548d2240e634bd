/* Wheel application on the board core: voltage to signed duty, filtered tachometer, status bits. */
#include "firmware/core/wheel_board.h"

#include "firmware/core/pack.h"

static float abs_f(float v) { return v < 0.0f ? -v : v; }

/* The voltage the wheel gets: the command clipped to the limit, 0 V unless following. */
static float drive_V(const fw_wheel_board *wb, uint8_t wheel) {
  if (!fw_board_following(&wb->board)) return 0.0f;
  const float limit = wb->config.voltage_limit_V;
  const float v = wb->command_V[wheel];
  return v > limit ? limit : (v < -limit ? -limit : v);
}

static bool wheel_fault(const fw_wheel_board *wb, uint8_t wheel) {
  const fw_hal *hal = wb->board.hal;
  return hal->wheel_fault(hal->ctx, wheel);
}

uint8_t fw_wheel_status(const fw_wheel_board *wb, uint8_t wheel) {
  uint8_t status = 0;
  const bool following = fw_board_following(&wb->board);
  const bool failed = wheel_fault(wb, wheel);
  if (!following) status |= FW_WHEEL_ZEROED;
  if (following && !failed && abs_f(wb->command_V[wheel]) > wb->config.voltage_limit_V) {
    status |= FW_WHEEL_VOLTAGE_LIMITED;
  }
  if (abs_f(wb->speed_rad_s[wheel]) >= wb->config.speed_limit_rad_s) status |= FW_WHEEL_SPEED_LIMITED;
  if (failed) status |= FW_WHEEL_FAILED;
  return status;
}

static uint8_t channel_count(const void *app) {
  return ((const fw_wheel_board *)app)->config.wheel_count;
}

static bool command_valid(const void *app, const fw_frame *command) {
  const fw_wheel_board *wb = app;
  const fw_wheel_voltage *m = &command->u.wheel_voltage;
  if (m->wheel_count != wb->config.wheel_count) return false;
  /* The decoder refuses non-finite values already; a NaN must not reach a PWM register even if
   * a future caller hands frames in some other way. */
  for (uint8_t i = 0; i < m->wheel_count; ++i) {
    if (!fw_f32_is_finite(m->voltage_V[i])) return false;
  }
  return true;
}

static void forget_command(void *app) {
  fw_wheel_board *wb = app;
  for (uint8_t i = 0; i < FW_MAX_WHEELS; ++i) wb->command_V[i] = 0.0f;
}

static void take_command(void *app, const fw_frame *command, bool applied) {
  fw_wheel_board *wb = app;
  if (!applied) {
    forget_command(app);
    return;
  }
  for (uint8_t i = 0; i < wb->config.wheel_count; ++i) {
    wb->command_V[i] = command->u.wheel_voltage.voltage_V[i];
  }
}

static uint16_t duty_of(float volts, float supply_V) {
  const float fraction = abs_f(volts) / supply_V;
  if (fraction >= 1.0f) return (uint16_t)FW_DUTY_FULL;
  return (uint16_t)(fraction * (float)FW_DUTY_FULL + 0.5f);
}

static void control_tick(void *app) {
  fw_wheel_board *wb = app;
  const fw_hal *hal = wb->board.hal;
  for (uint8_t i = 0; i < wb->config.wheel_count; ++i) {
    const float v = drive_V(wb, i);
    hal->wheel_drive(hal->ctx, i, duty_of(v, wb->config.supply_V), v < 0.0f);
    const float sample = hal->tach_read_rad_s(hal->ctx, i);
    if (!fw_f32_is_finite(sample)) continue; /* a broken reading keeps the last good speed */
    wb->speed_rad_s[i] = wb->speed_valid
                             ? wb->speed_rad_s[i] + wb->config.tach_filter_alpha * (sample - wb->speed_rad_s[i])
                             : sample;
  }
  wb->speed_valid = true;
}

static void fill_report(const void *app, fw_frame *report) {
  const fw_wheel_board *wb = app;
  report->type = FW_MSG_WHEEL_SPEED;
  fw_wheel_speed *m = &report->u.wheel_speed;
  m->ack_seq = wb->board.ack_seq;
  m->wheel_count = wb->config.wheel_count;
  for (uint8_t i = 0; i < FW_MAX_WHEELS; ++i) {
    const bool used = i < wb->config.wheel_count;
    m->speed_rad_s[i] = used ? wb->speed_rad_s[i] : 0.0f;
    m->status[i] = used ? fw_wheel_status(wb, i) : 0u;
  }
}

static bool fault_present(const void *app) {
  const fw_wheel_board *wb = app;
  for (uint8_t i = 0; i < wb->config.wheel_count; ++i) {
    if (wheel_fault(wb, i)) return true;
  }
  return false;
}

static const fw_app_ops kWheelOps = {
    .board_kind = FW_KIND_WHEEL_BOARD,
    .command_type = FW_MSG_WHEEL_VOLTAGE,
    .channel_count = channel_count,
    .command_valid = command_valid,
    .take_command = take_command,
    .forget_command = forget_command,
    .control_tick = control_tick,
    .fill_report = fill_report,
    .fault_present = fault_present,
};

void fw_wheel_board_init(fw_wheel_board *wb, const fw_board_config *board_config,
                         const fw_wheel_config *config, const fw_hal *hal) {
  wb->config = *config;
  for (uint8_t i = 0; i < FW_MAX_WHEELS; ++i) wb->speed_rad_s[i] = 0.0f;
  wb->speed_valid = false;
  fw_board_init(&wb->board, board_config, hal, &kWheelOps, wb);
}
