/* hcsr04: see hcsr04.h. */
#include "hcsr04.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include <sim_cycle_timers.h>

static avr_cycle_count_t us_to_cycles(const avr_t *avr, double us)
{
	double c = us * (double)avr->frequency / 1e6;
	return c <= 0 ? 0 : (avr_cycle_count_t)llround(c);
}

/* xorshift64* (Vigna): deterministic, good enough for noise, state never 0. */
static uint64_t rng_next(hcsr04_t *p)
{
	p->rng ^= p->rng >> 12;
	p->rng ^= p->rng << 25;
	p->rng ^= p->rng >> 27;
	return p->rng * 0x2545F4914F6CDD1DULL;
}

/* Uniform in (0, 1). */
static double rng_uniform(hcsr04_t *p)
{
	return ((double)(rng_next(p) >> 11) + 0.5) / 9007199254740992.0;
}

/* Standard normal (Box-Muller; one value a call keeps the stream simple to reason about). */
static double rng_gauss(hcsr04_t *p)
{
	double u1 = rng_uniform(p), u2 = rng_uniform(p);
	return sqrt(-2.0 * log(u1)) * cos(6.283185307179586 * u2);
}

static void drive_echo(hcsr04_t *p, int level)
{
	if (p->echo == level)
		return;
	p->echo = level;
	avr_raise_irq(p->irq + HCSR04_IRQ_ECHO, (uint32_t)level);
}

static avr_cycle_count_t echo_end(avr_t *avr, avr_cycle_count_t when, void *param)
{
	(void)avr;
	(void)when;
	hcsr04_t *p = param;
	drive_echo(p, 0);
	p->busy = 0;
	if (p->listening || p->end_heard) {
		p->listening = 0;
		if (p->end_heard) {
			p->last_range_cm = (double)(p->end_cycle - p->burst_cycle) * 1e6 /
			                   (double)p->avr->frequency / p->us_per_cm;
			p->foreign_echoes += (unsigned)p->end_foreign;
			if (p->echo_fn)
				p->echo_fn(p->echo_ctx, p, p->end_x, p->end_y, p->end_foreign);
		}
	}
	return 0;
}

/* Arrival mode: the burst has gone out; ECHO rises, the module listens. */
static void start_listening(avr_t *avr, hcsr04_t *p)
{
	p->pings++;
	p->burst_cycle = avr->cycle;
	p->listening = 1;
	p->end_heard = 0;
	p->end_foreign = 0;
	p->lost = p->dropout > 0 && rng_uniform(p) < p->dropout;
	p->last_range_cm = HCSR04_NO_TARGET;
	p->end_cycle = avr->cycle + us_to_cycles(avr, p->no_echo_us);
	drive_echo(p, 1);
	avr_cycle_timer_register(avr, p->end_cycle - avr->cycle, echo_end, p);
	p->burst_fn(p->burst_ctx, p);
}

/* The burst has gone out: ECHO rises and stays high for the flight time of the echo. */
static avr_cycle_count_t burst_done(avr_t *avr, avr_cycle_count_t when, void *param)
{
	(void)when;
	hcsr04_t *p = param;
	if (p->mode != HCSR04_NORMAL) {
		p->busy = 0;
		return 0;
	}
	if (p->burst_fn) {
		start_listening(avr, p);
		return 0;
	}
	double r = p->range_fn ? p->range_fn(p->range_ctx, p) : p->range_cm;
	int echo = !(r < 0 || isnan(r) || r > p->max_cm);
	if (echo && p->noise_cm > 0) {
		r += p->noise_cm * rng_gauss(p);
		if (r < 0)
			r = 0;
	}
	if (echo && p->dropout > 0 && rng_uniform(p) < p->dropout)
		echo = 0;
	p->pings++;
	p->last_range_cm = echo ? r : HCSR04_NO_TARGET;
	drive_echo(p, 1);
	double us = echo ? r * p->us_per_cm : p->no_echo_us;
	avr_cycle_timer_register(avr, us_to_cycles(avr, us), echo_end, p);
	return 0;
}

static void on_trig(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq;
	hcsr04_t *p = param;
	int level = value != 0;
	if (level == p->trig_level)
		return; /* port writes re-raise unchanged pins */
	p->trig_level = level;
	avr_cycle_count_t now = p->avr->cycle;
	if (level) {
		p->trig_rise = now;
		return;
	}
	if (now - p->trig_rise < us_to_cycles(p->avr, HCSR04_TRIG_MIN_US)) {
		p->short_triggers++;
		return;
	}
	if (p->mode != HCSR04_NORMAL) {
		p->dead_triggers++;
		return;
	}
	if (p->busy) {
		p->busy_triggers++;
		return;
	}
	p->busy = 1;
	p->last_trigger_cycle = now;
	avr_cycle_timer_register(p->avr, us_to_cycles(p->avr, p->burst_delay_us), burst_done, p);
}

