/*
 * Test firmware: the navigation (src/nav) on the ATmega128, driven by the simavr harness
 * (harness.c) through a mailbox in SRAM and two pins on port G, as test/sim/fuzzy_avr does
 * (test/lib/fw_mailbox.h): each request is in mb_in, each answer in mb_out, and the bracket
 * holds exactly one nav_step() call.
 * mb_in, little-endian: op (0 step, 1 goal + go), pose x, y (int32), heading (int16), goal x,
 * y (int32), tolerance (uint16), ranges 5 x uint16, fault mask, fresh mask, now (uint32).
 * mb_out: nav_output_t's fields in declaration order, little-endian, no padding.
 * Op 2 checks the AVR's multiplies instead: a, b (int16) at 1 and 3 in, fx_mul16(a, b) and
 * fx_mul16su(a, b) (int32 each) out.
 * mb_sp: the stack pointer just before the call, so that the harness can tell nav_step()'s
 * own stack from the painted peak.
 */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>

/* by its path: the test firmware's build searches include/ only */
#include "../../lib/fw_mailbox.h"
#include "fixmath.h"
#include "nav.h"

#define IN_SIZE  39
#define OUT_SIZE 25

volatile uint8_t mb_in[IN_SIZE], mb_out[OUT_SIZE];
volatile uint8_t mb_done;
volatile int8_t mb_init_status;
volatile uint16_t mb_nav_size;
volatile uint16_t mb_sp; /* SP just before nav_step(): what the caller already uses */

static nav_t nav;

static uint32_t get(uint8_t at, uint8_t bytes)
{
	uint32_t v = 0;
	while (bytes--)
		v = (v << 8) | mb_in[at + bytes];
	return v;
}

static uint8_t put(uint8_t at, uint32_t v, uint8_t bytes)
{
	for (uint8_t i = 0; i < bytes; i++, v >>= 8)
		mb_out[at + i] = (uint8_t)v;
	return (uint8_t)(at + bytes);
}

int main(void)
{
	fw_mailbox_init();
	mb_nav_size = sizeof(nav_t);
	mb_init_status = (int8_t)nav_init(&nav);
	nav_pose_t pose;
	nav_sonar_t sonar;
	nav_output_t out;

	fw_mailbox_calibrate();
	while (!fw_mailbox_next(&mb_done)) {
		pose.x_mm = (int32_t)get(1, 4);
		pose.y_mm = (int32_t)get(5, 4);
		pose.heading_cdeg = (int16_t)get(9, 2);
		for (uint8_t i = 0; i < ROBOT_SONAR_COUNT; i++)
			sonar.range_cm[i] = (uint16_t)get((uint8_t)(21 + 2 * i), 2);
		sonar.fault_mask = mb_in[31];
		sonar.fresh_mask = mb_in[32];
		sonar.partial_mask = mb_in[37];
		uint32_t now = get(33, 4);
		if (mb_in[0] == 2) {
			int16_t a = (int16_t)get(1, 2), b = (int16_t)get(3, 2);
			put(put(0, (uint32_t)fx_mul16(a, b), 4), (uint32_t)fx_mul16su(a, (uint16_t)b), 4);
			fw_mailbox_answered();
			continue;
		}
		if (mb_in[0] == 1) {
			nav_set_goal(&nav, (int32_t)get(11, 4), (int32_t)get(15, 4), (uint16_t)get(19, 2));
			nav_go(&nav);
		}
		mb_sp = SP;
		fw_mailbox_bracket_open();
		nav_step(&nav, &pose, &sonar, now, &out);
		fw_mailbox_bracket_close();
		uint8_t at = put(0, (uint16_t)out.v_mm_s, 2);
		at = put(at, (uint16_t)out.omega_cdeg_s, 2);
		at = put(at, out.state, 1);
		at = put(at, out.why, 2);
		at = put(at, out.has_p, 1);
		at = put(at, out.p_sensor, 1);
		at = put(at, out.d_mm, 2);
		at = put(at, (uint16_t)out.alpha_cdeg, 2);
		at = put(at, (uint16_t)out.theta_cdeg, 2);
		at = put(at, out.side, 1);
		at = put(at, (uint16_t)out.heading_cmd_cdeg, 2);
		at = put(at, out.goal_dist_mm, 4);
		at = put(at, out.path_mm, 2);
		put(at, out.blind_mask, 1);
		fw_mailbox_answered();
	}
	cli();
	sleep_cpu();
	for (;;)
		;
}
