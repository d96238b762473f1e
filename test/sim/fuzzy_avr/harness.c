/*
 * simavr test of the fuzzy engine on the ATmega128 (fw.c): the AVR build (assembly) must
 * give bit-identical results to the host build (C) for the paper's controller and for the
 * made-up systems of tables.h, and stay within the cycle budget; with --bench, the
 * cycles per inference, stack and RAM it needs.
 *
 *   test_fuzzy_avr FIRMWARE.elf            test: grids over all six systems, both sides
 *   test_fuzzy_avr --bench FIRMWARE.elf    key=value figures over the dense paper grid,
 *                                          then finer around the slowest points found
 *                                          (FUZZY_BENCH_FULL=1: every input)
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzzy.h"
#include "fuzzy_reference.h"
#include "harness.h"
#include "simboard.h"
#include "tables.h"
#include "testlib.h"

/* The budget for one fuzzy_eval() on the 16 MHz ATmega128: 125 µs. */
#define FUZZY_AVR_CYCLES_MAX 2000u

#define N_TABLES             6
static const fuzzy_system_t *const systems[N_TABLES] = {
	&fuzzy_obstacle_system, &fuzzy_test_other, &fuzzy_avr_stress,
	&fuzzy_test_extreme,    &fuzzy_avr_plain,  &fuzzy_avr_ramps,
};

typedef struct {
	uint8_t table, side;
	int16_t x0, x1;
} point_t;

typedef struct run {
	simboard_t board;
	long a_x0, a_x1, a_side, a_table, a_done, a_out, a_flags, a_fired, a_sum, a_status, a_size;
	point_t *pts;
	uint32_t *cycles;              /* per point */
	long n_pts, cap, cur;          /* cur: the point under way, -1 before the first */
	void (*refine)(struct run *r); /* called once when the points run out: may add more */
	int finished;
	long mismatches, init_failures;
	fuzzy_engine_t host[N_TABLES];
	uint8_t table;             /* the firmware's current system */
	harness_bracket_t bracket; /* PG1: one fuzzy_eval(), the first one empty */
	int request_level;         /* last seen PG0 level: act on real edges only */
	/* deepest use below the caller's SP, by fuzzy_eval() on table 0 before the first switch of
	 * tables (fuzzy_init() uses more) */
	unsigned eval_stack;
} run_t;

static void add_point(run_t *r, uint8_t table, int x0, int x1, uint8_t side)
{
	if (r->n_pts == r->cap) {
		r->cap = r->cap ? 2 * r->cap : 4096;
		r->pts = realloc(r->pts, (size_t)r->cap * sizeof *r->pts);
		r->cycles = realloc(r->cycles, (size_t)r->cap * sizeof *r->cycles);
		if (!r->pts || !r->cycles)
			abort();
	}
	r->pts[r->n_pts] = (point_t){ table, side, (int16_t)x0, (int16_t)x1 };
	r->cycles[r->n_pts] = 0;
	r->n_pts++;
}

/* Every x0 in steps of s0, every x1 in steps of s1, both sides, of system t. */
static void add_grid(run_t *r, uint8_t t, int s0, int s1)
{
	const fuzzy_system_t *s = systems[t];
	for (uint8_t side = FUZZY_SIDE_L; side <= FUZZY_SIDE_R; side++)
		for (int x0 = s->in[0].min; x0 <= s->in[0].max; x0 += s0)
			for (int x1 = s->in[1].min; x1 <= s->in[1].max; x1 += s1)
				add_point(r, t, x0, x1, side);
}

static void poke16(run_t *r, long addr, int16_t v)
{
	simboard_poke(&r->board, addr, (uint16_t)v, 2);
}

