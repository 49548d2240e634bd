/* ATmega2560 HAL: USART0 rings, Timer0 tick, Timer1/3 PWM, ADC scan, PORTC valves, AVR watchdog. */
#include "firmware/ports/avr/avr_port.h"

#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/wdt.h>
#include <util/atomic.h>

#include "firmware/core/messages.h"

#ifndef FW_AVR_BAUD
#define FW_AVR_BAUD 57600ul
#endif
/* The tachometer's voltage spans the ADC's 0..AVcc for -FULL_SCALE..+FULL_SCALE (mid-scale is
 * standstill); default: the lab wheels' 5000 rpm speed limit. */
#ifndef FW_AVR_TACH_FULL_SCALE_RAD_S
#define FW_AVR_TACH_FULL_SCALE_RAD_S 523.6f
#endif

/* 20 kHz PWM (above hearing, within an H-bridge's switching rate): 16 MHz / 800, fast PWM to ICR. */
#define PWM_TOP 799u
#define RX_BYTES 64u  /* a power of two: the indices wrap by masking */
#define TX_BYTES 128u

_Static_assert(TX_BYTES >= 2u * FW_MAX_WIRE_BYTES, "a report and a board_status fit at once");

static volatile uint32_t g_millis;
static volatile uint8_t g_rx[RX_BYTES];
static volatile uint8_t g_rx_head, g_rx_tail;
static volatile uint8_t g_tx[TX_BYTES];
static volatile uint8_t g_tx_head, g_tx_tail;
/* Per wheel: the sum and number of ADC samples since the last tach_read_rad_s(), at most
 * MAX_SAMPLES so that a 16-bit sum of 10-bit samples cannot overflow (256 ms without a report:
 * the mean is then of the first 64 ms). */
#define MAX_SAMPLES 64u
static volatile uint16_t g_adc_sum[FW_MAX_WHEELS];
static volatile uint8_t g_adc_count[FW_MAX_WHEELS];
static volatile uint8_t g_adc_channel;
static float g_tach_rad_s[FW_MAX_WHEELS]; /* the last mean: kept when no sample came since */

/* The tick also starts one ADC conversion: each wheel is sampled every 4 ms, 5 times per 20 ms
 * report. A free-running ADC would sample 40 times as often for 5 % of the CPU in its ISR. */
ISR(TIMER0_COMPA_vect) {
  ++g_millis;
  ADCSRA = (uint8_t)(ADCSRA | _BV(ADSC));
}

/* A byte that finds the ring full is dropped: the decoder's CRC refuses the damaged frame. */
ISR(USART0_RX_vect) {
  const uint8_t byte = UDR0;
  const uint8_t next = (uint8_t)((g_rx_head + 1u) & (RX_BYTES - 1u));
  if (next != g_rx_tail) {
    g_rx[g_rx_head] = byte;
    g_rx_head = next;
  }
}

ISR(USART0_UDRE_vect) {
  if (g_tx_tail == g_tx_head) {
    UCSR0B = (uint8_t)(UCSR0B & (uint8_t)~_BV(UDRIE0));
    return;
  }
  UDR0 = g_tx[g_tx_tail];
  g_tx_tail = (uint8_t)((g_tx_tail + 1u) & (TX_BYTES - 1u));
}

/* One conversion per channel in turn (13 ADC clocks at 125 kHz: 0.1 ms); the multiplexer is
 * switched between conversions, so no sample mixes two channels. */
ISR(ADC_vect) {
  const uint8_t ch = g_adc_channel;
  if (g_adc_count[ch] < MAX_SAMPLES) {
    g_adc_sum[ch] = (uint16_t)(g_adc_sum[ch] + ADC);
    ++g_adc_count[ch];
  }
  g_adc_channel = (uint8_t)((ch + 1u) & (FW_MAX_WHEELS - 1u));
  ADMUX = (uint8_t)(_BV(REFS0) | g_adc_channel);
}

