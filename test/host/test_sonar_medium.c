/*
 * The simulated HC-SR04s in the acoustic medium (sim/sonar_rig.c in arrival mode): the
 * module's own behaviour (no-echo pulse, noise, detection cycles, ringing, temperature)
 * and crosstalk from geometry: a module hears a neighbour's ping when a reflective
 * corridor brings it into its beam, when the two pings are a few ms apart, and not at the
 * firmware's 20 ms slots. No firmware runs: the test drives the TRIG lines itself and
 * moves simulated time through simavr's cycle timers.
 */
#include <math.h>
#include <string.h>

#include <avr_extint.h>
#include <sim_avr.h>
#include <sim_cycle_timers.h>

#include "sonar_rig.h"
#include "simboard.h"
#include "testlib.h"
#include "world/world_query.h"

#define F     16000000u
#define US(x) ((avr_cycle_count_t)llround((x) * (F / 1e6)))

typedef struct {
	avr_cycle_count_t rise, fall;
	int n_rise, n_fall;
} edge_log_t;

typedef struct {
	avr_t *avr;
	sonar_rig_t rig;
	world_t world;
	acoustic_xdcr_t pose[ROBOT_SONAR_COUNT];
	edge_log_t log[ROBOT_SONAR_COUNT];
	int foreign[ROBOT_SONAR_COUNT];
} bench_t;

static bench_t b;

static acoustic_xdcr_t pose_of(void *ctx, int i)
{
	(void)ctx;
	return b.pose[i];
}

static void on_hit(void *ctx, int i, double x, double y, int foreign)
{
	(void)ctx;
	(void)x;
	(void)y;
	b.foreign[i] = foreign;
}

static void on_echo(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq;
	edge_log_t *l = param;
	if (value) {
		l->rise = b.avr->cycle;
		l->n_rise++;
	} else {
		l->fall = b.avr->cycle;
		l->n_fall++;
	}
}

/* A fresh rig in an empty world at temp_c; the caller adds obstacles and poses. */
static void setup(double temp_c)
{
	static avr_t *avr;
	if (!avr) {
		avr = simboard_bare_mcu();
		/* The echo pin is INT7 too: without this, simavr polls its level every cycle. */
		for (int i = 0; i < 8; i++)
			avr_extint_set_strict_lvl_trig(avr, i, 0);
	}
	avr_cycle_timer_reset(avr);
	avr->cycle = 1000;
	b.avr = avr;
	memset(b.log, 0, sizeof b.log);
	memset(b.foreign, 0, sizeof b.foreign);
	world_init(&b.world, "medium");
	sonar_rig_init(&b.rig, avr);
	acoustic_params_t ap;
	acoustic_params_real(&ap);
	hcsr04_module_t m = hcsr04_module_default();
	sonar_rig_set_acoustics(&b.rig, &b.world, &ap, &m, temp_c, pose_of, NULL, on_hit, NULL);
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++) {
		b.pose[i] = (acoustic_xdcr_t){ 0.0, -1000.0 * (i + 1), 0.0 }; /* far apart */
		avr_irq_register_notify(b.rig.sensor[i].irq + HCSR04_IRQ_ECHO, on_echo, &b.log[i]);
	}
}

static void run_until(avr_cycle_count_t target)
{
	while (b.avr->cycle < target) {
		avr_cycle_count_t wait = avr_cycle_timer_process(b.avr);
		b.avr->cycle = (b.avr->cycle + wait < target) ? b.avr->cycle + wait : target;
	}
	avr_cycle_timer_process(b.avr);
}

static void run_us(double us)
{
	run_until(b.avr->cycle + US(us));
}

/* A 12 us trigger of sensor i now. */
static void trigger(int i)
{
	avr_raise_irq(b.rig.sensor[i].irq + HCSR04_IRQ_TRIG, 1);
	run_us(12);
	avr_raise_irq(b.rig.sensor[i].irq + HCSR04_IRQ_TRIG, 0);
}