static void on_request(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq;
	run_t *r = param;
	if (!harness_level_changed(&r->request_level, value))
		return;
	if (!value) { /* result ready: compare with the host build */
		const point_t *p = &r->pts[r->cur];
		fuzzy_result_t want;
		fuzzy_eval(&r->host[p->table], p->x0, p->x1, p->side, &want);
		uint16_t sum = 0;
		for (uint8_t i = 0; i < want.n_fired && i < FUZZY_MAX_FIRED; i++)
			sum = (uint16_t)(sum * 31u + want.fired[i].number * 7u + want.fired[i].strength);
		int16_t out = (int16_t)harness_peek16(&r->board, r->a_out);
		uint8_t flags = r->board.avr->data[r->a_flags], fired = r->board.avr->data[r->a_fired];
		if (out != want.out || flags != want.flags || fired != want.n_fired ||
		    harness_peek16(&r->board, r->a_sum) != sum) {
			if (r->mismatches < 5)
				printf("  mismatch table %u x0=%d x1=%d σ=%u: AVR %d/%u/%u host %d/%u/%u\n",
				       p->table, p->x0, p->x1, p->side, out, flags, fired, want.out, want.flags,
				       want.n_fired);
			r->mismatches++;
		}
		return;
	}
	/* The firmware wants inputs. */
	if (r->cur + 1 >= r->n_pts && r->refine) {
		void (*refine)(run_t *) = r->refine;
		r->refine = NULL;
		refine(r);
	}
	if (r->finished || r->cur + 1 >= r->n_pts) {
		r->finished = 1;
		r->board.avr->data[r->a_done] = 1;
		return;
	}
	const point_t *p = &r->pts[++r->cur];
	if (p->table != r->table) { /* fuzzy_init() will run: the stack figure stops here */
		if (r->table == 0 && !r->eval_stack)
			r->eval_stack = harness_bracket_stack(&r->bracket, &r->board);
		r->table = p->table;
	}
	r->board.avr->data[r->a_table] = p->table;
	poke16(r, r->a_x0, p->x0);
	poke16(r, r->a_x1, p->x1);
	r->board.avr->data[r->a_side] = p->side;
}

static void on_bracket(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq;
	run_t *r = param;
	uint64_t dt;
	if (harness_bracket_edge(&r->bracket, &r->board, value, &dt) == HARNESS_BRACKET_CLOSED)
		r->cycles[r->cur] = (uint32_t)dt;
}

static int run(run_t *r, const char *elf)
{
	r->cur = -1;
	for (int t = 0; t < N_TABLES; t++)
		if (fuzzy_init(&r->host[t], systems[t]) != FUZZY_OK) {
			fprintf(stderr, "test_fuzzy_avr: system %d refused by fuzzy_init()\n", t);
			return -1;
		}
	if (simboard_load(&r->board, elf) != 0)
		return -1;
	const harness_symbol_t syms[] = {
		{ "mb_x0", &r->a_x0 },
		{ "mb_x1", &r->a_x1 },
		{ "mb_side", &r->a_side },
		{ "mb_table", &r->a_table },
		{ "mb_done", &r->a_done },
		{ "mb_out", &r->a_out },
		{ "mb_flags", &r->a_flags },
		{ "mb_fired", &r->a_fired },
		{ "mb_fired_sum", &r->a_sum },
		{ "mb_init_status", &r->a_status },
		{ "mb_engine_size", &r->a_size },
	};
	if (harness_symbols(&r->board, syms, sizeof syms / sizeof syms[0], "test_fuzzy_avr", elf) != 0)
		return -1;
	r->bracket.calibrate = 1;
	r->bracket.paint_stack = 1;
	avr_irq_register_notify(simboard_pin(&r->board, 'G', 0), on_request, r);
	avr_irq_register_notify(simboard_pin(&r->board, 'G', 1), on_bracket, r);
	/* Simulated time: far more than the points need (~1400 cycles each; a refinement may
	 * add some), so that only a hung firmware hits it. */
	int state = simboard_run(&r->board, 600.0 + (double)r->n_pts * 4000.0 / SIMBOARD_F_CPU, NULL);
	if (r->table == 0 && !r->eval_stack) /* only table 0 ran */
		r->eval_stack = harness_bracket_stack(&r->bracket, &r->board);
	return state == cpu_Done ? 0 : -1;
}

