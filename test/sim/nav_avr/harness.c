/*
 * simavr test of the navigation on the ATmega128 (fw.c): over a long stateful sequence of
 * random scenes (goals, poses, ranges, faults, stale sensors), the AVR build's nav_step()
 * must give bit-identical outputs to the host build's; and the cycles one step takes, the
 * stack it needs and the RAM of nav_t, measured.
 *
 * Before the steps, the multiplies the navigation is built on (fixmath.h: fx_mul16 and
 * fx_mul16su, assembly on the AVR) against the host's C, over every pair of edge values and
 * random pairs.
 *
 *   test_nav_avr FIRMWARE.elf            test: 3000 steps
 *   test_nav_avr --bench FIRMWARE.elf    prints key=value figures over 20000 steps
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fixmath.h"
#include "harness.h"
#include "nav.h"
#include "simboard.h"
#include "testlib.h"

#define IN_SIZE  39
#define OUT_SIZE 25

typedef struct {
	simboard_t board;
	long a_in, a_out, a_done, a_status, a_size, a_sp;
	nav_t host;
	int steps, max_steps, mismatches;
	uint8_t in[IN_SIZE];
	int request_level;
	harness_bracket_t bracket; /* PG1: one nav_step(), the first one empty */
	uint64_t cyc_min, cyc_max, cyc_sum;
	/* the scene under way */
	nav_pose_t pose;
	nav_sonar_t sonar;
	uint32_t now;
	uint8_t op;
	int32_t gx, gy;
	uint16_t tol;
	/* the multiplies: pairs to ask (0: none), asked, wrong; the pair under way */
	int mul_pairs, mul_asked, mul_wrong;
	int16_t mul_a, mul_b;
} run_t;

static void put(uint8_t *b, int at, uint32_t v, int bytes)
{
	for (int i = 0; i < bytes; i++, v >>= 8)
		b[at + i] = (uint8_t)v;
}

static uint32_t get(const uint8_t *b, int at, int bytes)
{
	uint32_t v = 0;
	while (bytes--)
		v = (v << 8) | b[at + bytes];
	return v;
}

/* The next scene: a random walk of the pose, new goals now and then, random returns,
 * occasional faults and stale sensors. */
static void next_scene(run_t *r)
{
	r->op = (r->steps % 40 == 0);
	if (r->op) {
		r->gx = rand() % 6001 - 3000;
		r->gy = rand() % 6001 - 3000;
		r->tol = (uint16_t)(rand() % 3 ? 0 : 50 + rand() % 200);
	}
	r->pose.x_mm += rand() % 41 - 20;
	r->pose.y_mm += rand() % 41 - 20;
	r->pose.heading_cdeg = (int16_t)(r->pose.heading_cdeg + rand() % 2001 - 1000);
	if (r->steps % 97 == 0) {
		r->pose.x_mm = rand() % 4001 - 2000;
		r->pose.y_mm = rand() % 4001 - 2000;
	}
	for (int k = 0; k < ROBOT_SONAR_COUNT; k++)
		r->sonar.range_cm[k] = (rand() % 3) ? (uint16_t)(rand() % 250) : NAV_RANGE_NONE;
	r->sonar.fault_mask = (rand() % 8 == 0) ? (uint8_t)(rand() & 0x1F) : 0;
	r->sonar.fresh_mask = (rand() % 10 == 0) ? (uint8_t)(rand() & 0x1F) : 0x1F;
	r->sonar.partial_mask = (uint8_t)(r->sonar.fault_mask & rand());
	r->now += 20 + rand() % 60;
}

/* Factors where a multiply's carries and signs turn: every pair of these, then random. */
static const int16_t MUL_EDGES[] = { -32768, -32767, -256, -255, -129, -128, -1,
	                                 0,      1,      127,  128,  255,  256,  32767 };
#define MUL_EDGE_COUNT ((int)(sizeof MUL_EDGES / sizeof MUL_EDGES[0]))

/* The multiplies' half of on_request(): 1 when it handled the edge. */
static int multiply_request(run_t *r, uint32_t value, uint8_t *data)
{
	if (r->mul_asked >= r->mul_pairs)
		return 0;
	if (value) {
		int k = r->mul_asked;
		if (k < MUL_EDGE_COUNT * MUL_EDGE_COUNT) {
			r->mul_a = MUL_EDGES[k / MUL_EDGE_COUNT];
			r->mul_b = MUL_EDGES[k % MUL_EDGE_COUNT];
		} else {
			r->mul_a = (int16_t)(rand() & 0xFFFF);
			r->mul_b = (int16_t)(rand() & 0xFFFF);
		}
		memset(r->in, 0, sizeof r->in);
		r->in[0] = 2;
		put(r->in, 1, (uint16_t)r->mul_a, 2);
		put(r->in, 3, (uint16_t)r->mul_b, 2);
		memcpy(&data[r->a_in], r->in, sizeof r->in);
		return 1;
	}
	int32_t s = (int32_t)get(&data[r->a_out], 0, 4), su = (int32_t)get(&data[r->a_out], 4, 4);
	if (s != fx_mul16(r->mul_a, r->mul_b) || su != fx_mul16su(r->mul_a, (uint16_t)r->mul_b)) {
		if (r->mul_wrong < 5)
			printf("  %d x %d: AVR %ld and %ld (su), host %ld and %ld\n", r->mul_a, r->mul_b,
			       (long)s, (long)su, (long)fx_mul16(r->mul_a, r->mul_b),
			       (long)fx_mul16su(r->mul_a, (uint16_t)r->mul_b));
		r->mul_wrong++;
	}
	r->mul_asked++;
	return 1;
}

