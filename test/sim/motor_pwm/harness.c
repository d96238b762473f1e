/*
 * simavr test of the H-bridge driver (fw.c runs motor_pwm_set() through table.h): for each
 * row and each motor, the EN pin's duty measured from its edges, the PWM frequency, steady
 * levels for 0 %, 100 % and brake, the direction pins; and that the motor_hbridge part,
 * wired to the same pins, measures the same duty and bridge state.
 *
 * Every edge of both EN pins is recorded with its cycle; each row is analysed after the
 * run over its window (from 0.5 ms after the row starts to 0.5 ms before the next), over
 * whole PWM periods (first to last rising edge), so the duty is exact to the cycle.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <sim_cycle_timers.h>

#include "parts/motor_hbridge.h"
#include "board.h"
#include "drive_rig.h"
#include "harness.h"
#include "simboard.h"
#include "table.h"
#include "testlib.h"

#define SETTLE_CYCLES (SIMBOARD_F_CPU / 2000u) /* 0.5 ms */
#define MAX_EDGES     40000
#define MAX_STEPS     1000
#define STEP_CYCLES   (SIMBOARD_F_CPU / 1000u) /* the part is stepped every 1 ms */

typedef struct {
	avr_cycle_count_t t;
	int level;
} edge_t;

typedef struct {
	avr_cycle_count_t t; /* cycle at the step's end */
	double duty[2], share[2][MOTOR_HBRIDGE_STATES];
} step_rec_t;

typedef struct {
	simboard_t board;
	motor_hbridge_t bridge[2];
	edge_t edges[2][MAX_EDGES];
	int n_edges[2];
	int level[2];
	int early_high; /* EN high before the first row */
	avr_cycle_count_t row_start[MOTOR_PWM_ROWS + 1];
	int in1[MOTOR_PWM_ROWS][2], in2[MOTOR_PWM_ROWS][2];
	int rows; /* rows started */
	step_rec_t steps[MAX_STEPS];
	int n_steps;
	int marker;
} run_t;

static run_t run;

static void on_en(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq;
	int s = (int)(intptr_t)param, v = value ? 1 : 0;
	if (v == run.level[s])
		return;
	run.level[s] = v;
	if (run.rows == 0 && v)
		run.early_high = 1;
	if (run.n_edges[s] < MAX_EDGES)
		run.edges[s][run.n_edges[s]++] = (edge_t){ run.board.avr->cycle, v };
}

static void on_marker(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq;
	(void)param;
	if ((int)value == run.marker || run.rows >= (int)MOTOR_PWM_ROWS)
		return;
	run.marker = (int)value;
	int r = run.rows++;
	run.row_start[r] = run.board.avr->cycle;
	/* The firmware set the row before toggling the marker: the IN pins are final. */
	char dir = BOARD_PORT_CHAR(PIN_MOTOR_DIR_PORT);
	run.in1[r][0] = simboard_get_pin(&run.board, dir, PIN_MOTOR_L_IN1_BIT);
	run.in2[r][0] = simboard_get_pin(&run.board, dir, PIN_MOTOR_L_IN2_BIT);
	run.in1[r][1] = simboard_get_pin(&run.board, dir, PIN_MOTOR_R_IN1_BIT);
	run.in2[r][1] = simboard_get_pin(&run.board, dir, PIN_MOTOR_R_IN2_BIT);
}

static avr_cycle_count_t on_step(struct avr_t *avr, avr_cycle_count_t when, void *param)
{
	(void)param;
	if (run.n_steps < MAX_STEPS) {
		step_rec_t *st = &run.steps[run.n_steps++];
		st->t = avr->cycle;
		for (int s = 0; s < 2; s++) {
			motor_hbridge_step(&run.bridge[s], 0.001);
			st->duty[s] = run.bridge[s].duty;
			memcpy(st->share[s], run.bridge[s].share, sizeof st->share[s]);
		}
	}
	return when + STEP_CYCLES;
}