static uint32_t millis(void *ctx) {
  (void)ctx;
  uint32_t now;
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) { now = g_millis; }
  return now;
}

static bool uart_read(void *ctx, uint8_t *byte) {
  (void)ctx;
  if (g_rx_tail == g_rx_head) return false;
  *byte = g_rx[g_rx_tail];
  g_rx_tail = (uint8_t)((g_rx_tail + 1u) & (RX_BYTES - 1u));
  return true;
}

static bool uart_write(void *ctx, const uint8_t *bytes, size_t n) {
  (void)ctx;
  const uint8_t used = (uint8_t)((uint8_t)(g_tx_head - g_tx_tail) & (TX_BYTES - 1u));
  if (n > (size_t)(TX_BYTES - 1u - used)) return false;
  for (size_t i = 0; i < n; ++i) {
    g_tx[g_tx_head] = bytes[i];
    g_tx_head = (uint8_t)((g_tx_head + 1u) & (TX_BYTES - 1u));
  }
  UCSR0B = (uint8_t)(UCSR0B | _BV(UDRIE0));
  return true;
}

/* Wheel i: its compare register, its timer's control register A and its COM bit (OC1A PB5 pin 11,
 * OC1B PB6 pin 12, OC3A PE3 pin 5, OC3B PE4 pin 2); direction on PA0..PA3 (pins 22..25). */
typedef struct {
  volatile uint16_t *ocr;
  volatile uint8_t *tccra;
  uint8_t com;
} pwm_channel;

static const pwm_channel kPwm[FW_MAX_WHEELS] = {
    {&OCR1A, &TCCR1A, _BV(COM1A1)},
    {&OCR1B, &TCCR1A, _BV(COM1B1)},
    {&OCR3A, &TCCR3A, _BV(COM3A1)},
    {&OCR3B, &TCCR3A, _BV(COM3B1)},
};

static void wheel_drive(void *ctx, uint8_t wheel, uint16_t duty, bool reverse) {
  (void)ctx;
  const pwm_channel *ch = &kPwm[wheel];
  /* Fast PWM holds the pin high for OCR + 1 of the TOP + 1 counts, so OCR = 0 still pulses: duty
   * 0 disconnects the compare output instead. */
  const uint16_t counts = (uint16_t)(((uint32_t)duty * (PWM_TOP + 1u) + 0x8000ul) >> 16);
  if (counts == 0u) {
    *ch->tccra = (uint8_t)(*ch->tccra & (uint8_t)~ch->com);
  } else {
    *ch->ocr = (uint16_t)(counts - 1u);
    *ch->tccra = (uint8_t)(*ch->tccra | ch->com);
  }
  const uint8_t pin = (uint8_t)(1u << wheel);
  PORTA = reverse ? (uint8_t)(PORTA | pin) : (uint8_t)(PORTA & (uint8_t)~pin);
}

/* The mean of the samples since the previous read: a boxcar over the report period, the
 * anti-aliasing filter in front of the host's estimator, for one float division per report. */
static float tach_read_rad_s(void *ctx, uint8_t wheel) {
  (void)ctx;
  uint16_t sum;
  uint8_t count;
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    sum = g_adc_sum[wheel];
    count = g_adc_count[wheel];
    g_adc_sum[wheel] = 0;
    g_adc_count[wheel] = 0;
  }
  if (count > 0u) {
    const float counts = (float)sum / (float)count;
    g_tach_rad_s[wheel] = (counts - 512.0f) * (FW_AVR_TACH_FULL_SCALE_RAD_S / 512.0f);
  }
  return g_tach_rad_s[wheel];
}

/* No driver diagnostics wired on this port: a board with fault pins reads them here. */
static bool wheel_fault(void *ctx, uint8_t wheel) {
  (void)ctx;
  (void)wheel;
  return false;
}

