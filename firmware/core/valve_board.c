/* Valve application on the board core: interlock, minimum on-time and the valve position model. */
#include "firmware/core/valve_board.h"

#define SIDE_L 0x03u
#define SIDE_R 0x0Cu
#define SIDE_B 0x30u
#define SIDE_T 0xC0u

uint8_t fw_valve_interlock(uint8_t mask) {
  uint8_t out = mask;
  if ((mask & SIDE_L) != 0u && (mask & SIDE_R) != 0u) out &= (uint8_t)~(SIDE_L | SIDE_R);
  if ((mask & SIDE_B) != 0u && (mask & SIDE_T) != 0u) out &= (uint8_t)~(SIDE_B | SIDE_T);
  return out;
}

/* The two valves across the axis from valve i (sides pair up as bit pairs 0-1/2-3, 4-5/6-7). */
static uint8_t opposing_side(uint8_t valve) {
  const uint8_t side = (uint8_t)(valve / 2u);
  return (uint8_t)(0x03u << (2u * (uint8_t)(side ^ 1u)));
}

static uint8_t bit(uint8_t valve) { return (uint8_t)(1u << valve); }

static uint8_t commanded(const fw_valve_board *vb) {
  return fw_board_following(&vb->board) ? vb->host_mask : 0u;
}

/* Milliseconds since valve i's coil last changed state, at tick t. */
static uint32_t coil_age_ms(const fw_valve_board *vb, uint8_t i, uint32_t t_ms) {
  return t_ms - vb->coil_changed_ms[i];
}

/* The modelled valve follows its coil after the opening or closing delay. */
static void settle(fw_valve_board *vb, uint8_t i, uint32_t t_ms) {
  const bool coil = (vb->coils & bit(i)) != 0u;
  const bool open = (vb->open & bit(i)) != 0u;
  const uint16_t delay = coil ? vb->config.open_delay_ms : vb->config.close_delay_ms;
  if (open != coil && coil_age_ms(vb, i, t_ms) >= delay) {
    vb->open = coil ? (uint8_t)(vb->open | bit(i)) : (uint8_t)(vb->open & (uint8_t)~bit(i));
  }
}

/* The order of sim::ValveBank::step: releases first (a side closing now frees its axis now),
 * then the coils the interlock allows. */
static void tick_valves(fw_valve_board *vb, uint8_t want, uint32_t t_ms) {
  for (uint8_t i = 0; i < FW_VALVE_COUNT; ++i) {
    const bool coil = (vb->coils & bit(i)) != 0u;
    if (coil && (want & bit(i)) == 0u && coil_age_ms(vb, i, t_ms) >= vb->config.min_on_ms) {
      vb->coils &= (uint8_t)~bit(i);
      vb->coil_changed_ms[i] = t_ms;
    }
    settle(vb, i, t_ms);
  }
  const uint8_t busy = (uint8_t)(vb->open | vb->coils | want);
  uint8_t energise = 0;
  for (uint8_t i = 0; i < FW_VALVE_COUNT; ++i) {
    if ((want & bit(i)) != 0u && (vb->coils & bit(i)) == 0u && (busy & opposing_side(i)) == 0u) {
      energise |= bit(i);
    }
  }
  for (uint8_t i = 0; i < FW_VALVE_COUNT; ++i) {
    if ((energise & bit(i)) != 0u) {
      vb->coils |= bit(i);
      vb->coil_changed_ms[i] = t_ms;
      settle(vb, i, t_ms);
    }
  }
}

/* One millisecond. With every coil as commanded and every valve settled nothing can change,
 * which is most ticks: the bit loops run only when something is pending. */
static void control_tick(void *app) {
  fw_valve_board *vb = app;
  const uint8_t want = commanded(vb);
  if ((uint8_t)((vb->coils ^ want) | (vb->open ^ vb->coils)) != 0u) {
    tick_valves(vb, want, vb->board.last_tick_ms);
  }
  if (vb->coils != vb->written) {
    const fw_hal *hal = vb->board.hal;
    hal->valves_write(hal->ctx, vb->coils);
    vb->written = vb->coils;
  }
}

static uint8_t channel_count(const void *app) {
  (void)app;
  return FW_VALVE_COUNT;
}

/* Every mask is a command the board can apply (the interlock makes it safe). */
static bool command_valid(const void *app, const fw_frame *command) {
  (void)app;
  (void)command;
  return true;
}

static void forget_command(void *app) {
  fw_valve_board *vb = app;
  vb->host_mask = 0;
  vb->interlocked = false;
}

static void take_command(void *app, const fw_frame *command, bool applied) {
  fw_valve_board *vb = app;
  if (!applied) {
    forget_command(app);
    return;
  }
  const uint8_t requested = command->u.valve_open_mask;
  vb->host_mask = fw_valve_interlock(requested);
  vb->interlocked = vb->host_mask != requested;
}

static bool fault_present(const void *app) {
  const fw_valve_board *vb = app;
  const fw_hal *hal = vb->board.hal;
  return hal->valve_fault_mask(hal->ctx) != 0u;
}

static void fill_report(void *app, fw_frame *report) {
  const fw_valve_board *vb = app;
  report->type = FW_MSG_VALVE_REPORT;
  fw_valve_report *m = &report->u.valve_report;
  m->ack_seq = vb->board.ack_seq;
  /* A valve the driver reports as not following its coil is in the coil's other state. */
  const fw_hal *hal = vb->board.hal;
  const uint8_t fault = hal->valve_fault_mask(hal->ctx);
  m->applied_mask = (uint8_t)((vb->open & (uint8_t)~fault) | ((uint8_t)~vb->coils & fault));
  uint8_t status = 0;
  if (!fw_board_following(&vb->board)) status |= FW_VALVE_CLOSED_SAFE;
  if (vb->interlocked) status |= FW_VALVE_INTERLOCK;
  if (fault != 0u) status |= FW_VALVE_FAULT;
  m->status = status;
}

static const fw_app_ops kValveOps = {
    .board_kind = FW_KIND_VALVE_BOARD,
    .command_type = FW_MSG_VALVE_COMMAND,
    .channel_count = channel_count,
    .command_valid = command_valid,
    .take_command = take_command,
    .forget_command = forget_command,
    .control_tick = control_tick,
    .fill_report = fill_report,
    .fault_present = fault_present,
};

void fw_valve_board_init(fw_valve_board *vb, const fw_board_config *board_config,
                         const fw_valve_config *config, const fw_hal *hal) {
  vb->config = *config;
  vb->coils = 0;
  vb->open = 0;
  hal->valves_write(hal->ctx, 0u); /* power-up: the HAL hears the closed mask once */
  vb->written = 0;
  for (uint8_t i = 0; i < FW_VALVE_COUNT; ++i) vb->coil_changed_ms[i] = 0;
  fw_board_init(&vb->board, board_config, hal, &kValveOps, vb);
}
