/*
 * hcsr04: a simulated HC-SR04 ultrasonic ranger for simavr, timed by cycle timers only.
 *
 *   TRIG (input) ---> [ >= 10 us high, starts on the falling edge ]
 *                     burst_delay_us (450) later ECHO rises; it falls us_per_cm (58) us per cm
 *                     of range later, or after no_echo_us (38 ms) when nothing answers
 *   ECHO (output) <--
 *
 * As on the module: a trigger shorter than 10 us, or one that arrives while a measurement is
 * under way (burst or echo), is ignored (and counted). The range of each ping is asked, at
 * the moment of the burst, from a callback (the simulator's ray cast) or taken from a fixed
 * value; HCSR04_NO_TARGET or anything beyond max_cm (400) means no echo. Seeded noise and
 * dropouts come from a PRNG inside the part, so a run is repeatable from its seed.
 *
 * Two ways to give it echoes. Range mode (the `ideal` profile, and the default): one range
 * per ping, asked at the burst from range_fn or range_cm, plus optional Gaussian noise and
 * dropouts. Arrival mode (hcsr04_set_burst_fn, the `real` and `harsh` profiles): at the
 * burst the part tells burst_fn, which answers with hcsr04_hear() for every echo that will
 * reach this receiver, from its own ping or another module's; while listening, later
 * pings may add earlier arrivals. ECHO falls at the first arrival the module accepts,
 * after the module's own limits (struct hcsr04_module): range-dependent noise, detection
 * on a carrier cycle (25 us: 0.43 cm steps), the ringing of its own burst masking anything
 * closer than 2 cm, and a listening window of 400 cm.
 *
 * Faults: HCSR04_DEAD never raises ECHO (a broken or unplugged module behind a pull-down);
 * HCSR04_STUCK holds ECHO high. Either can be set and cleared at any time.
 *
 * Wiring (simavr): avr_connect_irq(trigger pin IRQ, part.irq + HCSR04_IRQ_TRIG) and
 * avr_connect_irq(part.irq + HCSR04_IRQ_ECHO, mux or echo pin IRQ). sim/sonar_rig.h wires
 * the robot's five.
 */
#ifndef HCSR04_H
#define HCSR04_H

#include <stdint.h>
#include <sim_avr.h>
#include <sim_irq.h>

enum {
	HCSR04_IRQ_TRIG = 0, /* input: the TRIG pin */
	HCSR04_IRQ_ECHO,     /* output: the ECHO pin */
	HCSR04_IRQ_COUNT
};

typedef enum {
	HCSR04_NORMAL = 0,
	HCSR04_DEAD, /* never echoes */
	HCSR04_STUCK /* echo held high */
} hcsr04_mode_t;

#define HCSR04_NO_TARGET      (-1.0) /* a range meaning "nothing to echo" */
#define HCSR04_TRIG_MIN_US    10.0
#define HCSR04_BURST_DELAY_US 450.0   /* trigger's fall to echo's rise */
#define HCSR04_US_PER_CM      58.0    /* the datasheet: echo high 58 us per cm */
#define HCSR04_NO_ECHO_US     38000.0 /* echo high when nothing answers */
#define HCSR04_MAX_CM         400.0   /* rated range: farther targets give no echo */

struct hcsr04;
/* Range in cm that sensor `part` sees now (its part->index tells which), or HCSR04_NO_TARGET. */
typedef double (*hcsr04_range_fn)(void *ctx, const struct hcsr04 *part);
/* Arrival mode: `part` has just sent its burst (it listens from now). */
typedef void (*hcsr04_burst_fn)(void *ctx, struct hcsr04 *part);
/* Arrival mode: ECHO fell at an accepted arrival that scattered at (x, y); foreign: it came
 * from another module's ping. */
typedef void (*hcsr04_echo_fn)(void *ctx, const struct hcsr04 *part, double x, double y,
                               int foreign);

/* The module's receiver in arrival mode (defaults: hcsr04_module_default()). */
typedef struct hcsr04_module {
	double noise_cm; /* range noise, standard deviation: noise_cm + noise_frac x range */
	double noise_frac;
	double quantum_us; /* arrivals are detected on a carrier cycle (25 us at 40 kHz) */
	double blank_cm;   /* its own ringing masks arrivals closer than this */
	double listen_cm;  /* arrivals later than this range are not heard */
} hcsr04_module_t;

