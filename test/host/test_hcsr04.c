/*
 * Host tests of the simulated HC-SR04 (sim/parts/hcsr04.c). No firmware runs: the test
 * drives the TRIG IRQ itself and moves simulated time forward through simavr's cycle timers,
 * so every edge time is exact and nothing depends on wall time.
 */
#include <math.h>
#include <string.h>

#include <sim_avr.h>
#include <sim_cycle_timers.h>

#include "parts/hcsr04.h"
#include "simboard.h"
#include "testlib.h"

#define F     16000000u
#define US(x) ((avr_cycle_count_t)llround((x) * (F / 1e6)))

typedef struct {
	avr_cycle_count_t rise[64], fall[64];
	int n_rise, n_fall;
	int level;
} echo_log_t;

typedef struct {
	echo_log_t log;
	avr_t *avr;
	hcsr04_t part;
} bench_t;

static void on_echo(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq;
	bench_t *b = param;
	echo_log_t *log = &b->log;
	if (value && log->n_rise < 64)
		log->rise[log->n_rise++] = b->avr->cycle;
	if (!value && log->n_fall < 64)
		log->fall[log->n_fall++] = b->avr->cycle;
	log->level = (int)value;
}

static avr_t *new_avr(void)
{
	return simboard_bare_mcu();
}

static bench_t *bench(void)
{
	static bench_t b;
	static avr_t *avr;
	if (!avr)
		avr = new_avr();
	avr_cycle_timer_reset(avr);
	avr->cycle = 1000;
	memset(&b.log, 0, sizeof b.log);
	b.avr = avr;
	hcsr04_init(avr, &b.part, "s", 3);
	avr_irq_register_notify(b.part.irq + HCSR04_IRQ_ECHO, on_echo, &b);
	return &b;
}

static void run_us(bench_t *b, double us)
{
	simboard_advance_timers(b->avr, b->avr->cycle + US(us));
}

/* A trigger pulse `us` long starting now; returns the cycle of its falling edge. */
static avr_cycle_count_t trigger(bench_t *b, double us)
{
	avr_raise_irq(b->part.irq + HCSR04_IRQ_TRIG, 1);
	run_us(b, us);
	avr_raise_irq(b->part.irq + HCSR04_IRQ_TRIG, 0);
	return b->avr->cycle;
}

TEST(test_hcsr04_echo_timing_is_exact)
{
	static const double ranges[] = { 2, 10, 57.3, 100, 250.25, 399.9, 400 };
	for (size_t k = 0; k < sizeof ranges / sizeof ranges[0]; k++) {
		bench_t *b = bench();
		hcsr04_set_range(&b->part, ranges[k]);
		avr_cycle_count_t fall = trigger(b, 10);
		run_us(b, 40000);
		CHECK_EQ(b->log.n_rise, 1);
		CHECK_EQ(b->log.n_fall, 1);
		CHECK_EQ(b->log.rise[0] - fall, US(450));
		CHECK_EQ(b->log.fall[0] - b->log.rise[0], US(58 * ranges[k]));
		CHECK_EQ(b->part.pings, 1);
		CHECK_EQ(b->part.last_trigger_cycle, fall);
	}
}

TEST(test_hcsr04_no_target_holds_echo_38_ms)
{
	static const double ranges[] = { HCSR04_NO_TARGET, 400.01, 1e9, NAN };
	for (size_t k = 0; k < sizeof ranges / sizeof ranges[0]; k++) {
		bench_t *b = bench();
		hcsr04_set_range(&b->part, ranges[k]);
		trigger(b, 12);
		run_us(b, 50000);
		CHECK_EQ(b->log.n_fall, 1);
		CHECK_EQ(b->log.fall[0] - b->log.rise[0], US(38000));
		CHECK(b->part.last_range_cm < 0);
	}
}

TEST(test_hcsr04_ignores_short_and_busy_triggers)
{
	bench_t *b = bench();
	hcsr04_set_range(&b->part, 100);
	trigger(b, 9.9);
	run_us(b, 10000);
	CHECK_EQ(b->log.n_rise, 0);
	CHECK_EQ(b->part.short_triggers, 1);
	trigger(b, 10);
	run_us(b, 2000); /* echo under way (5.8 ms) */
	trigger(b, 20);
	run_us(b, 20000);
	CHECK_EQ(b->log.n_rise, 1);
	CHECK_EQ(b->part.busy_triggers, 1);
	trigger(b, 10); /* idle again: accepted */
	run_us(b, 20000);
	CHECK_EQ(b->log.n_rise, 2);
	/* A trigger during the 450 us burst is just as ignored. */
	trigger(b, 10);
	run_us(b, 100);
	trigger(b, 10);
	run_us(b, 20000);
	CHECK_EQ(b->log.n_rise, 3);
	CHECK_EQ(b->part.busy_triggers, 2);
	/* A trigger held high for long still counts once, at its fall. */
	avr_cycle_count_t fall = trigger(b, 5000);
	run_us(b, 20000);
	CHECK_EQ(b->log.n_rise, 4);
	CHECK_EQ(b->log.rise[3] - fall, US(450));
}

