/*
 * Test firmware for robotsim's early ends and contacts: a robot that sees nothing and does
 * what it is told to. It prints the boot banner, then for each line received on the
 * command link:
 *   say TEXT     sends TEXT back as a line of its own (e.g. "say ev=blocked t=1 why=0400")
 *   state N      publishes navigation state N in robot_snapshot (as a control step would)
 *   drive N      both motors forward at duty N of 1024 (0..1024, open loop), 0: braked
 * Anything else is ignored (robotsim's pose, goal and go). Until told to drive the motors
 * stay off: the body does not move, so robotsim's "no motion for 5 s" rule is what ends a
 * stopped run.
 */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>

#include "motor.h"
#include "sleep_idle.h"
#include "snapshot.h"
#include "uart.h"

volatile robot_snapshot_t robot_snapshot;

static char line[65]; /* NUL-terminated when a line is run */
static uint8_t len;

/* Sends the NUL-terminated s as a line. */
static void send(const char *s)
{
	char buf[72];
	uint8_t k = 0;
	while (*s && k < sizeof buf - 2)
		buf[k++] = *s++;
	buf[k++] = '\r';
	buf[k++] = '\n';
	while (!uart_write(buf, k))
		; /* the ring drains under interrupts */
}

static uint8_t starts(const char *p)
{
	uint8_t i = 0;
	for (; p[i]; i++)
		if (i >= len || line[i] != p[i])
			return 0;
	return 1;
}

static void run_line(void)
{
	line[len] = '\0';
	if (starts("say ")) {
		send(line + 4);
	} else if (starts("state ")) {
		uint8_t st = 0;
		for (uint8_t i = 6; i < len && line[i] >= '0' && line[i] <= '9'; i++)
			st = (uint8_t)(st * 10 + (line[i] - '0'));
		robot_snapshot.seq++;
		robot_snapshot.state = st;
		robot_snapshot.seq++;
	} else if (starts("drive ")) {
		int16_t duty = 0;
		for (uint8_t i = 6; i < len && line[i] >= '0' && line[i] <= '9' && duty <= 1024; i++)
			duty = (int16_t)(duty * 10 + (line[i] - '0'));
		for (uint8_t side = MOTOR_LEFT; side <= MOTOR_RIGHT; side++)
			motor_pwm_set(side, duty ? MOTOR_DRIVE : MOTOR_BRAKE, duty);
	}
}

int main(void)
{
	motor_pwm_init();
	uart_init();
	set_sleep_mode(SLEEP_MODE_IDLE);
	sei();
	send("boot reset=power fw=test-early-end");
	for (;;) {
		int16_t c = uart_getc();
		if (c == UART_NONE) {
			cli();
			if (!uart_rx_pending())
				sleep_idle_once();
			sei();
			continue;
		}
		if (c == '\n') {
			run_line();
			len = 0;
		} else if (c >= 0x20 && c < 0x7f && len < sizeof line - 1) {
			line[len++] = (char)c;
		}
	}
}
