/*
 * gp2y0a21: a simulated Sharp GP2Y0A21YK0F infrared ranger for simavr, timed by cycle timers.
 *
 *   every period (38.3 ms ± 9.6 ms: each part has its own, drawn once within the datasheet's
 *   spread, and a little jitter) the part measures: it asks its range source for the distance
 *   its beam sees, and holds the voltage of its curve at that distance, with the noise of one
 *   measurement, until the next one. Each ADC conversion that starts on its channel reads
 *   that voltage, now and then with a spike on it (the LED's current pulses on the supply).
 *
 * The curve (gp2y0a21_curve_mv): the datasheet's typical curve, the inverse law
 * V = 27.79 / (d + 2.42) + 0.063 V (0.40 V at 80 cm, 2.30 V at 10 cm, 1.30 V at 20 cm),
 * peaking at 3.18 V at 6.5 cm; nearer, the output folds back, falling linearly to 0.30 V at
 * contact; with nothing in the beam (or beyond about 1.5 m) it flattens at 0.25 V. A part
 * departs from it by its own V80 and gain (gp2y0a21_set_spread), within the datasheet's
 * 0.25-0.55 V at 80 cm and 1.65-2.15 V from 80 to 10 cm.
 *
 * Power-on: the output is undefined during the first measurement (datasheet); the part
 * drives 0 V until its first value.
 *
 * Faults: GP2Y0A21_UNPLUGGED drives 0 V (the board's pull-down); GP2Y0A21_STUCK holds the
 * output where it is, without noise or spikes.
 *
 * Wiring (simavr): the part listens to the ADC's ADC_IRQ_OUT_TRIGGER (a conversion starts)
 * and raises ADC_IRQ_ADC0 + channel with its output in mV, the simavr ADC's input unit.
 * sim/ir_rig.h wires the robot's rangers.
 */
#ifndef GP2Y0A21_H
#define GP2Y0A21_H

#include <stdint.h>
#include <sim_avr.h>
#include <sim_irq.h>

#define GP2Y0A21_NO_TARGET        (-1.0) /* a range meaning "nothing in the beam" */
#define GP2Y0A21_PERIOD_MS        38.3   /* datasheet: 38.3 ms ± 9.6 ms */
#define GP2Y0A21_PERIOD_SPREAD_MS 9.6
#define GP2Y0A21_PEAK_CM          6.5   /* where the output peaks; nearer, it folds back */
#define GP2Y0A21_FLOOR_MV         250.0 /* output with nothing in the beam */
#define GP2Y0A21_CONTACT_MV       300.0 /* output with an object at the lens */
#define GP2Y0A21_V80_MV           400.0 /* typical output at 80 cm */

typedef enum {
	GP2Y0A21_NORMAL = 0,
	GP2Y0A21_UNPLUGGED, /* 0 V */
	GP2Y0A21_STUCK      /* output frozen */
} gp2y0a21_mode_t;

struct gp2y0a21;
/* Distance in cm from the part to what its beam sees now (part->index tells which part), or
 * GP2Y0A21_NO_TARGET. */
typedef double (*gp2y0a21_range_fn)(void *ctx, const struct gp2y0a21 *part);

typedef struct gp2y0a21 {
	avr_t *avr;
	avr_irq_t *out; /* the MCU's ADC input it drives (ADC_IRQ_ADC0 + channel) */
	int index;      /* the caller's number for it */
	int channel;    /* its ADC channel */
	gp2y0a21_range_fn range_fn;
	void *range_ctx;
	gp2y0a21_mode_t mode;
	/* This part. */
	double period_ms;         /* its measurement period */
	double v80_mv, gain;      /* its output at 80 cm, and its swing against the typical part */
	double noise_mv;          /* standard deviation of one measurement's voltage */
	double spike_p, spike_mv; /* probability that a conversion sees a spike, its largest size */
	/* State. */
	uint64_t rng;  /* xorshift64* state; never 0 */
	int measured;  /* the first measurement is done */
	double out_mv; /* the held output */
	/* Statistics, for tests. */
	unsigned measurements, conversions, spikes;
	double last_range_cm; /* what the last measurement saw (GP2Y0A21_NO_TARGET: nothing) */
	avr_cycle_count_t last_measure_cycle;
} gp2y0a21_t;

/* The typical part's output (mV) at distance cm (GP2Y0A21_NO_TARGET or beyond reach: the
 * floor), with the fold-back nearer than GP2Y0A21_PEAK_CM. */
double gp2y0a21_curve_mv(double cm);

/* Sets up a part on ADC channel `channel` of avr: the typical part, period 38.3 ms, no
 * noise or spikes, NORMAL, no target, PRNG seeded with seed; starts its measurements. */
void gp2y0a21_init(avr_t *avr, gp2y0a21_t *p, int index, int channel, uint64_t seed);
/* The range source for every later measurement (NULL: nothing in the beam). */
void gp2y0a21_set_range_fn(gp2y0a21_t *p, gp2y0a21_range_fn fn, void *ctx);
/* This part's curve: output at 80 cm (mV) and gain against the typical swing, and its
 * period (ms). */
void gp2y0a21_set_spread(gp2y0a21_t *p, double v80_mv, double gain, double period_ms);
/* Draws a part within the datasheet's spread from the PRNG, scaled by `spread` (0: the
 * typical part, 1: anywhere within the datasheet's limits). */
void gp2y0a21_draw_spread(gp2y0a21_t *p, double spread);
/* Measurement noise (mV, standard deviation) and conversion spikes (probability, largest
 * size in mV: a spike is uniform within ±size, at least a quarter of it). */
void gp2y0a21_set_noise(gp2y0a21_t *p, double noise_mv, double spike_p, double spike_mv);
/* NORMAL, UNPLUGGED or STUCK, from now. */
void gp2y0a21_set_mode(gp2y0a21_t *p, gp2y0a21_mode_t mode);
/* The channel a conversion samples, from the value of the ADC's ADC_IRQ_OUT_TRIGGER, or -1
 * when it is not a single-ended input (a differential or internal one). */
int gp2y0a21_adc_channel(uint32_t trigger_value);
/* Re-arms the measurements after an MCU reset (simavr's reset drops every cycle timer). */
void gp2y0a21_restart(gp2y0a21_t *p);

#endif