static void valves_write(void *ctx, uint8_t coil_mask) {
  (void)ctx;
  PORTC = coil_mask; /* PC0..PC7, Mega pins 37..30, high = coil energised */
}

static uint8_t valve_fault_mask(void *ctx) {
  (void)ctx;
  return 0u;
}

static void watchdog_kick(void *ctx) {
  (void)ctx;
  wdt_reset();
}

/* After a watchdog reset the watchdog stays enabled at its shortest timeout: switch it off
 * before main (avr-libc's wdt.h advice), so the start-up cannot reset the MCU again. */
void fw_avr_early_wdt_off(void) __attribute__((naked, used, section(".init3")));
void fw_avr_early_wdt_off(void) {
  MCUSR = 0;
  wdt_disable();
}

uint8_t fw_avr_strapped_wheel_count(void) {
  DDRA = (uint8_t)(DDRA & (uint8_t)~(_BV(PA4) | _BV(PA5)));
  PORTA = (uint8_t)(PORTA | _BV(PA4) | _BV(PA5));
  for (volatile uint8_t settle = 0; settle < 10u; ++settle) {
  }
  return (uint8_t)(1u + ((PINA >> PA4) & 3u));
}

void fw_avr_port_init(fw_hal *hal) {
  /* Outputs first, all off: direction PA0..PA3, PWM pins, valves. */
  PORTA = (uint8_t)(PORTA & 0xF0u);
  DDRA = (uint8_t)(DDRA | 0x0Fu);
  PORTB = (uint8_t)(PORTB & (uint8_t)~(_BV(PB5) | _BV(PB6)));
  DDRB = (uint8_t)(DDRB | _BV(PB5) | _BV(PB6));
  PORTE = (uint8_t)(PORTE & (uint8_t)~(_BV(PE3) | _BV(PE4)));
  DDRE = (uint8_t)(DDRE | _BV(PE3) | _BV(PE4));
  PORTC = 0;
  DDRC = 0xFF;

  /* Timer1 and Timer3: fast PWM, TOP = ICR (mode 14), no prescaler; outputs connected per wheel. */
  ICR1 = PWM_TOP;
  TCCR1A = _BV(WGM11);
  TCCR1B = (uint8_t)(_BV(WGM13) | _BV(WGM12) | _BV(CS10));
  ICR3 = PWM_TOP;
  TCCR3A = _BV(WGM31);
  TCCR3B = (uint8_t)(_BV(WGM33) | _BV(WGM32) | _BV(CS30));

  /* Timer0: CTC at 16 MHz / 64 / 250 = 1 kHz. */
  TCCR0A = _BV(WGM01);
  OCR0A = 249;
  TCCR0B = (uint8_t)(_BV(CS01) | _BV(CS00));
  TIMSK0 = _BV(OCIE0A);

  /* USART0, 8N1, double speed (smaller baud error at 16 MHz: 57600 Bd is 57143, -0.8 %). */
  UCSR0A = _BV(U2X0);
  UBRR0 = (uint16_t)((F_CPU + 4ul * FW_AVR_BAUD) / (8ul * FW_AVR_BAUD) - 1ul);
  UCSR0C = (uint8_t)(_BV(UCSZ01) | _BV(UCSZ00));
  UCSR0B = (uint8_t)(_BV(RXEN0) | _BV(TXEN0) | _BV(RXCIE0));

  /* ADC: AVcc reference, 16 MHz / 128 = 125 kHz clock, a conversion per tick over ADC0..ADC3. */
  DIDR0 = 0x0F;
  ADMUX = _BV(REFS0);
  ADCSRA = (uint8_t)(_BV(ADEN) | _BV(ADIE) | _BV(ADPS2) | _BV(ADPS1) | _BV(ADPS0));

  /* 60 ms: many polls (each well under 1 ms), yet a stuck core stops the outputs quickly. */
  wdt_enable(WDTO_60MS);

  *hal = (fw_hal){
      .ctx = 0,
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
  sei();
}
