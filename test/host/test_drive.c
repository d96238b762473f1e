/*
 * The drive train of the `real` and `harsh` profiles (sim/physics/drive.c with the bridge
 * channels of sim/parts/motor_hbridge.c): the per-robot spread of motors and wheels, the
 * supply's sag when both motors start, wheel slip in hard starts, spins and turns at any
 * rate, a grip that stays stable at any speed, and motors that reach the speeds
 * --robot-info reports. The bridge inputs are driven directly (no firmware); simulated time
 * moves by hand.
 */
#include <math.h>
#include <string.h>

#include <sim_avr.h>

#include "parts/motor_hbridge.h"
#include "physics/drive.h"
#include "simboard.h"
#include "testlib.h"

#define F  16000000u
#define DT 0.001

static avr_t *avr;
static motor_hbridge_t mot[2];

/* Two channels on a fresh MCU, set up as robot p's motors. */
static void channels(const drive_params_t *p)
{
	if (!avr) {
		avr = simboard_bare_mcu();
	}
	avr->cycle = 1000;
	for (int i = 0; i < 2; i++) {
		motor_hbridge_init(avr, &mot[i], i ? "right" : "left");
		drive_setup_motor(p, i, &mot[i]);
	}
}

/* Drive level of channel i: +1 full forward, -1 full reverse, 0 coast (EN held). */
static void command(int i, int dir)
{
	avr_raise_irq(mot[i].irq + MOTOR_HBRIDGE_IRQ_IN1, dir > 0);
	avr_raise_irq(mot[i].irq + MOTOR_HBRIDGE_IRQ_IN2, dir < 0);
	avr_raise_irq(mot[i].irq + MOTOR_HBRIDGE_IRQ_EN, dir != 0);
}

typedef struct {
	double wheel_mm[2]; /* rotation the encoders see */
	double body_cm, body_rad;
	double min_channel_ratio;
	double max_slip_ratio; /* of a wheel, once its rim runs faster than 5 cm/s */
} run_t;

static void run(const drive_params_t *p, drive_state_t *s, double seconds, run_t *r)
{
	motor_hbridge_t *const m[2] = { &mot[0], &mot[1] };
	double full = drive_full_volts(p);
	for (int k = 0; k < (int)llround(seconds / DT); k++) {
		avr->cycle += (avr_cycle_count_t)(DT * F);
		double travel[2], ds, dth;
		drive_step(p, s, m, DT, travel, &ds, &dth);
		for (int i = 0; i < 2; i++) {
			r->wheel_mm[i] += travel[i];
			r->min_channel_ratio = fmin(r->min_channel_ratio, s->channel_v[i] / full);
			double rim = fabs(m[i]->speed_mm_s) / 1000.0 * p->motor[i].wheel_mm / 65.0;
			if (rim > 0.05)
				r->max_slip_ratio = fmax(r->max_slip_ratio, fabs(s->slip_m_s[i]) / rim);
		}
		r->body_cm += ds;
		r->body_rad += dth;
	}
}

