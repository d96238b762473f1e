/*
 * motor_avr.c: the robot API of motor.h, joining the portable controller (motor_ctl.c) to
 * the drivers (motor_pwm_avr.c, motor_encoder_avr.c). AVR only; main-loop context only
 * (not re-entrant, not for ISRs).
 *
 * Cost of motor_update(): when a step is due, the speed loop, the bridge and the odometry
 * with each wheel's own calibration (motor_cal, read at run time rather than folded into
 * compile-time constants: the price of calibrating without recompiling); otherwise a
 * compare, and motor_idle_ms() tells the main loop how long it may sleep. test_motor_loop
 * measures its cycles and stack; make bench prints the speed loop's share of the CPU.
 */
#include "motor.h"

#include "compiler.h"

static motor_ctl_t ctl;
static int16_t enc_last[MOTOR_SIDES]; /* encoder counters at the last step */

static void apply(void)
{
	motor_pwm_set(MOTOR_LEFT, ctl.w[MOTOR_LEFT].out.mode, ctl.w[MOTOR_LEFT].out.duty);
	motor_pwm_set(MOTOR_RIGHT, ctl.w[MOTOR_RIGHT].out.mode, ctl.w[MOTOR_RIGHT].out.duty);
}

void motor_init(void)
{
	motor_pwm_init(); /* bridge off first */
	motor_ctl_init(&ctl);
	motor_encoder_init();
	motor_encoder_read(&enc_last[MOTOR_LEFT], &enc_last[MOTOR_RIGHT]);
	apply();
}

void motor_set_wheels(int16_t left_mm_s, int16_t right_mm_s, uint32_t now_ms)
{
	motor_ctl_set(&ctl, left_mm_s, right_mm_s, now_ms);
}

void motor_drive(int16_t v_mm_s, int16_t w_cdeg_s, uint32_t now_ms)
{
	int16_t l, r;
	uint8_t scaled = motor_mix(v_mm_s, w_cdeg_s, MOTOR_SPEED_LIMIT_MM_S, &l, &r);
	motor_ctl_set(&ctl, l, r, now_ms);
	if (scaled)
		ctl.faults |= MOTOR_FAULT_CLAMPED;
}

void motor_stop(uint32_t now_ms)
{
	motor_ctl_stop(&ctl, now_ms);
	apply();
}

void motor_off(void)
{
	motor_ctl_off(&ctl);
	apply();
}

void motor_calibrate(uint32_t now_ms)
{
	motor_ctl_calibrate(&ctl, now_ms);
	apply();
}

uint8_t motor_calibrating(void)
{
	return ctl.state == MOTOR_STATE_CALIBRATE;
}

uint8_t motor_calibration_take(void)
{
	uint8_t r = ctl.cal_result;
	ctl.cal_result = MOTOR_CAL_NONE;
	return r;
}

/* The step itself, out of line: motor_update()'s test then saves no registers. */
static NOINLINE uint8_t update_step(uint32_t now_ms, odometry_t *odo)
{
	int16_t l, r;
	motor_encoder_read(&l, &r);
	/* Differences of the wrapping counters, modulo 2^16 (valid below 32768 counts, 18 m,
	 * between two steps). */
	int16_t dl = (int16_t)(uint16_t)((uint16_t)l - (uint16_t)enc_last[MOTOR_LEFT]);
	int16_t dr = (int16_t)(uint16_t)((uint16_t)r - (uint16_t)enc_last[MOTOR_RIGHT]);
	enc_last[MOTOR_LEFT] = l;
	enc_last[MOTOR_RIGHT] = r;
	motor_output_t out[MOTOR_SIDES];
	motor_ctl_step(&ctl, now_ms, dl, dr, out);
	apply(); /* the bridge first: the pose can wait 0.3 ms */
	if (odo)
		odometry_update(odo, dl, dr);
	return 1;
}

uint8_t motor_update(uint32_t now_ms, odometry_t *odo)
{
	/* motor_ctl_due(), inline: this runs on every main-loop pass (about 20 cycles). */
	if (ctl.stepped && (uint16_t)((uint16_t)now_ms - ctl.last_step_ms) < MOTOR_PERIOD_MS)
		return 0;
	return update_step(now_ms, odo);
}

uint8_t motor_idle_ms(uint32_t now_ms)
{
	uint16_t el = (uint16_t)((uint16_t)now_ms - ctl.last_step_ms);
	return (!ctl.stepped || el >= MOTOR_PERIOD_MS) ? 0 : (uint8_t)(MOTOR_PERIOD_MS - el);
}

void motor_get_status(motor_status_t *s)
{
	motor_ctl_status(&ctl, s);
}

int16_t motor_target(uint8_t side)
{
	return ctl.w[side].target;
}
