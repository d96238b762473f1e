/*
 * Test firmware: the whole motion module as the robot runs it (motor_init, motor_update
 * every main-loop pass with the 1 kHz clock, odometry), commanded by the harness through
 * a mailbox:
 *   mb_cmd_seq changes   -> motor_set_wheels(mb_left, mb_right) now;
 *   mb_keepalive = 1     -> the last command is re-sent every 100 ms (0: the timeout test);
 *   mb_done = 1          -> cli; sleep.
 * After every control step it publishes the status, the pose, the encoder counters and the
 * time of the last command, then toggles PG0 (the harness reads the mailbox on that edge).
 * PG1 is high during each motor_update() call: the harness measures its cycles.
 */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>

#include "clock.h"
#include "motor.h"
#include "odometry.h"

volatile int16_t mb_left, mb_right;
volatile uint8_t mb_cmd_seq, mb_keepalive, mb_done;
volatile motor_status_t mb_status;
volatile odometry_t mb_odo;
volatile int16_t mb_enc_l, mb_enc_r;
volatile uint32_t mb_now_ms, mb_last_cmd_ms;

static odometry_t odo;

int main(void)
{
	DDRG = (1 << PG0) | (1 << PG1);
	motor_init();
	clock_init();
	odometry_init(&odo);
	sei();
	set_sleep_mode(SLEEP_MODE_IDLE);
	uint8_t seq = 0;
	uint32_t last_cmd = 0;
	while (!mb_done) {
		uint32_t now = clock_ms();
		if (mb_cmd_seq != seq) {
			seq = mb_cmd_seq;
			motor_set_wheels(mb_left, mb_right, now);
			last_cmd = now;
		} else if (mb_keepalive && (uint32_t)(now - last_cmd) >= 100) {
			motor_set_wheels(mb_left, mb_right, now);
			last_cmd = now;
		}
		PORTG |= (1 << PG1);
		uint8_t stepped = motor_update(now, &odo);
		PORTG &= (uint8_t) ~(1 << PG1);
		if (stepped) {
			motor_status_t s;
			int16_t l, r;
			motor_get_status(&s);
			motor_encoder_read(&l, &r);
			mb_status = s;
			mb_odo = odo;
			mb_enc_l = l;
			mb_enc_r = r;
			mb_now_ms = now;
			mb_last_cmd_ms = last_cmd;
			PORTG ^= (1 << PG0);
		}
		sleep_mode();
	}
	motor_off();
	cli();
	sleep_cpu();
	for (;;)
		;
}