/* Level of channel s at cycle t (from the recorded edges; 0 before any). */
static int level_at(int s, avr_cycle_count_t t)
{
	int lv = 0;
	for (int i = 0; i < run.n_edges[s] && run.edges[s][i].t <= t; i++)
		lv = run.edges[s][i].level;
	return lv;
}

typedef struct {
	double duty, freq_hz;
	int edges;        /* edges inside the window */
	int steady_level; /* when edges == 0 */
} measure_t;

static measure_t measure(int s, avr_cycle_count_t a, avr_cycle_count_t b)
{
	measure_t m = { 0, 0, 0, level_at(s, a) };
	int first = -1, last = -1, rises = 0;
	for (int i = 0; i < run.n_edges[s]; i++) {
		const edge_t *e = &run.edges[s][i];
		if (e->t < a || e->t >= b)
			continue;
		m.edges++;
		if (e->level) {
			if (first < 0)
				first = i;
			last = i;
			rises++;
		}
	}
	if (rises < 2) {
		m.duty = m.steady_level;
		return m;
	}
	/* High time over whole periods: from the first to the last rising edge (by index:
	 * simavr can raise and drop a pin in the same cycle). */
	avr_cycle_count_t high = 0;
	for (int i = first; i < last; i++)
		if (run.edges[s][i].level)
			high += run.edges[s][i + 1].t - run.edges[s][i].t;
	avr_cycle_count_t span = run.edges[s][last].t - run.edges[s][first].t;
	m.duty = (double)high / (double)span;
	m.freq_hz = (double)SIMBOARD_F_CPU * (rises - 1) / (double)span;
	return m;
}

static const char *side_name(int s)
{
	return s ? "right" : "left";
}