static void on_request(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq;
	run_t *r = param;
	if (!harness_level_changed(&r->request_level, value))
		return;
	uint8_t *data = r->board.avr->data;
	if (multiply_request(r, value, data))
		return;
	if (value) { /* the firmware wants the next request */
		if (r->steps >= r->max_steps) {
			data[r->a_done] = 1;
			return;
		}
		next_scene(r);
		memset(r->in, 0, sizeof r->in);
		r->in[0] = r->op;
		put(r->in, 1, (uint32_t)r->pose.x_mm, 4);
		put(r->in, 5, (uint32_t)r->pose.y_mm, 4);
		put(r->in, 9, (uint16_t)r->pose.heading_cdeg, 2);
		put(r->in, 11, (uint32_t)r->gx, 4);
		put(r->in, 15, (uint32_t)r->gy, 4);
		put(r->in, 19, r->tol, 2);
		for (int k = 0; k < ROBOT_SONAR_COUNT; k++)
			put(r->in, 21 + 2 * k, r->sonar.range_cm[k], 2);
		r->in[31] = r->sonar.fault_mask;
		r->in[32] = r->sonar.fresh_mask;
		put(r->in, 33, r->now, 4);
		r->in[37] = r->sonar.partial_mask;
		memcpy(&data[r->a_in], r->in, sizeof r->in);
		return;
	}
	/* The answer: the host does the same step and compares every field. */
	if (r->op) {
		nav_set_goal(&r->host, r->gx, r->gy, r->tol);
		nav_go(&r->host);
	}
	nav_output_t o;
	nav_step(&r->host, &r->pose, &r->sonar, r->now, &o);
	uint8_t want[OUT_SIZE];
	int at = 0;
	put(want, at, (uint16_t)o.v_mm_s, 2), at += 2;
	put(want, at, (uint16_t)o.omega_cdeg_s, 2), at += 2;
	put(want, at, o.state, 1), at += 1;
	put(want, at, o.why, 2), at += 2;
	put(want, at, o.has_p, 1), at += 1;
	put(want, at, o.p_sensor, 1), at += 1;
	put(want, at, o.d_mm, 2), at += 2;
	put(want, at, (uint16_t)o.alpha_cdeg, 2), at += 2;
	put(want, at, (uint16_t)o.theta_cdeg, 2), at += 2;
	put(want, at, o.side, 1), at += 1;
	put(want, at, (uint16_t)o.heading_cmd_cdeg, 2), at += 2;
	put(want, at, o.goal_dist_mm, 4), at += 4;
	put(want, at, o.path_mm, 2), at += 2;
	put(want, at, o.blind_mask, 1);
	const uint8_t *got = &data[r->a_out];
	if (memcmp(got, want, OUT_SIZE) != 0) {
		if (r->mismatches < 5)
			printf("  step %d: AVR v %d ω %d state %u why %04x d %u α %d θ %d hc %d, host v %d ω %d "
			       "state %u why %04x d %u α %d θ %d hc %d\n",
			       r->steps, (int16_t)get(got, 0, 2), (int16_t)get(got, 2, 2), got[4],
			       (unsigned)get(got, 5, 2), (unsigned)get(got, 9, 2), (int16_t)get(got, 11, 2),
			       (int16_t)get(got, 13, 2), (int16_t)get(got, 16, 2), o.v_mm_s, o.omega_cdeg_s,
			       o.state, o.why, o.d_mm, o.alpha_cdeg, o.theta_cdeg, o.heading_cmd_cdeg);
		r->mismatches++;
	}
	r->steps++;
}

static void on_bracket(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq;
	run_t *r = param;
	uint64_t dt;
	if (harness_bracket_edge(&r->bracket, &r->board, value, &dt) != HARNESS_BRACKET_CLOSED)
		return;
	if (dt < r->cyc_min)
		r->cyc_min = dt;
	if (dt > r->cyc_max)
		r->cyc_max = dt;
	r->cyc_sum += dt;
}

