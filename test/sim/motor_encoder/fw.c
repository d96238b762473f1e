/*
 * Test firmware: the encoder driver (motor_encoder_avr.c) alone. It publishes both counts
 * in mb_left / mb_right after every wake-up (encoder interrupts, the 1 kHz tick) until the
 * harness sets mb_done; then cli; sleep.
 */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>

#include "clock.h"
#include "motor.h"

volatile int16_t mb_left, mb_right;
volatile uint8_t mb_done;

int main(void)
{
	motor_encoder_init();
	clock_init();
	sei();
	set_sleep_mode(SLEEP_MODE_IDLE);
	while (!mb_done) {
		int16_t l, r;
		motor_encoder_read(&l, &r);
		mb_left = l;
		mb_right = r;
		sleep_mode();
	}
	cli();
	sleep_cpu();
	for (;;)
		;
}
