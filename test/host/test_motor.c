/*
 * Host tests of src/motor/motor_ctl.c: mixing and saturation, dead band, slew limit, the
 * speed loop against a plant model (step response, 70 % battery, anti-windup, reversal,
 * unequal motors), command timeout, stop, stall, and bad input.
 *
 * The plant is the reference robot's motor (docs/design.md §10), simulated in 0.1 ms steps: wheel speed follows
 * battery x 500 mm/s x g(duty) with a 0.1 s first-order lag, g = 0 below 10 % duty and
 * linear above; brake decays with 20 ms, coast with 0.4 s; the encoder is the floor of the
 * travel in counts (0.567 mm). The controller runs every MOTOR_PERIOD_MS as on the robot.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "motor.h"
#include "motor_geometry.h"
#include "testlib.h"

#define MM_PER_COUNT (MOTOR_UM_PER_COUNT_Q8 / 256000.0)

/* ---- Plant ---------------------------------------------------------------------------- */

typedef struct {
	double v[MOTOR_SIDES];        /* wheel speed, mm/s */
	double pos[MOTOR_SIDES];      /* wheel travel, mm */
	double battery[MOTOR_SIDES];  /* full-duty speed factor */
	double deadband[MOTOR_SIDES]; /* duty below which the wheel does not turn (0: 0.1) */
	int blocked[MOTOR_SIDES];     /* wheel held: no motion */
	long counts_seen[MOTOR_SIDES];
} plant_t;

static double plant_gain(double duty, double deadband)
{
	double a = fabs(duty), db = deadband > 0 ? deadband : 0.1;
	if (a < db)
		return 0.0;
	return (duty > 0 ? 1.0 : -1.0) * (a - db) / (1.0 - db);
}

/* Advances one wheel by 1 ms under out. */
static void plant_ms(plant_t *p, int i, motor_output_t out)
{
	for (int k = 0; k < 10; k++) {
		double dt = 1e-4, v = p->v[i];
		if (out.mode == MOTOR_BRAKE)
			v += -v * dt / 0.02;
		else if (out.mode == MOTOR_COAST)
			v += -v * dt / 0.4;
		else
			v += (500.0 * p->battery[i] * plant_gain(out.duty / 1024.0, p->deadband[i]) - v) * dt /
			     0.1;
		if (p->blocked[i])
			v = 0;
		p->v[i] = v;
		p->pos[i] += v * dt;
	}
}

static int16_t plant_counts(plant_t *p, int i)
{
	long c = (long)floor(p->pos[i] / MM_PER_COUNT);
	long d = c - p->counts_seen[i];
	p->counts_seen[i] = c;
	return (int16_t)d;
}

/* A closed-loop run: controller + plant, 1 ms resolution. */
typedef struct {
	motor_ctl_t c;
	plant_t p;
	motor_output_t out[MOTOR_SIDES];
	uint32_t now;
	int jitter; /* 1: each step comes 0..4 ms late (a busy main loop) */
	int hold;   /* ms the next due step is still postponed */
	unsigned seed;
} rig_t;

static void rig_init(rig_t *r, double battery)
{
	memset(r, 0, sizeof *r);
	motor_ctl_init(&r->c);
	r->p.battery[0] = r->p.battery[1] = battery;
	r->out[0].mode = r->out[1].mode = MOTOR_COAST;
}

/* Runs ms milliseconds; the controller steps when due. */
static void rig_run(rig_t *r, int ms)
{
	for (int k = 0; k < ms; k++) {
		if (motor_ctl_due(&r->c, r->now) && r->hold > 0) {
			r->hold--;
		} else if (motor_ctl_due(&r->c, r->now)) {
			int16_t dl = plant_counts(&r->p, 0), dr = plant_counts(&r->p, 1);
			motor_ctl_step(&r->c, r->now, dl, dr, r->out);
			if (r->jitter) {
				r->seed = r->seed * 1103515245u + 12345u;
				r->hold = (int)((r->seed >> 16) % 5);
			}
		}
		plant_ms(&r->p, 0, r->out[0]);
		plant_ms(&r->p, 1, r->out[1]);
		r->now++;
	}
}

/* Step response figures of the left wheel: command `cmd` (re-sent every 100 ms) for
 * `ms`; t95 = first time within 5 % of cmd (at least 5 mm/s, 1 % of full speed: the
 * encoder's quantisation leaves a ripple of ~3 mm/s p-p) that it then stays within for the
 * rest. */
typedef struct {
	double t95, peak, mean, ptp; /* s, mm/s, mm/s (last 500 ms), peak-to-peak (last 500 ms) */
} step_fig_t;

