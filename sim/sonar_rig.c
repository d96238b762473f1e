/* sonar_rig: see sonar_rig.h. */
#include "sonar_rig.h"

#include <math.h>
#include <stdio.h>

#include <avr_ioport.h>

#define ECHOES_PER_PATH 8 /* echoes of one ping offered to one receiver, first ones */

static avr_irq_t *pin(avr_t *avr, char port, int bit)
{
	return avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ(port), bit);
}

void sonar_rig_init(sonar_rig_t *rig, avr_t *avr)
{
	mux151_init(avr, &rig->mux, "echo_mux");
	rig->world = NULL;
	rig->n_pings = 0;
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++) {
		char name[16];
		snprintf(name, sizeof name, "sonar%d", i);
		hcsr04_init(avr, &rig->sensor[i], name, i);
		avr_connect_irq(pin(avr, BOARD_PORT_CHAR(PIN_SONAR_TRIG_PORT), PIN_SONAR_TRIG_BIT0 + i),
		                rig->sensor[i].irq + HCSR04_IRQ_TRIG);
		avr_connect_irq(rig->sensor[i].irq + HCSR04_IRQ_ECHO,
		                rig->mux.irq + MUX151_IRQ_D0 + MUX_CHANNEL_OF_SONAR(i));
	}
	for (int s = 0; s < 3; s++)
		avr_connect_irq(pin(avr, BOARD_PORT_CHAR(PIN_MUX_SEL_PORT), PIN_MUX_SEL_BIT0 + s),
		                rig->mux.irq + MUX151_IRQ_S0 + s);
	avr_connect_irq(rig->mux.irq + MUX151_IRQ_Y,
	                pin(avr, BOARD_PORT_CHAR(PIN_ECHO_PORT), PIN_ECHO_BIT));
}

void sonar_rig_set_range_fn(sonar_rig_t *rig, hcsr04_range_fn fn, void *ctx)
{
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++)
		hcsr04_set_range_fn(&rig->sensor[i], fn, ctx);
}

void sonar_rig_set_noise(sonar_rig_t *rig, double noise_cm, double dropout, uint64_t seed)
{
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++)
		hcsr04_set_noise(&rig->sensor[i], noise_cm, dropout, seed + (uint64_t)i);
}

double sonar_rig_us_per_cm(double temp_c)
{
	/* Ideal gas: the speed of sound goes as the square root of the absolute temperature. */
	return HCSR04_US_PER_CM * sqrt(293.15 / (273.15 + temp_c));
}

/* Offers receiver rx the echoes of ping pg. */
static void deliver(sonar_rig_t *rig, const sonar_rig_ping_t *pg, hcsr04_t *rx)
{
	acoustic_echo_t e[ECHOES_PER_PATH];
	acoustic_xdcr_t where = rig->pose_fn(rig->pose_ctx, rx->index);
	double cyc_per_us = (double)rx->avr->frequency / 1e6;
	/* The world as it was when the ping left (the movers then). */
	int n = acoustic_echoes_at(rig->world, &rig->acoustics,
	                           (double)pg->at / (double)rx->avr->frequency, &pg->tx, &where, e,
	                           ECHOES_PER_PATH);
	for (int k = 0; k < n; k++) {
		/* Flight time of the whole path (the range scale counts there and back). */
		double arrival_cyc = (double)pg->at + 0.5 * e[k].path_cm * rig->us_per_cm * cyc_per_us;
		double delay_us = (arrival_cyc - (double)rx->burst_cycle) / cyc_per_us;
		if (delay_us > 0.0)
			hcsr04_hear(rx, delay_us, e[k].x, e[k].y, pg->sensor != rx->index);
	}
}

/* A module sent its burst: a ping into the world. */
static void on_burst(void *ctx, hcsr04_t *part)
{
	sonar_rig_t *rig = ctx;
	sonar_rig_ping_t *pg = &rig->ping[rig->n_pings % SONAR_RIG_PINGS];
	pg->at = part->burst_cycle;
	pg->sensor = part->index;
	pg->tx = rig->pose_fn(rig->pose_ctx, part->index);
	rig->n_pings++;
	/* The new listener hears its own ping and any recent one still in the air (younger
	 * than the flight time of the longest path searched) ... */
	avr_cycle_count_t alive =
			(avr_cycle_count_t)(0.5 * rig->acoustics.max_path_cm * rig->us_per_cm *
	                            (double)part->avr->frequency / 1e6);
	unsigned kept = rig->n_pings < SONAR_RIG_PINGS ? rig->n_pings : SONAR_RIG_PINGS;
	for (unsigned k = 0; k < kept; k++) {
		const sonar_rig_ping_t *old = &rig->ping[(rig->n_pings - 1 - k) % SONAR_RIG_PINGS];
		if (old->at + alive < pg->at)
			continue; /* its echoes have all arrived */
		deliver(rig, old, part);
	}
	/* ... and every other module still listening hears this one. */
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++)
		if (i != part->index && hcsr04_listening(&rig->sensor[i]))
			deliver(rig, pg, &rig->sensor[i]);
}

static void on_echo(void *ctx, const hcsr04_t *part, double x, double y, int foreign)
{
	sonar_rig_t *rig = ctx;
	if (rig->hit_fn)
		rig->hit_fn(rig->hit_ctx, part->index, x, y, foreign);
}

void sonar_rig_set_acoustics(sonar_rig_t *rig, const world_t *w, const acoustic_params_t *p,
                             const hcsr04_module_t *m, double temp_c, sonar_rig_pose_fn pose_fn,
                             void *pose_ctx, sonar_rig_hit_fn hit_fn, void *hit_ctx)
{
	rig->world = w;
	rig->acoustics = *p;
	rig->pose_fn = pose_fn;
	rig->pose_ctx = pose_ctx;
	rig->hit_fn = hit_fn;
	rig->hit_ctx = hit_ctx;
	rig->us_per_cm = sonar_rig_us_per_cm(temp_c);
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++) {
		rig->sensor[i].module = *m;
		/* The module converts with its own 58 us/cm: the air sets the flight time only. */
		hcsr04_set_burst_fn(&rig->sensor[i], on_burst, rig, on_echo, rig);
	}
}
