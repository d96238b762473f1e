/*
 * The PWM test's script, shared by the test firmware (fw.c) and its harness (harness.c):
 * one row every MOTOR_PWM_ROW_MS, both motors at once (different values, so that a swapped
 * channel shows). Duty: -1024..1024 of full, as motor_pwm_set() takes it.
 */
#ifndef MOTOR_PWM_TABLE_H
#define MOTOR_PWM_TABLE_H

#include "motor.h"

#define MOTOR_PWM_ROW_MS 20

typedef struct {
	uint8_t mode_l;
	int16_t duty_l;
	uint8_t mode_r;
	int16_t duty_r;
} motor_pwm_row_t;

static const motor_pwm_row_t motor_pwm_rows[] = {
	{ MOTOR_COAST, 0, MOTOR_COAST, 0 },
	{ MOTOR_DRIVE, 512, MOTOR_DRIVE, -512 },
	{ MOTOR_DRIVE, 102, MOTOR_DRIVE, 1023 },
	{ MOTOR_DRIVE, -256, MOTOR_DRIVE, 768 },
	{ MOTOR_DRIVE, 1024, MOTOR_DRIVE, 1 },
	{ MOTOR_DRIVE, 10, MOTOR_DRIVE, -1024 },
	{ MOTOR_BRAKE, 0, MOTOR_DRIVE, 300 },
	{ MOTOR_DRIVE, -900, MOTOR_BRAKE, 0 },
	{ MOTOR_DRIVE, 0, MOTOR_DRIVE, 0 },        /* EN low, direction kept */
	{ MOTOR_DRIVE, 5000, MOTOR_DRIVE, -5000 }, /* clamped to full */
	{ MOTOR_DRIVE, 333, MOTOR_DRIVE, 333 },
	/* PWM mostly high -> EN low while the other side makes no port write: the pin must
	 * still drop (simavr leaves a disconnected compare pin where the PWM left it). */
	{ MOTOR_DRIVE, 1000, MOTOR_DRIVE, 1024 },
	{ MOTOR_DRIVE, 0, MOTOR_DRIVE, 1024 },
	{ MOTOR_DRIVE, -1000, MOTOR_DRIVE, 1024 },
	{ MOTOR_DRIVE, -1000, MOTOR_DRIVE, 0 },
	{ MOTOR_DRIVE, 0, MOTOR_DRIVE, 0 },
	{ MOTOR_COAST, 0, MOTOR_COAST, 0 },
};

#define MOTOR_PWM_ROWS (sizeof motor_pwm_rows / sizeof motor_pwm_rows[0])

#endif