static step_fig_t step_response(rig_t *r, int16_t cmd, int ms)
{
	step_fig_t f = { -1, 0, 0, 0 };
	double lo = 1e9, hi = -1e9, sum = 0;
	int n = 0, since_in = -1;
	for (int k = 0; k < ms; k++) {
		if (k % 100 == 0)
			motor_ctl_set(&r->c, cmd, cmd, r->now);
		rig_run(r, 1);
		double v = r->p.v[0] * (cmd < 0 ? -1 : 1);
		double c = fabs((double)cmd);
		if (v > f.peak)
			f.peak = v;
		if (fabs(v - c) <= fmax(0.05 * c, 5.0)) {
			if (since_in < 0)
				since_in = k;
		} else {
			since_in = -1;
		}
		if (k >= ms - 500) {
			sum += v;
			n++;
			lo = v < lo ? v : lo;
			hi = v > hi ? v : hi;
		}
	}
	f.t95 = since_in < 0 ? -1 : (since_in + 1) / 1000.0;
	f.mean = sum / n;
	f.ptp = hi - lo;
	return f;
}

/* ---- Mixing --------------------------------------------------------------------------- */

TEST(test_motor_mix_kinematics)
{
	int16_t l, r;
	CHECK_EQ(motor_mix(200, 0, 400, &l, &r), 0);
	CHECK_EQ(l, 200);
	CHECK_EQ(r, 200);
	/* 90 deg/s on a 150 mm track: each wheel pi/2 x 75 = 117.8 mm/s, left backwards. */
	CHECK_EQ(motor_mix(0, 9000, 400, &l, &r), 0);
	CHECK_EQ(l, -118);
	CHECK_EQ(r, 118);
	CHECK_EQ(motor_mix(-100, -4500, 400, &l, &r), 0);
	CHECK_EQ(l, -100 + 59);
	CHECK_EQ(r, -100 - 59);
	/* Against the exact formula over a grid. */
	for (int v = -400; v <= 400; v += 37)
		for (int w = -20000; w <= 20000; w += 1234) {
			double half = w / 100.0 * M_PI / 180.0 * ROBOT_TRACK_MM / 2.0;
			if (abs(v) + fabs(half) > 399)
				continue;
			motor_mix((int16_t)v, (int16_t)w, 400, &l, &r);
			CHECK_NEAR(l, v - half, 0.51);
			CHECK_NEAR(r, v + half, 0.51);
		}
}

TEST(test_motor_mix_saturation_keeps_turn_ratio)
{
	int16_t l, r;
	/* 400 mm/s with 90 deg/s: 282 / 518 unscaled; scaled by 400/518. */
	CHECK_EQ(motor_mix(400, 9000, 400, &l, &r), 1);
	CHECK_EQ(r, 400);
	CHECK_NEAR((double)l / r, 282.0 / 518.0, 0.003);
	int worst_over = 0;
	double worst_ratio = 0;
	for (int v = -32000; v <= 32000; v += 997)
		for (int w = -32000; w <= 32000; w += 1013) {
			double half = w / 100.0 * M_PI / 180.0 * ROBOT_TRACK_MM / 2.0;
			double ul = v - half, ur = v + half;
			uint8_t s = motor_mix((int16_t)v, (int16_t)w, 300, &l, &r);
			int m = abs(l) > abs(r) ? abs(l) : abs(r);
			if (m > 300)
				worst_over = m;
			CHECK_EQ(s, fmax(fabs(ul), fabs(ur)) > 300.5 ? 1 : s);
			if (!s)
				continue;
			CHECK(m >= 299); /* the faster wheel is at the limit */
			/* Same direction of turn, same curvature: l/r = ul/ur, i.e. l x ur = r x ul
			 * to the rounding of a few mm/s. */
			double cross = fabs(l * ur - r * ul) / fmax(fabs(ul), fabs(ur));
			if (cross > worst_ratio)
				worst_ratio = cross;
			CHECK((l >= 0) == (ul >= -0.5) || abs(l) <= 1);
			CHECK((r >= 0) == (ur >= -0.5) || abs(r) <= 1);
		}
	printf("  worst turn-ratio deviation %.2f mm/s\n", worst_ratio);
	CHECK_EQ(worst_over, 0);
	CHECK(worst_ratio <= 1.5);
	/* A pure spin past the limit stays a pure spin. */
	motor_mix(0, 30000, 300, &l, &r);
	CHECK_EQ(l, -r);
	CHECK_EQ(r, 300);
}

/* ---- Dead band and slew --------------------------------------------------------------- */

TEST(test_motor_deadband)
{
	CHECK_EQ(motor_deadband(0, MOTOR_DEADBAND_DUTY), 0);
	CHECK_EQ(motor_deadband(1, MOTOR_DEADBAND_DUTY), MOTOR_DEADBAND_DUTY + 1);
	CHECK_EQ(motor_deadband(MOTOR_DUTY_FULL, MOTOR_DEADBAND_DUTY), MOTOR_DUTY_FULL);
	CHECK_EQ(motor_deadband(-MOTOR_DUTY_FULL, MOTOR_DEADBAND_DUTY), -MOTOR_DUTY_FULL);
	CHECK_EQ(motor_deadband(30000, MOTOR_DEADBAND_DUTY), MOTOR_DUTY_FULL);
	CHECK_EQ(motor_deadband(-30000, MOTOR_DEADBAND_DUTY), -MOTOR_DUTY_FULL);
	/* Linear above the dead band: drive/1024 = (duty - DB)/(1024 - DB), odd, monotonic. */
	int prev = 0;
	for (int d = 1; d <= MOTOR_DUTY_FULL; d++) {
		int duty = motor_deadband((int16_t)d, MOTOR_DEADBAND_DUTY);
		double want = MOTOR_DEADBAND_DUTY + d * (1024.0 - MOTOR_DEADBAND_DUTY) / 1024.0;
		CHECK_NEAR(duty, want, 0.51);
		CHECK_EQ(motor_deadband((int16_t)-d, MOTOR_DEADBAND_DUTY), -duty);
		CHECK(duty >= prev);
		prev = duty;
	}
}

