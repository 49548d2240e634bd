/* Wheel application on the board core: voltage to signed duty, tachometer readings, status bits. */
#include "firmware/core/wheel_board.h"

#include "firmware/core/pack.h"

/* On the bit pattern: a soft-float compare costs ~60 cycles on an AVR, a mask four. */
static float abs_f(float v) {
  union {
    float f;
    uint32_t u;
  } bits;
  bits.f = v;
  bits.u &= 0x7FFFFFFFul;
  return bits.f;
}

static bool wheel_fault(const fw_wheel_board *wb, uint8_t wheel) {
  const fw_hal *hal = wb->board.hal;
  return hal->wheel_fault(hal->ctx, wheel);
}

/* Folds one tachometer reading into the reported speed. */
static void sample(fw_wheel_board *wb, uint8_t wheel) {
  const fw_hal *hal = wb->board.hal;
  const float reading = hal->tach_read_rad_s(hal->ctx, wheel);
  if (!fw_f32_is_finite(reading)) return; /* a broken reading keeps the last good speed */
  float *speed = &wb->speed_rad_s[wheel];
  *speed = wb->speed_valid && wb->filtering
               ? *speed + wb->config.tach_filter_alpha * (reading - *speed)
               : reading;
}

static uint8_t status_of(const fw_wheel_board *wb, uint8_t wheel) {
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

/* The command clipped to the limit, as a duty of the supply. */
static void set_command(fw_wheel_board *wb, uint8_t wheel, float volts) {
  wb->command_V[wheel] = volts;
  const float limit = wb->config.voltage_limit_V;
  const float clipped = volts > limit ? limit : (volts < -limit ? -limit : volts);
  const float duty = abs_f(clipped) * wb->duty_per_V + 0.5f;
  wb->duty[wheel] = duty >= (float)FW_DUTY_FULL ? (uint16_t)FW_DUTY_FULL : (uint16_t)duty;
  wb->reverse[wheel] = clipped < 0.0f;
  wb->drive_changed = true;
}

static void forget_command(void *app) {
  fw_wheel_board *wb = app;
  for (uint8_t i = 0; i < FW_MAX_WHEELS; ++i) set_command(wb, i, 0.0f);
}

static void take_command(void *app, const fw_frame *command, bool applied) {
  fw_wheel_board *wb = app;
  if (!applied) {
    forget_command(app);
    return;
  }
  for (uint8_t i = 0; i < wb->config.wheel_count; ++i) {
    set_command(wb, i, command->u.wheel_voltage.voltage_V[i]);
  }
}

static void control_tick(void *app) {
  fw_wheel_board *wb = app;
  const fw_hal *hal = wb->board.hal;
  const bool following = fw_board_following(&wb->board);
  /* Most ticks: nothing to drive and nothing to sample. */
  if (wb->driven && !wb->drive_changed && following == wb->driven_following && !wb->filtering) {
    return;
  }
  for (uint8_t i = 0; i < wb->config.wheel_count; ++i) {
    const uint16_t duty = following ? wb->duty[i] : 0u;
    const bool reverse = following && wb->reverse[i];
    if (!wb->driven || duty != wb->driven_duty[i] || reverse != wb->driven_reverse[i]) {
      hal->wheel_drive(hal->ctx, i, duty, reverse);
      wb->driven_duty[i] = duty;
      wb->driven_reverse[i] = reverse;
    }
    if (wb->filtering) sample(wb, i);
  }
  wb->driven = true;
  wb->driven_following = following;
  wb->drive_changed = false;
  if (wb->filtering) wb->speed_valid = true;
}

static void fill_report(void *app, fw_frame *report) {
  fw_wheel_board *wb = app;
  report->type = FW_MSG_WHEEL_SPEED;
  fw_wheel_speed *m = &report->u.wheel_speed;
  m->ack_seq = wb->board.ack_seq;
  m->wheel_count = wb->config.wheel_count;
  for (uint8_t i = 0; i < FW_MAX_WHEELS; ++i) {
    const bool used = i < wb->config.wheel_count;
    if (used && !wb->filtering) sample(wb, i);
    m->speed_rad_s[i] = used ? wb->speed_rad_s[i] : 0.0f;
    m->status[i] = used ? status_of(wb, i) : 0u;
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
  wb->duty_per_V = (float)FW_DUTY_FULL / config->supply_V;
  wb->filtering = config->tach_filter_alpha < 1.0f;
  wb->driven = false;
  for (uint8_t i = 0; i < FW_MAX_WHEELS; ++i) wb->speed_rad_s[i] = 0.0f;
  wb->speed_valid = false;
  fw_board_init(&wb->board, board_config, hal, &kWheelOps, wb);
}