/* Width of sensor i's last echo pulse, us. */
static double width_us(int i)
{
	return (double)(b.log[i].fall - b.log[i].rise) / (F / 1e6);
}

/* Sensor i pings once; its echo width in cm (58 us/cm), or -1 for the no-echo pulse. */
static double ping_cm(int i)
{
	int before = b.log[i].n_fall;
	trigger(i);
	run_us(60000);
	if (b.log[i].n_fall == before)
		return -2.0;
	double us = width_us(i);
	return fabs(us - HCSR04_NO_ECHO_US) < 1.0 ? -1.0 : us / HCSR04_US_PER_CM;
}

TEST(test_medium_no_echo_holds_38_ms)
{
	setup(20);
	b.pose[2] = (acoustic_xdcr_t){ 0, 0, 0 };
	CHECK_NEAR(ping_cm(2), -1.0, 0);
	CHECK_NEAR(width_us(2), 38000.0, 0.1);
	/* A wall reflecting the ping away (40 deg) is as silent as nothing at all. */
	world_add_wall(&b.world, 100, -100, 100 + 200 * tan(40 * GEOM_DEG), 100, 2);
	CHECK_NEAR(ping_cm(2), -1.0, 0);
}

TEST(test_medium_noise_statistics_and_detection_steps)
{
	static const double range[] = { 50, 100, 300 };
	for (int k = 0; k < 3; k++) {
		setup(20);
		b.pose[0] = (acoustic_xdcr_t){ 0, 0, 0 };
		world_add_wall(&b.world, range[k] + 1, -300, range[k] + 1, 300, 2);
		enum { N = 1500 };
		double sum = 0, sq = 0, off_grid = 0;
		for (int n = 0; n < N; n++) {
			double cm = ping_cm(0);
			double us = width_us(0);
			/* every width is a whole number of 25 us carrier cycles */
			off_grid = fmax(off_grid, fabs(us / 25.0 - floor(us / 25.0 + 0.5)));
			sum += cm;
			sq += cm * cm;
		}
		double mean = sum / N, sd = sqrt(sq / N - mean * mean);
		double want = 0.3 + 0.005 * range[k];
		/* The width is the true flight time (at 20 C: the modules' 58 us/cm). */
		printf("  wall at %3.0f cm: mean %.2f cm, sd %.2f cm (model %.2f), steps of 25 us (0.43 cm)\n",
		       range[k], mean, sd, want);
		CHECK_NEAR(mean, range[k], 0.05 + 3.0 * want / sqrt(N) + 0.01);
		CHECK_MSG(fabs(sd - want) < 0.1 * want + 0.04, "sd %.3f, want %.3f", sd, want);
		CHECK_MSG(off_grid < 1e-3, "a width off the 25 us grid by %.4f cycle", off_grid);
	}
}

TEST(test_medium_closer_than_2_cm_is_never_read)
{
	setup(20);
	b.pose[1] = (acoustic_xdcr_t){ 0, 0, 0 };
	world_add_wall(&b.world, 2.0, -50, 2.0, 50, 2); /* its face 1 cm away */
	for (int n = 0; n < 50; n++) {
		double cm = ping_cm(1);
		CHECK_MSG(cm == -1.0 || cm >= 2.0, "read %.2f cm", cm);
	}
	CHECK(b.rig.sensor[1].masked_arrivals > 0);
}

TEST(test_medium_speed_of_sound_follows_temperature)
{
	double at[3];
	static const double t[3] = { 0, 20, 40 };
	for (int k = 0; k < 3; k++) {
		setup(t[k]);
		b.rig.sensor[0].module.noise_cm = b.rig.sensor[0].module.noise_frac = 0;
		b.pose[0] = (acoustic_xdcr_t){ 0, 0, 0 };
		world_add_wall(&b.world, 201, -300, 201, 300, 2);
		at[k] = ping_cm(0);
	}
	printf("  a wall at 200 cm reads %.2f cm at 0 C, %.2f at 20 C, %.2f at 40 C\n", at[0], at[1],
	       at[2]);
	/* The module converts at 58 us/cm whatever the air: about 0.17 % per degree. */
	CHECK_NEAR(at[1], 200.0, 0.25);
	CHECK_NEAR((at[0] - at[2]) / at[1] / 40.0 * 100.0, 0.17, 0.01);
}

