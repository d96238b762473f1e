/* gp2y0a21: see gp2y0a21.h. */
#include "gp2y0a21.h"

#include <math.h>
#include <string.h>

#include <avr_adc.h>
#include <sim_cycle_timers.h>

#include "parts/prng.h"

#define JITTER_MS 0.5 /* period-to-period jitter of one part (uniform ±) */

/* The datasheet's typical curve, the inverse law through its figures (header). */
static double law_mv(double cm)
{
	return 1000.0 * (27.79 / (cm + 2.42) + 0.063);
}

double gp2y0a21_curve_mv(double cm)
{
	if (cm < 0 || isnan(cm))
		return GP2Y0A21_FLOOR_MV;
	if (cm < GP2Y0A21_PEAK_CM)
		return GP2Y0A21_CONTACT_MV +
		       (law_mv(GP2Y0A21_PEAK_CM) - GP2Y0A21_CONTACT_MV) * cm / GP2Y0A21_PEAK_CM;
	return fmax(law_mv(cm), GP2Y0A21_FLOOR_MV);
}

/* This part's output at cm: its own V80 and swing around the typical curve. */
static double part_mv(const gp2y0a21_t *p, double cm)
{
	return p->v80_mv + (gp2y0a21_curve_mv(cm) - GP2Y0A21_V80_MV) * p->gain;
}

static avr_cycle_count_t ms_to_cycles(const avr_t *avr, double ms)
{
	double c = ms * (double)avr->frequency / 1e3;
	return c < 1 ? 1 : (avr_cycle_count_t)llround(c);
}

static avr_cycle_count_t measure(avr_t *avr, avr_cycle_count_t when, void *param)
{
	gp2y0a21_t *p = param;
	if (p->mode == GP2Y0A21_NORMAL) {
		double r = p->range_fn ? p->range_fn(p->range_ctx, p) : GP2Y0A21_NO_TARGET;
		double v = part_mv(p, r);
		if (p->noise_mv > 0)
			v += p->noise_mv * prng_gauss(&p->rng);
		p->out_mv = fmax(v, 0.0);
		p->last_range_cm = r;
		p->measured = 1;
		p->measurements++;
		p->last_measure_cycle = when;
	}
	double next = p->period_ms + JITTER_MS * (2.0 * prng_uniform(&p->rng) - 1.0);
	return when + ms_to_cycles(avr, next);
}

/* The output a conversion reads now, in mV (the simavr ADC's unit). */
static uint32_t output_mv(gp2y0a21_t *p)
{
	if (p->mode == GP2Y0A21_UNPLUGGED || !p->measured)
		return 0;
	double v = p->out_mv;
	if (p->mode == GP2Y0A21_NORMAL && p->spike_p > 0 && prng_uniform(&p->rng) < p->spike_p) {
		double u = 2.0 * prng_uniform(&p->rng) - 1.0; /* size 1/4..1 of spike_mv, either way */
		v += p->spike_mv * (u < 0 ? -0.25 + 0.75 * u : 0.25 + 0.75 * u);
		p->spikes++;
	}
	v = fmin(fmax(v, 0.0), 65535.0);
	return (uint32_t)lround(v);
}

int gp2y0a21_adc_channel(uint32_t trigger_value)
{
	/* simavr sends the mux's avr_adc_mux_t through a union with a uint32_t */
	union {
		avr_adc_mux_t mux;
		uint32_t v;
	} e = { .v = trigger_value };
	return e.mux.kind == ADC_MUX_SINGLE ? (int)e.mux.src : -1;
}

/* A conversion starts: the ADC samples the channel it selected. */
static void on_adc_start(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq;
	gp2y0a21_t *p = param;
	if (gp2y0a21_adc_channel(value) != p->channel)
		return;
	p->conversions++;
	avr_raise_irq(p->out, output_mv(p));
}

void gp2y0a21_init(avr_t *avr, gp2y0a21_t *p, int index, int channel, uint64_t seed)
{
	memset(p, 0, sizeof *p);
	p->avr = avr;
	p->index = index;
	p->channel = channel;
	p->mode = GP2Y0A21_NORMAL;
	p->period_ms = GP2Y0A21_PERIOD_MS;
	p->v80_mv = GP2Y0A21_V80_MV;
	p->gain = 1.0;
	p->rng = prng_seed(seed);
	p->last_range_cm = GP2Y0A21_NO_TARGET;
	p->out = avr_io_getirq(avr, AVR_IOCTL_ADC_GETIRQ, ADC_IRQ_ADC0 + channel);
	avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_ADC_GETIRQ, ADC_IRQ_OUT_TRIGGER),
	                        on_adc_start, p);
	gp2y0a21_restart(p);
}

void gp2y0a21_restart(gp2y0a21_t *p)
{
	avr_cycle_timer_cancel(p->avr, measure, p);
	avr_cycle_timer_register(p->avr, ms_to_cycles(p->avr, p->period_ms), measure, p);
}

void gp2y0a21_set_range_fn(gp2y0a21_t *p, gp2y0a21_range_fn fn, void *ctx)
{
	p->range_fn = fn;
	p->range_ctx = ctx;
}

void gp2y0a21_set_spread(gp2y0a21_t *p, double v80_mv, double gain, double period_ms)
{
	p->v80_mv = v80_mv;
	p->gain = gain;
	p->period_ms = period_ms;
}

void gp2y0a21_draw_spread(gp2y0a21_t *p, double spread)
{
	/* Datasheet: V80 0.25-0.55 V, swing 80 -> 10 cm 1.65-2.15 V (typical 1.9), period
	 * 38.3 ± 9.6 ms. */
	double u1 = 2.0 * prng_uniform(&p->rng) - 1.0, u2 = 2.0 * prng_uniform(&p->rng) - 1.0;
	double u3 = 2.0 * prng_uniform(&p->rng) - 1.0;
	gp2y0a21_set_spread(p, GP2Y0A21_V80_MV + 150.0 * spread * u1, 1.0 + (0.25 / 1.9) * spread * u2,
	                    GP2Y0A21_PERIOD_MS + GP2Y0A21_PERIOD_SPREAD_MS * spread * u3);
}

void gp2y0a21_set_noise(gp2y0a21_t *p, double noise_mv, double spike_p, double spike_mv)
{
	p->noise_mv = noise_mv > 0 ? noise_mv : 0;
	p->spike_p = spike_p < 0 ? 0 : (spike_p > 1 ? 1 : spike_p);
	p->spike_mv = spike_mv > 0 ? spike_mv : 0;
}

void gp2y0a21_set_mode(gp2y0a21_t *p, gp2y0a21_mode_t mode)
{
	p->mode = mode;
}
