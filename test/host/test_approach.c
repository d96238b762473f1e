/* Host tests of giving way to movers (src/nav/approach.c, approach.h). */
#include <string.h>

#include "approach.h"
#include "fixmath.h"
#include "testlib.h"

#define SCAN_US 100000u /* the default: 5 sensors x 20 ms */

static approach_t a;
static nav_sonar_t now;
static approach_input_t in;
static nav_output_t out;
static int16_t heading; /* cdeg, integrated from the steps' commands */

/* The navigation's output of a step: driving at v, turning at w, path clear. */
static void nav_says(int16_t v, int16_t w)
{
	memset(&out, 0, sizeof out);
	out.state = NAV_DRIVING;
	out.v_mm_s = v;
	out.omega_cdeg_s = w;
	out.path_mm = NAV_PATH_CLEAR;
}

static void fresh(void)
{
	approach_init(&a);
	memset(&in, 0, sizeof in);
	memset(&now, 0, sizeof now);
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++)
		now.range_cm[i] = 300;
	in.scan_us = SCAN_US;
	in.now = &now;
	heading = 0;
}

/* One control step (40 ms) in which sensor i (or none: i < 0) has readings r0 (newest),
 * r1, r2; returns approach_step()'s mask. The heading follows the output. */
static uint8_t step(int i, uint16_t r0, uint16_t r1, uint16_t r2, uint8_t running)
{
	in.look_mask = 0;
	if (i >= 0) {
		in.cm[i][0] = r0;
		in.cm[i][1] = r1;
		in.cm[i][2] = r2;
		in.look_mask = (uint8_t)(1u << i);
		now.range_cm[i] = r1; /* the median */
	}
	uint8_t seen = approach_step(&a, &in, running, heading, &out);
	heading = fx_wrap_cdeg((int32_t)heading + out.omega_cdeg_s / 25);
	return seen;
}

/* Drives at v for a second with nothing near, so that the speed bound is v. */
static void cruise(int16_t v)
{
	for (int k = 0; k < 25; k++) {
		nav_says(v, 0);
		step(-1, 0, 0, 0, 1);
	}
}

TEST(test_approach_own_motion_is_no_approach)
{
	fresh();
	cruise(250);
	/* Driving at 25 cm/s toward a wall: 2.5 cm a scan, and 5 cm (own + 2.5): explained. */
	nav_says(250, 0);
	CHECK_EQ(step(1, 145, 147, 150, 1), 0);
	nav_says(250, 0);
	CHECK_EQ(step(1, 145, 150, 155, 1), 0);
	CHECK_EQ(out.state, NAV_DRIVING);
	CHECK_EQ(out.v_mm_s, 250);
	/* 6 cm a scan while driving at 2.5: 35 cm/s beyond its own motion: a walker. */
	nav_says(250, 0);
	CHECK_EQ(step(1, 138, 144, 150, 1), 0x02);
	CHECK_EQ(out.state, NAV_YIELD);
	CHECK_EQ(out.v_mm_s, 0);
	CHECK_EQ(out.omega_cdeg_s, 0);
}

TEST(test_approach_at_rest_a_slower_walker_is_seen)
{
	fresh();
	cruise(0);
	/* At rest, 3 cm a scan (30 cm/s) is enough; 2 cm is not. */
	nav_says(0, 0);
	CHECK_EQ(step(4, 144, 147, 150, 1), 0x10);
	fresh();
	cruise(0);
	nav_says(0, 0);
	CHECK_EQ(step(4, 146, 148, 150, 1), 0);
}

