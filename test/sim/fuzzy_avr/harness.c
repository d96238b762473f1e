/*
 * simavr test of the fuzzy engine on the ATmega128 (fw.c): the AVR build must give
 * bit-identical results to the host build over a grid, and (with --bench) the cycles per
 * inference, stack and RAM it needs.
 *
 *   test_fuzzy_avr FIRMWARE.elf            test: grid d 0..400 step 2, α -90..90 step 1°, L/R
 *   test_fuzzy_avr --bench FIRMWARE.elf    prints key=value figures over a denser grid
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzzy.h"
#include "simboard.h"
#include "testlib.h"

typedef struct {
	simboard_t board;
	long a_d, a_alpha, a_side, a_done, a_out, a_flags, a_fired, a_status, a_size;
	int d_step, alpha_step;
	int d, alpha, side;          /* inputs of the point under way */
	int finished;                /* grid exhausted */
	long points, mismatches;
	fuzzy_engine_t host;
	uint64_t t_start, overhead;
	int calibrated;
	int request_level, bracket_level; /* last seen pin levels: act on real edges only */
	uint64_t cyc_min, cyc_max, cyc_sum;
	int max_d, max_alpha, max_side; /* the slowest input */
} run_t;

static void poke16(run_t *r, long addr, int16_t v)
{
	r->board.avr->data[addr] = (uint8_t)v;
	r->board.avr->data[addr + 1] = (uint8_t)((uint16_t)v >> 8);
}

static int16_t peek16(run_t *r, long addr)
{
	return (int16_t)(r->board.avr->data[addr] | (r->board.avr->data[addr + 1] << 8));
}

/* Next grid point; returns 0 when the grid is done. */
static int advance(run_t *r)
{
	if (r->points == 0 && r->mismatches == 0 && r->d == -1) {
		r->d = 0; r->alpha = -9000; r->side = FUZZY_SIDE_L;
		return 1;
	}
	r->alpha += r->alpha_step;
	if (r->alpha > 9000) {
		r->alpha = -9000;
		r->d += r->d_step;
		if (r->d > 400) {
			r->d = 0;
			if (++r->side > FUZZY_SIDE_R)
				return 0;
		}
	}
	return 1;
}

static void on_request(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq;
	run_t *r = param;
	if ((int)value == r->request_level)
		return;
	r->request_level = (int)value;
	if (value) { /* firmware wants inputs */
		if (r->finished || !advance(r)) {
			r->finished = 1;
			r->board.avr->data[r->a_done] = 1;
			return;
		}
		poke16(r, r->a_d, (int16_t)r->d);
		poke16(r, r->a_alpha, (int16_t)r->alpha);
		r->board.avr->data[r->a_side] = (uint8_t)r->side;
	} else { /* result ready */
		fuzzy_result_t want;
		fuzzy_eval(&r->host, (int16_t)r->d, (int16_t)r->alpha, (uint8_t)r->side, &want);
		int16_t out = peek16(r, r->a_out);
		uint8_t flags = r->board.avr->data[r->a_flags], fired = r->board.avr->data[r->a_fired];
		if (out != want.out || flags != want.flags || fired != want.n_fired) {
			if (r->mismatches < 5)
				printf("  mismatch d=%d α=%d σ=%d: AVR %d/%u/%u host %d/%u/%u\n", r->d, r->alpha,
				       r->side, out, flags, fired, want.out, want.flags, want.n_fired);
			r->mismatches++;
		}
		r->points++;
	}
}

static void on_bracket(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq;
	run_t *r = param;
	uint64_t now = r->board.avr->cycle;
	if ((int)value == r->bracket_level)
		return;
	r->bracket_level = (int)value;
	if (value) {
		r->t_start = now;
		return;
	}
	uint64_t dt = now - r->t_start;
	if (!r->calibrated) {
		r->overhead = dt;
		r->calibrated = 1;
		return;
	}
	dt -= r->overhead;
	if (dt < r->cyc_min)
		r->cyc_min = dt;
	if (dt > r->cyc_max) {
		r->cyc_max = dt;
		r->max_d = r->d;
		r->max_alpha = r->alpha;
		r->max_side = r->side;
	}
	r->cyc_sum += dt;
}