TEST(test_drive_robot_spread_is_seeded_and_within_bounds)
{
	double max_gain = 0, max_asym = 0, max_wheel = 0;
	for (uint64_t seed = 0; seed < 500; seed++) {
		drive_params_t a, b;
		drive_params_robot(&a, 0, seed);
		drive_params_robot(&b, 0, seed);
		CHECK(memcmp(&a, &b, sizeof a) == 0);
		for (int i = 0; i < 2; i++) {
			const drive_motor_t *m = &a.motor[i];
			double gain = 0.5 * (m->gain_fwd + m->gain_rev),
				   asym = (m->gain_fwd - m->gain_rev) / gain;
			double wheel = m->wheel_mm / 65.0 - 1.0;
			CHECK_MSG(fabs(gain - 1.0) <= 0.05 + 1e-9 && fabs(asym) <= 0.03 + 1e-9 &&
			                  fabs(wheel) <= 0.01 + 1e-9,
			          "seed %llu motor %d: gain %.4f asym %.4f wheel %.4f",
			          (unsigned long long)seed, i, gain, asym, wheel);
			CHECK(m->deadband >= 0.08 - 1e-9 && m->deadband <= 0.12 + 1e-9);
			CHECK(m->tau_s >= 0.08 - 1e-9 && m->tau_s <= 0.12 + 1e-9);
			max_gain = fmax(max_gain, fabs(gain - 1.0));
			max_asym = fmax(max_asym, fabs(asym));
			max_wheel = fmax(max_wheel, fabs(wheel));
		}
	}
	/* The spread fills its range (not a constant), and seeds differ. */
	CHECK(max_gain > 0.045 && max_asym > 0.027 && max_wheel > 0.009);
	drive_params_t a, b, h;
	drive_params_robot(&a, 0, 1);
	drive_params_robot(&b, 0, 2);
	CHECK(a.motor[0].gain_fwd != b.motor[0].gain_fwd);
	/* harsh: +-8 % motors */
	double hmax = 0;
	for (uint64_t seed = 0; seed < 500; seed++) {
		drive_params_robot(&h, 1, seed);
		hmax = fmax(hmax, fabs(0.5 * (h.motor[0].gain_fwd + h.motor[0].gain_rev) - 1.0));
	}
	CHECK(hmax > 0.07 && hmax <= 0.08 + 1e-9);
}

TEST(test_drive_motors_reach_the_speeds_robot_info_reports)
{
	/* Wheels off the ground (no grip): each motor alone, full forward then full reverse. */
	drive_params_t p;
	drive_params_robot(&p, 0, 7);
	p.traction_n = 1e-9;
	for (int i = 0; i < 2; i++)
		for (int dir = -1; dir <= 1; dir += 2) {
			channels(&p);
			drive_state_t s;
			drive_state_init(&p, &s);
			run_t r = { { 0, 0 }, 0, 0, 1, 0 };
			command(i, dir);
			run(&p, &s, 1.5, &r);
			double want = p.full_speed_mm_s * (dir > 0 ? p.motor[i].gain_fwd : p.motor[i].gain_rev);
			double got = fabs(mot[i].speed_mm_s);
			printf("  motor %d %s: %.1f mm/s (reported %.1f)\n", i, dir > 0 ? "forward" : "reverse",
			       got, want);
			CHECK_MSG(fabs(got / want - 1.0) < 0.02, "motor %d dir %d: %.1f vs %.1f", i, dir, got,
			          want);
		}
}

TEST(test_drive_supply_sags_when_both_motors_start)
{
	for (int harsh = 0; harsh <= 1; harsh++) {
		drive_params_t p;
		drive_params_nominal(&p, harsh);
		double ratio[2];
		for (int both = 0; both <= 1; both++) {
			channels(&p);
			drive_state_t s;
			drive_state_init(&p, &s);
			run_t r = { { 0, 0 }, 0, 0, 1, 0 };
			command(0, 1);
			if (both)
				command(1, 1);
			run(&p, &s, 0.3, &r);
			ratio[both] = r.min_channel_ratio;
		}
		printf("  %s: channel voltage down to %.0f %% (one motor starting: %.0f %%)\n",
		       harsh ? "harsh" : "real", 100 * ratio[1], 100 * ratio[0]);
		if (!harsh)
			CHECK_MSG(ratio[1] >= 0.80 && ratio[1] <= 0.90, "both start: %.3f of full", ratio[1]);
		else
			CHECK_MSG(ratio[1] < 0.80, "harsh sags more: %.3f", ratio[1]);
		CHECK(ratio[0] > ratio[1]);
	}
}