TEST(test_approach_ghosts_dropouts_jumps_and_far_returns_are_not_walkers)
{
	static const struct {
		uint16_t r0, r1, r2;
		const char *what;
	} cases[] = {
		{ 148, 100, 150, "a ghost: one short reading between two longer" },
		{ 100, 148, 150, "a ghost as the newest: a jump" },
		{ 140, 148, 300, "a lost echo (its range) before" },
		{ 100, 140, 150, "a fall of 40 cm in a scan: something new in the cone" },
		{ 176, 180, 200, "20 cm then 4: a post entering the cone's edge" },
		{ 190, 200, 204, "4 cm then 10: accelerating beyond a factor of two" },
		{ 194, 200, 206, "steady, but the oldest beyond the watched range" },
		{ 150, 150, 156, "no fall in the last scan" },
	};
	for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
		fresh();
		cruise(0);
		nav_says(0, 0);
		uint8_t seen = step(2, cases[k].r0, cases[k].r1, cases[k].r2, 1);
		CHECK_MSG(seen == 0, "%s: seen", cases[k].what);
		CHECK_MSG(out.state == NAV_DRIVING, "%s: state %d", cases[k].what, out.state);
	}
	/* Within range and steady: seen (by the left sensor, so it waits). */
	fresh();
	cruise(0);
	nav_says(0, 0);
	CHECK_EQ(step(4, 188, 194, 200, 1), 0x10);
}

TEST(test_approach_waits_then_drives_on)
{
	fresh();
	cruise(250);
	nav_says(250, 0);
	CHECK_EQ(step(0, 138, 144, 150, 1), 0x01);
	/* A side sensor: it waits in place, APPROACH_WAIT_STEPS steps after the last approach. */
	for (int k = 1; k < APPROACH_WAIT_STEPS; k++) {
		nav_says(250, 500);
		step(-1, 0, 0, 0, 1);
		CHECK_MSG(out.state == NAV_YIELD && out.v_mm_s == 0 && out.omega_cdeg_s == 0,
		          "step %d: state %d v %d", k, out.state, out.v_mm_s);
	}
	/* Seen again while waiting: the wait starts over. */
	nav_says(250, 0);
	CHECK_EQ(step(0, 120, 126, 132, 1), 0x01);
	for (int k = 1; k < APPROACH_WAIT_STEPS; k++) {
		nav_says(250, 0);
		step(-1, 0, 0, 0, 1);
		CHECK_EQ(out.state, NAV_YIELD);
	}
	nav_says(250, 500);
	step(-1, 0, 0, 0, 1);
	CHECK_EQ(out.state, NAV_DRIVING);
	CHECK_EQ(out.v_mm_s, 250);
	CHECK_EQ(out.omega_cdeg_s, 500);
}

TEST(test_approach_not_while_turning)
{
	fresh();
	cruise(0);
	/* Turning at 60 deg/s (from the step after it was told to): ranges mean nothing. */
	nav_says(0, 6000);
	step(-1, 0, 0, 0, 1);
	for (int k = 0; k < 10; k++) {
		nav_says(0, 6000);
		CHECK_EQ(step(2, 130, 140, 150, 1), 0);
	}
	/* The turn stops; the bound falls (10 deg/s a step) below the quiet rate at once, and
	 * what a slant could explain at 150 cm shrinks with it: seen again within a few steps. */
	int seen_at = -1;
	for (int k = 0; k < 20 && seen_at < 0; k++) {
		nav_says(0, 0);
		if (step(4, 130, 140, 150, 1))
			seen_at = k;
	}
	CHECK_MSG(seen_at >= 1 && seen_at <= 8, "seen again after %d steps", seen_at);
	/* Turning at 20 deg/s: a wall at the steepest slant that still echoes (30 deg), at
	 * 150 cm, seems to close at r·ω·tan(slant) = 30 cm/s, 3 cm a scan: allowed for; 10 cm
	 * a scan is a walker. */
	fresh();
	for (int k = 0; k < 25; k++) {
		nav_says(0, 2000);
		step(-1, 0, 0, 0, 1);
	}
	nav_says(0, 2000);
	CHECK_EQ(step(0, 140, 145, 150, 1), 0);
	nav_says(0, 2000);
	CHECK_EQ(step(0, 130, 140, 150, 1), 0x01);
}