typedef struct hcsr04 {
	avr_irq_t *irq; /* HCSR04_IRQ_COUNT IRQs */
	avr_t *avr;
	int index; /* the caller's number for it (sensor index) */
	/* Behaviour, settable at any time. */
	hcsr04_mode_t mode;
	double range_cm; /* used when range_fn is NULL */
	hcsr04_range_fn range_fn;
	void *range_ctx;
	double noise_cm;          /* standard deviation of Gaussian range noise (0 = none) */
	double dropout;           /* probability that a ping gets no echo (0..1) */
	hcsr04_burst_fn burst_fn; /* non-NULL: arrival mode */
	void *burst_ctx;
	hcsr04_echo_fn echo_fn; /* arrival mode: told when ECHO falls at an arrival */
	void *echo_ctx;
	hcsr04_module_t module;
	double burst_delay_us, us_per_cm, no_echo_us, max_cm; /* the module's timing */
	/* State. */
	uint64_t rng; /* xorshift64* state; never 0 */
	int trig_level;
	avr_cycle_count_t trig_rise;
	int busy;                      /* between a valid trigger and the end of its echo */
	int echo;                      /* the level ECHO drives */
	avr_cycle_count_t burst_cycle; /* arrival mode: when the burst left (listening from) */
	int listening;                 /* arrival mode: ECHO high, no arrival accepted yet */
	int lost;                      /* arrival mode: this ping is dropped (--dropout) */
	avr_cycle_count_t end_cycle;   /* arrival mode: when ECHO falls (cycle) */
	double end_x, end_y;           /* arrival mode: where the accepted arrival scattered */
	int end_foreign, end_heard;
	/* Statistics, for tests. */
	unsigned pings;           /* bursts sent */
	unsigned short_triggers;  /* triggers under 10 us, ignored */
	unsigned busy_triggers;   /* triggers during a measurement, ignored */
	unsigned dead_triggers;   /* valid triggers while DEAD or STUCK */
	double last_range_cm;     /* range the last ping echoed (after noise), or NO_TARGET */
	unsigned foreign_echoes;  /* arrival mode: pings ended by another module's echo */
	unsigned masked_arrivals; /* arrival mode: arrivals lost in the ringing (too close) */
	/* falling edge of the last valid trigger */
	avr_cycle_count_t last_trigger_cycle;
} hcsr04_t;

/* Sets up a part: NORMAL, no target, no noise; name (e.g. "sonar0") names its IRQs. */
void hcsr04_init(avr_t *avr, hcsr04_t *p, const char *name, int index);
/* A fixed range in cm (HCSR04_NO_TARGET for none), used while no callback is set. */
void hcsr04_set_range(hcsr04_t *p, double cm);
/* The range source for every later ping (NULL: back to the fixed range). */
void hcsr04_set_range_fn(hcsr04_t *p, hcsr04_range_fn fn, void *ctx);
/* Noise (cm, standard deviation), dropout probability (0..1) and PRNG seed (any value). */
void hcsr04_set_noise(hcsr04_t *p, double noise_cm, double dropout, uint64_t seed);
/* NORMAL, DEAD or STUCK, from now; a measurement under way is abandoned (echo low). */
void hcsr04_set_mode(hcsr04_t *p, hcsr04_mode_t mode);

/* The HC-SR04's receiver as measured (noise 0.3 cm + 0.5 %, 25 us cycles, 2 cm, 400 cm). */
hcsr04_module_t hcsr04_module_default(void);
/* Arrival mode from the next ping on (fn NULL: back to range mode); echo_fn may be NULL. */
void hcsr04_set_burst_fn(hcsr04_t *p, hcsr04_burst_fn fn, void *ctx, hcsr04_echo_fn echo_fn,
                         void *echo_ctx);
/* True while the module listens (arrival mode: burst sent, no arrival accepted yet). */
int hcsr04_listening(const hcsr04_t *p);
/* Arrival mode: an echo reaches the receiver delay_us after this module's burst (it may
 * come from any ping); the module accepts it, after its noise and limits, if it comes
 * before the arrival it had. (x, y): where it scattered; foreign: another module's ping. */
void hcsr04_hear(hcsr04_t *p, double delay_us, double x, double y, int foreign);

#endif