TEST(test_motor_pwm_duty_direction_and_part)
{
	const char *elf = harness_firmware("build/avr/test_motor_pwm.elf");
	memset(&run, 0, sizeof run);
	if (simboard_load(&run.board, elf) != 0) {
		CHECK_MSG(0, "cannot load %s", elf);
		return;
	}
	simboard_t *b = &run.board;
	char en_port = BOARD_PORT_CHAR(PIN_MOTOR_L_EN_PORT);
	avr_irq_register_notify(simboard_pin(b, en_port, PIN_MOTOR_L_EN_BIT), on_en, (void *)0);
	avr_irq_register_notify(
			simboard_pin(b, BOARD_PORT_CHAR(PIN_MOTOR_R_EN_PORT), PIN_MOTOR_R_EN_BIT), on_en,
			(void *)1);
	avr_irq_register_notify(simboard_pin(b, 'G', 0), on_marker, NULL);
	drive_rig_motors(b->avr, run.bridge);
	avr_cycle_timer_register(b->avr, STEP_CYCLES, on_step, NULL);

	int state = simboard_run(b, 1.0, NULL);
	CHECK_EQ(state, cpu_Done);
	CHECK_EQ(run.rows, (int)MOTOR_PWM_ROWS);
	CHECK_EQ(run.early_high, 0);
	run.row_start[run.rows] = b->avr->cycle;
	if (testlib_current_failures())
		return;

	int prev_in1[2] = { 0, 0 }, prev_in2[2] = { 0, 0 };
	double worst = 0;
	for (int r = 0; r < run.rows; r++) {
		const motor_pwm_row_t *row = &motor_pwm_rows[r];
		/* The firmware applies the next row just before it toggles the marker: stop short. */
		avr_cycle_count_t a = run.row_start[r] + SETTLE_CYCLES;
		avr_cycle_count_t e = run.row_start[r + 1] - SETTLE_CYCLES;
		for (int s = 0; s < 2; s++) {
			uint8_t mode = s ? row->mode_r : row->mode_l;
			int16_t duty = s ? row->duty_r : row->duty_l;
			int mag = abs(duty) > 1024 ? 1024 : abs(duty);
			double want = mode == MOTOR_BRAKE ? 1.0 : (mode == MOTOR_DRIVE ? mag / 1024.0 : 0.0);
			measure_t m = measure(s, a, e);
			double err = fabs(m.duty - want);
			worst = err > worst ? err : worst;
			CHECK_MSG(err <= 0.01, "row %d %s: duty %.4f, want %.4f", r, side_name(s), m.duty,
			          want);
			if (want > 0 && want < 1) {
				CHECK_MSG(fabs(m.freq_hz - 15625.0) <= 5, "row %d %s: %.1f Hz", r, side_name(s),
				          m.freq_hz);
				/* Within 1 % of the duty too, down to 1 % duty. (Duty 1/1024 is a pulse of
				 * one cycle on the chip, 1023/1024 a gap of one; simavr 1.6 may process both
				 * of its edges in the same cycle.) */
				if (want >= 0.01)
					CHECK_MSG(err <= 0.01 * want, "row %d %s: duty %.4f, want %.4f (1 %%)", r,
					          side_name(s), m.duty, want);
				/* In fact exact to simavr's timing: each edge lands on its cycle or one
				 * after (simavr 1.6 wakes a sleeping core a cycle late). */
				if (want >= 0.01)
					CHECK_MSG(err <= 1.5 / 1024, "row %d %s: duty %.5f, want %.5f (exact)", r,
					          side_name(s), m.duty, want);
			} else {
				CHECK_MSG(m.edges == 0, "row %d %s: %d edges on a steady level", r, side_name(s),
				          m.edges);
			}
			/* Direction: forward IN1, reverse IN2, brake/coast both low, duty 0 keeps them. */
			int w1 = 0, w2 = 0;
			if (mode == MOTOR_DRIVE && duty > 0) {
				w1 = 1;
			} else if (mode == MOTOR_DRIVE && duty < 0) {
				w2 = 1;
			} else if (mode == MOTOR_DRIVE) {
				w1 = prev_in1[s];
				w2 = prev_in2[s];
			}
			CHECK_MSG(run.in1[r][s] == w1 && run.in2[r][s] == w2,
			          "row %d %s: IN1/IN2 %d%d, want %d%d", r, side_name(s), run.in1[r][s],
			          run.in2[r][s], w1, w2);
			prev_in1[s] = run.in1[r][s];
			prev_in2[s] = run.in2[r][s];

			/* The part: its per-step duty, averaged over the steps inside the window. */
			double pd = 0, fwd = 0, rev = 0, brk = 0;
			int n = 0;
			for (int k = 0; k < run.n_steps; k++) {
				const step_rec_t *st = &run.steps[k];
				if (st->t < a + STEP_CYCLES || st->t > e)
					continue;
				pd += st->duty[s];
				fwd += st->share[s][MOTOR_HBRIDGE_FORWARD];
				rev += st->share[s][MOTOR_HBRIDGE_REVERSE];
				brk += st->share[s][MOTOR_HBRIDGE_BRAKE];
				n++;
			}
			CHECK(n >= MOTOR_PWM_ROW_MS - 3);
			if (!n)
				continue;
			pd /= n;
			fwd /= n;
			rev /= n;
			brk /= n;
			CHECK_MSG(fabs(pd - m.duty) <= 0.002, "row %d %s: part duty %.4f, pin %.4f", r,
			          side_name(s), pd, m.duty);
			if (mode == MOTOR_BRAKE)
				CHECK_MSG(brk > 0.999, "row %d %s: brake share %.3f", r, side_name(s), brk);
			if (mode == MOTOR_DRIVE && duty > 0)
				CHECK_MSG(fabs(fwd - want) <= 0.003 && rev == 0, "row %d %s: forward %.4f", r,
				          side_name(s), fwd);
			if (mode == MOTOR_DRIVE && duty < 0)
				CHECK_MSG(fabs(rev - want) <= 0.003 && fwd == 0, "row %d %s: reverse %.4f", r,
				          side_name(s), rev);
		}
	}
	printf("  %d rows x 2 motors, worst duty error %.5f, %d/%d EN edges\n", run.rows, worst,
	       run.n_edges[0], run.n_edges[1]);
	/* At the end both motors coast: EN low, IN low. */
	CHECK_EQ(run.level[0], 0);
	CHECK_EQ(run.level[1], 0);
	simboard_free(b);
}