TEST(test_motor_slew_limit)
{
	CHECK_EQ(motor_slew(0, 1024, 10), 10 * MOTOR_SLEW_PER_MS);
	CHECK_EQ(motor_slew(0, -1024, 10), -10 * MOTOR_SLEW_PER_MS);
	CHECK_EQ(motor_slew(500, 510, 10), 510);
	CHECK_EQ(motor_slew(-1024, 1024, 1), -1024 + MOTOR_SLEW_PER_MS);
	/* In the loop: a full step is ramped, never faster than the limit per period. */
	rig_t r;
	rig_init(&r, 1.0);
	motor_ctl_set(&r.c, 400, -400, 0);
	int16_t prev[2] = { 0, 0 };
	int worst = 0;
	for (int k = 0; k < 30; k++) {
		rig_run(&r, MOTOR_PERIOD_MS);
		for (int i = 0; i < 2; i++) {
			int d = abs(r.c.w[i].drive - prev[i]);
			worst = d > worst ? d : worst;
			prev[i] = r.c.w[i].drive;
		}
	}
	CHECK(worst <= MOTOR_SLEW_PER_MS * MOTOR_PERIOD_MS);
	CHECK(worst >= MOTOR_SLEW_PER_MS * MOTOR_PERIOD_MS / 2); /* the limit was reached */
}

/* ---- Speed loop ----------------------------------------------------------------------- */

TEST(test_motor_loop_step_nominal)
{
	static const int16_t cmds[] = { 60, 150, 300, -250, 400 };
	for (size_t i = 0; i < sizeof cmds / sizeof cmds[0]; i++) {
		rig_t r;
		rig_init(&r, 1.0);
		step_fig_t f = step_response(&r, cmds[i], 1500);
		double c = fabs((double)cmds[i]);
		printf("  nominal %4d mm/s: t95 %.3f s, peak %.1f, mean %.1f, ripple %.1f mm/s p-p\n",
		       cmds[i], f.t95, f.peak, f.mean, f.ptp);
		CHECK(f.t95 > 0 && f.t95 <= 0.5);
		CHECK(f.peak <= c * 1.05 + 3);       /* overshoot small */
		CHECK_NEAR(f.mean, c, 0.02 * c + 1); /* no steady error */
		CHECK(f.ptp <= 0.04 * c + 6);        /* no sustained oscillation */
		CHECK_EQ(r.c.faults & MOTOR_FAULT_SATURATED, 0);
		/* On the nominal plant the feed-forward and the dead-band compensation do the
		 * work: the integral term stays within 2 % of full duty (without the dead-band
		 * compensation it would have to make up 10 %). */
		double u_i = r.c.w[0].err / 256.0 * MOTOR_DUTY_FULL * (MOTOR_KI_PCT_PER_S / 100.0) /
		             (MOTOR_FF_SPEED_MM_S * 1000.0);
		CHECK_MSG(fabs(u_i) <= 0.02 * MOTOR_DUTY_FULL, "integral term %.1f of 1024", u_i);
	}
}

TEST(test_motor_loop_step_weak_battery)
{
	/* The PI makes up 30 % of the feed-forward: the same commands, 70 % of full speed. */
	static const int16_t cmds[] = { 60, 150, 300, -250 };
	for (size_t i = 0; i < sizeof cmds / sizeof cmds[0]; i++) {
		rig_t r;
		rig_init(&r, 0.7);
		step_fig_t f = step_response(&r, cmds[i], 1500);
		double c = fabs((double)cmds[i]);
		printf("  70 %% battery %4d mm/s: t95 %.3f s, peak %.1f, mean %.1f, ripple %.1f\n", cmds[i],
		       f.t95, f.peak, f.mean, f.ptp);
		CHECK(f.t95 > 0 && f.t95 <= 0.5);
		CHECK(f.peak <= c * 1.05 + 3);
		CHECK_NEAR(f.mean, c, 0.02 * c + 1);
		CHECK(f.ptp <= 0.04 * c + 6);
	}
}

/* Time from the command 200 mm/s until the left wheel is within 5 % of it, and its lowest
 * speed after that, s and mm/s. */
static double drop_to_200(rig_t *r, double *low)
{
	double t_back = -1;
	*low = 1e9;
	for (int k = 0; k < 1000; k++) {
		if (k % 100 == 0)
			motor_ctl_set(&r->c, 200, 200, r->now);
		rig_run(r, 1);
		if (t_back < 0 && r->p.v[0] <= 210)
			t_back = k / 1000.0;
		if (t_back >= 0 && r->p.v[0] < *low)
			*low = r->p.v[0];
	}
	return t_back;
}

