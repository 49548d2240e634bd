/* Host HAL: byte rings, a settable clock and pin mirrors, for the emulator and the unit tests. */
#include "firmware/ports/host/host_port.h"

static fw_host_port *port_of(void *ctx) { return (fw_host_port *)ctx; }

static uint32_t millis(void *ctx) { return port_of(ctx)->now_ms; }

static bool uart_read(void *ctx, uint8_t *byte) {
  fw_host_port *p = port_of(ctx);
  if (p->rx_count == 0u) return false;
  *byte = p->rx[p->rx_head];
  p->rx_head = (p->rx_head + 1u) % FW_HOST_RX_BYTES;
  --p->rx_count;
  return true;
}

static bool uart_write(void *ctx, const uint8_t *bytes, size_t n) {
  fw_host_port *p = port_of(ctx);
  if (n > FW_HOST_TX_BYTES - p->tx_count) return false;
  for (size_t i = 0; i < n; ++i) p->tx[p->tx_count++] = bytes[i];
  return true;
}

static void wheel_drive(void *ctx, uint8_t wheel, uint16_t duty, bool reverse) {
  fw_host_port *p = port_of(ctx);
  p->wheel_duty[wheel] = duty;
  p->wheel_reverse[wheel] = reverse;
}

static float tach_read_rad_s(void *ctx, uint8_t wheel) { return port_of(ctx)->tach_rad_s[wheel]; }

static bool wheel_fault(void *ctx, uint8_t wheel) { return port_of(ctx)->wheel_failed[wheel]; }

static void valves_write(void *ctx, uint8_t coil_mask) { port_of(ctx)->valve_coils = coil_mask; }

static uint8_t valve_fault_mask(void *ctx) { return port_of(ctx)->valve_fault_mask; }

static void watchdog_kick(void *ctx) { ++port_of(ctx)->watchdog_kicks; }

void fw_host_port_init(fw_host_port *port) {
  *port = (fw_host_port){0};
  port->hal = (fw_hal){
      .ctx = port,
      .millis = millis,
      .uart_read = uart_read,
      .uart_write = uart_write,
      .wheel_drive = wheel_drive,
      .tach_read_rad_s = tach_read_rad_s,
      .wheel_fault = wheel_fault,
      .valves_write = valves_write,
      .valve_fault_mask = valve_fault_mask,
      .watchdog_kick = watchdog_kick,
  };
}

size_t fw_host_port_feed(fw_host_port *port, const uint8_t *bytes, size_t n) {
  size_t taken = 0;
  for (; taken < n && port->rx_count < FW_HOST_RX_BYTES; ++taken) {
    port->rx[(port->rx_head + port->rx_count) % FW_HOST_RX_BYTES] = bytes[taken];
    ++port->rx_count;
  }
  port->rx_dropped += (uint32_t)(n - taken);
  return taken;
}

size_t fw_host_port_take(fw_host_port *port, uint8_t *out, size_t cap) {
  const size_t n = port->tx_count < cap ? port->tx_count : cap;
  for (size_t i = 0; i < n; ++i) out[i] = port->tx[i];
  for (size_t i = n; i < port->tx_count; ++i) port->tx[i - n] = port->tx[i];
  port->tx_count -= n;
  return n;
}

float fw_host_port_wheel_V(const fw_host_port *port, uint8_t wheel, float supply_V) {
  const float magnitude = supply_V * (float)port->wheel_duty[wheel] / (float)FW_DUTY_FULL;
  return port->wheel_reverse[wheel] ? -magnitude : magnitude;
}
