/*
 * Test firmware: the H-bridge driver (motor_pwm_avr.c) through the rows of table.h, one
 * every MOTOR_PWM_ROW_MS. After applying a row it toggles PG0, so that the harness knows
 * when each row's pin levels begin. Ends with cli; sleep.
 */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>

#include "clock.h"
#include "motor.h"
#include "table.h"

volatile uint8_t mb_row; /* the row applied last */

int main(void)
{
	DDRG = (1 << PG0);
	motor_pwm_init();
	clock_init();
	sei();
	set_sleep_mode(SLEEP_MODE_IDLE);
	for (uint8_t i = 0; i < MOTOR_PWM_ROWS; i++) {
		uint32_t start = clock_ms();
		motor_pwm_set(MOTOR_LEFT, motor_pwm_rows[i].mode_l, motor_pwm_rows[i].duty_l);
		motor_pwm_set(MOTOR_RIGHT, motor_pwm_rows[i].mode_r, motor_pwm_rows[i].duty_r);
		mb_row = i;
		PORTG ^= (1 << PG0);
		while ((uint32_t)(clock_ms() - start) < MOTOR_PWM_ROW_MS)
			sleep_mode();
	}
	cli();
	sleep_cpu();
	for (;;)
		;
}