TEST(test_motor_loop_anti_windup)
{
	/* 400 mm/s cannot be reached at 70 % (350 max): full duty, the integral bounded; when
	 * the command drops to 200 the wheel follows as fast as from a reachable 340 mm/s: no
	 * wound-up surplus to unwind first. */
	rig_t r;
	double low, low_ref;
	rig_init(&r, 0.7);
	step_fig_t ref = step_response(&r, 340, 2000);
	double t_ref = drop_to_200(&r, &low_ref);

	rig_init(&r, 0.7);
	step_fig_t f = step_response(&r, 400, 2000);
	CHECK(r.c.faults & MOTOR_FAULT_SATURATED);
	CHECK_NEAR(f.mean, 350, 5);
	CHECK(r.c.w[0].drive >= 950);
	/* The integral term alone is at most full duty: travel error bounded. */
	CHECK(labs((long)r.c.w[0].err) <= 256L * ((1024L << 20) / 32212 + 1));
	double t_back = drop_to_200(&r, &low);
	printf("  to 200 mm/s from saturation at 350: %.3f s (from 340 unsaturated: %.3f s), "
	       "lowest %.1f\n",
	       t_back, t_ref, low);
	CHECK_NEAR(ref.mean, 340, 5);
	CHECK(t_back >= 0 && t_back <= t_ref + 0.06);
	CHECK(low >= 190); /* no undershoot either */
	CHECK_NEAR(r.p.v[0], 200, 5);
}

TEST(test_motor_loop_reversal_and_zero)
{
	rig_t r;
	rig_init(&r, 1.0);
	step_response(&r, 300, 800);
	step_fig_t f = step_response(&r, -300, 1000);
	printf("  +300 -> -300: t95 %.3f s, peak %.1f\n", f.t95, f.peak);
	CHECK(f.t95 > 0 && f.t95 <= 0.6);
	/* The lag the slew limit causes is not integrated: no more than 3 % overshoot (it
	 * would be 4 % if it were). */
	CHECK(f.peak <= 300 * 1.03);
	CHECK_NEAR(f.mean, 300, 7);
	/* A zero command brakes and holds. */
	motor_ctl_set(&r.c, 0, 0, r.now);
	rig_run(&r, 1);
	rig_run(&r, MOTOR_PERIOD_MS);
	CHECK_EQ(r.out[0].mode, MOTOR_BRAKE);
	CHECK_EQ(r.out[1].mode, MOTOR_BRAKE);
	for (int k = 0; k < 2; k++) {
		motor_ctl_set(&r.c, 0, 0, r.now);
		rig_run(&r, 100);
	}
	CHECK(fabs(r.p.v[0]) < 1);
	CHECK_EQ(r.c.state, MOTOR_STATE_RUN);
}

TEST(test_motor_loop_unequal_motors_drive_straight)
{
	/* The integral is of travel: a weaker right motor still covers the same distance. */
	rig_t r;
	rig_init(&r, 1.0);
	r.p.battery[1] = 0.8;
	for (int k = 0; k < 30; k++) {
		motor_ctl_set(&r.c, 250, 250, r.now);
		rig_run(&r, 100);
	}
	double diff = r.p.pos[0] - r.p.pos[1];
	printf("  3 s at 250 mm/s, right motor 80 %%: travel %.1f / %.1f mm\n", r.p.pos[0], r.p.pos[1]);
	CHECK(fabs(diff) <= 10); /* 10 mm in 750: heading error 3.8 deg, all from the rise */
	CHECK_NEAR(r.p.pos[0], 250 * 3.0 - 250 * 0.1, 15);
}

TEST(test_motor_loop_jittery_period)
{
	/* Steps 10..14 ms apart (a busy main loop): the loop uses the real dt. */
	rig_t r;
	rig_init(&r, 1.0);
	r.jitter = 1;
	r.seed = 7;
	double lo = 1e9, hi = -1e9, reported = 0;
	int n = 0;
	uint32_t last = r.c.last_step_ms;
	for (int k = 0; k < 1500; k++) {
		if (k % 100 == 0)
			motor_ctl_set(&r.c, 200, 200, r.now);
		rig_run(&r, 1);
		if (k >= 1000) {
			lo = fmin(lo, r.p.v[0]);
			hi = fmax(hi, r.p.v[0]);
			if (r.c.last_step_ms != last) { /* a step ran: its measured speed */
				reported += r.c.w[0].speed;
				n++;
			}
		}
		last = r.c.last_step_ms;
	}
	printf("  jittery period: %.1f..%.1f mm/s, measured %.1f mm/s on average\n", lo, hi,
	       reported / n);
	CHECK_NEAR((lo + hi) / 2, 200, 6);
	CHECK(hi - lo <= 15);
	CHECK_NEAR(reported / n, 200, 4); /* speeds measured over the real dt */
}

/* ---- Safety --------------------------------------------------------------------------- */

