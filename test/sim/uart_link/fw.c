/*
 * Test firmware: the command link (uart_avr.c + cmd.c) on the ATmega128, driven by the
 * simavr harness (harness.c) through the USART and a mailbox in SRAM:
 *   mb_loops      main loop iterations (the harness checks the loop never stalls)
 *   mb_busy_ms    set by the harness: the loop stops reading the link for that long
 *   mb_pattern    set by the harness: stall 30 ms, read 20 bytes, stall 30 ms (two losses
 *                 before the reader reaches the first)
 *   mb_burst      set by the harness: write that many 62-byte lines back to back; PG0 is
 *                 high during the burst, mb_burst_ok counts the lines queued
 *   mb_tx_dropped, mb_rx_lost   the driver's counters
 *   mb_hold       set by the harness: the loop stops reading the link (it still asks the
 *                 driver whether a stop line arrived: PG1 goes high when one has)
 *   mb_cli_ms     set by the harness: interrupts off that long (the USART overruns)
 *   mb_stops      stop lines the driver reported (uart_rx_poll)
 *
 * link_poll() is the main-loop code recommended for firmware/main.c: replies are kept when
 * the TX ring is momentarily full (the RX ring holds the input meanwhile), never dropped.
 */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <util/delay.h>

#include "clock.h"
#include "cmd.h"
#include "uart.h"

_Static_assert(UART_LOST == CMD_LOST, "uart.h and cmd.h disagree on the lost-input value");
_Static_assert(UART_STOP == CMD_STOP, "uart.h and cmd.h disagree on the stop-line value");

volatile uint32_t mb_loops;
volatile uint16_t mb_busy_ms;
volatile uint8_t mb_pattern;
volatile uint8_t mb_burst, mb_burst_ok;
volatile uint16_t mb_tx_dropped, mb_rx_lost;
volatile uint8_t mb_hold, mb_cli_ms, mb_stops;

static cmd_t cmd;
static nav_t nav; /* the settings' home (get/set), and the goal's */
static char reply[CMD_REPLY_MAX + 2];
static uint8_t reply_len;

/* `link`'s counters: the driver's, as the robot's firmware reports them. */
static void report(cmd_status_t *s)
{
	s->pose.x_mm = s->pose.y_mm = 0;
	s->pose.heading_cdeg = 0;
	s->nav_state = 0;
	s->nav_why = 0;
	s->tx_dropped = uart_tx_dropped();
	s->rx_lost = uart_rx_lost();
}

/* No odometry here: a pose is answered and forgotten. */
static void set_pose(int32_t x_mm, int32_t y_mm, int16_t h_cdeg)
{
	(void)x_mm;
	(void)y_mm;
	(void)h_cdeg;
}

static const FLASH cmd_hooks_t hooks = { report, set_pose };

/* Reads what the link received, executes complete lines, queues their answers. Bounded: at
 * most `budget` bytes per call (UART_RX_SIZE in the main loop). */
static void link_poll(uint8_t budget)
{
	for (uint8_t i = 0; i < budget; i++) {
		if (reply_len) {
			if (uart_tx_free() < reply_len)
				return; /* the answer waits; the input stays in the RX ring */
			uart_write(reply, reply_len);
			reply_len = 0;
		}
		int16_t c = uart_getc();
		if (c == UART_NONE)
			return;
		uint8_t n = cmd_feed(&cmd, c, reply, CMD_REPLY_MAX);
		if (n) {
			reply[n] = '\r';
			reply[n + 1] = '\n';
			reply_len = (uint8_t)(n + 2);
		}
	}
}

static void burst(uint8_t lines)
{
	char line[62];
	for (uint8_t i = 0; i < sizeof line - 2; i++)
		line[i] = (char)('a' + i % 26);
	line[sizeof line - 2] = '\r';
	line[sizeof line - 1] = '\n';
	PORTG |= (1 << PG0);
	uint8_t ok = 0;
	for (uint8_t i = 0; i < lines; i++) {
		line[0] = (char)('0' + i / 10);
		line[1] = (char)('0' + i % 10);
		ok = (uint8_t)(ok + uart_write(line, sizeof line));
	}
	PORTG &= (uint8_t) ~(1 << PG0);
	mb_burst_ok = ok;
}

int main(void)
{
	DDRG = (1 << PG0) | (1 << PG1);
	nav_init(&nav);
	settings_init(&settings, &nav);
	cmd_init(&cmd, &hooks);
	clock_init();
	uart_init();
	sei();
	for (;;) {
		mb_loops++;
		if (uart_rx_poll(clock_ms8()) & UART_RX_STOP) {
			mb_stops++;
			PORTG |= (1 << PG1);
		}
		if (!mb_hold)
			link_poll(UART_RX_SIZE);
		cmd.st.events = 0; /* a robot would apply them here */
		mb_tx_dropped = uart_tx_dropped();
		mb_rx_lost = uart_rx_lost();
		if (mb_burst) {
			burst(mb_burst);
			mb_burst = 0;
		}
		while (mb_busy_ms) {
			_delay_ms(1);
			mb_busy_ms--;
		}
		if (mb_cli_ms) {
			cli();
			for (uint8_t i = mb_cli_ms; i; i--)
				_delay_ms(1);
			sei();
			mb_cli_ms = 0;
		}
		if (mb_pattern) {
			_delay_ms(30);
			link_poll(20);
			_delay_ms(30);
			mb_pattern = 0;
		}
	}
}