static int run_grid(run_t *r, const char *elf, int d_step, int alpha_step)
{
	memset(r, 0, sizeof *r);
	r->d = -1;
	r->d_step = d_step;
	r->alpha_step = alpha_step;
	r->cyc_min = UINT64_MAX;
	if (fuzzy_init(&r->host, &fuzzy_obstacle_system) != FUZZY_OK)
		return -1;
	if (simboard_load(&r->board, elf) != 0)
		return -1;
	const char *names[] = { "mb_d", "mb_alpha", "mb_side", "mb_done", "mb_out", "mb_flags",
	                        "mb_fired", "mb_init_status", "mb_engine_size" };
	long *addrs[] = { &r->a_d, &r->a_alpha, &r->a_side, &r->a_done, &r->a_out, &r->a_flags,
	                  &r->a_fired, &r->a_status, &r->a_size };
	for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
		*addrs[i] = simboard_symbol(&r->board, names[i]);
		if (*addrs[i] < 0) {
			fprintf(stderr, "test_fuzzy_avr: symbol %s missing in %s\n", names[i], elf);
			return -1;
		}
	}
	simboard_paint_stack(&r->board);
	avr_irq_register_notify(simboard_pin(&r->board, 'G', 0), on_request, r);
	avr_irq_register_notify(simboard_pin(&r->board, 'G', 1), on_bracket, r);
	int state = simboard_run(&r->board, 600.0, NULL);
	return state == cpu_Done ? 0 : -1;
}

static const char *firmware(void)
{
	const char *elf = testlib_arg(0);
	return elf ? elf : "build/avr/test_fuzzy_avr.elf";
}

TEST(test_fuzzy_avr_is_bit_identical_to_host)
{
	if (testlib_flag("--bench")) {
		testlib_skip("the benchmark runs the denser grid");
		return;
	}
	static run_t r;
	CHECK_EQ(run_grid(&r, firmware(), 2, 100), 0);
	CHECK_EQ(r.board.avr->data[r.a_status], FUZZY_OK);
	CHECK_EQ(r.points, 2L * 201 * 181);
	CHECK_EQ(r.mismatches, 0);
	CHECK(r.cyc_max > 0);
	printf("  %ld points, cycles per inference min %llu mean %llu max %llu (d=%d α=%d σ=%d), stack %u B\n",
	       r.points, (unsigned long long)r.cyc_min,
	       (unsigned long long)(r.points ? r.cyc_sum / (uint64_t)r.points : 0),
	       (unsigned long long)r.cyc_max, r.max_d, r.max_alpha, r.max_side,
	       simboard_stack_peak(&r.board));
}

/* make bench-fuzzy: figures over the dense grid of the host test (α step 0.5°). Runs only
 * with --bench, as `test_fuzzy_avr --bench -k bench FIRMWARE.elf`. */
TEST(bench_fuzzy_avr_cycles)
{
	if (!testlib_flag("--bench")) {
		testlib_skip("benchmark: run with --bench");
		return;
	}
	static run_t r;
	CHECK_EQ(run_grid(&r, firmware(), 1, 50), 0);
	CHECK_EQ(r.mismatches, 0);
	CHECK(r.points > 0);
	if (testlib_current_failures())
		return;
	printf("fuzzy_points=%ld\n", r.points);
	printf("fuzzy_cycles_min=%llu\n", (unsigned long long)r.cyc_min);
	printf("fuzzy_cycles_mean=%llu\n", (unsigned long long)(r.cyc_sum / (uint64_t)r.points));
	printf("fuzzy_cycles_max=%llu\n", (unsigned long long)r.cyc_max);
	printf("fuzzy_cycles_max_at=d%d_a%d_s%c\n", r.max_d, r.max_alpha, r.max_side ? 'R' : 'L');
	printf("fuzzy_us_max=%.1f\n", (double)r.cyc_max / (SIMBOARD_F_CPU / 1e6));
	printf("fuzzy_engine_ram_bytes=%u\n", r.board.avr->data[r.a_size]);
	printf("fuzzy_stack_peak_bytes=%u\n", simboard_stack_peak(&r.board));
}