TEST(test_motor_timeout_stops)
{
	rig_t r;
	rig_init(&r, 1.0);
	CHECK_EQ(r.c.state, MOTOR_STATE_OFF);
	motor_ctl_set(&r.c, 300, 300, 0);
	rig_run(&r, MOTOR_CMD_TIMEOUT_MS - 1);
	CHECK_EQ(r.c.state, MOTOR_STATE_RUN);
	CHECK_EQ(r.out[0].mode, MOTOR_DRIVE);
	CHECK(r.p.v[0] > 250);
	rig_run(&r, MOTOR_PERIOD_MS + 1); /* the next step sees the timeout */
	CHECK(r.c.faults & MOTOR_FAULT_TIMEOUT);
	CHECK(r.c.state == MOTOR_STATE_STOPPING || r.c.state == MOTOR_STATE_OFF);
	CHECK(r.out[0].mode == MOTOR_BRAKE && r.out[1].mode == MOTOR_BRAKE);
	rig_run(&r, 200);
	CHECK_EQ(r.c.state, MOTOR_STATE_OFF);
	CHECK(r.out[0].mode == MOTOR_COAST && r.out[1].mode == MOTOR_COAST);
	CHECK_EQ(r.out[0].duty, 0);
	CHECK(fabs(r.p.v[0]) < 12 && fabs(r.p.v[1]) < 12); /* only coasting out */
	/* A new command clears the fault and drives again. */
	motor_ctl_set(&r.c, 100, 100, r.now);
	CHECK_EQ(r.c.faults, 0);
	rig_run(&r, 50);
	CHECK_EQ(r.out[0].mode, MOTOR_DRIVE);

	/* Refreshed commands never time out. */
	rig_init(&r, 1.0);
	for (int k = 0; k < 20; k++) {
		motor_ctl_set(&r.c, 200, 200, r.now);
		rig_run(&r, MOTOR_CMD_TIMEOUT_MS - 2 * MOTOR_PERIOD_MS);
		CHECK_EQ(r.c.state, MOTOR_STATE_RUN);
	}
	CHECK_EQ(r.c.faults, 0);

	/* The timeout is wrap-safe: commands around the 2^32 ms wrap. */
	rig_init(&r, 1.0);
	r.now = 0xFFFFFF00u;
	motor_ctl_set(&r.c, 200, 200, r.now);
	rig_run(&r, 200);
	CHECK_EQ(r.c.state, MOTOR_STATE_RUN);
	rig_run(&r, MOTOR_CMD_TIMEOUT_MS);
	CHECK(r.c.faults & MOTOR_FAULT_TIMEOUT);
}

TEST(test_motor_stop_brakes_then_off)
{
	rig_t r;
	rig_init(&r, 1.0);
	step_response(&r, 300, 600);
	motor_ctl_stop(&r.c, r.now);
	CHECK_EQ(r.c.state, MOTOR_STATE_STOPPING);
	CHECK(r.c.w[0].out.mode == MOTOR_BRAKE);
	uint32_t t0 = r.now;
	while (r.c.state != MOTOR_STATE_OFF && r.now - t0 < 1000)
		rig_run(&r, 1);
	printf("  stop from 300 mm/s: off after %u ms\n", (unsigned)(r.now - t0));
	CHECK(r.now - t0 <= 200);
	CHECK(fabs(r.p.v[0]) < 5);
	CHECK_EQ(r.out[0].mode, MOTOR_COAST);
	/* A stop while off stays off. */
	motor_ctl_stop(&r.c, r.now);
	CHECK_EQ(r.c.state, MOTOR_STATE_OFF);
}

TEST(test_motor_stall_stops)
{
	rig_t r;
	rig_init(&r, 1.0);
	r.p.blocked[1] = 1; /* right wheel held, or its encoder dead */
	uint32_t stop_at = 0;
	for (int k = 0; k < 15 && !stop_at; k++) {
		motor_ctl_set(&r.c, 200, 200, r.now);
		for (int j = 0; j < 100 && !stop_at; j++) {
			rig_run(&r, 1);
			if (r.c.faults & MOTOR_FAULT_STALL)
				stop_at = r.now;
		}
	}
	printf("  blocked wheel: stall detected after %u ms\n", (unsigned)stop_at);
	CHECK(stop_at >= MOTOR_STALL_MS && stop_at <= MOTOR_STALL_MS + 100);
	CHECK(r.c.state != MOTOR_STATE_RUN);
	CHECK(r.out[0].mode == MOTOR_BRAKE || r.out[0].mode == MOTOR_COAST);
}