/* One step as step() does, but with the heading as the odometry measured it (h), not as
 * the commands would have turned it. */
static uint8_t step_heading(int i, uint16_t r0, uint16_t r1, uint16_t r2, int16_t h)
{
	heading = h;
	uint8_t seen = step(i, r0, r1, r2, 1);
	heading = h;
	return seen;
}

TEST(test_approach_the_turn_made_not_the_turn_told)
{
	/* Weaving past an obstacle: told +-90 deg/s turn by turn, the wheels follow a fraction
	 * of it and the heading swings by 0.4 deg a step (10 deg/s): the ranges still compare,
	 * and a walker 10 cm a scan nearer is seen. */
	fresh();
	cruise(0);
	int16_t h = 0;
	for (int k = 0; k < 25; k++) {
		nav_says(0, (k & 1) ? 9000 : -9000);
		h = (int16_t)((k & 1) ? 40 : 0);
		step_heading(-1, 0, 0, 0, h);
	}
	nav_says(0, -9000);
	CHECK_EQ(step_heading(2, 130, 140, 150, 0), 0x04);
	/* Told to stop turning while the heading still turns at 90 deg/s (360 cdeg a step):
	 * the turn made keeps the test shut. */
	fresh();
	cruise(0);
	h = 0;
	for (int k = 0; k < 10; k++) {
		nav_says(0, 0);
		h = (int16_t)(h + 360);
		CHECK_EQ(step_heading(k < 5 ? -1 : 2, 130, 140, 150, h), 0);
	}
}

TEST(test_approach_speed_bound_outlasts_the_stop)
{
	fresh();
	cruise(250);
	/* The navigation stops: for a while the wheels may still turn, so 4.5 cm a scan (2.5
	 * of them its own at full speed) is still explained ... */
	nav_says(0, 0);
	CHECK_EQ(step(3, 141, 145, 150, 1), 0);
	/* ... and once the bound has fallen (4 cm/s a step), it is not. */
	for (int k = 0; k < 20; k++) {
		nav_says(0, 0);
		step(-1, 0, 0, 0, 1);
	}
	nav_says(0, 0);
	CHECK_EQ(step(3, 141, 145, 150, 1), 0x08);
}

/* Runs steps until the phase leaves `phase` (at most n); returns how many. */
static int steps_in(uint8_t phase, int n, uint16_t path_mm)
{
	int k = 0;
	while (a.phase == phase && k < n) {
		nav_says(250, 0);
		out.path_mm = path_mm;
		step(-1, 0, 0, 0, 1);
		k++;
	}
	return k;
}

TEST(test_approach_head_on_steps_aside_then_waits)
{
	fresh();
	cruise(250);
	now.range_cm[0] = 80; /* the right is nearer: it steps aside to the left */
	now.range_cm[4] = 150;
	nav_says(250, 0);
	CHECK_EQ(step(2, 150, 160, 170, 1), 0x04);
	CHECK_EQ(a.phase, APPROACH_TURN);
	CHECK_EQ(a.aside_cdeg, 9000);
	CHECK_EQ(out.state, NAV_YIELD);
	CHECK_EQ(out.v_mm_s, 0);
	CHECK(out.omega_cdeg_s > 0);
	/* The quarter turn, in place. */
	int turned = steps_in(APPROACH_TURN, 200, NAV_PATH_CLEAR);
	CHECK_EQ(a.phase, APPROACH_ASIDE);
	CHECK_MSG(heading > 7000 && heading < 9100, "turned to %d cdeg in %d steps", heading, turned);
	/* The drive aside, until its swept path has a return within the clearance. */
	nav_says(250, 0);
	step(-1, 0, 0, 0, 1);
	CHECK_EQ(out.v_mm_s, APPROACH_ASIDE_MM_S);
	CHECK_EQ(out.state, NAV_YIELD);
	int drove = steps_in(APPROACH_ASIDE, 30, NAV_PATH_CLEAR);
	CHECK_EQ(drove, 30);
	steps_in(APPROACH_ASIDE, 1, APPROACH_ASIDE_CLEAR_MM - 1);
	CHECK_EQ(a.phase, APPROACH_WAIT);
	CHECK_EQ(out.v_mm_s, 0);
	/* Then it waits APPROACH_WAIT_STEPS steps, and drives on. */
	int waited = 0;
	for (int k = 0; k < 300; k++) {
		nav_says(250, 0);
		step(-1, 0, 0, 0, 1);
		if (out.state != NAV_YIELD)
			break;
		CHECK(out.v_mm_s == 0 && out.omega_cdeg_s == 0);
		waited++;
	}
	CHECK_EQ(waited, APPROACH_WAIT_STEPS);
	CHECK_EQ(out.state, NAV_DRIVING);
	CHECK_EQ(out.v_mm_s, 250);
}