TEST(test_drive_wheels_slip_in_hard_starts_and_spins)
{
	drive_params_t p;
	drive_params_nominal(&p, 0);
	/* Full drive from rest: the wheels spin ahead of the body at first. */
	channels(&p);
	drive_state_t s;
	drive_state_init(&p, &s);
	run_t r = { { 0, 0 }, 0, 0, 1, 0 };
	command(0, 1);
	command(1, 1);
	run(&p, &s, 0.3, &r);
	double start_slip = 0.5 * (r.wheel_mm[0] + r.wheel_mm[1]) / (10.0 * r.body_cm) - 1.0;
	run_t c = { { 0, 0 }, 0, 0, 1, 0 };
	run(&p, &s, 2.0, &c);
	double cruise_slip = 0.5 * (c.wheel_mm[0] + c.wheel_mm[1]) / (10.0 * c.body_cm) - 1.0;
	printf("  hard start: wheels %.1f %% ahead of the body (slip ratio up to %.1f %%); cruising at %.0f mm/s: %.2f %%\n",
	       100 * start_slip, 100 * r.max_slip_ratio, 1000 * s.v_m_s, 100 * cruise_slip);
	/* The peak slip ratio is a few %; over the 0.3 s, most of it past the peak, the wheels
	 * run ahead by a share of that. */
	CHECK_MSG(r.max_slip_ratio > 0.02 && r.max_slip_ratio < 0.25, "peak slip ratio %.3f",
	          r.max_slip_ratio);
	CHECK_MSG(start_slip > 0.005 && start_slip < r.max_slip_ratio, "start slip %.3f", start_slip);
	CHECK_MSG(cruise_slip >= 0.0 && cruise_slip < 0.01, "cruise slip %.4f", cruise_slip);
	/* On the floor, rolling resistance keeps it a few % under the free-running speed. */
	CHECK_NEAR(1000 * s.v_m_s, 0.97 * p.full_speed_mm_s, 0.03 * p.full_speed_mm_s);
	/* Turning in place at a third of full drive: odometry's turn exceeds the true one by a few %. */
	channels(&p);
	drive_state_init(&p, &s);
	run_t t = { { 0, 0 }, 0, 0, 1, 0 };
	command(0, -1);
	command(1, 1);
	run(&p, &s, 2.0, &t);
	double odo_rad = (t.wheel_mm[1] - t.wheel_mm[0]) / (1000.0 * p.track_m);
	double spin_slip = odo_rad / t.body_rad - 1.0;
	printf("  spin in place: odometry turns %.1f deg, the body %.1f deg (%.1f %% slip)\n",
	       odo_rad / (3.14159265358979 / 180.0), t.body_rad / (3.14159265358979 / 180.0),
	       100 * spin_slip);
	CHECK_MSG(spin_slip > 0.01 && spin_slip < 0.10, "spin slip %.3f", spin_slip);
	CHECK(fabs(t.body_cm) < 0.5);
}

/* The relative slip of a steady turn of nominal robot p: each wheel's rim held at its
 * speed by an ideal speed loop (the motor makes up within the step what the grip's load
 * takes: the firmware's loop holds the wheels within a few mm/s), the drive's ground step
 * alone; the odometry's turn (the rims' speeds over the track) over the body's, minus 1,
 * over the last second of three. */
static double turn_slip(const drive_params_t *p, double forward_mm_s, double yaw_deg_s)
{
	double half = yaw_deg_s * (3.14159265358979 / 180.0) * 0.5 * p->track_m * 1000.0;
	const double want[2] = { forward_mm_s - half, forward_mm_s + half };
	drive_state_t s;
	drive_state_init(p, &s);
	double odo = 0.0, body = 0.0;
	for (int k = 0; k < 3000; k++) {
		double rim[2], w0 = s.omega_rad_s;
		for (int i = 0; i < 2; i++)
			rim[i] = want[i] + DT * s.force_n[i] / p->reflected_kg * 1000.0;
		drive_ground(p, &s, rim, DT);
		if (k >= 2000) {
			odo += (rim[1] - rim[0]) / 1000.0 / p->track_m * DT;
			body += 0.5 * (w0 + s.omega_rad_s) * DT;
		}
	}
	return odo / body - 1.0;
}