TEST(test_motor_bad_input)
{
	motor_ctl_t c;
	motor_output_t out[2];
	motor_ctl_init(&c);
	CHECK_EQ(motor_ctl_set(&c, 30000, -30000, 0), 1);
	CHECK(c.faults & MOTOR_FAULT_CLAMPED);
	CHECK_EQ(c.w[0].target, MOTOR_SPEED_LIMIT_MM_S);
	CHECK_EQ(c.w[1].target, -MOTOR_SPEED_LIMIT_MM_S);
	/* Absurd encoder deltas and time jumps: outputs stay in range, no overflow (UBSan in
	 * the fuzz build would say). */
	static const int16_t d[] = { 32767, -32768, 0, 12345, -1, 8000 };
	uint32_t now = 0;
	for (int k = 0; k < 200; k++) {
		now += (k % 7 == 0) ? 100000u : (uint32_t)(k % 5);
		motor_ctl_set(&c, (int16_t)(k * 997), (int16_t)(-k * 331), now);
		motor_ctl_step(&c, now, d[k % 6], d[(k + 3) % 6], out);
		for (int i = 0; i < 2; i++) {
			CHECK(out[i].duty >= -MOTOR_DUTY_FULL && out[i].duty <= MOTOR_DUTY_FULL);
			CHECK(out[i].mode <= MOTOR_BRAKE);
			CHECK(labs((long)c.w[i].err) <= (1L << 30));
		}
	}
	/* The first step after init uses the nominal period, whatever now is. */
	motor_ctl_init(&c);
	CHECK_EQ(motor_ctl_due(&c, 123456), 1);
	motor_ctl_step(&c, 123456, 0, 0, out);
	CHECK_EQ(motor_ctl_due(&c, 123456 + MOTOR_PERIOD_MS - 1), 0);
	CHECK_EQ(motor_ctl_due(&c, 123456 + MOTOR_PERIOD_MS), 1);
	CHECK_EQ(out[0].mode, MOTOR_COAST);
}

TEST(test_motor_status_snapshot)
{
	motor_ctl_t c;
	motor_output_t out[2];
	motor_status_t s;
	motor_ctl_init(&c);
	motor_ctl_set(&c, 100, -50, 0);
	motor_ctl_step(&c, 0, 0, 0, out);
	motor_ctl_status(&c, &s);
	CHECK_EQ(s.target[0], 100);
	CHECK_EQ(s.target[1], -50);
	CHECK_EQ(s.duty[0], out[0].duty);
	CHECK_EQ(s.duty[1], out[1].duty);
	CHECK(s.duty[0] > MOTOR_DEADBAND_DUTY && s.duty[1] < -MOTOR_DEADBAND_DUTY);
	CHECK_EQ(s.mode[0], MOTOR_DRIVE);
	CHECK_EQ(s.state, MOTOR_STATE_RUN);
	motor_ctl_step(&c, MOTOR_PERIOD_MS, 3, -2, out);
	motor_ctl_status(&c, &s);
	CHECK_EQ(s.speed[0], lround(3 * MOTOR_UM_PER_COUNT_Q8 / (MOTOR_PERIOD_MS * 256.0)));
	CHECK_EQ(s.speed[1], lround(-2 * MOTOR_UM_PER_COUNT_Q8 / (MOTOR_PERIOD_MS * 256.0)));
	motor_ctl_stop(&c, 2 * MOTOR_PERIOD_MS);
	motor_ctl_status(&c, &s);
	CHECK_EQ(s.state, MOTOR_STATE_STOPPING);
	CHECK_EQ(s.mode[0], MOTOR_BRAKE);
	CHECK_EQ(s.duty[0], 0);
}

/* ---- Calibration values (motor_cal) ------------------------------------------------------ */

/* a and b hold the same values (field by field: the host pads the struct). */
static int same_cal(const motor_cal_t *a, const motor_cal_t *b)
{
	for (int i = 0; i < MOTOR_SIDES; i++)
		if (a->wheel_10um[i] != b->wheel_10um[i] || a->deadband[i] != b->deadband[i] ||
		    a->ff_q11[i] != b->ff_q11[i] || a->um_per_count_q8[i] != b->um_per_count_q8[i] ||
		    a->bam_per_count[i] != b->bam_per_count[i])
			return 0;
	return a->track_10um == b->track_10um && a->counts_per_rev == b->counts_per_rev &&
	       a->mm_s_per_cdeg_s_q20 == b->mm_s_per_cdeg_s_q20;
}

TEST(test_motor_cal_defaults_match_compile_time_geometry)
{
	/* The defaults' derived values are motor_geometry.h's; motor_cal_update() must give the
	 * same numbers from the settings, or the defaults would behave unlike a recalibration. */
	motor_cal_t c;
	motor_cal_default(&c);
	CHECK_EQ(motor_cal_check(&c), MOTOR_CAL_OK);
	motor_cal_t d = c;
	memset(d.um_per_count_q8, 0, sizeof d.um_per_count_q8);
	memset(d.bam_per_count, 0, sizeof d.bam_per_count);
	d.mm_s_per_cdeg_s_q20 = 0;
	motor_cal_update(&d);
	for (int i = 0; i < MOTOR_SIDES; i++) {
		CHECK_EQ(d.um_per_count_q8[i], MOTOR_UM_PER_COUNT_Q8);
		CHECK_EQ(d.bam_per_count[i], ODOMETRY_BAM_PER_COUNT);
		CHECK_EQ(d.ff_q11[i], motor_cal_ff_q11(MOTOR_FF_SPEED_MM_S));
	}
	CHECK_EQ(d.mm_s_per_cdeg_s_q20, MOTOR_MM_S_PER_CDEG_S_Q20);
	CHECK(same_cal(&c, &motor_cal));
}