TEST(test_approach_aside_drive_is_bounded_and_the_side_rule)
{
	fresh();
	cruise(0);
	/* Left nearer: to the right. */
	now.range_cm[3] = 60;
	nav_says(0, 0);
	CHECK_EQ(step(2, 150, 160, 170, 1), 0x04);
	CHECK_EQ(a.aside_cdeg, -9000);
	steps_in(APPROACH_TURN, 200, NAV_PATH_CLEAR);
	CHECK_EQ(a.phase, APPROACH_ASIDE);
	CHECK_EQ(steps_in(APPROACH_ASIDE, 1000, NAV_PATH_CLEAR), APPROACH_ASIDE_STEPS);
	CHECK_EQ(a.phase, APPROACH_WAIT);
	/* A tie keeps to the right; a faulty sensor is not free. */
	fresh();
	cruise(0);
	nav_says(0, 0);
	step(2, 150, 160, 170, 1);
	CHECK_EQ(a.aside_cdeg, -9000);
	fresh();
	cruise(0);
	now.fault_mask = 0x01;
	nav_says(0, 0);
	step(2, 150, 160, 170, 1);
	CHECK_EQ(a.aside_cdeg, 9000);
	/* A turn that cannot be done ends in waiting. */
	fresh();
	cruise(0);
	nav_says(0, 0);
	step(2, 150, 160, 170, 1);
	int k;
	for (k = 0; k < 1000 && a.phase == APPROACH_TURN; k++) {
		nav_says(0, 0);
		approach_step(&a, &in, 1, 0, &out); /* the heading never changes */
		in.look_mask = 0;
	}
	CHECK_EQ(k, APPROACH_ASIDE_STEPS - 1);
	CHECK_EQ(a.phase, APPROACH_WAIT);
}

TEST(test_approach_leaves_faults_and_idle_alone)
{
	fresh();
	cruise(0);
	nav_says(0, 0);
	CHECK_EQ(step(4, 144, 147, 150, 1), 0x10);
	CHECK_EQ(out.state, NAV_YIELD);
	/* A fault stop stays a fault stop, and ends the waiting. */
	nav_says(0, 0);
	out.state = NAV_FAULT;
	step(-1, 0, 0, 0, 1);
	CHECK_EQ(out.state, NAV_FAULT);
	CHECK_EQ(a.phase, APPROACH_NONE);
	/* Not driving: nothing is overridden, whatever approaches. */
	nav_says(0, 0);
	out.state = NAV_IDLE;
	CHECK_EQ(step(4, 144, 147, 150, 0), 0x10);
	CHECK_EQ(out.state, NAV_IDLE);
	CHECK_EQ(a.phase, APPROACH_NONE);
	/* A long scan is taken as 0.5 s: the test is only stricter. */
	fresh();
	cruise(0);
	in.scan_us = 4000000u;
	nav_says(0, 0);
	CHECK_EQ(step(4, 144, 147, 150, 1), 0);
	nav_says(0, 0);
	CHECK_EQ(step(4, 130, 145, 160, 1), 0x10);
}