/* Cycles per point of table t: min, mean, max and the slowest point. */
typedef struct {
	uint32_t min, max;
	uint64_t sum;
	long n, at;
} stats_t;

static stats_t stats(const run_t *r, uint8_t t)
{
	stats_t s = { UINT32_MAX, 0, 0, 0, -1 };
	for (long i = 0; i < r->n_pts; i++) {
		if (r->pts[i].table != t)
			continue;
		uint32_t c = r->cycles[i];
		s.min = c < s.min ? c : s.min;
		if (c > s.max) {
			s.max = c;
			s.at = i;
		}
		s.sum += c;
		s.n++;
	}
	return s;
}

TEST(test_fuzzy_avr_is_bit_identical_to_host)
{
	if (testlib_flag("--bench")) {
		testlib_skip("the benchmark runs the denser grid");
		return;
	}
	static run_t r;
	add_grid(&r, 0, 163, 100); /* the paper's: d every 2.04 cm (fractions too), α every 1° */
	add_grid(&r, 1, 1, 1);     /* the other table: every point */
	add_grid(&r, 2, 20, 1);
	add_grid(&r, 3, 1, 1);
	add_grid(&r, 4, 1, 1);
	add_grid(&r, 5, 1, 1);
	for (int x0 = 1101; x0 <= 1110; x0++) /* tiny clip heights: a tiny area to normalise */
		for (int x1 = -100; x1 <= 100; x1 += 3)
			add_point(&r, 2, x0, x1, FUZZY_SIDE_L);
	for (int a = -9000; a <= 9000; a += 1500)
		add_point(&r, 0, 50, a, 7); /* a side byte that is neither: L */
	CHECK_EQ(run(&r, harness_firmware("build/avr/test_fuzzy_avr.elf")), 0);
	if (testlib_current_failures())
		return;
	CHECK_EQ(r.board.avr->data[r.a_status], FUZZY_OK); /* the last system's fuzzy_init() */
	CHECK_EQ(r.cur + 1, r.n_pts);
	CHECK_EQ(r.mismatches, 0);
	const char *names[N_TABLES] = { "paper", "other", "stress", "extreme", "plain", "ramps" };
	for (uint8_t t = 0; t < N_TABLES; t++) {
		stats_t s = stats(&r, t);
		printf("  %s: %ld points, cycles min %u mean %llu max %u (x0=%d x1=%d σ=%u)\n", names[t],
		       s.n, s.min, (unsigned long long)(s.sum / (uint64_t)s.n), s.max, r.pts[s.at].x0,
		       r.pts[s.at].x1, r.pts[s.at].side);
		CHECK(s.min > 0);
		if (t == 0) /* the budget is the paper's controller's (8 terms and more cost more) */
			CHECK_MSG(s.max <= FUZZY_AVR_CYCLES_MAX, "%u cycles > %u", s.max, FUZZY_AVR_CYCLES_MAX);
	}
	printf("  stack of one fuzzy_eval() call: %u B\n", r.eval_stack);

	/* The made-up systems against the double reference, through the host build (which the
	 * AVR build matched bit for bit above): within the other table's resolution (0.1 unit,
	 * as in test_fuzzy.c), for the stress system far within it. The extreme system gets the
	 * engine's first accuracy target, 0.25 unit: where its split leaves one term clipped at
	 * 1/200, h² is 0 or 1 in Q15 and the centroid is off by 0.11 unit (the original engine's too); a constant
	 * beyond int16 would be off by tens of units. */
	static const double tolerance[N_TABLES] = { 0, 0.1, 0.1, 0.25, 0.02, 0.02 };
	for (uint8_t t = 1; t < N_TABLES; t++) {
		double worst = 0;
		for (long i = 0; i < r.n_pts; i++) {
			const point_t *p = &r.pts[i];
			if (p->table != t)
				continue;
			fuzzy_result_t res;
			fuzzy_eval(&r.host[t], p->x0, p->x1, p->side, &res);
			double err = fabs(res.out / (double)systems[t]->out.scale -
			                  fuzzy_ref_eval(systems[t], p->x0, p->x1, p->side));
			worst = err > worst ? err : worst;
		}
		printf("  %s vs reference: worst %.4f units\n", names[t], worst);
		CHECK(worst <= tolerance[t]);
	}
}

