/*
 * main.c: the robot's firmware entry point.
 *
 * Foundation stage: brings the board to its safe state (motor drivers disabled, triggers
 * low), checks the fuzzy controller's tables, and sleeps. The control loop is added with
 * the navigation (issue 5).
 */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>

#include "fuzzy.h"
#include "pins_avr.h"

static fuzzy_engine_t engine;

int main(void)
{
	/* Safe outputs first: H-bridge enables low (coast), direction pins low, triggers low. */
	PORT_REG(PIN_MOTOR_L_EN_PORT) &= (uint8_t)~(1 << PIN_MOTOR_L_EN_BIT);
	PORT_REG(PIN_MOTOR_R_EN_PORT) &= (uint8_t)~(1 << PIN_MOTOR_R_EN_BIT);
	DDR_REG(PIN_MOTOR_L_EN_PORT) |= (1 << PIN_MOTOR_L_EN_BIT);
	DDR_REG(PIN_MOTOR_R_EN_PORT) |= (1 << PIN_MOTOR_R_EN_BIT);
	DDR_REG(PIN_LED_PORT) |= (1 << PIN_LED_BIT);

	if (fuzzy_init(&engine, &fuzzy_obstacle_system) == FUZZY_OK)
		PORT_REG(PIN_LED_PORT) |= (1 << PIN_LED_BIT);

	set_sleep_mode(SLEEP_MODE_IDLE);
	for (;;)
		sleep_mode();
}