/* A corridor with smooth walls at y = +-40: sensor 0 at (0, 0) looking up at 45 deg,
 * sensor 1 at (80, 0) looking up at 135 deg. Each alone hears nothing (the walls are
 * 45 deg off), but 0's ping reaches 1 off the upper wall at (40, 39): a 111 cm path. */
static void corridor(void)
{
	setup(20);
	world_add_wall(&b.world, -300, 40, 400, 40, 2);
	world_add_wall(&b.world, -300, -40, 400, -40, 2);
	b.pose[0] = (acoustic_xdcr_t){ 0, 0, 45 };
	b.pose[1] = (acoustic_xdcr_t){ 80, 0, 135 };
	for (int i = 0; i < 2; i++)
		b.rig.sensor[i].module.noise_cm = b.rig.sensor[i].module.noise_frac = 0;
}

TEST(test_medium_crosstalk_in_a_reflective_corridor)
{
	corridor();
	CHECK_NEAR(ping_cm(0), -1.0, 0); /* alone: silent */
	CHECK_NEAR(ping_cm(1), -1.0, 0);
	/* Sensor 1 fires 2 ms after sensor 0: 0's echo arrives while 1 listens. */
	static const double gap_ms[] = { 1.0, 2.0, 3.0 };
	for (int k = 0; k < 3; k++) {
		corridor();
		trigger(0);
		run_us(gap_ms[k] * 1000.0 - 12.0);
		trigger(1);
		run_us(60000);
		double path = 2.0 * hypot(40.0, 39.0);
		double ghost_cm = 0.5 * path - gap_ms[k] * 1000.0 / HCSR04_US_PER_CM;
		double got = width_us(1) / HCSR04_US_PER_CM;
		printf("  pings %.0f ms apart: sensor 1 reads a ghost at %.1f cm (geometry: %.1f cm)\n",
		       gap_ms[k], got, ghost_cm);
		CHECK_NEAR(got, ghost_cm, 0.3);
		CHECK_EQ(b.foreign[1], 1);
		CHECK_EQ(b.rig.sensor[1].foreign_echoes, 1);
		/* And 0, still listening, hears 1's ping the same way back: later by the gap. */
		CHECK_NEAR(width_us(0) / HCSR04_US_PER_CM,
		           0.5 * path + gap_ms[k] * 1000.0 / HCSR04_US_PER_CM, 0.3);
		CHECK_EQ(b.foreign[0], 1);
	}
	/* At the firmware's cadence (20 ms slots) the same geometry gives no ghost: 0's echo
	 * has come and gone before 1 listens. */
	corridor();
	trigger(0);
	run_us(20000 - 12.0);
	trigger(1);
	run_us(60000);
	CHECK_NEAR(width_us(1), 38000.0, 0.1);
	CHECK_EQ(b.rig.sensor[1].foreign_echoes, 0);
}

TEST(test_medium_late_ping_reaches_an_earlier_listener)
{
	/* Sensor 1 fires first and hears nothing of its own; sensor 0 fires 1 ms later: its
	 * echo reaches 1 while 1 still listens, and ends 1's pulse. */
	corridor();
	trigger(1);
	run_us(1000 - 12.0);
	trigger(0);
	run_us(60000);
	double path = 2.0 * hypot(40.0, 39.0);
	double got = width_us(1) / HCSR04_US_PER_CM;
	CHECK_NEAR(got, 0.5 * path + 1000.0 / HCSR04_US_PER_CM, 0.3);
	CHECK_EQ(b.foreign[1], 1);
}