void hcsr04_init(avr_t *avr, hcsr04_t *p, const char *name, int index)
{
	char trig[64], echo[64];
	snprintf(trig, sizeof trig, "<%s.trig", name ? name : "hcsr04");
	snprintf(echo, sizeof echo, ">%s.echo", name ? name : "hcsr04");
	const char *names[HCSR04_IRQ_COUNT] = { trig, echo };
	memset(p, 0, sizeof *p);
	p->avr = avr;
	p->index = index;
	p->irq = avr_alloc_irq(&avr->irq_pool, 0, HCSR04_IRQ_COUNT, names);
	p->mode = HCSR04_NORMAL;
	p->range_cm = HCSR04_NO_TARGET;
	p->burst_delay_us = HCSR04_BURST_DELAY_US;
	p->us_per_cm = HCSR04_US_PER_CM;
	p->no_echo_us = HCSR04_NO_ECHO_US;
	p->max_cm = HCSR04_MAX_CM;
	p->module = hcsr04_module_default();
	p->rng = 1;
	p->last_range_cm = HCSR04_NO_TARGET;
	avr_irq_register_notify(p->irq + HCSR04_IRQ_TRIG, on_trig, p);
}

void hcsr04_set_range(hcsr04_t *p, double cm)
{
	p->range_cm = cm;
}

void hcsr04_set_range_fn(hcsr04_t *p, hcsr04_range_fn fn, void *ctx)
{
	p->range_fn = fn;
	p->range_ctx = ctx;
}

void hcsr04_set_noise(hcsr04_t *p, double noise_cm, double dropout, uint64_t seed)
{
	p->noise_cm = noise_cm > 0 ? noise_cm : 0;
	p->dropout = dropout < 0 ? 0 : (dropout > 1 ? 1 : dropout);
	/* Spread small seeds (1, 2, 3...) apart so that sensors seeded i + 1 do not correlate. */
	uint64_t z = seed + 0x9E3779B97F4A7C15ULL;
	z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
	z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
	z ^= z >> 31;
	p->rng = z ? z : 1;
}

void hcsr04_set_mode(hcsr04_t *p, hcsr04_mode_t mode)
{
	p->mode = mode;
	avr_cycle_timer_cancel(p->avr, burst_done, p);
	avr_cycle_timer_cancel(p->avr, echo_end, p);
	p->busy = 0;
	p->listening = 0;
	p->end_heard = 0;
	drive_echo(p, mode == HCSR04_STUCK);
}

hcsr04_module_t hcsr04_module_default(void)
{
	hcsr04_module_t m = { 0.3, 0.005, 25.0, 2.0, 400.0 };
	return m;
}

void hcsr04_set_burst_fn(hcsr04_t *p, hcsr04_burst_fn fn, void *ctx, hcsr04_echo_fn echo_fn,
                         void *echo_ctx)
{
	p->burst_fn = fn;
	p->burst_ctx = ctx;
	p->echo_fn = echo_fn;
	p->echo_ctx = echo_ctx;
}

int hcsr04_listening(const hcsr04_t *p)
{
	return p->listening &&
	       p->avr->cycle <=
	               p->burst_cycle + us_to_cycles(p->avr, p->module.listen_cm * p->us_per_cm);
}

void hcsr04_hear(hcsr04_t *p, double delay_us, double x, double y, int foreign)
{
	if (!p->listening || p->lost || !(delay_us >= 0.0))
		return;
	const hcsr04_module_t *m = &p->module;
	double cm = delay_us / p->us_per_cm;
	double sigma = m->noise_cm + m->noise_frac * cm + p->noise_cm;
	if (sigma > 0.0)
		cm += sigma * rng_gauss(p);
	double us = cm * p->us_per_cm;
	if (m->quantum_us > 0.0)
		us = floor(us / m->quantum_us + 0.5) * m->quantum_us;
	if (us < m->blank_cm * p->us_per_cm) {
		p->masked_arrivals++;
		return;
	}
	if (us > m->listen_cm * p->us_per_cm)
		return;
	avr_cycle_count_t at = p->burst_cycle + us_to_cycles(p->avr, us);
	if (at < p->avr->cycle)
		at = p->avr->cycle; /* heard late (a later ping's path): it ends now */
	if (at >= p->end_cycle)
		return; /* after the arrival it has, or the no-echo timeout */
	p->end_cycle = at;
	p->end_heard = 1;
	p->end_x = x;
	p->end_y = y;
	p->end_foreign = foreign;
	avr_cycle_timer_cancel(p->avr, echo_end, p);
	avr_cycle_timer_register(p->avr, at - p->avr->cycle, echo_end, p);
}