TEST(test_hcsr04_dead_and_stuck_modes)
{
	bench_t *b = bench();
	hcsr04_set_range(&b->part, 50);
	hcsr04_set_mode(&b->part, HCSR04_DEAD);
	for (int k = 0; k < 3; k++) {
		trigger(b, 12);
		run_us(b, 50000);
	}
	CHECK_EQ(b->log.n_rise, 0);
	CHECK_EQ(b->part.dead_triggers, 3);
	hcsr04_set_mode(&b->part, HCSR04_STUCK);
	CHECK_EQ(b->log.n_rise, 1);
	trigger(b, 12);
	run_us(b, 100000);
	CHECK_EQ(b->log.level, 1); /* held high, triggers ignored */
	CHECK_EQ(b->log.n_fall, 0);
	hcsr04_set_mode(&b->part, HCSR04_NORMAL);
	CHECK_EQ(b->log.level, 0);
	avr_cycle_count_t fall = trigger(b, 12);
	run_us(b, 10000);
	CHECK_EQ(b->log.n_rise, 2);
	CHECK_EQ(b->log.rise[1] - fall, US(450));
	CHECK_EQ(b->log.fall[1] - b->log.rise[1], US(58 * 50));
	/* Going dead mid-echo drops the echo at once. */
	trigger(b, 12);
	run_us(b, 1000);
	CHECK_EQ(b->log.level, 1);
	hcsr04_set_mode(&b->part, HCSR04_DEAD);
	CHECK_EQ(b->log.level, 0);
	run_us(b, 10000);
	CHECK_EQ(b->log.n_fall, 3);
}

typedef struct {
	int calls;
	int index;
	avr_cycle_count_t when;
	avr_t *avr;
	double next;
} source_t;

static double range_source(void *ctx, const hcsr04_t *part)
{
	source_t *s = ctx;
	s->calls++;
	s->index = part->index;
	s->when = s->avr->cycle;
	s->next += 10;
	return s->next;
}

TEST(test_hcsr04_asks_the_range_at_the_burst)
{
	bench_t *b = bench();
	source_t src = { .avr = b->avr, .next = 0 };
	hcsr04_set_range(&b->part, 300); /* overridden by the callback */
	hcsr04_set_range_fn(&b->part, range_source, &src);
	for (int k = 1; k <= 3; k++) {
		avr_cycle_count_t fall = trigger(b, 12);
		run_us(b, 30000);
		CHECK_EQ(src.calls, k);
		CHECK_EQ(src.index, 3);
		CHECK_EQ(src.when, fall + US(450));
		CHECK_EQ(b->log.fall[k - 1] - b->log.rise[k - 1], US(58 * 10 * k));
	}
	hcsr04_set_range_fn(&b->part, NULL, NULL);
	trigger(b, 12);
	run_us(b, 30000);
	CHECK_EQ(src.calls, 3);
	CHECK_EQ(b->log.fall[3] - b->log.rise[3], US(58 * 300));
}

/* Widths of n pings at range cm, in cm. */
static void pings(bench_t *b, int n, double cm, double *out)
{
	hcsr04_set_range(&b->part, cm);
	for (int k = 0; k < n; k++) {
		int before = b->log.n_fall;
		trigger(b, 12);
		run_us(b, 40000);
		if (b->log.n_fall > before) {
			int j = (b->log.n_fall - 1) % 64;
			out[k] = (double)(b->log.fall[j] - b->log.rise[(b->log.n_rise - 1) % 64]) / US(58);
		}
		/* keep the logs from filling */
		b->log.n_rise = b->log.n_fall = 0;
	}
}

TEST(test_hcsr04_noise_is_seeded_and_gaussian)
{
	enum { N = 2000 };
	static double a[N], c[N], d[N];
	bench_t *b = bench();
	hcsr04_set_noise(&b->part, 2.0, 0, 42);
	pings(b, N, 150, a);
	b = bench();
	hcsr04_set_noise(&b->part, 2.0, 0, 42);
	pings(b, N, 150, c);
	b = bench();
	hcsr04_set_noise(&b->part, 2.0, 0, 43);
	pings(b, N, 150, d);
	int same = 1, differ = 0;
	double sum = 0, sq = 0;
	for (int k = 0; k < N; k++) {
		same &= fabs(a[k] - c[k]) < 1e-9;
		differ += fabs(a[k] - d[k]) > 1e-3;
		sum += a[k];
		sq += (a[k] - 150) * (a[k] - 150);
	}
	CHECK(same);                /* same seed, same stream */
	CHECK(differ > N * 9 / 10); /* another seed, another stream */
	CHECK_NEAR(sum / N, 150, 0.2);
	CHECK_NEAR(sqrt(sq / N), 2.0, 0.15);
}

TEST(test_hcsr04_dropouts_read_as_no_echo)
{
	enum { N = 1000 };
	static double w[N];
	bench_t *b = bench();
	hcsr04_set_noise(&b->part, 0, 0.25, 7);
	pings(b, N, 80, w);
	int lost = 0, exact = 0;
	for (int k = 0; k < N; k++) {
		if (fabs(w[k] - 38000.0 / 58) < 1e-6)
			lost++;
		else if (fabs(w[k] - 80) < 1e-6)
			exact++;
	}
	CHECK_EQ(lost + exact, N);
	CHECK_NEAR(lost, N / 4, 45); /* 3 sigma of a binomial(1000, 0.25) is 41 */
	CHECK_EQ(b->part.pings, N);
}