/* After the grid: every point within 1 cm and 0.5° of the 32 slowest, d every mm, α every
 * 0.01°. */
static void refine_slowest(run_t *r)
{
	long n = r->n_pts;
	for (int k = 0; k < 32; k++) {
		long at = -1;
		for (long i = 0; i < n; i++)
			if (r->cycles[i] != UINT32_MAX && (at < 0 || r->cycles[i] > r->cycles[at]))
				at = i;
		if (at < 0)
			break;
		point_t p = r->pts[at];
		uint32_t c = r->cycles[at];
		r->cycles[at] = UINT32_MAX; /* taken: not again */
		for (int d = p.x0 - FUZZY_D_PER_CM; d <= p.x0 + FUZZY_D_PER_CM; d += FUZZY_D_PER_MM)
			for (int a = p.x1 - 50; a <= p.x1 + 50; a++)
				if (d >= 0 && d <= 400 * FUZZY_D_PER_CM && a >= -9000 && a <= 9000)
					add_point(r, 0, d, a, p.side);
		r->cycles[at] = c;
	}
}

/* make bench-fuzzy: d every cm, α every 0.5°, then the neighbourhoods of the slowest points,
 * d every mm and α every 0.01°. That finds the slowest paths, not always the slowest point:
 * the division's correction steps and the area's normalising shifts add up to ~20 cycles
 * that vary from one input to the next. FUZZY_BENCH_FULL=1 runs d every cm and α every
 * 0.01° instead (both sides: 14.4 million points, ~5 minutes). Runs
 * only with --bench, as `test_fuzzy_avr --bench -k bench FIRMWARE.elf`. */
TEST(bench_fuzzy_avr_cycles)
{
	if (!testlib_flag("--bench")) {
		testlib_skip("benchmark: run with --bench");
		return;
	}
	static run_t r;
	const char *full_env = getenv("FUZZY_BENCH_FULL");
	int full = full_env && strcmp(full_env, "1") == 0;
	add_grid(&r, 0, FUZZY_D_PER_CM, full ? 1 : 50);
	long grid = r.n_pts;
	if (!full)
		r.refine = refine_slowest;
	CHECK_EQ(run(&r, harness_firmware("build/avr/test_fuzzy_avr.elf")), 0);
	if (testlib_current_failures())
		return;
	CHECK_EQ(r.mismatches, 0);
	CHECK_EQ(r.cur + 1, r.n_pts);
	if (testlib_current_failures())
		return;
	stats_t s = stats(&r, 0);
	uint64_t grid_sum = 0;
	for (long i = 0; i < grid; i++)
		grid_sum += r.cycles[i];
	const point_t *p = &r.pts[s.at];
	printf("fuzzy_grid=%s\n", full ? "full" : "refined");
	printf("fuzzy_points=%ld\n", r.n_pts);
	printf("fuzzy_cycles_min=%u\n", s.min);
	printf("fuzzy_cycles_mean=%llu\n", (unsigned long long)(grid_sum / (uint64_t)grid));
	printf("fuzzy_cycles_max=%u\n", s.max);
	printf("fuzzy_cycles_max_at=d%.3fcm_a%.2fdeg_s%c\n", p->x0 / (double)FUZZY_D_PER_CM,
	       p->x1 / 100.0, p->side ? 'R' : 'L');
	printf("fuzzy_us_max=%.1f\n", s.max / (SIMBOARD_F_CPU / 1e6));
	printf("fuzzy_engine_ram_bytes=%u\n", r.board.avr->data[r.a_size]);
	printf("fuzzy_stack_eval_bytes=%u\n", r.eval_stack);
	printf("fuzzy_stack_peak_bytes=%u\n", simboard_stack_peak(&r.board));
}