TEST(test_motor_cal_update_is_exact)
{
	/* Against the exact rationals, over the accepted ranges: each derived value is the
	 * nearest integer (pi = 355/113 as the compile-time constants take it). */
	unsigned seed = 7;
	for (int k = 0; k < 20000; k++) {
		seed = seed * 1103515245u + 12345u;
		motor_cal_t c;
		motor_cal_default(&c);
		c.wheel_10um[0] = c.wheel_10um[1] =
				(uint16_t)(MOTOR_CAL_WHEEL_MIN +
		                   (seed >> 8) % (MOTOR_CAL_WHEEL_MAX - MOTOR_CAL_WHEEL_MIN + 1));
		seed = seed * 1103515245u + 12345u;
		c.counts_per_rev =
				(uint16_t)(MOTOR_CAL_COUNTS_MIN +
		                   (seed >> 8) % (MOTOR_CAL_COUNTS_MAX - MOTOR_CAL_COUNTS_MIN + 1));
		seed = seed * 1103515245u + 12345u;
		c.track_10um = (uint16_t)(MOTOR_CAL_TRACK_MIN +
		                          (seed >> 8) % (MOTOR_CAL_TRACK_MAX - MOTOR_CAL_TRACK_MIN + 1));
		int8_t chk = motor_cal_check(&c);
		double um_q8 = c.wheel_10um[0] * 10.0 * 355.0 * 256.0 / (113.0 * c.counts_per_rev);
		CHECK_EQ(chk, um_q8 > MOTOR_CAL_UM_PER_COUNT_Q8_MAX + 0.5 ? MOTOR_CAL_ERR_RESOLUTION
		                                                          : MOTOR_CAL_OK);
		if (chk != MOTOR_CAL_OK)
			continue;
		motor_cal_update(&c);
		double bam_half =
				(double)c.wheel_10um[0] * 1073741824.0 / ((double)c.counts_per_rev * c.track_10um);
		double q20 = c.track_10um * 355.0 * 1048576.0 / (113.0 * 3600000.0);
		CHECK_NEAR(c.um_per_count_q8[0], um_q8, 0.5);
		CHECK_NEAR(c.bam_per_count[0], 2.0 * bam_half, 1.0);
		CHECK_EQ(c.bam_per_count[0] % 2, 0);
		CHECK_NEAR(c.mm_s_per_cdeg_s_q20, q20, 0.5);
	}
}

TEST(test_motor_cal_check_ranges)
{
	motor_cal_t c;
	motor_cal_default(&c);
	c.wheel_10um[1] = MOTOR_CAL_WHEEL_MAX + 1;
	CHECK_EQ(motor_cal_check(&c), MOTOR_CAL_ERR_RANGE);
	motor_cal_default(&c);
	c.track_10um = MOTOR_CAL_TRACK_MIN - 1;
	CHECK_EQ(motor_cal_check(&c), MOTOR_CAL_ERR_RANGE);
	motor_cal_default(&c);
	c.deadband[0] = MOTOR_CAL_DEADBAND_MAX + 1;
	CHECK_EQ(motor_cal_check(&c), MOTOR_CAL_ERR_RANGE);
	motor_cal_default(&c);
	c.counts_per_rev = 90; /* a 65 mm wheel at 90 counts: 2.27 mm a count */
	CHECK_EQ(motor_cal_check(&c), MOTOR_CAL_ERR_RESOLUTION);
	c.counts_per_rev = 100; /* 2.04 mm a count */
	CHECK_EQ(motor_cal_check(&c), MOTOR_CAL_OK);
}

TEST(test_motor_cal_ff_round_trip)
{
	for (unsigned v = MOTOR_CAL_FF_MIN_MM_S; v <= MOTOR_CAL_FF_MAX_MM_S; v++) {
		uint16_t q = motor_cal_ff_q11((uint16_t)v);
		if (v <= 1448)
			CHECK_EQ(motor_cal_full_mm_s(q), v);
		else
			CHECK(abs((int)motor_cal_full_mm_s(q) - (int)v) <= 1);
		CHECK_EQ(motor_cal_ff_q11(motor_cal_full_mm_s(q)), q);
	}
}

TEST(test_motor_per_wheel_feed_forward_and_dead_band)
{
	/* Each wheel's own calibration: a right motor 20 % weaker with a 20 % dead band, told so,
	 * needs no help from the integral; told nothing, it does. */
	for (int told = 0; told <= 1; told++) {
		motor_cal_default(&motor_cal);
		if (told) {
			motor_cal.ff_q11[1] = motor_cal_ff_q11(400);
			motor_cal.deadband[1] = 205;
		}
		rig_t r;
		rig_init(&r, 1.0);
		r.p.battery[1] = 0.8;
		r.p.deadband[1] = 205 / 1024.0;
		step_fig_t f = step_response(&r, 200, 1500);
		(void)f;
		double u_i = r.c.w[1].err / 256.0 * MOTOR_DUTY_FULL * (MOTOR_KI_PCT_PER_S / 100.0) /
		             (MOTOR_FF_SPEED_MM_S * 1000.0);
		printf("  right motor at 80 %% gain, 20 %% dead band, %s: integral term %.1f of 1024, "
		       "speed %.1f mm/s\n",
		       told ? "calibrated" : "not calibrated", u_i, r.p.v[1]);
		CHECK_NEAR(r.p.v[1], 200, 6);
		if (told)
			CHECK(fabs(u_i) <= 0.02 * MOTOR_DUTY_FULL);
		else
			CHECK(fabs(u_i) >= 0.05 * MOTOR_DUTY_FULL);
	}
	motor_cal_default(&motor_cal);
}