TEST(test_drive_turns_slip_a_few_percent_at_any_rate)
{
	/* Tyres grip by slip ratio: the scrub a turn must overcome takes the same share of the
	 * wheels' speed however slowly they turn (a slip-speed law would make slow turns slip by
	 * an order of magnitude more than fast ones). Rolling on a curve the scrub falls with
	 * the curve (a torque whatever the forward speed would make a gentle arc's wheels slip
	 * by a quarter at 10 deg/s). */
	static const double rate[3] = { 10.0, 30.0, 120.0 };
	for (int harsh = 0; harsh <= 1; harsh++) {
		drive_params_t p;
		drive_params_nominal(&p, harsh);
		double slip[3];
		for (int j = 0; j < 3; j++) {
			slip[j] = turn_slip(&p, 0.0, rate[j]);
			double arc = turn_slip(&p, 250.0, rate[j]);
			printf("  %s, turning in place at %3.0f deg/s: %.1f %% slip (arcing at 25 cm/s: %.1f %%)\n",
			       harsh ? "harsh" : "real", rate[j], 100 * slip[j], 100 * arc);
			CHECK_MSG(slip[j] > 0.0 && slip[j] < (harsh ? 0.15 : 0.10), "%s, %.0f deg/s: slip %.3f",
			          harsh ? "harsh" : "real", rate[j], slip[j]);
			CHECK_MSG(arc > 0.0 && arc < (harsh ? 0.08 : 0.05),
			          "%s, arcing at %.0f deg/s: slip %.3f", harsh ? "harsh" : "real", rate[j],
			          arc);
		}
		CHECK_MSG(slip[0] < 2.0 * slip[2], "%s: %.3f at 10 deg/s against %.3f at 120",
		          harsh ? "harsh" : "real", slip[0], slip[2]);
	}
}

/* Both rims driven at want_mm_s (a stiff speed source) under a body moving at v0_m_s, for
 * seconds: the sign changes of the left wheel's grip force, and the body's final speed and
 * the left wheel's final slip. */
static int hold_rims(const drive_params_t *p, double v0_m_s, double want_mm_s, double seconds,
                     double *v_end, double *slip_end)
{
	drive_state_t s;
	drive_state_init(p, &s);
	s.v_m_s = v0_m_s;
	s.slip_m_s[0] = s.slip_m_s[1] = want_mm_s / 1000.0 - v0_m_s;
	int flips = 0;
	double last = 0.0;
	for (int k = 0; k < (int)llround(seconds / DT); k++) {
		double rim[2] = { want_mm_s, want_mm_s };
		drive_ground(p, &s, rim, DT);
		if (fabs(s.force_n[0]) > 1e-3) {
			if (last != 0.0 && (s.force_n[0] > 0) != (last > 0))
				flips++;
			last = s.force_n[0];
		}
	}
	*v_end = s.v_m_s;
	*slip_end = s.slip_m_s[0];
	return flips;
}

TEST(test_drive_grip_is_stable_at_any_speed)
{
	/* The grip is stiffest at rest (the floor speed): the implicit step must neither
	 * oscillate nor creep there, a creeping wheel must hold (its slip a small share of the
	 * floor speed), and a wheel reversed under a moving body must pull it round at the limit
	 * without the force chattering from step to step. */
	for (int harsh = 0; harsh <= 1; harsh++) {
		drive_params_t p;
		drive_params_nominal(&p, harsh);
		double v, slip;
		CHECK(hold_rims(&p, 0.0, 0.0, 1.0, &v, &slip) == 0);
		CHECK(fabs(v) < 1e-9 && fabs(slip) < 1e-9);
		static const double creep[3] = { 1.0, 5.0, 30.0 };
		for (int j = 0; j < 3; j++) {
			int flips = hold_rims(&p, 0.0, creep[j], 1.0, &v, &slip);
			CHECK_MSG(flips == 0 && v > 0.0 && fabs(slip) < 1e-4,
			          "%s, creep at %.0f mm/s: body %.3f mm/s, slip %.4f mm/s, %d flips",
			          harsh ? "harsh" : "real", creep[j], 1000 * v, 1000 * slip, flips);
		}
		int flips = hold_rims(&p, 0.4, -400.0, 2.0, &v, &slip);
		printf("  %s: rims reversed under a body at 40 cm/s: body at %.1f cm/s after 2 s, %d force reversals\n",
		       harsh ? "harsh" : "real", 100 * v, flips);
		CHECK(flips == 0);
		CHECK_NEAR(v, -0.4, 0.02);
	}
}
