/*
 * simavr test of the encoder driver (fw.c) against the wheel_encoder part: both wheels,
 * both directions, slow and fast (twice the robot's top speed), reversals, a wheel rocking
 * on an A edge, and A glitches shorter than the ISR's latency. After each phase the wheels
 * rest and the firmware's counts must equal the part's (what the pins showed) and the
 * wheel's travel in counts (to one count). Also measures the ISR's cycles.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <sim_cycle_timers.h>

#include "parts/wheel_encoder.h"
#include "board.h"
#include "drive_rig.h"
#include "harness.h"
#include "robot.h"
#include "simboard.h"
#include "testlib.h"

#define MM_PER_COUNT (M_PI * ROBOT_WHEEL_DIAMETER_UM / 1000.0 / ROBOT_ENC_COUNTS_PER_REV)

typedef double (*speed_fn)(int side, double t); /* mm/s at t s into the phase */

typedef struct {
	simboard_t board;
	wheel_encoder_t enc[2];
	long a_left, a_right, a_done;
	double travel[2]; /* mm, integrated by the harness */
	speed_fn speed;
	double phase_t; /* s into the phase */
	avr_cycle_count_t step_cycles;
	/* ISR cost */
	harness_isr_t isr; /* the left encoder's interrupt */
} run_t;

static run_t run;

static avr_cycle_count_t on_step(struct avr_t *avr, avr_cycle_count_t when, void *param)
{
	(void)param;
	double dt = (double)run.step_cycles / avr->frequency;
	if (!run.speed)
		return when + run.step_cycles; /* resting, or moved by hand: leave the windows */
	for (int s = 0; s < 2; s++) {
		double v = run.speed(s, run.phase_t);
		wheel_encoder_move(&run.enc[s], v * dt, dt);
		run.travel[s] += v * dt;
	}
	run.phase_t += dt;
	return when + run.step_cycles;
}

/* Runs a phase for `seconds`, then lets the wheels rest 20 ms and compares the counts. */
static void phase(const char *name, speed_fn f, double seconds)
{
	run.speed = f;
	run.phase_t = 0;
	simboard_run(&run.board, seconds, NULL);
	run.speed = NULL;
	simboard_run(&run.board, 0.02, NULL);
	for (int s = 0; s < 2; s++) {
		int16_t fw = (int16_t)harness_peek16(&run.board, s ? run.a_right : run.a_left);
		int64_t shown = wheel_encoder_count(&run.enc[s]);
		double want = run.travel[s] / MM_PER_COUNT;
		CHECK_MSG(fw == (int16_t)shown, "%s, %s wheel: firmware %d, pins showed %lld", name,
		          s ? "right" : "left", fw, (long long)shown);
		CHECK_MSG(fabs(fw - want) <= 1.0, "%s, %s wheel: firmware %d, travel %.2f counts", name,
		          s ? "right" : "left", fw, want);
	}
	printf("  %-34s counts %6d %6d  travel %8.2f %8.2f counts\n", name,
	       (int16_t)harness_peek16(&run.board, run.a_left),
	       (int16_t)harness_peek16(&run.board, run.a_right), run.travel[0] / MM_PER_COUNT,
	       run.travel[1] / MM_PER_COUNT);
}

static double v_cruise(int s, double t)
{
	(void)t;
	return s ? -150.0 : 300.0;
}

static double v_fast(int s, double t)
{
	(void)t;
	return s ? 1000.0 : -600.0;
}

static double v_slow(int s, double t)
{
	(void)t;
	return s ? 5.0 : -3.0;
}

static double v_wobble(int s, double t)
{
	return (s ? 250.0 : 180.0) * sin(2 * M_PI * (s ? 7.0 : 5.0) * t);
}

TEST(test_motor_encoder_counts_match_travel)
{
	const char *elf = harness_firmware("build/avr/test_motor_encoder.elf");
	memset(&run, 0, sizeof run);
	if (simboard_load(&run.board, elf) != 0) {
		CHECK_MSG(0, "cannot load %s", elf);
		return;
	}
	simboard_t *b = &run.board;
	run.a_left = simboard_symbol(b, "mb_left");
	run.a_right = simboard_symbol(b, "mb_right");
	run.a_done = simboard_symbol(b, "mb_done");
	CHECK(run.a_left > 0 && run.a_right > 0 && run.a_done > 0);
	if (testlib_current_failures())
		return;
	drive_rig_encoders(b->avr, run.enc);
	harness_time_isr(b, BOARD_VECTOR_ENC_L, &run.isr);
	run.step_cycles = b->avr->frequency / 1000;
	avr_cycle_timer_register(b->avr, run.step_cycles, on_step, NULL);
	simboard_run(b, 0.01, NULL); /* let the firmware set up */

	phase("forward 300 / backward 150 mm/s", v_cruise, 0.3);
	phase("backward 600 / forward 1000 mm/s", v_fast, 0.15);
	phase("slow 3 / 5 mm/s", v_slow, 0.5);
	phase("reversing 5 / 7 Hz", v_wobble, 0.6);

	/* Rocking on an A edge: +-0.6 quarter around the next A boundary, 0.2 ms each way. */
	for (int s = 0; s < 2; s++) {
		wheel_encoder_t *e = &run.enc[s];
		double q = e->q_end, target = 2.0 * floor((q - 1.0) / 2.0) + 3.0; /* next A edge */
		double mm = (target - 0.3 - q) / (4.0 * e->lines) * e->mm_per_rev;
		wheel_encoder_move(e, mm, 0.001);
		run.travel[s] += mm;
	}
	simboard_run(b, 0.002, NULL);
	uint64_t edges0 = run.enc[0].edges;
	for (int k = 0; k < 200; k++) {
		for (int s = 0; s < 2; s++) {
			double mm = (k % 2 ? -0.6 : 0.6) / (4.0 * run.enc[s].lines) * run.enc[s].mm_per_rev;
			wheel_encoder_move(&run.enc[s], mm, 0.0002);
			run.travel[s] += mm;
		}
		simboard_run(b, 0.0003, NULL);
	}
	CHECK(run.enc[0].edges - edges0 >= 200);
	phase("rocking on an A edge", NULL, 0.0);

	/* Glitches: A up and down again within 1 us (16 cycles), before the ISR can read it.
	 * The count must not move. */
	for (int k = 0; k < 50; k++) {
		for (int s = 0; s < 2; s++) {
			double mm = 0.6 / (4.0 * run.enc[s].lines) * run.enc[s].mm_per_rev;
			wheel_encoder_move(&run.enc[s], mm, 0.5e-6);
		}
		simboard_run(b, 0.5e-6, NULL);
		for (int s = 0; s < 2; s++) {
			double mm = -0.6 / (4.0 * run.enc[s].lines) * run.enc[s].mm_per_rev;
			wheel_encoder_move(&run.enc[s], mm, 0.5e-6);
		}
		simboard_run(b, 0.0005, NULL);
	}
	phase("glitches of 1 us on A", NULL, 0.0);

	printf("  ISR: %llu runs, mean %.1f, max %llu cycles (vector to reti)\n",
	       (unsigned long long)run.isr.count,
	       run.isr.count ? (double)run.isr.total / run.isr.count : 0.0,
	       (unsigned long long)run.isr.max);
	CHECK(run.isr.count > 100);
	CHECK(run.isr.max <= 80);

	b->avr->data[run.a_done] = 1;
	CHECK_EQ(simboard_run(b, 0.01, NULL), cpu_Done);
	simboard_free(b);
}