static int run_steps(run_t *r, const char *elf, int mul_pairs, int steps)
{
	memset(r, 0, sizeof *r);
	r->mul_pairs = mul_pairs;
	r->max_steps = steps;
	r->cyc_min = UINT64_MAX;
	r->now = 1000;
	srand(8086);
	if (nav_init(&r->host) != FUZZY_OK || simboard_load(&r->board, elf) != 0)
		return -1;
	const harness_symbol_t syms[] = {
		{ "mb_in", &r->a_in },         { "mb_out", &r->a_out },
		{ "mb_done", &r->a_done },     { "mb_init_status", &r->a_status },
		{ "mb_nav_size", &r->a_size }, { "mb_sp", &r->a_sp },
	};
	if (harness_symbols(&r->board, syms, sizeof syms / sizeof syms[0], "test_nav_avr", elf) != 0)
		return -1;
	r->bracket.calibrate = 1;
	simboard_paint_stack(&r->board);
	avr_irq_register_notify(simboard_pin(&r->board, 'G', 0), on_request, r);
	avr_irq_register_notify(simboard_pin(&r->board, 'G', 1), on_bracket, r);
	return simboard_run(&r->board, 600.0, NULL) == cpu_Done ? 0 : -1;
}

/* nav_step()'s own stack: the painted peak less what was in use at the call (the stack
 * pointer points at the next free byte). */
static unsigned step_stack(const run_t *r)
{
	unsigned sp = harness_peek16(&r->board, r->a_sp);
	return simboard_stack_peak(&r->board) - (unsigned)(r->board.avr->ramend - sp);
}

TEST(test_nav_avr_is_bit_identical_to_host)
{
	if (testlib_flag("--bench")) {
		testlib_skip("the benchmark runs the longer sequence");
		return;
	}
	static run_t r;
	CHECK_EQ(run_steps(&r, harness_firmware("build/avr/test_nav_avr.elf"), 3000, 3000), 0);
	CHECK_EQ(r.mul_asked, 3000);
	CHECK_EQ(r.mul_wrong, 0);
	CHECK_EQ((int8_t)r.board.avr->data[r.a_status], FUZZY_OK);
	CHECK_EQ(r.steps, 3000);
	CHECK_EQ(r.mismatches, 0);
	CHECK(r.cyc_max > 0);
	/* The budgets (simulated cycles, deterministic): a step within 26000 cycles (1.6 ms,
	 * 4 % of a 40 ms control period; these scenes change every range every step, so the
	 * memory and its seen-past test, nav.c, run at their worst) on these steps, within 190
	 * bytes of stack: the step's scratch
	 * (nav_work_t) lives there, not in static RAM, and the firmware's whole stack stays
	 * within its 256 bytes. */
	CHECK_MSG(r.cyc_max <= 26000, "worst step %llu cycles, budget 26000",
	          (unsigned long long)r.cyc_max);
	CHECK_MSG(step_stack(&r) <= 190, "nav_step stack %u B, budget 190", step_stack(&r));
	printf("  %d steps; cycles per nav_step min %llu mean %llu max %llu (%.2f ms); stack %u B "
	       "(painted peak %u B); nav_t %u B\n",
	       r.steps, (unsigned long long)r.cyc_min,
	       (unsigned long long)(r.steps ? r.cyc_sum / (uint64_t)r.steps : 0),
	       (unsigned long long)r.cyc_max, r.cyc_max / 16000.0, step_stack(&r),
	       simboard_stack_peak(&r.board), (unsigned)harness_peek16(&r.board, r.a_size));
}

/* Figures for make bench (the lead wires it): `test_nav_avr --bench -k bench FIRMWARE.elf`. */
TEST(bench_nav_avr_cycles)
{
	if (!testlib_flag("--bench")) {
		testlib_skip("benchmark: run with --bench");
		return;
	}
	static run_t r;
	CHECK_EQ(run_steps(&r, harness_firmware("build/avr/test_nav_avr.elf"), 0, 20000), 0);
	CHECK_EQ(r.mismatches, 0);
	if (testlib_current_failures())
		return;
	printf("nav_steps=%d\n", r.steps);
	printf("nav_cycles_min=%llu\n", (unsigned long long)r.cyc_min);
	printf("nav_cycles_mean=%llu\n", (unsigned long long)(r.cyc_sum / (uint64_t)r.steps));
	printf("nav_cycles_max=%llu\n", (unsigned long long)r.cyc_max);
	printf("nav_us_max=%.1f\n", (double)r.cyc_max / (SIMBOARD_F_CPU / 1e6));
	printf("nav_ram_bytes=%u\n", (unsigned)harness_peek16(&r.board, r.a_size));
	printf("nav_stack_peak_bytes=%u\n", simboard_stack_peak(&r.board));
	printf("nav_step_stack_bytes=%u\n", step_stack(&r));
}