/* Runs a calibration on the rig (wheels in the air: the plant has no load) to its end. */
static uint8_t run_calibration(rig_t *r, int *ms_taken)
{
	motor_ctl_calibrate(&r->c, r->now);
	uint32_t t0 = r->now;
	while (r->c.state != MOTOR_STATE_OFF && r->now - t0 < 30000)
		rig_run(r, 1);
	*ms_taken = (int)(r->now - t0);
	return r->c.cal_result;
}

TEST(test_motor_calibration_measures_each_motor)
{
	static const struct {
		double gain[2], db[2];
	} motors[] = {
		{ { 1.00, 1.00 }, { 0.10, 0.10 } },
		{ { 0.90, 1.08 }, { 0.07, 0.16 } },
		{ { 1.20, 0.75 }, { 0.30, 0.02 } },
	};
	for (size_t m = 0; m < sizeof motors / sizeof motors[0]; m++) {
		motor_cal_default(&motor_cal);
		rig_t r;
		rig_init(&r, 1.0);
		for (int i = 0; i < 2; i++) {
			r.p.battery[i] = motors[m].gain[i];
			r.p.deadband[i] = motors[m].db[i];
		}
		int ms;
		uint8_t res = run_calibration(&r, &ms);
		CHECK_EQ(res, MOTOR_CAL_DONE);
		for (int i = 0; i < 2; i++) {
			double full = 500.0 * motors[m].gain[i], db = motors[m].db[i] * 1024.0;
			double got_full = motor_cal_full_mm_s(motor_cal.ff_q11[i]);
			printf("  motor %zu %s: dead band %u (true %.1f), full speed %.0f mm/s (true %.0f), %d ms\n",
			       m, i ? "right" : "left", motor_cal.deadband[i], db, got_full, full, ms);
			/* Within 5 %, and within 3 duty counts for a very narrow dead band. */
			CHECK_NEAR(motor_cal.deadband[i], db, fmax(0.05 * db, 3.0));
			CHECK_NEAR(got_full, full, 0.05 * full);
		}
		CHECK(ms <= 13000);
	}
	motor_cal_default(&motor_cal);
}

TEST(test_motor_calibration_turns_wheels_opposite_ways)
{
	/* On the floor by mistake, the robot must only spin on the spot: never both wheels the
	 * same way. */
	motor_cal_default(&motor_cal);
	rig_t r;
	rig_init(&r, 1.0);
	motor_ctl_calibrate(&r.c, r.now);
	int same = 0, driven = 0;
	while (r.c.state == MOTOR_STATE_CALIBRATE) {
		rig_run(&r, 1);
		if (r.out[0].mode == MOTOR_DRIVE || r.out[1].mode == MOTOR_DRIVE)
			driven++;
		if (r.out[0].mode == MOTOR_DRIVE && r.out[1].mode == MOTOR_DRIVE &&
		    (r.out[0].duty > 0) == (r.out[1].duty > 0))
			same++;
	}
	CHECK(driven > 5000);
	CHECK_EQ(same, 0);
	motor_cal_default(&motor_cal);
}

TEST(test_motor_calibration_failures)
{
	int ms;
	/* A blocked wheel: stall. */
	motor_cal_default(&motor_cal);
	rig_t r;
	rig_init(&r, 1.0);
	r.p.blocked[0] = 1;
	CHECK_EQ(run_calibration(&r, &ms), MOTOR_CAL_STALLED);
	CHECK(r.c.faults & MOTOR_FAULT_STALL);
	CHECK(ms < 2000);
	/* A dead band above the low duty: no motion there. */
	rig_init(&r, 1.0);
	r.p.deadband[1] = 0.45;
	uint8_t res = run_calibration(&r, &ms);
	CHECK(res == MOTOR_CAL_NO_MOTION || res == MOTOR_CAL_STALLED);
	/* A wheel that counts backwards (motor or encoder leads swapped). */
	rig_init(&r, 1.0);
	r.p.battery[1] = -1.0;
	CHECK_EQ(run_calibration(&r, &ms), MOTOR_CAL_REVERSED);
	/* A stop, or a wheel command, abandons it and keeps the old figures. */
	rig_init(&r, 1.0);
	motor_ctl_calibrate(&r.c, r.now);
	rig_run(&r, 2000);
	motor_ctl_stop(&r.c, r.now);
	CHECK_EQ(r.c.cal_result, MOTOR_CAL_STOPPED);
	CHECK_EQ(r.c.state, MOTOR_STATE_STOPPING);
	rig_init(&r, 1.0);
	motor_ctl_calibrate(&r.c, r.now);
	rig_run(&r, 3000);
	motor_ctl_set(&r.c, 100, 100, r.now);
	CHECK_EQ(r.c.cal_result, MOTOR_CAL_STOPPED);
	CHECK_EQ(r.c.state, MOTOR_STATE_RUN);
	motor_cal_t d;
	motor_cal_default(&d);
	CHECK(same_cal(&d, &motor_cal));
}
